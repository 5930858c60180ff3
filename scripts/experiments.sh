#!/usr/bin/env bash
# The main job: builds the host simulation (preset `release`) and runs the paper's experiments in the
# built-in simulated home with the rendered camera (pictures from ../shared/data/textures; add
# `--camera features` for the fast feature-level camera); the report lands in out/experiments/report.md.
# Usage: scripts/experiments.sh [hybridloc-sim experiments OPTIONS...]
#   e.g. scripts/experiments.sh --seed 7 --positions 50 --fine paper
# Installs what the build needs first (scripts/deps.sh build).
set -euo pipefail
# shellcheck source=scripts/common.sh
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
cd "$HYBRIDLOC_ROOT"

start=$(date +%s)
sim=$(build_dir release)/host_sim/hybridloc-sim
step deps scripts/deps.sh build
step configure cmake --preset release
step build cmake --build --preset release --parallel "$HYBRIDLOC_JOBS" --target hybridloc-sim
step experiments "$sim" experiments --out out/experiments "$@"
echo "experiments.sh: $(($(date +%s) - start)) s in all"
echo "report: out/experiments/report.md"
