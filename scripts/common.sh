#!/usr/bin/env bash
# Shared by the scripts in this folder (sourced, not run): repo root, build directories, timed steps.
#
# Environment knobs (all optional):
#   HYBRIDLOC_BUILD_PREFIX  prefix of the preset build directories: build/${prefix}test, ...
#                           (CMakePresets.json reads the same variable; e.g. HYBRIDLOC_BUILD_PREFIX=me-)
#   HYBRIDLOC_JOBS          parallel build and test jobs (default: nproc)

HYBRIDLOC_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export HYBRIDLOC_BUILD_PREFIX=${HYBRIDLOC_BUILD_PREFIX:-}
HYBRIDLOC_JOBS=${HYBRIDLOC_JOBS:-$(nproc)}

# build_dir PRESET: the binary directory that CMakePresets.json gives that configure preset.
build_dir() {
  echo "$HYBRIDLOC_ROOT/build/${HYBRIDLOC_BUILD_PREFIX}$1"
}

# step NAME COMMAND...: prints the command, runs it, prints how long it took. Fails when it fails.
step() {
  local name=$1 start rc
  shift
  echo "==> [$name] $*"
  start=$(date +%s)
  if "$@"; then rc=0; else rc=$?; fi
  echo "<== [$name] $(($(date +%s) - start)) s$([[ $rc -ne 0 ]] && echo ", FAILED (exit $rc)")"
  return "$rc"
}

# exp3_rate KEY RESULTS_JSON [DECIMALS]: experiment 3's KEY (a rate) of the leading variant of a
# `hybridloc-sim experiments` results.json, in percent; "n/a" when the file or key is missing.
exp3_rate() {
  { grep -o '"experiment3": {[^}]*' "$2" 2>/dev/null || true; } | head -n 1 | { grep -o "\"$1\": [0-9.]*" || true; } |
    awk -v d="${3:-0}" '{ printf "%.*f", d, $2 * 100; found = 1 } END { if (!found) printf "n/a" }'
}

# generate_worlds SIM DIR KIND:SEED...: writes DIR/KIND-SEED.world for each with `SIM generate`, and sets
# the array world_names to home and the KIND-SEED names, in order (the home is built in, no file).
generate_worlds() {
  local sim=$1 dir=$2 w
  shift 2
  world_names=(home)
  for w in "$@"; do
    "$sim" generate --kind "${w%%:*}" --seed "${w##*:}" --out "$dir/${w%%:*}-${w##*:}.world" >/dev/null
    world_names+=("${w%%:*}-${w##*:}")
  done
}
