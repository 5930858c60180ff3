#!/usr/bin/env bash
# The ablation table of docs/fine_pose.md: experiment 3 (feature-level camera, 100 positions, seed 1,
# with people and removed objects) on the home and on generated worlds, with the default variant and
# with each of its changes switched off in turn (`hybridloc-sim experiments --fine-ablate NAME`,
# names from `hybridloc-sim ablations`: the post-filter table, algo/src/post_filter_steps.cpp). Prints the table; with --write, also puts it into
# docs/fine_pose.md between its ablation-table markers.
# Usage: scripts/ablation.sh [--write] [WORLD_KIND:SEED ...]   (--steps-only: the post-filter table alone)
#   (default: apartment:1 apartment:4 apartment:8 office:1 office:5 office:8)
# Uses build/release (scripts/experiments.sh builds it).
set -euo pipefail
# shellcheck source=scripts/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
cd "$HYBRIDLOC_ROOT"
write=0
if [[ ${1:-} == --write ]]; then write=1; shift; fi
# --steps-only: only the post-filter table (`hybridloc-sim steps`) into docs/fine_pose.md.
if [[ ${1:-} == --steps-only ]]; then
  steps=$(mktemp)
  "$(build_dir release)/host_sim/hybridloc-sim" steps >"$steps"
  awk -v table="$steps" '
    /<!-- post-filter-steps:begin -->/ { print; while ((getline line < table) > 0) print line; skip = 1; next }
    /<!-- post-filter-steps:end -->/ { skip = 0 }
    !skip' docs/fine_pose.md >"$steps.md"
  cp "$steps.md" docs/fine_pose.md
  rm -f "$steps" "$steps.md"
  exit 0
fi
worlds=("$@")
[[ ${#worlds[@]} -gt 0 ]] || worlds=(apartment:1 apartment:4 apartment:8 office:1 office:5 office:8)
sim=$(build_dir release)/host_sim/hybridloc-sim
ablations=$("$sim" ablations | cut -f1)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
generate_worlds "$sim" "$work" "${worlds[@]}"
names=("${world_names[@]}")
jobs=()
for a in default $ablations; do
  for n in "${names[@]}"; do
    args=(experiments --camera features --positions 100 --seed 1 --out "$work/$a/$n")
    [[ $n == home ]] || args+=(--world "$work/$n.world")
    [[ $a == default ]] || args+=(--fine-ablate "$a")
    jobs+=("$(printf '%q ' "$sim" "${args[@]}")")
  done
done
# A run that fails leaves its cells "n/a" (and says so on stderr); the others still make the table.
printf '%s\n' "${jobs[@]}" | xargs -P "$HYBRIDLOC_JOBS" -I{} sh -c '{} >/dev/null' || echo "$(basename "$0"): some runs failed" >&2
# rate KEY FILE: experiment 3's KEY of the leading variant, in percent.
rate() { exp3_rate "$1" "$2" 0; }
table=$work/table.md
{
  printf '| switched off |'
  for n in "${names[@]}"; do printf ' %s |' "$n"; done
  printf '\n|---|'
  for _ in "${names[@]}"; do printf -- '---|'; done
  printf '\n'
  for a in default $ablations; do
    if [[ $a == default ]]; then printf '| nothing (default) |'; else printf '| `%s` |' "$a"; fi
    for n in "${names[@]}"; do
      f=$work/$a/$n/results.json
      printf ' %s / %s / %s |' "$(rate correct_node_rate "$f")" "$(rate localized_rate "$f")" "$(rate wrong_place_rate "$f")"
    done
    printf '\n'
  done
} >"$table"
cat "$table"
if [[ $write -eq 1 ]]; then
  awk -v table="$table" '
    /<!-- ablation-table:begin -->/ { print; while ((getline line < table) > 0) print line; skip = 1; next }
    /<!-- ablation-table:end -->/ { skip = 0 }
    !skip' docs/fine_pose.md >"$work/fine_pose.md"
  cp "$work/fine_pose.md" docs/fine_pose.md
  scripts/ablation.sh --steps-only
  echo "ablation.sh: docs/fine_pose.md updated"
fi
