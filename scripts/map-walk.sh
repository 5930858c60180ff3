#!/usr/bin/env bash
# Maps a world the way a robot maps a building, end to end, and localizes on the result; the same places
# on the map `hybridloc-sim record` makes of the same world, for comparison (issue 19):
#   hybridloc-sim walk (the mapper's walk as service requests)
#   -> hybridloc-fw --board sim --sim-world W --stdio (records OUTDIR/walk.mcap)
#   -> hybridloc-sim label-truth (OUTDIR/labels.json: the object outlines a careful person would draw)
#   -> hybridloc-map build --recording OUTDIR/walk.mcap --labels OUTDIR/labels.json (OUTDIR/map.map)
#   -> hybridloc-fw on that map at 50 places of no test (hybridloc-sim poses) -> OUTDIR/places.json
# and hybridloc-sim record + hybridloc-map build --recording (OUTDIR/map-record.map) -> OUTDIR/places-record.json.
# Each places file: a JSON array of {"truth": {"x_mm", "y_mm", "theta_deg"}, "answer": {the localize answer}},
# truth in the map frame (the world's: the labels' origin is the world's first node pose). Also left there:
# poses.txt, record.rec, map-record.map, walk.jsonl, walk-answers.jsonl (the firmware's answers). Prints per map:
# right (localized within 50 mm and 2 deg), loose (localized 50-500 mm or 2-10 deg off: the right place, off
# by the map's node poses), wrong place (localized further off), ambiguous, not localized. The walk is
# recorded by a firmware booted without a map (a robot's first walk).
# Usage: scripts/map-walk.sh WORLD OUTDIR
#   WORLD: a world file (`hybridloc-sim generate ... --out FILE`) or `home` (the built-in home).
#   Environment: MAP_WALK_SEED (the places' seed, default 7), MAP_WALK_COUNT (default 50),
#   MAP_WALK_RECORD_ONLY=1 (only the hybridloc-sim record half), MAP_WALK_PRESET (the CMake preset built and
#   used, default release: build/${HYBRIDLOC_BUILD_PREFIX}release).
set -euo pipefail
# shellcheck source=scripts/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
[[ $# -eq 2 ]] || { sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
world=$1
out=$2
seed=${MAP_WALK_SEED:-7}
count=${MAP_WALK_COUNT:-50}
if [[ $world == home ]]; then
  sim_world=(--builtin home)
  poses_world=()
else
  [[ -f $world ]] || { echo "map-walk: no world file '$world'" >&2; exit 2; }
  world=$(cd "$(dirname "$world")" && pwd)/$(basename "$world")
  sim_world=(--world "$world")
  poses_world=(--world "$world")
fi
mkdir -p "$out"
out=$(cd "$out" && pwd)
cd "$HYBRIDLOC_ROOT"
preset=${MAP_WALK_PRESET:-release}
step configure cmake --preset "$preset" >/dev/null
step build cmake --build --preset "$preset" --parallel "$HYBRIDLOC_JOBS" --target hybridloc-sim hybridloc-map hybridloc-fw
bdir=$(build_dir "$preset")
sim=$bdir/host_sim/hybridloc-sim
map=$bdir/tools/map/hybridloc-map
fw=$bdir/firmware/hybridloc-fw

# places MAP OUT.json: the firmware on MAP at the places of $out/poses.txt; the answers paired with the truth.
places() {
  local map_file=$1 json=$2 requests answers errors
  requests=$(mktemp)
  answers=$(mktemp)
  errors=$(mktemp)
  awk '{ printf "{\"cmd\":\"sim_place\",\"x_mm\":%s,\"y_mm\":%s,\"theta_deg\":%s}\n{\"cmd\":\"localize\"}\n", $1, $2, $3 }
    END { print "{\"cmd\":\"stop\"}" }' "$out/poses.txt" >"$requests"
  "$fw" --board sim --map "$map_file" --sim-world "${world}" --stdio <"$requests" >"$answers" 2>"$errors" ||
    { cat "$errors" >&2; return 1; }
  python3 - "$out/poses.txt" "$answers" "$json" <<'EOF' || return 1
import json, sys
poses = [line.split() for line in open(sys.argv[1]) if line.strip()]
answers = [json.loads(line) for line in open(sys.argv[2]) if line.strip()]
if len(answers) < 2 * len(poses):
    sys.exit("map-walk: the firmware gave %d answers for %d places" % (len(answers), len(poses)))
entries = [{"truth": {"x_mm": float(p[0]), "y_mm": float(p[1]), "theta_deg": float(p[2])}, "answer": answers[2 * k + 1]}
           for k, p in enumerate(poses)]
with open(sys.argv[3], "w") as f:
    json.dump(entries, f, indent=1)
    f.write("\n")
EOF
  rm -f "$requests" "$answers" "$errors"
}

# summary NAME PLACES.json: right / wrong place / ambiguous / not localized.
summary() {
  python3 - "$1" "$2" <<'EOF'
import json, math, sys
right = loose = wrong = ambiguous = lost = 0
errors = []
for e in json.load(open(sys.argv[2])):
    t, a = e["truth"], e["answer"]
    status = a.get("status")
    if status == "localized":
        dx, dy = a["map_x_mm"] - t["x_mm"], a["map_y_mm"] - t["y_mm"]
        d = math.hypot(dx, dy)
        dt = (a["map_theta_deg"] - t["theta_deg"] + 180.0) % 360.0 - 180.0
        if d <= 50.0 and abs(dt) <= 2.0:
            right += 1
            errors.append(d)
            continue
        if d <= 500.0 and abs(dt) <= 10.0:
            loose += 1
            kind = "loose"
        else:
            wrong += 1
            kind = "wrong place"
        print("  %s: (%.1f, %.1f, %.2f) -> %s (%.1f, %.1f, %.2f): %.0f mm, %.2f deg off" % (kind, t["x_mm"], t["y_mm"],
              t["theta_deg"], a.get("node"), a["map_x_mm"], a["map_y_mm"], a["map_theta_deg"], d, dt))
    elif status == "ambiguous":
        ambiguous += 1
    else:
        lost += 1
errors.sort()
median = "%.1f mm" % errors[(len(errors) - 1) // 2] if errors else "-"
print("map-walk: %-34s right %d, loose %d, wrong place %d, ambiguous %d, not localized %d"
      " (median error of the right: %s)" % (sys.argv[1] + ":", right, loose, wrong, ambiguous, lost, median))
EOF
}

# shellcheck disable=SC2016 # the inner shell expands them
step poses sh -c '"$@" >"$0"' "$out/poses.txt" "$sim" poses "${poses_world[@]}" --count "$count" --seed "$seed"
step record "$sim" record "${sim_world[@]}" --out "$out/record.rec"
step map-record "$map" build --recording "$out/record.rec" --out "$out/map-record.map"
step places-record places "$out/map-record.map" "$out/places-record.json"
if [[ ${MAP_WALK_RECORD_ONLY:-0} != 1 ]]; then
  step walk "$sim" walk "${sim_world[@]}" --out "$out/walk.jsonl" --path walk.mcap
  rm -f "$out/walk.mcap"  # record_start never replaces a file
  # No map: the robot's first walk (the service records; localize would say there is no map).
  # shellcheck disable=SC2016 # the inner shell expands them
  step record-walk sh -c '"$1" --board sim --sim-world "$2" --record-dir "$3" --stdio <"$3/walk.jsonl" \
    >"$3/walk-answers.jsonl"' sh "$fw" "$world" "$out"
  if grep -E '"status":"(error|failed)"|recording failed' "$out/walk-answers.jsonl" >&2; then
    echo "map-walk: the firmware refused part of the walk (above; all answers: $out/walk-answers.jsonl)" >&2
    exit 1
  fi
  step label-truth "$sim" label-truth "${sim_world[@]}" --recording "$out/walk.mcap" --out "$out/labels.json"
  step map "$map" build --recording "$out/walk.mcap" --labels "$out/labels.json" --out "$out/map.map"
  step places places "$out/map.map" "$out/places.json"
fi
echo "map-walk: $count places of no test (hybridloc-sim poses --seed $seed) on $(basename "$world"):"
if [[ -f $out/places.json && ${MAP_WALK_RECORD_ONLY:-0} != 1 ]]; then
  summary "the walk's map (map.map)" "$out/places.json"
fi
summary "the record map (map-record.map)" "$out/places-record.json"
