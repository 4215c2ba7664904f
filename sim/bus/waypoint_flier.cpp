#include "palace/sim_bus/waypoint_flier.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "palace/msgs/decode.hpp"
#include "palace/vehicle_command_t.hpp"
#include "palace/vehicle_waypoint_t.hpp"

namespace palace::sim_bus {
namespace {

constexpr double kPi = 3.14159265358979323846;

Expected<double> Field(const std::string& text, const std::string& where, const char* what) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  while (used < text.size() && (text[used] == ' ' || text[used] == '\t' || text[used] == '\r'))
    ++used;
  if (used == 0 || used != text.size() || !std::isfinite(v))
    return MakeError(ErrorCode::kParseError,
                     where + ": " + what + " '" + text + "' is not a finite number");
  return v;
}

}  // namespace

Expected<std::vector<FlightWaypoint>> ParseFlightPlan(const std::string& text,
                                                      const std::string& name) {
  std::vector<FlightWaypoint> plan;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  static const char* const kNames[] = {"north_m", "east_m",  "down_m",
                                       "yaw_deg", "hover_s", "speed_mps"};
  while (std::getline(in, line)) {
    ++line_no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (std::isalpha(static_cast<unsigned char>(line[first])) && plan.empty()) continue;  // header
    std::vector<std::string> fields;
    std::stringstream ls(line);
    std::string f;
    while (std::getline(ls, f, ','))
      fields.push_back(f);
    const std::string where = name + " line " + std::to_string(line_no);
    if (fields.size() < 3 || fields.size() > 6)
      return MakeError(ErrorCode::kParseError,
                       where +
                           ": expected 3 to 6 fields (north_m,east_m,down_m[,yaw_deg[,hover_s"
                           "[,speed_mps]]]), got " +
                           std::to_string(fields.size()));
    double v[6] = {0, 0, 0, 0, 0, 0};
    for (std::size_t i = 0; i < fields.size(); ++i) {
      auto x = Field(fields[i], where, kNames[i]);
      if (!x) return x.error();
      v[i] = *x;
    }
    FlightWaypoint wp;
    wp.p_inertial_m = Eigen::Vector3d(v[0], v[1], v[2]);
    wp.yaw_rad = fields.size() > 3 ? v[3] * kPi / 180.0 : std::nan("");
    wp.hover_s = v[4];
    wp.speed_mps = v[5];
    if (wp.p_inertial_m.z() >= 0)
      return MakeError(
          ErrorCode::kInvalidArgument,
          where + ": down_m must be negative (above the take-off point), got " + fields[2]);
    if (wp.hover_s < 0 || wp.hover_s > 3600)
      return MakeError(ErrorCode::kInvalidArgument, where + ": hover_s must be in [0, 3600]");
    if (wp.speed_mps < 0 || wp.speed_mps > 10)
      return MakeError(ErrorCode::kInvalidArgument, where + ": speed_mps must be in [0, 10]");
    plan.push_back(wp);
  }
  if (plan.empty()) return MakeError(ErrorCode::kInvalidArgument, name + ": no waypoints");
  return plan;
}

Expected<std::vector<FlightWaypoint>> ReadFlightPlan(const std::string& path) {
  std::ifstream in(path);
  if (!in) return MakeError(ErrorCode::kNotFound, "flight plan " + path + ": cannot be opened");
  std::stringstream text;
  text << in.rdbuf();
  if (text.str().size() > (1u << 20))
    return MakeError(ErrorCode::kInvalidArgument, "flight plan " + path + ": larger than 1 MiB");
  return ParseFlightPlan(text.str(), "flight plan " + path);
}

Expected<std::unique_ptr<WaypointFlier>> WaypointFlier::Create(lcm::LCM* lcm,
                                                               std::vector<FlightWaypoint> plan,
                                                               const FlierOptions& options) {
  if (plan.empty()) return MakeError(ErrorCode::kInvalidArgument, "flier: empty flight plan");
  if (!(options.waypoint_timeout_s > 0))
    return MakeError(ErrorCode::kInvalidArgument, "flier: waypoint timeout must be > 0");
  std::unique_ptr<WaypointFlier> f(new WaypointFlier(lcm, std::move(plan), options));
  WaypointFlier* self = f.get();
  f->m_subscriptions.push_back(
      lcm->subscribe("PALACE_DYNAMIC_STATE", &WaypointFlier::OnState, self));
  f->m_subscriptions.push_back(
      lcm->subscribe("PALACE_WAYPOINT_ACHIEVED", &WaypointFlier::OnAchieved, self));
  f->m_subscriptions.push_back(
      lcm->subscribe("PALACE_VEHICLE_STATUS", &WaypointFlier::OnStatus, self));
  auto client = bus::LockstepClient::Create(
      lcm, options.client_id, [self](const palace::sim_step_t& s) { self->OnStep(s); });
  if (!client) return client.error();
  f->m_client = std::move(*client);
  // Real time: it follows the steps as ticks and answers none.
  if (!options.lockstep) f->m_client->Unregister();
  return f;
}

WaypointFlier::~WaypointFlier() {
  for (lcm::Subscription* s : m_subscriptions)
    m_lcm->unsubscribe(s);
}

void WaypointFlier::Poll() {
  if (m_client && m_options.lockstep) m_client->Poll();
}

void WaypointFlier::OnState(const lcm::ReceiveBuffer*, const std::string&,
                            const palace::dynamic_state_t* m) {
  m_state = *m;
}

