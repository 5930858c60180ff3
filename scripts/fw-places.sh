#!/usr/bin/env bash
# Drives one firmware binary with the sim board at COUNT random free places of the built-in home (or of
# the world FW_WORLD) (drawn by `hybridloc-sim poses` from SEED: places of no test) and sums up what it
# answered: `localized` within 50 mm and 2 deg of the truth in the map frame, `localized` but wrong,
# `ambiguous`, `not_localized`; the error median and maximum over the right ones; per answer the
# robot's time (`robot_ms`, the board's clock; `ms` of a firmware that has no `robot_ms`), the CPU time
# (`cpu_ms`) and the views taken: medians and the mean of the views; heap after boot.
# Usage: [FW_WORLD=FILE] [FW_MAP=FILE] scripts/fw-places.sh FW_BINARY BUILD_DIR COUNT SEED [CAMERA]
#        [EMULATOR ARGS...]
#   BUILD_DIR holds tools/map/hybridloc-map and host_sim/hybridloc-sim (e.g. build/release);
#   CAMERA: rendered (default) or features. FW_WORLD: a world file (default: the built-in home; its
#   world frame is taken as the map frame). FW_MAP: a map image built by that camera in that world
#   (default: built here with `hybridloc-map build`, which takes a while with the rendered camera).
#   FW_SWEEP=full asks for the whole sweep as it was before it was ordered and cut short (`"sweep":"full"`;
#   default: the firmware's default). FW_ANSWERS=FILE keeps the answers.
set -euo pipefail
fw=$1
bdir=$2
count=$3
seed=$4
camera=${5:-rendered}
shift $(($# < 5 ? $# : 5))
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
world=${FW_WORLD:-home}
if [[ $world == home ]]; then world_args=(--builtin home); else world_args=(--world "$world"); fi
map=${FW_MAP:-$work/home.map}
if [[ -z ${FW_MAP:-} ]]; then
  "$bdir/tools/map/hybridloc-map" build "${world_args[@]}" --camera "$camera" --out "$map" >/dev/null
fi
pose_args=()
if [[ $world != home ]]; then pose_args=(--world "$world"); fi
"$bdir/host_sim/hybridloc-sim" poses "${pose_args[@]}" --count "$count" --seed "$seed" >"$work/poses"
sweep_key=""
if [[ -n ${FW_SWEEP:-} ]]; then sweep_key=",\"sweep\":\"$FW_SWEEP\""; fi
awk -v sweep="$sweep_key" '{ printf "{\"cmd\":\"sim_place\",\"x_mm\":%s,\"y_mm\":%s,\"theta_deg\":%s}\n{\"cmd\":\"localize\"%s}\n", $1, $2, $3, sweep }
  END { print "{\"cmd\":\"health\"}"; print "{\"cmd\":\"stop\"}" }' "$work/poses" >"$work/requests"
start=$(date +%s)
"$@" "$fw" --board sim --map "$map" --sim-world "$world" --sim-camera "$camera" --stdio \
  <"$work/requests" >"$work/answers" 2>"$work/stderr" || { cat "$work/stderr" >&2; exit 1; }
awk 'NR % 2 == 0' "$work/answers" | head -n "$count" >"$work/localize"
if [[ -n ${FW_ANSWERS:-} ]]; then cp "$work/localize" "$FW_ANSWERS"; fi
paste -d' ' "$work/poses" "$work/localize" | awk -v camera="$camera" -v seed="$seed" -v errors="$work/errors" \
  -v times="$work/times" '
  function num(key,   m) { if (match($0, "\"" key "\":-?[0-9.]+")) { m = substr($0, RSTART, RLENGTH); sub(/.*:/, "", m); return m + 0 } return "" }
  {
    x = $1; y = $2; t = $3; st = $0; sub(/.*"status":"/, "", st); sub(/".*/, "", st)
    robot = num("robot_ms"); if (robot == "") robot = num("ms"); cpu = num("cpu_ms"); if (cpu == "") cpu = "nan"
    print robot, cpu, num("views") > times
    if (st == "localized") {
      dx = num("map_x_mm") - x; dy = num("map_y_mm") - y; dt = num("map_theta_deg") - t
      while (dt > 180) dt -= 360; while (dt < -180) dt += 360
      if (dx * dx <= 2500 && dy * dy <= 2500 && dt * dt <= 4) { right++; print sqrt(dx * dx + dy * dy) > errors }
      else { wrong++; printf "  wrong: (%s, %s, %s) -> (%s, %s, %s)\n", x, y, t, num("map_x_mm"), num("map_y_mm"), num("map_theta_deg") }
    } else if (st == "ambiguous") { amb++; printf "  ambiguous: (%s, %s, %s)\n", x, y, t }
    else { nl++; printf "  not_localized: (%s, %s, %s)\n", x, y, t }
  }
  END {
    printf "fw-places: %s camera, seed %s, %d places: localized right %d, localized wrong %d, ambiguous %d, not_localized %d\n", camera, seed, NR, right + 0, wrong + 0, amb + 0, nl + 0
  }'
if [[ -s $work/errors ]]; then
  sort -g "$work/errors" | awk '{ e[NR] = $1 } END { printf "fw-places: error over the right ones: median %.1f mm, max %.1f mm\n", e[int((NR + 1) / 2)], e[NR] }'
fi
sort -g -k1,1 "$work/times" | awk '{ r[NR] = $1 } END { m = r[int((NR + 1) / 2)]; printf "fw-places: robot_ms median %.1f, max %.1f", m, r[NR] }'
sort -g -k2,2 "$work/times" | awk '{ c[NR] = $2; v += $3 } END { printf "; cpu_ms median %s; views mean %.2f\n", c[int((NR + 1) / 2)], v / NR }'
echo "fw-places: $(grep -o '"allocations_after_boot":[0-9]*' "$work/answers" | tail -n1); $(($(date +%s) - start)) s"
