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
# The MCAP reference reader (@mcap/core, locked in tests/mcap_reference/package-lock.json). Without node
# or the npm registry its test reports itself skipped.
command -v node >/dev/null 2>&1 || scripts/deps.sh node || echo "test.sh: no Node.js"
if command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1; then
  step npm npm ci --no-audit --no-fund --prefix tests/mcap_reference ||
    echo "test.sh: npm ci failed: the MCAP reference check will be reported skipped"
fi
# The labelling page's browser test (tests/browser): headless Chromium, chromedriver, Selenium. Without
# them it reports itself skipped.
command -v chromedriver >/dev/null 2>&1 || scripts/deps.sh browser ||
  echo "test.sh: no chromium / chromedriver / selenium: the labelling page's browser test will be reported skipped"
step configure cmake --preset test
step build cmake --build --preset test --parallel "$HYBRIDLOC_JOBS"
# -V: every test binary's own output (CppUTest's totals line, SKIPPED lines), which .ci/run counts.
step test ctest --preset test -V --parallel "$HYBRIDLOC_JOBS" "$@"
echo "test.sh: host tests passed ($(build_dir test)), $(($(date +%s) - start)) s in all"
