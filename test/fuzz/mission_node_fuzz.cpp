// palace_mission's LCM handlers (palace/mission/mission_node.hpp) on hostile messages: one
// mission manager's node on a memq:// bus, made once (as palace_mission runs for a whole
// flight, so state carries from input to input), and a second one that requires signed
// operator messages (command_auth.hpp) with a clock. The first byte picks a channel the nodes
// subscribe to (MissionNode's inputs, then the simulator's step), the rest is published on it
// raw: every decoder and handler, and on a step the 10 Hz cycle, sees the bytes.
#include <lcm/lcm-cpp.hpp>
#include <memory>

#include "fuzz_support.hpp"
#include "palace/bus/lockstep.hpp"
#include "palace/mission/mission_node.hpp"
#include "palace/mission/mission_plan.hpp"
#include "palace/sim/stereo_rig.hpp"

namespace {

using namespace palace;

// data/missions/parking_lot.yaml's shape: a short flight and a landing.
constexpr const char* kMission = R"(
waypoints:
  - {ne_m: [0, 0], height_m: 15}
  - {ne_m: [-13, 28], height_m: 15, yaw_deg: -90}
  - {ne_m: [-13, 9], height_m: 15, yaw_deg: -90, land: true}
rally: {ne_m: [0, 0], height_m: 20}
autonomy: full
approval_timeout_s: 30
landing: {survey_height_m: 12, search_radius_m: 100, glide_step_m: 6}
)";

// The channels in the order the first byte picks them (fuzz_seeds.cpp writes the same).
constexpr const char* kChannels[] = {"PALACE_DYNAMIC_STATE",     "PALACE_LASER_RANGE",
                                     "PALACE_STEREO_IMAGES",     "PALACE_WAYPOINT_ACHIEVED",
                                     "PALACE_VEHICLE_STATUS",    "PALACE_MISSION_COMMAND",
                                     "PALACE_MISSION_WAYPOINTS", "PALACE_AUTONOMY_LEVEL",
                                     "PALACE_HEADING_FUZZY_SET", bus::kSimStepChannel};

std::unique_ptr<mission::MissionNode> MakeNode(lcm::LCM* lcm, const char* client_id,
                                               std::shared_ptr<mission::CommandVerifier> verifier) {
  auto plan = mission::ParseMissionPlan(kMission, "fuzz mission");
  PALACE_FUZZ_CHECK(plan.has_value());
  auto rig = sim::DefaultStereoRigOfSize(64, 48);  // fuzz_seeds.cpp's frames are this size
  PALACE_FUZZ_CHECK(rig.has_value());
  const mission::RigGeometry geometry{rig->left, rig->right, sim::TBodyFromRig(*rig),
                                      rig->camera_pitch_rad};
  mission::MissionManagerOptions mo;
  mo.deterministic = true;
  auto manager = mission::MissionManager::Create(*plan, geometry, mo);
  PALACE_FUZZ_CHECK(manager.has_value());
  mission::MissionNodeOptions no;
  no.client_id = client_id;
  no.verifier = std::move(verifier);
  auto node = mission::MissionNode::Create(lcm, std::move(*manager), no);
  PALACE_FUZZ_CHECK(node.has_value());
  return std::move(*node);
}

struct Bus {
  lcm::LCM lcm{"memq://"};
  std::unique_ptr<mission::MissionNode> open, signed_only;
  Bus() {
    PALACE_FUZZ_CHECK(lcm.good());
    open = MakeNode(&lcm, "palace_mission", nullptr);
    mission::VerifierOptions vo;
    vo.clock = [] { return std::int64_t{1'767'225'600'000'000}; };  // 2026-01-01
    auto verifier = std::make_shared<mission::CommandVerifier>(vo);
    PALACE_FUZZ_CHECK(verifier->AddKey({0, std::vector<std::uint8_t>(32, 0x5a), "fuzz key"}).ok());
    signed_only = MakeNode(&lcm, "palace_mission_signed", verifier);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Bus* bus = new Bus;  // never destroyed: the nodes live for the whole run
  if (size < 1) return 0;
  constexpr std::size_t kCount = sizeof(kChannels) / sizeof(kChannels[0]);
  bus->lcm.publish(kChannels[data[0] % kCount], data + 1, static_cast<unsigned>(size - 1));
  // Deliver it, and what the nodes published in answer (bounded: nothing subscribes to their
  // outputs, but a step makes each publish a few).
  for (int i = 0; i < 64 && bus->lcm.handleTimeout(0) > 0; ++i) {
  }
  bus->open->Poll();
  bus->signed_only->Poll();
  return 0;
}
