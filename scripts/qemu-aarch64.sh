#!/usr/bin/env bash
# Runs one cross-built aarch64 program under qemu-user with one consistent C library: the loader from the
# cross runtime (-L /usr/aarch64-linux-gnu) and, through LD_LIBRARY_PATH, libc.so.6 and libstdc++ from the
# same place. Without LD_LIBRARY_PATH the cross loader finds the arm64 multiarch libc in
# /lib/aarch64-linux-gnu (installed with libcpputest-dev:arm64 and libstb-dev:arm64), a different glibc
# build, and the program's first pthread_create spins forever. cmake/toolchain-aarch64.cmake runs the test
# binaries the same way.
# Usage: scripts/qemu-aarch64.sh PROGRAM [ARGS...]
set -euo pipefail
runtime=${HYBRIDLOC_CROSS_RUNTIME:-/usr/aarch64-linux-gnu}
exec qemu-aarch64 -L "$runtime" -E "LD_LIBRARY_PATH=$runtime/lib" "$@"