void WaypointFlier::OnAchieved(const lcm::ReceiveBuffer*, const std::string&,
                               const palace::waypoint_achieved_t* m) {
  m_achieved_id = m->waypoint_id;
  if (m_leg >= 0 && m_result.legs[m_leg].waypoint_id == m->waypoint_id &&
      m_result.legs[m_leg].achieved_s < 0) {
    m_result.legs[m_leg].achieved_s = UsToSeconds(m->utime);
    m_result.legs[m_leg].achieved_p_inertial_m =
        Eigen::Vector3d(m->p_inertial_m[0], m->p_inertial_m[1], m->p_inertial_m[2]);
  }
}

void WaypointFlier::OnStatus(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  palace::vehicle_status_t status;
  if (!msgs::DecodeMessage(rbuf->data, rbuf->data_size, &status)) return;
  const palace::vehicle_status_t* m = &status;
  if (m_rejected_at_start < 0) m_rejected_at_start = m->rejected_count;
  m_rejected = m->rejected_count;
  m_last_rejection = m->last_rejection;
  if (m->touched_down && !m_touchdown) m_touchdown = *m;
}

void WaypointFlier::OnStep(const palace::sim_step_t& step) {
  m_now_us = step.utime;
  if (!finished()) Act(step.utime);
}

void WaypointFlier::Fail(const std::string& why) {
  m_result.failed = true;
  m_result.failure = why;
  m_result.end_s = UsToSeconds(m_now_us);
  m_phase = Phase::kDone;
}

void WaypointFlier::SendWaypoint(int id, const FlightWaypoint& wp, TimeUs now_us) {
  palace::vehicle_waypoint_t m;
  m.utime = now_us;
  m.seq = m_seq_waypoint++;
  m.waypoint_id = id;
  for (int i = 0; i < 3; ++i)
    m.p_inertial_m[i] = wp.p_inertial_m[i];
  m.speed_mps = wp.speed_mps;
  m.yaw_rad = wp.yaw_rad;
  m_lcm->publish("PALACE_VEHICLE_WAYPOINT", &m);
  LegResult leg;
  leg.waypoint_id = id;
  leg.requested_s = UsToSeconds(now_us);
  m_result.legs.push_back(leg);
  m_leg = static_cast<int>(m_result.legs.size()) - 1;
  m_leg_start_us = now_us;
  m_achieved_id.reset();
  m_phase = Phase::kFlying;
}

void WaypointFlier::SendLand(TimeUs now_us) {
  palace::vehicle_command_t m;
  m.utime = now_us;
  m.seq = m_seq_command++;
  m.command = palace::vehicle_command_t::COMMAND_LAND;
  const Eigen::Vector3d& p = m_plan.back().p_inertial_m;
  for (int i = 0; i < 3; ++i)
    m.p_inertial_m[i] = p[i];
  m.yaw_rad = std::nan("");
  m_lcm->publish("PALACE_VEHICLE_COMMAND", &m);
  m_leg_start_us = now_us;
  m_phase = Phase::kLanding;
}

void WaypointFlier::Act(TimeUs now_us) {
  if (m_rejected_at_start >= 0 && m_rejected > m_rejected_at_start)
    return Fail("the vehicle refused a request: " + m_last_rejection);
  const double leg_s = UsToSeconds(now_us - m_leg_start_us);
  switch (m_phase) {
    case Phase::kWaitState: {
      if (!m_state || m_rejected_at_start < 0) return;  // no state or status yet
      // Take-off: straight up from where the vehicle stands to the first waypoint's height.
      FlightWaypoint up;
      up.p_inertial_m = Eigen::Vector3d(
          m_state->p_inertial_m[0], m_state->p_inertial_m[1],
          m_options.takeoff_d_m < 0 ? m_options.takeoff_d_m : m_plan.front().p_inertial_m.z());
      up.yaw_rad = std::nan("");
      SendWaypoint(0, up, now_us);
      return;
    }
    case Phase::kFlying: {
      const int id = m_result.legs[m_leg].waypoint_id;
      if (m_achieved_id && *m_achieved_id == id) {
        const double hover_s = id == 0 ? 0.0 : m_plan[id - 1].hover_s;
        m_hover_until_us = now_us + SecondsToUs(hover_s);
        m_phase = Phase::kHovering;
        return;
      }
      if (leg_s > m_options.waypoint_timeout_s)
        return Fail("waypoint " + std::to_string(id) + " not achieved in " +
                    std::to_string(m_options.waypoint_timeout_s) + " s");
      return;
    }
    case Phase::kHovering: {
      if (now_us < m_hover_until_us) return;
      const int next = m_result.legs[m_leg].waypoint_id + 1;
      if (next <= static_cast<int>(m_plan.size()))
        return SendWaypoint(next, m_plan[next - 1], now_us);
      if (!m_options.land) {
        m_result.done = true;
        m_result.end_s = UsToSeconds(now_us);
        m_phase = Phase::kDone;
        return;
      }
      return SendLand(now_us);
    }
    case Phase::kLanding: {
      if (m_touchdown) {
        m_result.touchdown = m_touchdown;
        m_result.done = true;
        m_result.end_s = UsToSeconds(now_us);
        m_phase = Phase::kDone;
        return;
      }
      if (leg_s > m_options.waypoint_timeout_s)
        return Fail("no touchdown " + std::to_string(m_options.waypoint_timeout_s) +
                    " s after the landing command");
      return;
    }
    case Phase::kDone:
      return;
  }
}

}  // namespace palace::sim_bus
