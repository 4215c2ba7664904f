// World files (palace/sim/world.hpp): ParseWorld, and for a world that parses ValidateWorld and
// its YAML form parsed again (ToYaml is meant to be ParseWorld's inverse).
#include "fuzz_support.hpp"
#include "palace/sim/world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto world = palace::sim::ParseWorld(palace::fuzz::AsText(data, size), "fuzz.yaml");
  if (!world) return 0;
  (void)palace::sim::ValidateWorld(*world);
  (void)palace::sim::ParseWorld(palace::sim::ToYaml(*world), "fuzz-again.yaml");
  return 0;
}
