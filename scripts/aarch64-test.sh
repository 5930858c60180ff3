#!/usr/bin/env bash
# Cross-builds base, algo, hal, firmware (and host_sim's library for the sim board) with their test
# binaries for aarch64 (preset `aarch64`, cmake/toolchain-aarch64.cmake), runs every test binary under
# qemu-user through ctest, then checks that the aarch64 hybridloc-fw boots and serves (fw-robot-smoke.sh).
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

echo "aarch64: running ${#binaries[@]} test binaries on aarch64 under qemu-aarch64 -L /usr/aarch64-linux-gnu"
step test ctest --preset aarch64 --output-on-failure --parallel "$HYBRIDLOC_JOBS" "$@"

# The firmware program itself, cross-built, boots under qemu and serves: the robot board (whose devices are
# not there: it must say so and keep serving) answers health and a localize. The sim board's simulated
# devices (threads on ptys) hang under qemu-user at thread start; until that is understood the sim-board
# localize runs on the host build only (tests/contract/test_firmware_e2e.cpp, scripts/fw-check.sh).
fw="$dir/firmware/hybridloc-fw"
machine=$(aarch64-linux-gnu-readelf -h "$fw" | sed -n 's/^ *Machine: *//p')
echo "aarch64: hybridloc-fw: ELF machine '$machine'"
[[ $machine == AArch64 ]] || { echo "aarch64-test.sh: $fw is not an aarch64 binary" >&2; exit 1; }
step firmware scripts/fw-robot-smoke.sh "$fw" qemu-aarch64 -L /usr/aarch64-linux-gnu
