// Mission files (palace/mission/mission_plan.hpp): ParseMissionPlan (the YAML mission) and
// ParseLandingSettings (palace_mission --landing's text) of the same bytes.
#include "fuzz_support.hpp"
#include "palace/mission/mission_plan.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace palace::mission;
  const std::string text = palace::fuzz::AsText(data, size);
  auto plan = ParseMissionPlan(text, "fuzz.yaml");
  if (plan && plan->Validate()) (void)plan->nominal_landing_ne_m();
  LandingSettings settings;
  (void)ParseLandingSettings(text, "--landing", &settings);
  return 0;
}
