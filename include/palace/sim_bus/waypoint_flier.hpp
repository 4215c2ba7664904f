// A scripted flight over the bus, no vision: take-off, waypoints (each held for its hover
// time), landing at the last one — what palace_fly does, and the speed benchmark's mission.
// It talks only LCM (vehicle_waypoint_t, vehicle_command_t out; dynamic_state_t,
// waypoint_achieved_t, vehicle_status_t in), so it flies palace_sim or a real vehicle alike;
// in lock-step it answers every step through a bus::LockstepClient.
#pragma once

#include <Eigen/Core>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "palace/bus/lockstep.hpp"
#include "palace/core/expected.hpp"
#include "palace/dynamic_state_t.hpp"
#include "palace/vehicle_status_t.hpp"
#include "palace/waypoint_achieved_t.hpp"

namespace palace::sim_bus {

struct FlightWaypoint {
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Zero();  // NED, D < 0
  double yaw_rad = 0;                                      // NaN: keep
  double hover_s = 0;                                      // held after it is achieved
  double speed_mps = 0;                                    // 0: the vehicle's default
};

// CSV: north_m,east_m,down_m[,yaw_deg[,hover_s[,speed_mps]]] per line; '#' comments and a
// header line of names are skipped. Errors name the line and the field.
Expected<std::vector<FlightWaypoint>> ReadFlightPlan(const std::string& path);
Expected<std::vector<FlightWaypoint>> ParseFlightPlan(const std::string& text,
                                                      const std::string& name);

struct FlierOptions {
  std::string client_id = "palace_fly";
  bool lockstep = true;
  double takeoff_d_m = 0;           // 0: the first waypoint's D
  double waypoint_timeout_s = 180;  // simulated (vehicle) time per leg
  bool land = true;
};

struct LegResult {
  int waypoint_id = 0;                      // 0 = take-off, 1.. = the plan's waypoints
  double requested_s = 0, achieved_s = -1;  // vehicle time
  Eigen::Vector3d achieved_p_inertial_m = Eigen::Vector3d::Zero();
};

struct FlightResult {
  bool done = false, failed = false;
  std::string failure;
  std::vector<LegResult> legs;
  std::optional<palace::vehicle_status_t> touchdown;  // the status that reported it
  double end_s = 0;
};

class WaypointFlier {
 public:
  static Expected<std::unique_ptr<WaypointFlier>> Create(lcm::LCM* lcm,
                                                         std::vector<FlightWaypoint> plan,
                                                         const FlierOptions& options);
  ~WaypointFlier();
  // Call in the handle loop (registration).
  void Poll();
  const FlightResult& result() const { return m_result; }
  bool finished() const { return m_result.done || m_result.failed; }

 private:
  WaypointFlier(lcm::LCM* lcm, std::vector<FlightWaypoint> plan, const FlierOptions& options)
      : m_lcm(lcm), m_plan(std::move(plan)), m_options(options) {}
  void OnStep(const palace::sim_step_t& step);
  void OnState(const lcm::ReceiveBuffer*, const std::string&, const palace::dynamic_state_t* m);
  void OnAchieved(const lcm::ReceiveBuffer*, const std::string&,
                  const palace::waypoint_achieved_t* m);
  // Raw, decoded by msgs::DecodeMessage: its string would make LCM's typed decode throw.
  void OnStatus(const lcm::ReceiveBuffer* rbuf, const std::string&);
  void Act(TimeUs now_us);
  void SendWaypoint(int id, const FlightWaypoint& wp, TimeUs now_us);
  void SendLand(TimeUs now_us);
  void Fail(const std::string& why);

  lcm::LCM* m_lcm;
  std::vector<FlightWaypoint> m_plan;
  FlierOptions m_options;
  std::unique_ptr<bus::LockstepClient> m_client;
  std::vector<lcm::Subscription*> m_subscriptions;

  enum class Phase { kWaitState, kFlying, kHovering, kLanding, kDone };
  Phase m_phase = Phase::kWaitState;
  int m_leg = -1;  // index into m_result.legs of the leg flown
  TimeUs m_leg_start_us = 0, m_hover_until_us = 0, m_now_us = 0;
  std::optional<palace::dynamic_state_t> m_state;
  std::optional<int> m_achieved_id;
  std::int64_t m_rejected_at_start = -1, m_rejected = 0;
  std::string m_last_rejection;
  std::optional<palace::vehicle_status_t> m_touchdown;
  std::int64_t m_seq_waypoint = 0, m_seq_command = 0;
  FlightResult m_result;
};

}  // namespace palace::sim_bus
