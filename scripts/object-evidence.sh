#!/usr/bin/env bash
# docs/decisions.md's table "Objects decide where layouts are alike": experiment 3 (feature-level
# camera, 100 positions, seed 1, the scenes as mapped) on the home and generated worlds, with the
# objects' two ways of deciding (the filter's factors, object_evidence; the choice after the filter,
# object_choice) both on (default), each alone, and neither. Each cell: correct node / answered
# `localized` / wrong place, in percent.
# Usage: scripts/object-evidence.sh [WORLD_KIND:SEED ...]
#   (default: apartment:1 apartment:2 apartment:3 office:1 office:2 office:3)
# Uses build/release (scripts/experiments.sh builds it).
set -euo pipefail
# shellcheck source=scripts/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
cd "$HYBRIDLOC_ROOT"
worlds=("$@")
[[ ${#worlds[@]} -gt 0 ]] || worlds=(apartment:1 apartment:2 apartment:3 office:1 office:2 office:3)
sim=$(build_dir release)/host_sim/hybridloc-sim
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
generate_worlds "$sim" "$work" "${worlds[@]}"
names=("${world_names[@]}")
declare -A off=([neither]="object_evidence object_choice" [factors]="object_choice" [choice]="object_evidence"
  [both]="")
ways=(neither factors choice both)
jobs=()
for way in "${ways[@]}"; do
  for n in "${names[@]}"; do
    args=(experiments --camera features --positions 100 --seed 1 --static-scenes --out "$work/$way/$n")
    [[ $n == home ]] || args+=(--world "$work/$n.world")
    for a in ${off[$way]}; do args+=(--fine-ablate "$a"); done
    jobs+=("$(printf '%q ' "$sim" "${args[@]}")")
  done
done
printf '%s\n' "${jobs[@]}" | xargs -P "$HYBRIDLOC_JOBS" -I{} sh -c '{} >/dev/null' || echo "$(basename "$0"): some runs failed" >&2
cell() { echo "$(exp3_rate correct_node_rate "$1" 0) / $(exp3_rate localized_rate "$1" 0) / $(exp3_rate wrong_place_rate "$1" 0)"; }
echo "| world | neither (laser picks) | filter's factors only | choice only | both (default) |"
echo "|---|---|---|---|---|"
for n in "${names[@]}"; do
  row="| ${n/-/ seed } |"
  for way in "${ways[@]}"; do row+=" $(cell "$work/$way/$n/results.json") |"; done
  echo "$row"
done
