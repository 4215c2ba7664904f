// Flight-plan CSV files (palace/sim_bus/waypoint_flier.hpp, what palace_fly reads).
#include "fuzz_support.hpp"
#include "palace/sim_bus/waypoint_flier.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)palace::sim_bus::ParseFlightPlan(palace::fuzz::AsText(data, size), "fuzz.csv");
  return 0;
}
