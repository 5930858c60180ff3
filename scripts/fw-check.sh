#!/usr/bin/env bash
# Checks one firmware binary end to end: boots hybridloc-fw with the sim board and a map image of the
# built-in home, places the simulated robot, asks for one localization and health, and checks that the
# answer is `localized` within 50 mm and 2 deg of the truth with no heap after boot.
# Usage: scripts/fw-check.sh FW_BINARY MAP_TOOL [EMULATOR ARGS...]
#   e.g. scripts/fw-check.sh build/aarch64/firmware/hybridloc-fw build/test/tools/map/hybridloc-map \
#          scripts/qemu-aarch64.sh
# The map image is written by the host's hybridloc-map: the format is the same on every CPU.
set -euo pipefail
fw=$1
map_tool=$2
shift 2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$map_tool" build --builtin home --out "$work/home.map" >/dev/null
printf '%s\n' '{"cmd":"sim_place","x_mm":6500,"y_mm":1500,"theta_deg":30}' '{"cmd":"localize"}' \
  '{"cmd":"health"}' '{"cmd":"stop"}' >"$work/requests"
start=$(date +%s)
timeout 300 "$@" "$fw" --board sim --map "$work/home.map" --sim-world home --stdio <"$work/requests" >"$work/answers" \
  2>"$work/stderr" || { cat "$work/stderr" >&2; echo "fw-check: hybridloc-fw failed" >&2; exit 1; }
echo "fw-check: $(head -n1 "$work/stderr")"
localize=$(sed -n 2p "$work/answers")
health=$(sed -n 3p "$work/answers")
echo "fw-check: localize -> ${localize:0:240}"
num() { sed -n "s/.*\"$1\":\(-\{0,1\}[0-9.]*\).*/\1/p" <<<"$localize"; }
x=$(num map_x_mm)
y=$(num map_y_mm)
t=$(num map_theta_deg)
ok=$(awk -v x="$x" -v y="$y" -v t="$t" 'BEGIN {
  dx = x - 6500; dy = y - 1500; dt = t - 30;
  print (x != "" && dx * dx <= 2500 && dy * dy <= 2500 && dt * dt <= 4) ? "yes" : "no" }')
if [[ $localize != *'"status":"localized"'* || $ok != yes ]]; then
  echo "fw-check: FAILED: not localized within 50 mm and 2 deg of (6500, 1500, 30)" >&2
  exit 1
fi
if [[ $health != *'"allocations_after_boot":0}'* ]]; then
  echo "fw-check: FAILED: allocations after boot: ${health: -60}" >&2
  exit 1
fi
echo "fw-check: localized at ($x mm, $y mm, $t deg), truth (6500, 1500, 30); no heap after boot; $(($(date +%s) - start)) s"
