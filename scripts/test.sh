#!/usr/bin/env bash
# Builds and runs the whole test suite on this machine (host build, preset `test`).
# Usage: scripts/test.sh [CTEST ARGS...]   e.g. scripts/test.sh -R algo
# Installs what the build needs first (scripts/deps.sh build). Exits non-zero on any failure.
set -euo pipefail
# shellcheck source=scripts/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
cd "$HYBRIDLOC_ROOT"

start=$(date +%s)
step deps scripts/deps.sh build
step configure cmake --preset test
step build cmake --build --preset test --parallel "$HYBRIDLOC_JOBS"
# -V: every test binary's own output (CppUTest's totals line, SKIPPED lines), which .ci/run counts.
step test ctest --preset test -V --parallel "$HYBRIDLOC_JOBS" "$@"
echo "test.sh: host tests passed ($(build_dir test)), $(($(date +%s) - start)) s in all"
