#!/usr/bin/env bash
# Issue 9's table: experiment 3 (feature-level camera, seed 1, with people and removed objects) on
# generated worlds, default variant. Prints one markdown row per world (correct node, answered
# localized / ambiguous / not localized, wrong place) and how many worlds meet wrong place <= 1 % and
# correct node >= 90 %.
# Usage: scripts/worlds.sh [POSITIONS [FIRST_SEED [LAST_SEED]]]   (default: 150 1 10)
# Uses build/release (scripts/experiments.sh builds it).
set -euo pipefail
# shellcheck source=scripts/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
cd "$HYBRIDLOC_ROOT"
positions=${1:-150}
first=${2:-1}
last=${3:-10}
sim=$(build_dir release)/host_sim/hybridloc-sim
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
jobs=()
for kind in apartment office; do
  for ((s = first; s <= last; ++s)); do
    "$sim" generate --kind "$kind" --seed "$s" --out "$work/$kind-$s.world" >/dev/null
    jobs+=("$(printf '%q ' "$sim" experiments --world "$work/$kind-$s.world" --camera features \
      --positions "$positions" --seed 1 --out "$work/$kind-$s")")
  done
done
# A run that fails leaves its cells "n/a" (and says so on stderr); the others still make the table.
printf '%s\n' "${jobs[@]}" | xargs -P "$HYBRIDLOC_JOBS" -I{} sh -c '{} >/dev/null' || echo "$(basename "$0"): some runs failed" >&2
rate() { exp3_rate "$1" "$2" 1; }
echo "| world | correct node | localized | ambiguous | not localized | wrong place |"
echo "|---|---|---|---|---|---|"
meet_wrong=0
meet_correct=0
n=0
for kind in apartment office; do
  for ((s = first; s <= last; ++s)); do
    f=$work/$kind-$s/results.json
    c=$(rate correct_node_rate "$f")
    w=$(rate wrong_place_rate "$f")
    printf '| %s seed %d | %s %% | %s %% | %s %% | %s %% | %s %% |\n' "$kind" "$s" "$c" "$(rate localized_rate "$f")" \
      "$(rate ambiguous_rate "$f")" "$(rate not_localized_rate "$f")" "$w"
    n=$((n + 1))
    awk -v w="$w" 'BEGIN { exit !(w <= 1.0) }' && meet_wrong=$((meet_wrong + 1))
    awk -v c="$c" 'BEGIN { exit !(c >= 90.0) }' && meet_correct=$((meet_correct + 1))
  done
done
echo
echo "worlds.sh: $n worlds, $positions positions each: wrong place <= 1 % on $meet_wrong, correct node >= 90 % on $meet_correct"
