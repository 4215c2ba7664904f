#!/usr/bin/env bash
# The test command: builds palace twice and runs the whole ctest suite on each build —
#   1. Release                                  (build/release)
#   2. AddressSanitizer + UndefinedBehaviorSanitizer (build/asan; -O1 -g1, asserts on, to keep
#      the build short on a 2-core machine), every test except those labelled `regression`:
#      those measure figures (range error, calibration residuals) on long runs whose code the
#      unit and integration tests already drive under the sanitizers, and take half of the
#      sanitized suite's time (CI must stay well under 20 minutes on two cores); and except
#      `slurm` (whole missions through a one-node Slurm: the mission code runs under the
#      sanitizers in the mission suite, the campaign's own code in its unit tests)
#   3. the stereo and tracker suites once more with the portable kernels alone (build/portable,
#      PALACE_PORTABLE_SIMD: what an aarch64 or any non-x86 flight computer builds and runs;
#      src/stereo/simd_targets.hpp), the Middlebury accuracy included; about a minute
#   4. every libFuzzer target for 5 s (scripts/fuzz.sh: build/fuzz, Clang + ASan + UBSan, only
#      the targets' libraries, unity, -O1; about 3.5 minutes from nothing; docs/fuzzing.md):
#      fails on any crash. The crashes once found replay in both suites above (ctest fuzz.*)
# and fails if any build or any test fails. Both are unity builds (CMAKE_UNITY_BUILD: each
# target compiled from a few combined sources, which parses the heavy headers once per batch):
# on two cores that cut the two builds from ~14 to ~9 minutes. A file-local name defined twice
# in one target therefore fails here first; give such helpers distinct names.
# Installs missing Debian packages first.
#
#   scripts/test.sh [ctest arguments...]     e.g. scripts/test.sh -L unit
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh
jobs=$(nproc)

run_suite() {
  local name=$1 exclude=$2
  shift 2
  echo "=== palace: ${name} build ==="
  cmake -S . -B "build/${name}" -G Ninja -DCMAKE_UNITY_BUILD=ON "$@"
  cmake --build "build/${name}" -j "${jobs}"
  echo "=== palace: ${name} tests ==="
  ctest --test-dir "build/${name}" --output-on-failure -j "${jobs}" --timeout 900 ${exclude:+-LE "${exclude}"} \
    "${CTEST_ARGS[@]}"
}

CTEST_ARGS=("$@")
run_suite release '' -DCMAKE_BUILD_TYPE=Release
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  run_suite asan 'regression|slurm' -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
  -DPALACE_SANITIZERS=address,undefined -DPALACE_BUILD_BENCHMARKS=OFF
echo "=== palace: portable stereo and tracker kernels ==="
cmake -S . -B build/portable -G Ninja -DCMAKE_UNITY_BUILD=ON -DCMAKE_BUILD_TYPE=Release \
  -DPALACE_PORTABLE_SIMD=ON -DPALACE_BUILD_BENCHMARKS=OFF
cmake --build build/portable -j "${jobs}" --target palace_stereo_tests palace_track_tests
build/portable/test/palace_stereo_tests --gtest_brief=1  # every test, SharedData* included
build/portable/test/palace_track_tests --gtest_brief=1
bash scripts/fuzz.sh 5
echo "=== palace: Release, ASan+UBSan and portable suites and the fuzzers passed ==="
