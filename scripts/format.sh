#!/usr/bin/env bash
# Formats the C++ sources with clang-format (.clang-format at the root).
# Usage: scripts/format.sh            rewrite files in place
#        scripts/format.sh --check    change nothing; list files that need formatting, exit 1 if any
set -euo pipefail
# shellcheck source=scripts/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
cd "$HYBRIDLOC_ROOT"

check=0
case "${1:-}" in
  "") ;;
  --check) check=1 ;;
  *)
    echo "usage: scripts/format.sh [--check]" >&2
    exit 2
    ;;
esac

command -v clang-format >/dev/null 2>&1 || scripts/deps.sh format

dirs=()
for d in base algo hal firmware mapping host_sim tools tests fuzz; do
  [[ -d $d ]] && dirs+=("$d")
done
mapfile -t files < <(find "${dirs[@]}" -type f \( -name '*.h' -o -name '*.cpp' \) | sort)
if [[ ${#files[@]} -eq 0 ]]; then
  echo "format: no files"
  exit 0
fi

if [[ $check -eq 0 ]]; then
  clang-format -i "${files[@]}"
  echo "format: formatted ${#files[@]} files"
  exit 0
fi

bad=()
for f in "${files[@]}"; do
  clang-format --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [[ ${#bad[@]} -gt 0 ]]; then
  echo "format: ${#bad[@]} of ${#files[@]} files need clang-format (run scripts/format.sh):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "format: ${#files[@]} files clean"
