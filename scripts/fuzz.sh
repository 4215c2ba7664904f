#!/usr/bin/env bash
# The libFuzzer targets (test/fuzz, docs/fuzzing.md): every parser and decoder of external
# bytes — camera models, PFM, world and mission YAML, trajectory and flight-plan CSV, the
# stereo image message, every LCM type, palace_mission's and palace_sim's LCM handlers,
# palace_log's LCM log reader, the Riegl protocol, camera frame headers and the V4L2 capture's
# logic. Configures and builds build/fuzz with Clang (PALACE_FUZZ: AddressSanitizer,
# UndefinedBehaviorSanitizer and libFuzzer's coverage), gathers each target's seed corpus in
# build/fuzz/corpus/<target>/ (the committed seeds and crash regressions of test/fuzz/, the
# generated seeds of palace_fuzz_seeds, the repository's own files of the format; the corpus
# grows from run to run), runs each target in turn for SECONDS, and prints per target its
# executions, coverage (libFuzzer's cov: edges, ft: features) and crashes; the summary is
# build/fuzz/fuzz_summary.json. Exits 1 if any target crashed (its input is in
# build/fuzz/artifacts/<target>/: fix the bug, then copy the input to
# test/fuzz/regressions/<target>/, which ctest's fuzz.<target> replays in every build).
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]
#     SECONDS   per target (default 60)
#     TARGET    only these (default all), e.g. scripts/fuzz.sh 30 pfm rangefinder
# Needs clang and libclang-rt-14-dev (scripts/install-deps.sh). JOBS=N sets the build's jobs.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=60
targets=()
for arg in "$@"; do
  case $arg in
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option '$arg' (try --help)" >&2; exit 2 ;;
    *[!0-9]*) targets+=("$arg") ;;
    *) [[ ${#targets[@]} -eq 0 ]] || { echo "fuzz.sh: SECONDS comes first" >&2; exit 2; }
       seconds=$arg ;;
  esac
done
command -v clang++ > /dev/null || { echo "fuzz.sh: clang++ not found (scripts/install-deps.sh)" >&2; exit 2; }

build=build/fuzz
all_targets=(camera_model pfm world trajectory mission_plan flight_plan rangefinder camera_frame
  v4l2_logic stereo_image lcm_messages mission_node sim_bus lcm_log)
[[ ${#targets[@]} -gt 0 ]] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  [[ " ${all_targets[*]} " == *" $t "* ]] || { echo "fuzz.sh: no target '$t' (${all_targets[*]})" >&2; exit 2; }
done

echo "=== palace: fuzz build ($build) ==="
# Clang warns where GCC does not (-Wdouble-promotion on float → double in the SLAD and stereo
# code): the fuzz build does not fail on warnings; the GCC builds keep -Werror.
# -O1 -g1 and a unity build, as the sanitized suite's (scripts/test.sh): a short build on two
# cores, still fast enough to fuzz.
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DCMAKE_UNITY_BUILD=ON \
  -DPALACE_FUZZ=ON -DPALACE_BUILD_TESTS=OFF -DPALACE_BUILD_BENCHMARKS=OFF \
  -DPALACE_WARNINGS_AS_ERRORS=OFF > "$build.configure.log" 2>&1 \
  || { cat "$build.configure.log" >&2; exit 1; }
cmake --build "$build" --target palace_fuzz -j "${JOBS:-$(nproc)}"
bin=$build/test/fuzz

echo "=== palace: seed corpora ($build/corpus) ==="
rm -rf "$build/generated_seeds"
"$bin/palace_fuzz_seeds" "$build/generated_seeds"
# The repository's own files of each format (tracked files only; at most 256 KiB each).
repo_files() {
  git ls-files -- "$@" 2> /dev/null | while read -r f; do
    [[ -f $f && $(stat -c %s "$f") -le 262144 ]] && echo "$f"
  done
}
for t in "${targets[@]}"; do
  corpus=$build/corpus/$t
  mkdir -p "$corpus"
  for dir in "test/fuzz/seeds/$t" "test/fuzz/regressions/$t" "$build/generated_seeds/$t"; do
    [[ -d $dir ]] && cp -f "$dir"/* "$corpus"/ 2> /dev/null || true
  done
  case $t in
    world) files=$(repo_files 'data/worlds/*.yaml') ;;
    mission_plan) files=$(repo_files 'data/missions/*.yaml') ;;
    camera_model) files=$(repo_files '*.cahv' '*.cahvor' '*.cmod' '*camera*.yaml') ;;
    pfm) files=$(repo_files '*.pfm') ;;
    trajectory | flight_plan) files=$(repo_files '*.csv') ;;
    *) files="" ;;
  esac
  for f in $files; do cp -f "$f" "$corpus/repo_$(echo "$f" | tr '/' '_')"; done
done

echo "=== palace: fuzzing, ${seconds} s per target ==="
summary=$build/fuzz_summary.json
mkdir -p "$build/logs"
failed=0
rows=()
printf '%-14s %8s %12s %8s %8s %8s\n' target seconds executions cov ft crashes
for t in "${targets[@]}"; do
  artifacts=$build/artifacts/$t
  mkdir -p "$artifacts"
  log=$build/logs/$t.log
  before=$(find "$artifacts" -type f | wc -l)
  start=$(date +%s)
  set +e
  # -close_fd_mask=3: the targets' own messages (refusals) stay out of the log; libFuzzer's
  # and the sanitizers' reports do not.
  nice "$bin/palace_fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -close_fd_mask=3 -artifact_prefix="$artifacts/" \
    "$build/corpus/$t" > "$log" 2>&1
  rc=$?
  set -e
  wall=$(($(date +%s) - start))
  after=$(find "$artifacts" -type f | wc -l)
  crashes=$((after - before))
  if [[ $rc -ne 0 && $crashes -eq 0 ]]; then crashes=1; fi  # died without an artifact
  # (A target that crashes on its corpus stops before any status line.)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  stats=$(grep -Eo 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1 || true)
  cov=$(echo "$stats" | awk '{print $2}')
  ft=$(echo "$stats" | awk '{print $4}')
  printf '%-14s %8s %12s %8s %8s %8s\n' "$t" "$wall" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$crashes"
  if [[ $crashes -ne 0 ]]; then
    failed=1
    echo "  crashed: $log; input in $artifacts/" >&2
    grep -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error)' "$log" | head -3 | sed 's/^/  /' >&2 || true
  fi
  rows+=("$(printf '{"target": "%s", "seconds": %s, "executions": %s, "coverage_edges": %s, "features": %s, "crashes": %s}' \
    "$t" "$wall" "${execs:-null}" "${cov:-null}" "${ft:-null}" "$crashes")")
done
{
  echo "["
  for i in "${!rows[@]}"; do
    sep=","
    [[ $i -eq $((${#rows[@]} - 1)) ]] && sep=""
    echo "  ${rows[$i]}$sep"
  done
  echo "]"
} > "$summary"
echo "summary: $summary"
if [[ $failed -ne 0 ]]; then
  echo "=== palace: fuzzing found crashes ===" >&2
  exit 1
fi
echo "=== palace: fuzzing found no crash ==="
