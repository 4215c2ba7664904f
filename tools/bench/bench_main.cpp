// main() of the Google Benchmark programs (BENCHMARK_MAIN's, plus --version): like every palace
// tool they name the sources they were built from, so that a timing can be traced to a commit.
// --help and the --benchmark_* options stay Google Benchmark's.
#include <benchmark/benchmark.h>

#include "build_info.hpp"

int main(int argc, char** argv) {
  if (palace::tools::PrintVersion(argc, argv)) return 0;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
