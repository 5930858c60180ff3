#!/usr/bin/env bash
# Cross-builds base, algo, hal, firmware (and host_sim's library for the sim board) with their test
# binaries for aarch64 (preset `aarch64`, cmake/toolchain-aarch64.cmake), runs every test binary under
# qemu-user through ctest, then checks that the aarch64 hybridloc-fw boots and serves with the robot board (fw-robot-smoke.sh)
# and localizes with the sim board (fw-check.sh).
# Usage: scripts/aarch64-test.sh [CTEST ARGS...]
# Installs the cross toolchain, qemu-user and the arm64 CppUTest first (scripts/deps.sh build aarch64).
set -euo pipefail
# shellcheck source=scripts/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
cd "$HYBRIDLOC_ROOT"

start=$(date +%s)
dir=$(build_dir aarch64)
step deps scripts/deps.sh build aarch64
step configure cmake --preset aarch64
step build cmake --build --preset aarch64 --parallel "$HYBRIDLOC_JOBS"

# What is about to run, and proof that it is aarch64 code.
mapfile -t binaries < <(find "$dir/tests" -maxdepth 1 -type f -name 'hybridloc_*_tests' -perm -u+x | sort)
if [[ ${#binaries[@]} -eq 0 ]]; then
  echo "aarch64-test.sh: no test binaries in $dir/tests" >&2
  exit 1
fi
echo "aarch64: $(qemu-aarch64 --version | head -n1)"
for bin in "${binaries[@]}"; do
  machine=$(aarch64-linux-gnu-readelf -h "$bin" | sed -n 's/^ *Machine: *//p')
  echo "aarch64: $(basename "$bin"): ELF machine '$machine'"
  if [[ $machine != AArch64 ]]; then
    echo "aarch64-test.sh: $bin is not an aarch64 binary" >&2
    exit 1
  fi
done

echo "aarch64: running ${#binaries[@]} test binaries on aarch64 under qemu-aarch64 (scripts/qemu-aarch64.sh)"
# -V: every test binary's own output (CppUTest's totals line, SKIPPED lines), which .ci/run counts.
step test ctest --preset aarch64 -V --parallel "$HYBRIDLOC_JOBS" "$@"

# The firmware program itself, cross-built, boots under qemu and serves:
# - the robot board (whose devices are not there: it must say so and keep serving) answers health and a
#   localize (fw-robot-smoke.sh);
# - the sim board, with the simulated drives on the socketpair and the simulated lasers on ptys, answers a
#   localize within 50 mm and 2 deg of the placed pose with no heap after boot (fw-check.sh). The map image
#   comes from the host's hybridloc-map (the format is the same on every CPU).
fw="$dir/firmware/hybridloc-fw"
machine=$(aarch64-linux-gnu-readelf -h "$fw" | sed -n 's/^ *Machine: *//p')
echo "aarch64: hybridloc-fw: ELF machine '$machine'"
[[ $machine == AArch64 ]] || { echo "aarch64-test.sh: $fw is not an aarch64 binary" >&2; exit 1; }
step firmware-robot scripts/fw-robot-smoke.sh "$fw" scripts/qemu-aarch64.sh
host_dir=$(build_dir test)
if [[ ! -x $host_dir/tools/map/hybridloc-map ]]; then
  step host-map-tool-configure cmake --preset test
  step host-map-tool cmake --build --preset test --target hybridloc-map --parallel "$HYBRIDLOC_JOBS"
fi
step firmware-sim scripts/fw-check.sh "$fw" "$host_dir/tools/map/hybridloc-map" scripts/qemu-aarch64.sh
