// palace_mission on the bus: the MissionManager's inputs from LCM messages (docs/messages.md),
// its 10 Hz cycle driven by the simulator's steps (lock-step or real-time ticks) or by this
// machine's clock (MissionNodeOptions::wall_clock, a vehicle without the simulator), and its
// outputs published. Per cycle it measures its own latency and counts missed deadlines (a
// cycle over 100 ms of wall time), reported in mission_status_t.
#pragma once

#include <array>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "palace/bus/lockstep.hpp"
#include "palace/mission/command_auth.hpp"
#include "palace/mission/mission_manager.hpp"
#include "palace/mission_status_t.hpp"

namespace palace::mission {

// What the node hears (besides palace_sim's steps, bus/lockstep.hpp) and what it publishes
// (docs/messages.md): a replay (mission_replay.hpp) feeds the first and compares the second.
inline constexpr std::array<const char*, 9> kMissionInputChannels = {
    "PALACE_DYNAMIC_STATE",     "PALACE_LASER_RANGE",    "PALACE_STEREO_IMAGES",
    "PALACE_WAYPOINT_ACHIEVED", "PALACE_VEHICLE_STATUS", "PALACE_MISSION_COMMAND",
    "PALACE_MISSION_WAYPOINTS", "PALACE_AUTONOMY_LEVEL", "PALACE_HEADING_FUZZY_SET"};
inline constexpr std::array<const char*, 9> kMissionOutputChannels = {
    "PALACE_VEHICLE_WAYPOINT", "PALACE_VEHICLE_COMMAND", "PALACE_CAMERA_CONTROL",
    "PALACE_NAV_SOURCE",       "PALACE_HEADING_FUZZY",   "PALACE_POSITION_ESTIMATE",
    "PALACE_SLAD_RESULT",      "PALACE_TRACKER_STATUS",  "PALACE_MISSION_STATUS"};

struct MissionNodeOptions {
  std::string client_id = "palace_mission";
  bool lockstep = true;
  // The cycle on this machine's clock, Tick() called from the handle loop, instead of
  // palace_sim's steps: a vehicle without the simulator. Every source must stamp its messages
  // on the same clock (µs since the Unix epoch, LCM's utime convention).
  bool wall_clock = false;
  bool begin_at_start = true;  // BEGIN as soon as the vehicle reports (the main job, campaigns)
  bool verbose = false;        // events on stderr
  // Set: commands, waypoints and autonomy levels must be signed (command_auth.hpp); refused
  // ones are events ("command refused: forged: ..."). Null: all are accepted (simulation).
  std::shared_ptr<CommandVerifier> verifier;
};

// Per-cycle timing of the 10 Hz loop (wall clock).
struct CycleTiming {
  std::int64_t cycles = 0, missed_deadlines = 0;
  double last_ms = 0, max_ms = 0;
  std::vector<double> cycle_ms;  // every cycle's latency, for percentiles
};

class MissionNode {
 public:
  static Expected<std::unique_ptr<MissionNode>> Create(lcm::LCM* lcm,
                                                       std::unique_ptr<MissionManager> manager,
                                                       const MissionNodeOptions& options);
  ~MissionNode();
  void Poll();  // in the handle loop (lock-step registration)
  // wall_clock: runs the cycle when its 100 ms deadline has come (now_us on the messages'
  // clock); cycles the loop was too late for are skipped, each a missed deadline. Returns when
  // the next cycle is due.
  TimeUs Tick(TimeUs now_us);
  MissionManager& manager() { return *m_manager; }
  const MissionManager& manager() const { return *m_manager; }
  const CycleTiming& timing() const { return m_timing; }
  // Every event line with its simulated time, for the report.
  const std::vector<std::pair<TimeUs, std::string>>& events() const { return m_events; }
  // A fatal error of the cycle (the run should stop), empty if none.
  const std::string& failure() const { return m_failure; }

 private:
  MissionNode(lcm::LCM* lcm, std::unique_ptr<MissionManager> manager,
              const MissionNodeOptions& options)
      : m_lcm(lcm), m_manager(std::move(manager)), m_options(options) {}
  void OnStep(const palace::sim_step_t& step);
  void OnMessage(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void RunCycle(TimeUs now_us);
  void Publish(TimeUs now_us);
  void PublishStatus(TimeUs now_us);
  void PublishHeading(const HeadingOut& heading);

  lcm::LCM* m_lcm;
  std::unique_ptr<MissionManager> m_manager;
  MissionNodeOptions m_options;
  std::unique_ptr<bus::LockstepClient> m_client;
  std::vector<lcm::Subscription*> m_subscriptions;
  CycleOutputs m_out;
  CycleTiming m_timing;
  std::vector<std::pair<TimeUs, std::string>> m_events;
  std::string m_failure;
  bool m_begun = false;
  Phase m_last_phase = Phase::kIdle;
  TimeUs m_last_status_us = -1;
  TimeUs m_next_cycle_us = -1;         // wall_clock: the next cycle's deadline
  std::optional<bool> m_cameras_sent;  // camera_control_t's last state
  TimeUs m_cameras_sent_us = -1;
  std::int64_t m_seq = 0, m_image_seq = 0;
  cv::Mat m_left, m_right;  // decoded frames (reused)
};

}  // namespace palace::mission
