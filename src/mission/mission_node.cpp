#include "palace/mission/mission_node.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "palace/autonomy_level_t.hpp"
#include "palace/bus/image_codec.hpp"
#include "palace/camera_control_t.hpp"
#include "palace/dynamic_state_t.hpp"
#include "palace/heading_fuzzy_t.hpp"
#include "palace/laser_range_t.hpp"
#include "palace/mission_command_t.hpp"
#include "palace/mission_waypoints_t.hpp"
#include "palace/msgs/decode.hpp"
#include "palace/nav_source_t.hpp"
#include "palace/position_estimate_t.hpp"
#include "palace/slad_result_t.hpp"
#include "palace/stereo_image_pair_t.hpp"
#include "palace/tracker_status_t.hpp"
#include "palace/vehicle_command_t.hpp"
#include "palace/vehicle_status_t.hpp"
#include "palace/vehicle_waypoint_t.hpp"
#include "palace/waypoint_achieved_t.hpp"

namespace palace::mission {
namespace {

constexpr TimeUs kCycleUs = 100'000;  // 10 Hz (§3.2.1)

// heading_fuzzy_t's inputs to HeadingInputs or back: the fields share their names.
template <typename From, typename To>
void CopyHeadingFields(const From& from, To* to) {
  to->wind_from_rad = from.wind_from_rad;
  to->wind_speed_mps = from.wind_speed_mps;
  to->turbulence = from.turbulence;
  to->sun_azimuth_rad = from.sun_azimuth_rad;
  to->sun_elevation_rad = from.sun_elevation_rad;
  to->weight_wind = from.weight_wind;
  to->weight_turbulence = from.weight_turbulence;
  to->weight_sun = from.weight_sun;
}

// Through msgs::DecodeMessage: lcm-gen's decode throws on hostile lengths (msgs/decode.hpp).
template <typename T>
bool Decode(const lcm::ReceiveBuffer* rbuf, T* m) {
  return msgs::DecodeMessage(rbuf->data, rbuf->data_size, m);
}

std::int8_t StatusState(Phase p) {
  using S = palace::mission_status_t;
  switch (p) {
    case Phase::kIdle:
      return S::STATE_IDLE;
    case Phase::kTakeoff:
    case Phase::kWaypoints:
      return S::STATE_FLYING;
    case Phase::kPaused:
      return S::STATE_PAUSED;
    case Phase::kReview:
      return S::STATE_REVIEW_SITE;
    case Phase::kSpiral:
    case Phase::kSurveyFly:
    case Phase::kSurveySettle:
    case Phase::kAnalysing:
    case Phase::kCentre:
      return S::STATE_SEARCHING;
    case Phase::kGlide:
    case Phase::kFinal:
      return S::STATE_DESCENDING;
    case Phase::kLanded:
      return S::STATE_LANDED;
    case Phase::kAbortReverse:
    case Phase::kAbortClimb:
    case Phase::kAbortFly:
    case Phase::kAborted:
      return S::STATE_ABORTED;
  }
  return S::STATE_IDLE;
}

}  // namespace

Expected<std::unique_ptr<MissionNode>> MissionNode::Create(lcm::LCM* lcm,
                                                           std::unique_ptr<MissionManager> manager,
                                                           const MissionNodeOptions& options) {
  if (lcm == nullptr || !lcm->good())
    return MakeError(ErrorCode::kInvalidArgument, "mission node: LCM is not usable");
  std::unique_ptr<MissionNode> n(new MissionNode(lcm, std::move(manager), options));
  MissionNode* self = n.get();
  for (const char* channel : kMissionInputChannels)
    n->m_subscriptions.push_back(lcm->subscribe(channel, &MissionNode::OnMessage, self));
  if (options.wall_clock && options.lockstep)
    return MakeError(ErrorCode::kInvalidArgument,
                     "mission node: the wall clock and palace_sim's lock-step exclude each other");
  n->m_timing.cycle_ms.reserve(36'000);  // an hour of cycles
  if (options.wall_clock) return n;      // no simulator steps to follow
  auto client = bus::LockstepClient::Create(
      lcm, options.client_id, [self](const palace::sim_step_t& s) { self->OnStep(s); });
  if (!client) return client.error();
  n->m_client = std::move(*client);
  if (!options.lockstep) n->m_client->Unregister();
  return n;
}

TimeUs MissionNode::Tick(TimeUs now_us) {
  if (!m_options.wall_clock || !m_failure.empty()) return now_us + kCycleUs;
  if (m_next_cycle_us < 0) m_next_cycle_us = now_us;
  if (now_us < m_next_cycle_us) return m_next_cycle_us;
  // Late by whole cycles: those are skipped (each a missed deadline), not run in a burst.
  const TimeUs late_cycles = (now_us - m_next_cycle_us) / kCycleUs;
  m_timing.missed_deadlines += late_cycles;
  RunCycle(now_us);
  m_next_cycle_us += (late_cycles + 1) * kCycleUs;
  return m_next_cycle_us;
}

MissionNode::~MissionNode() {
  for (lcm::Subscription* s : m_subscriptions)
    m_lcm->unsubscribe(s);
}

void MissionNode::Poll() {
  if (m_client && m_options.lockstep) m_client->Poll();
}

void MissionNode::OnMessage(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  MissionManager& m = *m_manager;
  // Signed operator messages (m_options.verifier): a refusal is an event.
  const auto refused = [this](const auto& msg, const char* what) {
    const Status st = m_options.verifier ? m_options.verifier->Verify(msg) : Status{};
    if (!st) {
      m_events.emplace_back(msg.utime, std::string(what) + " refused: " + st.error().message);
      if (m_options.verbose)
        std::fprintf(stderr, "palace_mission: %s\n", m_events.back().second.c_str());
    }
    return !st;
  };
  if (channel == "PALACE_DYNAMIC_STATE") {
    palace::dynamic_state_t s;
    if (!Decode(rbuf, &s)) return;
    StateIn in;
    in.t_us = s.utime;
    in.attitude = {s.roll_rad, s.pitch_rad, s.yaw_rad};
    in.p_inertial_m = Eigen::Vector3d(s.p_inertial_m[0], s.p_inertial_m[1], s.p_inertial_m[2]);
    in.v_inertial_mps =
        Eigen::Vector3d(s.v_inertial_mps[0], s.v_inertial_mps[1], s.v_inertial_mps[2]);
    m.OnState(in);
  } else if (channel == "PALACE_LASER_RANGE") {
    palace::laser_range_t l;
    if (!Decode(rbuf, &l)) return;
    m.OnLaser(l.utime, l.valid ? std::optional<double>(l.range_m) : std::nullopt);
  } else if (channel == "PALACE_STEREO_IMAGES") {
    palace::stereo_image_pair_t p;
    if (!Decode(rbuf, &p)) return;
    if (!bus::DecodeStereoPair(p, &m_left, &m_right)) return;
    m_image_seq = p.seq;
    m.OnFrame(p.utime, m_left, m_right);
  } else if (channel == "PALACE_WAYPOINT_ACHIEVED") {
    palace::waypoint_achieved_t a;
    if (!Decode(rbuf, &a)) return;
    m.OnAchieved(a.utime, a.waypoint_id);
  } else if (channel == "PALACE_VEHICLE_STATUS") {
    palace::vehicle_status_t v;
    if (!Decode(rbuf, &v)) return;
    VehicleStatusIn in;
    in.t_us = v.utime;
    in.on_ground = v.mode == palace::vehicle_status_t::MODE_ON_GROUND;
    in.touched_down = v.touched_down;
    in.touchdown_hazard = v.touchdown_hazard;
    in.touchdown_p_inertial_m = Eigen::Vector3d(
        v.touchdown_p_inertial_m[0], v.touchdown_p_inertial_m[1], v.touchdown_p_inertial_m[2]);
    in.touchdown_speed_mps = v.touchdown_speed_mps;
    m.OnVehicleStatus(in);
  } else if (channel == "PALACE_MISSION_COMMAND") {
    palace::mission_command_t c;
    if (!Decode(rbuf, &c) || c.command < 0 || c.command > 4 || refused(c, "command")) return;
    const Status st = m.OnCommand(static_cast<Command>(c.command), c.utime);
    m_events.emplace_back(
        c.utime, st ? std::string("command ") + CommandName(static_cast<Command>(c.command))
                    : st.error().message);
  } else if (channel == "PALACE_AUTONOMY_LEVEL") {
    palace::autonomy_level_t a;
    if (!Decode(rbuf, &a) || a.level < 0 || a.level > 2 || refused(a, "autonomy level")) return;
    m.SetAutonomy(static_cast<AutonomyLevel>(a.level), a.approval_timeout_s);
  } else if (channel == "PALACE_HEADING_FUZZY_SET") {
    palace::heading_fuzzy_t h;
    if (!Decode(rbuf, &h) || refused(h, "heading variables")) return;
    HeadingInputs in;
    CopyHeadingFields(h, &in);
    const Status st = m.SetHeadingInputs(in);
    m_events.emplace_back(h.utime, st ? std::string("heading variables set")
                                      : "heading variables refused: " + st.error().message);
  } else if (channel == "PALACE_MISSION_WAYPOINTS") {
    palace::mission_waypoints_t w;
    if (!Decode(rbuf, &w) || refused(w, "waypoints")) return;
    std::vector<MissionWaypoint> list;
    for (const palace::waypoint_t& x : w.waypoints) {
      MissionWaypoint mw;
      mw.id = x.id;
      mw.p_inertial_m = Eigen::Vector3d(x.p_inertial_m[0], x.p_inertial_m[1], x.p_inertial_m[2]);
      mw.yaw_rad = x.yaw_rad;
      mw.speed_mps = x.speed_mps;
      mw.hover_s = x.hover_s;
      mw.land = x.action == palace::waypoint_t::ACTION_LAND;
      list.push_back(mw);
    }
    const Status st =
        m.OnWaypoints(list, w.mode == palace::mission_waypoints_t::MODE_REPLACE, w.utime);
    if (!st) m_events.emplace_back(w.utime, st.error().message);
  }
}

void MissionNode::OnStep(const palace::sim_step_t& step) {
  if (step.seq < 0 || !m_failure.empty()) return;
  if (step.utime % kCycleUs != 0) return;
  RunCycle(step.utime);
}

void MissionNode::RunCycle(TimeUs now_us) {
  if (m_options.begin_at_start && !m_begun) {
    if (m_manager->OnCommand(Command::kBegin, now_us)) m_begun = true;
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (Status st = m_manager->Cycle(now_us, &m_out); !st) {
    m_failure = st.error().message;
    m_events.emplace_back(now_us, "failure: " + m_failure);
    return;
  }
  Publish(now_us);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ++m_timing.cycles;
  m_timing.last_ms = ms;
  m_timing.max_ms = std::max(m_timing.max_ms, ms);
  if (ms > 100.0) ++m_timing.missed_deadlines;
  if (m_timing.cycle_ms.size() < m_timing.cycle_ms.capacity()) m_timing.cycle_ms.push_back(ms);
  PublishStatus(now_us);
}

void MissionNode::Publish(TimeUs now_us) {
  for (const std::string& e : m_out.events) {
    m_events.emplace_back(now_us, e);
    if (m_options.verbose)
      std::fprintf(stderr, "palace_mission: %8.1f s  %s\n", UsToSeconds(now_us), e.c_str());
  }
  for (const VehicleRequest& r : m_out.requests) {
    if (r.kind == VehicleRequest::Kind::kWaypoint) {
      palace::vehicle_waypoint_t w{};
      w.utime = now_us;
      w.seq = ++m_seq;
      w.waypoint_id = r.waypoint_id;
      for (int i = 0; i < 3; ++i)
        w.p_inertial_m[i] = r.p_inertial_m[i];
      w.speed_mps = r.speed_mps;
      w.yaw_rad = r.yaw_rad;
      m_lcm->publish("PALACE_VEHICLE_WAYPOINT", &w);
    } else {
      palace::vehicle_command_t c{};
      c.utime = now_us;
      c.seq = ++m_seq;
      c.command = r.kind == VehicleRequest::Kind::kLand ? palace::vehicle_command_t::COMMAND_LAND
                                                        : palace::vehicle_command_t::COMMAND_HOLD;
      for (int i = 0; i < 3; ++i)
        c.p_inertial_m[i] = r.p_inertial_m[i];
      c.yaw_rad = r.yaw_rad;
      m_lcm->publish("PALACE_VEHICLE_COMMAND", &c);
    }
  }
  const bool cameras = m_manager->cameras_wanted();
  if (cameras != m_cameras_sent || now_us - m_cameras_sent_us >= 1'000'000) {
    palace::camera_control_t c{};
    c.utime = now_us;
    c.seq = ++m_seq;
    c.streaming = cameras;
    c.reason = PhaseName(m_manager->phase());
    m_lcm->publish("PALACE_CAMERA_CONTROL", &c);
    m_cameras_sent = cameras;
    m_cameras_sent_us = now_us;
  }
  if (m_out.vision_navigation) {
    palace::nav_source_t n{};
    n.utime = now_us;
    n.seq = ++m_seq;
    n.source = *m_out.vision_navigation ? palace::nav_source_t::SOURCE_VISION
                                        : palace::nav_source_t::SOURCE_GPS;
    n.reason = m_out.nav_reason;
    m_lcm->publish("PALACE_NAV_SOURCE", &n);
  }
  if (m_out.heading) PublishHeading(*m_out.heading);
  if (m_out.estimate) {
    palace::position_estimate_t p{};
    p.utime = m_out.estimate->t_us;
    p.seq = ++m_seq;
    for (int i = 0; i < 3; ++i) {
      p.p_inertial_m[i] = m_out.estimate->p_inertial_m[i];
      p.sigma_inertial_m[i] = m_out.estimate->sigma_m;
    }
    p.source = palace::position_estimate_t::SOURCE_VISION;
    m_lcm->publish("PALACE_POSITION_ESTIMATE", &p);
  }
  if (m_out.slad) {
    const SiteAnswer& a = *m_out.slad;
    palace::slad_result_t s{};
    s.utime = a.exposure_t_us;
    s.seq = ++m_seq;
    s.image_seq = m_image_seq;
    s.found = a.site.found;
    for (int i = 0; i < 3; ++i)
      s.p_inertial_m[i] = a.site_inertial_m[i];
    s.site_radius_m = a.site.clearance_m;
    s.cost = 1.0 - a.site.confidence;
    s.pixel_left_px[0] = a.site_left_px.x();
    s.pixel_left_px[1] = a.site_left_px.y();
    s.processing_s = a.compute_ms / 1000.0;
    m_lcm->publish("PALACE_SLAD_RESULT", &s);
  }
  if (m_out.tracker) {
    palace::tracker_status_t t{};
    t.utime = m_out.tracker->t_us;
    t.seq = ++m_seq;
    t.image_seq = m_image_seq;
    t.state = m_out.tracker->result.state == track::TrackState::kLost
                  ? palace::tracker_status_t::STATE_LOST
                  : palace::tracker_status_t::STATE_TRACKING;
    t.pixel_px[0] = m_out.tracker->result.pixel.x();
    t.pixel_px[1] = m_out.tracker->result.pixel.y();
    t.correlation = m_out.tracker->result.coherence;
    t.num_features = 1 + m_out.tracker->result.supports_active;
    m_lcm->publish("PALACE_TRACKER_STATUS", &t);
  }
}

// Step 4's inputs and result (unsigned: the mission's output, not a command).
void MissionNode::PublishHeading(const HeadingOut& heading) {
  palace::heading_fuzzy_t h{};
  h.utime = heading.t_us;
  h.seq = ++m_seq;
  CopyHeadingFields(heading.inputs, &h);
  h.has_result = true;
  h.best_heading_rad = heading.choice.heading_rad;
  m_lcm->publish("PALACE_HEADING_FUZZY", &h);
}

void MissionNode::PublishStatus(TimeUs now_us) {
  const Phase phase = m_manager->phase();
  if (phase == m_last_phase && m_last_status_us >= 0 && now_us - m_last_status_us < 1'000'000)
    return;
  m_last_phase = phase;
  m_last_status_us = now_us;
  palace::mission_status_t s{};
  s.utime = now_us;
  s.seq = ++m_seq;
  s.state = StatusState(phase);
  s.current_waypoint_id = m_manager->current_waypoint_id();
  s.height_above_ground_m = m_manager->height_above_ground_m();
  char text[256];
  std::snprintf(text, sizeof text, "%s step %d: %s | cycle %.1f ms, max %.1f, missed %lld",
                PhaseName(phase), m_manager->step(), m_manager->text().c_str(), m_timing.last_ms,
                m_timing.max_ms, static_cast<long long>(m_timing.missed_deadlines));
  s.text = text;
  s.num_waypoints = 0;
  m_lcm->publish("PALACE_MISSION_STATUS", &s);
}

}  // namespace palace::mission
