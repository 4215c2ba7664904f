// MissionNode with a CommandVerifier (MissionNodeOptions::verifier): on memq, in one thread,
// signed commands reach the mission manager; forged, replayed, unsigned and stale ones are
// refused and recorded as events; without a verifier everything is accepted as before. And the
// node's wall clock (a vehicle without palace_sim's steps).
#include <gtest/gtest.h>

#include <cmath>
#include <lcm/lcm-cpp.hpp>

#include "palace/core/data_dir.hpp"
#include "palace/mission/command_auth.hpp"
#include "palace/mission/mission_node.hpp"
#include "palace/mission/mission_plan.hpp"
#include "palace/sim/stereo_rig.hpp"

namespace palace::mission {
namespace {

constexpr std::int64_t kNodeNowUs = 1'800'000'000'000'000;

CommandKey NodeKey(std::uint8_t fill = 0x42) {
  CommandKey k;
  k.secret.assign(32, fill);
  k.source = "test";
  return k;
}

class MissionNodeAuth : public ::testing::Test {
 protected:
  void Build(std::shared_ptr<CommandVerifier> verifier, bool wall_clock = false) {
    ASSERT_TRUE(m_lcm.good());
    auto dir = DataDir();
    ASSERT_TRUE(dir) << dir.error().message;
    auto plan = ReadMissionPlan((*dir / "missions" / "parking_lot.yaml").string());
    ASSERT_TRUE(plan) << plan.error().message;
    auto rig = sim::DefaultStereoRigOfSize(320, 240);
    ASSERT_TRUE(rig) << rig.error().message;
    const RigGeometry geometry{rig->left, rig->right, sim::TBodyFromRig(*rig),
                               rig->camera_pitch_rad};
    auto manager = MissionManager::Create(*plan, geometry, MissionManagerOptions{});
    ASSERT_TRUE(manager) << manager.error().message;
    MissionNodeOptions o;
    o.lockstep = false;
    o.begin_at_start = false;
    o.verifier = std::move(verifier);
    o.wall_clock = wall_clock;
    auto node = MissionNode::Create(&m_lcm, std::move(*manager), o);
    ASSERT_TRUE(node) << node.error().message;
    m_node = std::move(*node);
  }
  // Publishes, dispatches, and returns the event the node recorded for it ("" if none).
  std::string Send(const palace::mission_command_t& c) {
    const std::size_t before = m_node->events().size();
    m_lcm.publish("PALACE_MISSION_COMMAND", &c);
    while (m_lcm.handleTimeout(0) > 0) {
    }
    if (m_node->events().size() == before) return "";
    return m_node->events().back().second;
  }
  static std::shared_ptr<CommandVerifier> Verifier(bool clock = false) {
    VerifierOptions o;
    if (clock) o.clock = [] { return kNodeNowUs; };
    auto v = std::make_shared<CommandVerifier>(o);
    EXPECT_TRUE(v->AddKey(NodeKey()));
    return v;
  }
  static palace::mission_command_t Begin(std::int64_t timestamp_us, const CommandKey& key) {
    palace::mission_command_t c{};
    c.utime = 1'000'000;
    c.seq = 1;
    c.command = palace::mission_command_t::COMMAND_BEGIN;
    c.timestamp_us = timestamp_us;
    SignCommand(key, &c);
    return c;
  }
  lcm::LCM m_lcm{"memq://"};
  std::unique_ptr<MissionNode> m_node;
};

TEST_F(MissionNodeAuth, ASignedCommandReachesTheManager) {
  Build(Verifier(true));
  ASSERT_TRUE(m_node);
  EXPECT_EQ(Send(Begin(kNodeNowUs, NodeKey())), "command begin");
}

TEST_F(MissionNodeAuth, ForgedReplayedUnsignedAndStaleCommandsAreRefusedAsEvents) {
  Build(Verifier(true));
  ASSERT_TRUE(m_node);
  palace::mission_command_t forged = Begin(kNodeNowUs, NodeKey());
  forged.command = palace::mission_command_t::COMMAND_ABORT;  // changed after signing
  EXPECT_EQ(Send(forged).rfind("command refused: forged: bad signature", 0), 0u);
  EXPECT_EQ(Send(Begin(kNodeNowUs, NodeKey(0x13))).rfind("command refused: forged:", 0), 0u);
  palace::mission_command_t unsigned_begin{};
  EXPECT_EQ(Send(unsigned_begin).rfind("command refused: unsigned:", 0), 0u);
  EXPECT_EQ(Send(Begin(kNodeNowUs - 3'600'000'000, NodeKey())).rfind("command refused: stale:", 0),
            0u);

  const palace::mission_command_t good = Begin(kNodeNowUs, NodeKey());
  EXPECT_EQ(Send(good), "command begin");
  EXPECT_EQ(Send(good).rfind("command refused: replayed: timestamp", 0), 0u);
}

TEST_F(MissionNodeAuth, SignedWaypointsAndAutonomyAreCheckedToo) {
  Build(Verifier());
  ASSERT_TRUE(m_node);
  palace::autonomy_level_t a{};
  a.utime = 5;
  a.level = palace::autonomy_level_t::LEVEL_APPROVE_ALL;
  m_lcm.publish("PALACE_AUTONOMY_LEVEL", &a);  // unsigned
  palace::mission_waypoints_t w{};
  w.utime = 6;
  w.mode = palace::mission_waypoints_t::MODE_APPEND;
  w.timestamp_us = kNodeNowUs;
  SignCommand(NodeKey(0x99), &w);  // a wrong key
  m_lcm.publish("PALACE_MISSION_WAYPOINTS", &w);
  while (m_lcm.handleTimeout(0) > 0) {
  }
  ASSERT_GE(m_node->events().size(), 2u);
  const auto& e = m_node->events();
  EXPECT_EQ(e[e.size() - 2].second.rfind("autonomy level refused: unsigned:", 0), 0u);
  EXPECT_EQ(e.back().second.rfind("waypoints refused: forged:", 0), 0u);
}

// Step 4's variables (heading_fuzzy_t on PALACE_HEADING_FUZZY_SET) are the operator's too:
// signed ones are set, unsigned or forged ones refused, and values out of their domain refused
// with the variable named.
TEST_F(MissionNodeAuth, SignedHeadingVariablesAreSetAndBadOnesRefused) {
  Build(Verifier());
  ASSERT_TRUE(m_node);
  auto send = [&](const palace::heading_fuzzy_t& h) {
    m_lcm.publish("PALACE_HEADING_FUZZY_SET", &h);
    while (m_lcm.handleTimeout(0) > 0) {
    }
    return m_node->events().empty() ? std::string() : m_node->events().back().second;
  };
  palace::heading_fuzzy_t h{};
  h.utime = 7;
  h.wind_from_rad = 1.5;
  h.wind_speed_mps = 4;
  h.turbulence = 0.5;
  h.sun_azimuth_rad = h.sun_elevation_rad = NAN;
  h.weight_wind = h.weight_turbulence = h.weight_sun = 1;
  EXPECT_EQ(send(h).rfind("heading variables refused: unsigned:", 0), 0u);
  h.timestamp_us = kNodeNowUs;
  SignCommand(NodeKey(), &h);
  EXPECT_EQ(send(h), "heading variables set");
  h.turbulence = 0.9;  // changed after signing
  EXPECT_EQ(send(h).rfind("heading variables refused: forged:", 0), 0u);
  h.turbulence = 2;
  h.timestamp_us = kNodeNowUs + 1;
  SignCommand(NodeKey(), &h);
  const std::string bad = send(h);
  EXPECT_EQ(bad.rfind("heading variables refused: turbulence must be in [0, 1]", 0), 0u) << bad;
}

TEST_F(MissionNodeAuth, WithoutAVerifierUnsignedCommandsAreAccepted) {
  Build(nullptr);
  ASSERT_TRUE(m_node);
  palace::mission_command_t c{};
  c.utime = 1'000'000;
  c.command = palace::mission_command_t::COMMAND_BEGIN;
  EXPECT_EQ(Send(c), "command begin");
}

// MissionNodeOptions::wall_clock (palace_mission --wall-clock): Tick runs the cycle at each
// 100 ms deadline of the clock it is given, and a loop late by whole cycles skips them, each a
// missed deadline. Times given, not measured.
TEST_F(MissionNodeAuth, OnTheWallClockTheCycleRunsAtEachDeadlineAndCountsTheMissedOnes) {
  Build(nullptr, true);
  ASSERT_TRUE(m_node);
  int statuses = 0;
  struct Counter {
    int* n;
    void On(const lcm::ReceiveBuffer*, const std::string&) { ++*n; }
  } counter{&statuses};
  lcm::Subscription* sub = m_lcm.subscribe("PALACE_MISSION_STATUS", &Counter::On, &counter);
  const TimeUs t0 = kNodeNowUs;
  EXPECT_EQ(m_node->Tick(t0), t0 + 100'000);
  EXPECT_EQ(m_node->Tick(t0 + 50'000), t0 + 100'000);  // not yet
  EXPECT_EQ(m_node->Tick(t0 + 100'000), t0 + 200'000);
  EXPECT_EQ(m_node->timing().cycles, 2);
  EXPECT_EQ(m_node->timing().missed_deadlines, 0);
  EXPECT_EQ(m_node->Tick(t0 + 430'000), t0 + 500'000);  // 200 and 300 ms were missed
  EXPECT_EQ(m_node->timing().cycles, 3);
  EXPECT_EQ(m_node->timing().missed_deadlines, 2);
  // The status goes out on a change of phase and once a second.
  while (m_lcm.handleTimeout(0) > 0) {
  }
  EXPECT_EQ(statuses, 1);
  EXPECT_EQ(m_node->Tick(t0 + 1'000'000), t0 + 1'100'000);
  while (m_lcm.handleTimeout(0) > 0) {
  }
  EXPECT_EQ(statuses, 2);
  EXPECT_EQ(m_node->timing().missed_deadlines, 7);  // and 500–900 ms
  m_lcm.unsubscribe(sub);
}

TEST(MissionNode, TheWallClockAndTheLockStepExcludeEachOther) {
  lcm::LCM lcm("memq://");
  auto dir = DataDir();
  ASSERT_TRUE(dir);
  auto plan = ReadMissionPlan((*dir / "missions" / "parking_lot.yaml").string());
  ASSERT_TRUE(plan);
  auto rig = sim::DefaultStereoRigOfSize(320, 240);
  ASSERT_TRUE(rig);
  auto manager = MissionManager::Create(
      *plan, RigGeometry{rig->left, rig->right, sim::TBodyFromRig(*rig), rig->camera_pitch_rad},
      MissionManagerOptions{});
  ASSERT_TRUE(manager);
  MissionNodeOptions o;
  o.lockstep = true;
  o.wall_clock = true;
  EXPECT_FALSE(MissionNode::Create(&lcm, std::move(*manager), o));
}

}  // namespace
}  // namespace palace::mission
