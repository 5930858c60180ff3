#!/usr/bin/env bash
# Boots one firmware binary with the robot board on a machine without its devices and checks that it
# serves: health names the missing devices, a localize answers not_localized with the reason, no heap
# after boot, exit 0 after stop. Bounded: the binary gets 120 s.
# Usage: scripts/fw-robot-smoke.sh FW_BINARY [EMULATOR ARGS...]
set -euo pipefail
fw=$1
shift
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf 'can_interface = hlcan9\nlaser_front = %s/no-laser-front\nlaser_back = %s/no-laser-back\ncamera = %s/no-camera\ncalibration = %s/no-calib.yml\n' \
  "$work" "$work" "$work" "$work" >"$work/robot.conf"
printf '%s\n' '{"cmd":"health"}' '{"cmd":"localize"}' '{"cmd":"health"}' '{"cmd":"stop"}' >"$work/requests"
rc=0
timeout 120 "$@" "$fw" --board robot --config "$work/robot.conf" --map "$work/no.map" --stdio <"$work/requests" \
  >"$work/answers" 2>"$work/stderr" || rc=$?
echo "fw-robot-smoke: $(head -n1 "$work/stderr")"
[[ $rc -eq 0 ]] || { cat "$work/stderr" >&2; echo "fw-robot-smoke: FAILED: exit $rc" >&2; exit 1; }
health=$(sed -n 1p "$work/answers")
localize=$(sed -n 2p "$work/answers")
health2=$(sed -n 3p "$work/answers")
echo "fw-robot-smoke: localize -> $localize"
check() { [[ $2 == *"$3"* ]] || { echo "fw-robot-smoke: FAILED: $1 lacks $3: $2" >&2; exit 1; }; }
check health "$health" '"board":"robot"'
check health "$health" '"laser_front":{"state":"down"'
check health "$health" '"loaded":false'
check health "$health" '"pipeline":"not ready","pipeline_reason":"stereo calibration'
check health "$health" 'no-calib.yml: No such file or directory'
check localize "$localize" '"status":"not_localized"'
check localize "$localize" 'no.map'
check health "$health2" '"allocations_after_boot":0}'
check stop "$(sed -n 4p "$work/answers")" '"status":"stopping"'
echo "fw-robot-smoke: the firmware booted, named its missing devices and map, answered and stopped"
