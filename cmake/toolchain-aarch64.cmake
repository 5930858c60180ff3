# Cross toolchain for the robot's onboard computer: aarch64 Linux, Debian's cross compiler.
#
# Needs (scripts/deps.sh aarch64): g++-aarch64-linux-gnu, libc6-dev-arm64-cross, qemu-user and the arm64
# CppUTest (libcpputest-dev:arm64, after `dpkg --add-architecture arm64`).
#
# Where things are on Debian 12:
#   /usr/aarch64-linux-gnu          the cross C/C++ runtime (libc, libstdc++, the dynamic loader)
#   /usr/lib/aarch64-linux-gnu      arm64 multiarch -dev packages (libCppUTest.a, cpputest.pc)
#   /usr/include                    architecture-independent headers (Eigen, CppUTest); the cross g++
#                                   searches it last, after its own headers
#   /usr/share/eigen3/cmake         Eigen's CMake package (header-only, so the host copy serves any target)
#
# Test binaries run through CMAKE_CROSSCOMPILING_EMULATOR, so `ctest` runs them under qemu-user.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(HYBRIDLOC_CROSS_TRIPLE aarch64-linux-gnu)
set(HYBRIDLOC_CROSS_RUNTIME /usr/${HYBRIDLOC_CROSS_TRIPLE})
set(HYBRIDLOC_CROSS_MULTIARCH_LIBDIR /usr/lib/${HYBRIDLOC_CROSS_TRIPLE})

set(CMAKE_C_COMPILER ${HYBRIDLOC_CROSS_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${HYBRIDLOC_CROSS_TRIPLE}-g++)

# Where find_package/find_library/find_path look. Two target roots:
#   /usr/aarch64-linux-gnu   the cross runtime (libstdc++, libc, libm resolve here: its lib/)
#   /                        Debian multiarch: /usr/lib/aarch64-linux-gnu holds the arm64 -dev packages.
#                            CMAKE_LIBRARY_ARCHITECTURE (aarch64-linux-gnu, detected from the compiler) picks
#                            that directory; the host's libraries, in /usr/lib/x86_64-linux-gnu, are not searched
# Programs (pkg-config) come from the host. Packages may come from the host too: the only one we use is
# Eigen's, which is header-only.
set(CMAKE_FIND_ROOT_PATH ${HYBRIDLOC_CROSS_RUNTIME} /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# pkg-config reads the arm64 .pc files only (never the host's), with no sysroot prefix.
set(ENV{PKG_CONFIG_LIBDIR} ${HYBRIDLOC_CROSS_MULTIARCH_LIBDIR}/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "")

# The loader comes from the cross runtime (-L); LD_LIBRARY_PATH makes libc.so.6 come from there too.
# Without it the loader finds the arm64 multiarch libc (pulled in by libcpputest-dev:arm64), a different
# glibc build than the cross loader: the first pthread_create then spins forever under qemu.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;${HYBRIDLOC_CROSS_RUNTIME};-E;LD_LIBRARY_PATH=${HYBRIDLOC_CROSS_RUNTIME}/lib)
