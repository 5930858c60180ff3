#!/usr/bin/env bash
# Drives one firmware binary with the sim board at COUNT random free places of the built-in home (drawn
# by `hybridloc-sim poses` from SEED: places of no test) and sums up what it answered: `localized`
# within 50 mm and 2 deg of the truth in the map frame, `localized` but wrong, `ambiguous`,
# `not_localized`; the error median and maximum over the right ones; heap after boot.
# Usage: scripts/fw-places.sh FW_BINARY BUILD_DIR COUNT SEED [CAMERA] [EMULATOR ARGS...]
#   BUILD_DIR holds tools/map/hybridloc-map and host_sim/hybridloc-sim (e.g. build/release);
#   CAMERA: rendered (default) or features.
set -euo pipefail
fw=$1
bdir=$2
count=$3
seed=$4
camera=${5:-rendered}
shift $(($# < 5 ? $# : 5))
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bdir/tools/map/hybridloc-map" build --builtin home --camera "$camera" --out "$work/home.map" >/dev/null
"$bdir/host_sim/hybridloc-sim" poses --count "$count" --seed "$seed" >"$work/poses"
awk '{ printf "{\"cmd\":\"sim_place\",\"x_mm\":%s,\"y_mm\":%s,\"theta_deg\":%s}\n{\"cmd\":\"localize\"}\n", $1, $2, $3 }
  END { print "{\"cmd\":\"health\"}"; print "{\"cmd\":\"stop\"}" }' "$work/poses" >"$work/requests"
start=$(date +%s)
"$@" "$fw" --board sim --map "$work/home.map" --sim-world home --sim-camera "$camera" --stdio \
  <"$work/requests" >"$work/answers" 2>"$work/stderr" || { cat "$work/stderr" >&2; exit 1; }
awk 'NR % 2 == 0' "$work/answers" | head -n "$count" >"$work/localize"
paste -d' ' "$work/poses" "$work/localize" | awk -v camera="$camera" -v seed="$seed" -v errors="$work/errors" '
  function num(key,   m) { if (match($0, "\"" key "\":-?[0-9.]+")) { m = substr($0, RSTART, RLENGTH); sub(/.*:/, "", m); return m + 0 } return "" }
  {
    x = $1; y = $2; t = $3; st = $0; sub(/.*"status":"/, "", st); sub(/".*/, "", st)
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
echo "fw-places: $(grep -o '"allocations_after_boot":[0-9]*' "$work/answers" | tail -n1); $(($(date +%s) - start)) s"
