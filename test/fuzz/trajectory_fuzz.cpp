// Trajectory CSV files (palace/sim/trajectory.hpp, what palace_render --trajectory reads).
#include "fuzz_support.hpp"
#include "palace/sim/trajectory.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto trajectory = palace::sim::ParseTrajectoryCsv(palace::fuzz::AsText(data, size), "fuzz.csv");
  if (trajectory) (void)palace::sim::TrajectoryToCsv(*trajectory);
  return 0;
}
