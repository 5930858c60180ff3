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
