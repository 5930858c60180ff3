#!/usr/bin/env bash
# Builds the libFuzzer targets (hal decoders, map image, world file, CARMEN log and relations, the
# firmware's JSON request/answer and robot config) with clang (-fsanitize=fuzzer,address,undefined) in build/fuzz
# and runs each for a bounded time, starting from the seed corpus in fuzz/corpus/<target>/.
# Exits non-zero when a target crashes, leaks, times out or fails to build; crash inputs are kept
# in build/fuzz/artifacts/<target>/.
#
#   scripts/fuzz.sh                 # every target, 20 s each
#   scripts/fuzz.sh --smoke         # every target, 3 s each (CI)
#   FUZZ_SECONDS=60 scripts/fuzz.sh fuzz_lms_parser
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${FUZZ_BUILD_DIR:-$ROOT/build/fuzz}"
DEFAULT_SECONDS=20
if [[ "${1:-}" == "--smoke" ]]; then
  DEFAULT_SECONDS=3
  shift
fi
SECONDS_PER_TARGET="${FUZZ_SECONDS:-$DEFAULT_SECONDS}"
"$ROOT/scripts/deps.sh" fuzz  # clang and its libFuzzer runtime, when missing
CXX_COMPILER="${FUZZ_CXX:-$(command -v clang++-14 || command -v clang++ || true)}"
ALL_TARGETS=(fuzz_candump_parse fuzz_can_record fuzz_sdo_response fuzz_emcy_heartbeat fuzz_lms_parser fuzz_lms_scan
             fuzz_pgm_header fuzz_map_image fuzz_world_file fuzz_carmen_log fuzz_carmen_relations fuzz_recording_file
             fuzz_line_framer fuzz_json_request fuzz_robot_config)

if [[ -z "$CXX_COMPILER" ]]; then
  echo "fuzz.sh: clang++ not found (install clang-14 and libclang-rt-14-dev)" >&2
  exit 2
fi
if [[ $# -gt 0 ]]; then TARGETS=("$@"); else TARGETS=("${ALL_TARGETS[@]}"); fi

cmake -S "$ROOT/fuzz" -B "$BUILD" -G Ninja -DCMAKE_CXX_COMPILER="$CXX_COMPILER" \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHYBRIDLOC_WERROR=ON >/dev/null
cmake --build "$BUILD" -j2 --target "${TARGETS[@]}"

failed=()
for t in "${TARGETS[@]}"; do
  work="$BUILD/corpus/$t"        # grows as the fuzzer finds new inputs; the seeds stay untouched
  artifacts="$BUILD/artifacts/$t"
  mkdir -p "$work" "$artifacts"
  seeds=()
  [[ -d "$ROOT/fuzz/corpus/$t" ]] && seeds=("$ROOT/fuzz/corpus/$t")
  echo "== $t: ${SECONDS_PER_TARGET}s"
  set +e
  "$BUILD/$t" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "$work" "${seeds[@]}" >"$BUILD/$t.log" 2>&1
  rc=$?
  set -e
  grep -E "^stat::number_of_executed_units|^stat::new_units_added|^#[0-9]+.*DONE" "$BUILD/$t.log" || true
  if [[ $rc -ne 0 ]]; then
    echo "!! $t failed (exit $rc); see $BUILD/$t.log and $artifacts/" >&2
    tail -n 30 "$BUILD/$t.log" >&2
    failed+=("$t")
  fi
done

if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz.sh: FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz.sh: all ${#TARGETS[@]} targets ran ${SECONDS_PER_TARGET}s without a crash"
