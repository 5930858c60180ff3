#!/usr/bin/env bash
# Installs the Debian packages a task needs, and only those that are missing.
#
# Usage: scripts/deps.sh GROUP...
#   build    compiler, CMake, Ninja, pkg-config, Eigen, CppUTest, stb, nlohmann-json, zstd, lz4, cpp-httplib
#            (host build, tests; cpp-httplib: `hybridloc-map label`, the labelling page's server)
#   aarch64  aarch64 cross compiler, qemu-user, arm64 CppUTest, stb (cross build, tests under qemu)
#   fuzz     clang with its sanitizer/libFuzzer runtime
#   format   clang-format                                            (scripts/format.sh)
#   peers    PCL and OpenCV: optional, for the benchmarks' peers only (large)
#   node     Node.js and npm (the MCAP reference reader of tests/mcap_reference: npm ci there)
#   browser  headless Chromium, its WebDriver and Selenium (tests/browser: the labelling page)
#
# Idempotent: when every package is there it changes nothing and needs no root. Otherwise it runs
# `apt-get update` once and installs the missing ones, non-interactively, as root (or through sudo).
# It never removes a package (apt-get --no-remove): a conflict is an error, not a silent removal.
set -euo pipefail

usage() {
  sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'
}

# Packages per group. An `:arch` suffix names a foreign architecture (multiarch).
group_packages() {
  case "$1" in
    build) echo "cmake ninja-build g++ pkg-config libeigen3-dev libcpputest-dev libstb-dev nlohmann-json3-dev libzstd-dev liblz4-dev libcpp-httplib-dev" ;;
    aarch64) echo "g++-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user libcpputest-dev:arm64 libstb-dev:arm64" ;;
    fuzz) echo "clang libclang-rt-14-dev" ;;
    format) echo "clang-format" ;;
    peers) echo "libpcl-dev libopencv-dev" ;;
    node) echo "nodejs npm" ;;
    browser) echo "chromium chromium-driver python3-selenium" ;;
    *) return 1 ;;
  esac
}

log() { echo "deps: $*"; }

# True when the package (optionally NAME:ARCH) is installed. A bare name means the native architecture or
# an architecture-independent package; a bare dpkg-query would also match another architecture's copy.
is_installed() {
  local pkg=$1 candidates status
  if [[ $pkg == *:* ]]; then
    candidates=("$pkg")
  else
    candidates=("$pkg:$(dpkg --print-architecture)" "$pkg:all")
  fi
  for c in "${candidates[@]}"; do
    status=$(dpkg-query -W -f='${Status}' "$c" 2>/dev/null || true)
    [[ $status == "install ok installed" ]] && return 0
  done
  return 1
}

# Runs a command as root: directly when we are root, else through sudo.
as_root() {
  if [[ $(id -u) -eq 0 ]]; then
    "$@"
  elif command -v sudo >/dev/null 2>&1; then
    sudo -- "$@"
  else
    echo "deps: must run as root (or have sudo) to install: $*" >&2
    exit 1
  fi
}

if [[ $# -eq 0 ]]; then
  usage >&2
  exit 2
fi
if [[ $1 == -h || $1 == --help ]]; then
  usage
  exit 0
fi

wanted=()
need_arm64=0
for group in "$@"; do
  if ! pkgs=$(group_packages "$group"); then
    echo "deps: unknown group '$group'" >&2
    usage >&2
    exit 2
  fi
  [[ $group == aarch64 ]] && need_arm64=1
  read -r -a list <<<"$pkgs"
  wanted+=("${list[@]}")
done

if ! command -v dpkg-query >/dev/null 2>&1 || ! command -v apt-get >/dev/null 2>&1; then
  echo "deps: this script needs Debian's dpkg and apt-get (Debian 12 is the supported machine)" >&2
  exit 1
fi

need_update=0
if [[ $need_arm64 -eq 1 ]] && ! dpkg --print-foreign-architectures | grep -qx arm64; then
  log "adding the arm64 architecture (dpkg --add-architecture arm64)"
  as_root dpkg --add-architecture arm64
  need_update=1
fi

missing=()
for pkg in "${wanted[@]}"; do
  if ! is_installed "$pkg"; then
    missing+=("$pkg")
  fi
done

if [[ ${#missing[@]} -eq 0 && $need_update -eq 0 ]]; then
  log "all present: ${wanted[*]}"
  exit 0
fi

export DEBIAN_FRONTEND=noninteractive
apt_opts=(-q -y -o DPkg::Lock::Timeout=600 -o Dpkg::Options::=--force-confdef -o Dpkg::Options::=--force-confold)

log "apt-get update"
as_root env DEBIAN_FRONTEND=noninteractive apt-get "${apt_opts[@]}" update
if [[ ${#missing[@]} -gt 0 ]]; then
  log "installing: ${missing[*]}"
  as_root env DEBIAN_FRONTEND=noninteractive apt-get "${apt_opts[@]}" --no-install-recommends --no-remove \
    install "${missing[@]}"
fi

still=()
for pkg in "${missing[@]}"; do
  is_installed "$pkg" || still+=("$pkg")
done
if [[ ${#still[@]} -gt 0 ]]; then
  echo "deps: still missing after apt-get install: ${still[*]}" >&2
  exit 1
fi
log "installed: ${missing[*]:-(nothing; package indexes updated)}"
