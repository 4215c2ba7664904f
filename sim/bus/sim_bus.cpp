#include "palace/sim_bus/sim_bus.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "palace/bus/image_codec.hpp"
#include "palace/camera_control_t.hpp"
#include "palace/dynamic_state_t.hpp"
#include "palace/gps_fix_t.hpp"
#include "palace/laser_range_t.hpp"
#include "palace/msgs/decode.hpp"
#include "palace/nav_source_t.hpp"
#include "palace/position_estimate_t.hpp"
#include "palace/skid_switches_t.hpp"
#include "palace/sonar_range_t.hpp"
#include "palace/stereo_image_pair_t.hpp"
#include "palace/vehicle_command_t.hpp"
#include "palace/vehicle_heading_t.hpp"
#include "palace/vehicle_status_t.hpp"
#include "palace/vehicle_waypoint_t.hpp"
#include "palace/waypoint_achieved_t.hpp"

namespace palace::sim_bus {
namespace {

// The simulated take-off point's geodetic position (NASA Ames' Moffett Field, where the
// thesis's RMAX flew): gps_fix_t's latitude/longitude are the NED position on a sphere
// tangent there (metres to radians; ample for a lot a few hundred metres across).
constexpr double kOriginLatitudeRad = 37.4152 * 3.14159265358979323846 / 180.0;
constexpr double kOriginLongitudeRad = -122.0490 * 3.14159265358979323846 / 180.0;
constexpr double kOriginAltitudeM = 10.0;
constexpr double kEarthRadiusM = 6'371'000.0;

const char* const kWaypointChannel = "PALACE_VEHICLE_WAYPOINT";
const char* const kHeadingChannel = "PALACE_VEHICLE_HEADING";
const char* const kCommandChannel = "PALACE_VEHICLE_COMMAND";
const char* const kNavSourceChannel = "PALACE_NAV_SOURCE";
const char* const kEstimateChannel = "PALACE_POSITION_ESTIMATE";
const char* const kCameraControlChannel = "PALACE_CAMERA_CONTROL";

double UsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

int8_t ModeCode(const sim::VehicleStatus& s) {
  if (s.on_ground) return palace::vehicle_status_t::MODE_ON_GROUND;
  switch (s.mode) {
    case sim::FlightMode::kHold:
      return palace::vehicle_status_t::MODE_HOLD;
    case sim::FlightMode::kWaypoint:
      return palace::vehicle_status_t::MODE_WAYPOINT;
    case sim::FlightMode::kDescent:
      return palace::vehicle_status_t::MODE_DESCENT;
    case sim::FlightMode::kFinalDescent:
      return palace::vehicle_status_t::MODE_FINAL_DESCENT;
    case sim::FlightMode::kLanded:
      return palace::vehicle_status_t::MODE_LANDED;
  }
  return palace::vehicle_status_t::MODE_HOLD;
}

// The whole message, through msgs::DecodeMessage (lcm-gen's decode throws on hostile lengths).
template <typename T>
bool Decode(const std::vector<std::uint8_t>& bytes, T* msg) {
  std::size_t used = 0;
  return msgs::DecodeMessage(bytes.data(), bytes.size(), msg, &used) && used == bytes.size();
}

}  // namespace

std::vector<std::string> RequestChannels() {
  return {kWaypointChannel,  kHeadingChannel,  kCommandChannel,
          kNavSourceChannel, kEstimateChannel, kCameraControlChannel};
}

Expected<std::unique_ptr<SimBus>> SimBus::Create(lcm::LCM* lcm, sim::Simulation* sim,
                                                 const SimBusOptions& options) {
  if (sim == nullptr) return MakeError(ErrorCode::kInvalidArgument, "sim bus: no simulation");
  if (!(options.status_rate_hz > 0 && options.status_rate_hz <= 100))
    return MakeError(ErrorCode::kInvalidArgument, "sim bus: status rate must be in (0, 100] Hz");
  bus::LockstepServer::Options so;
  so.lockstep = options.pacing == Pacing::kLockstep;
  so.answer_timeout_us = options.answer_timeout_us;
  auto server = bus::LockstepServer::Create(lcm, so);
  if (!server) return server.error();
  std::unique_ptr<SimBus> b(new SimBus(lcm, sim, options));
  b->m_server = std::move(*server);
  for (const std::string& channel : RequestChannels())
    b->m_subscriptions.push_back(lcm->subscribe(channel, &SimBus::OnRequest, b.get()));
  return b;
}

SimBus::~SimBus() {
  for (lcm::Subscription* s : m_subscriptions)
    m_lcm->unsubscribe(s);
}

void SimBus::OnRequest(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
  const auto* data = static_cast<const std::uint8_t*>(rbuf->data);
  m_pending.push_back({channel, std::vector<std::uint8_t>(data, data + rbuf->data_size)});
}

void SimBus::Refused(const std::string& channel, const Status& st) {
  if (st.ok()) return;
  std::fprintf(stderr, "palace_sim: t = %.2f s: refused %s: %s\n", UsToSeconds(m_sim->t_us()),
               channel.c_str(), st.error().message.c_str());
}

void SimBus::ApplyRequests() {
  for (const Pending& p : m_pending) {
    auto malformed = [&] {
      const std::string why = p.channel + ": malformed message (" + std::to_string(p.bytes.size()) +
                              " bytes do not decode as its type)";
      m_sim->Reject(why);
      std::fprintf(stderr, "palace_sim: t = %.2f s: refused %s\n", UsToSeconds(m_sim->t_us()),
                   why.c_str());
    };
    if (p.channel == kWaypointChannel) {
      palace::vehicle_waypoint_t m{};
      if (!Decode(p.bytes, &m)) {
        malformed();
        continue;
      }
      Refused(p.channel,
              m_sim->RequestWaypoint(
                  m.waypoint_id,
                  Eigen::Vector3d(m.p_inertial_m[0], m.p_inertial_m[1], m.p_inertial_m[2]),
                  m.yaw_rad, m.speed_mps));
    } else if (p.channel == kHeadingChannel) {
      palace::vehicle_heading_t m{};
      if (!Decode(p.bytes, &m)) {
        malformed();
        continue;
      }
      Refused(p.channel, m_sim->RequestHeading(m.yaw_rad));
    } else if (p.channel == kCommandChannel) {
      palace::vehicle_command_t m{};
      if (!Decode(p.bytes, &m)) {
        malformed();
        continue;
      }
      if (m.command == palace::vehicle_command_t::COMMAND_LAND) {
        Refused(p.channel, m_sim->RequestLanding(
                               Eigen::Vector2d(m.p_inertial_m[0], m.p_inertial_m[1]), m.yaw_rad));
      } else if (m.command == palace::vehicle_command_t::COMMAND_HOLD) {
        Refused(p.channel, m_sim->RequestHold());
      } else {
        const std::string why =
            p.channel + ": unknown command " + std::to_string(static_cast<int>(m.command));
        m_sim->Reject(why);
        Refused(p.channel, MakeError(ErrorCode::kInvalidArgument, why));
      }
    } else if (p.channel == kNavSourceChannel) {
      palace::nav_source_t m{};
      if (!Decode(p.bytes, &m)) {
        malformed();
        continue;
      }
      if (m.source != palace::nav_source_t::SOURCE_GPS &&
          m.source != palace::nav_source_t::SOURCE_VISION) {
        const std::string why =
            p.channel + ": unknown source " + std::to_string(static_cast<int>(m.source));
        m_sim->Reject(why);
        Refused(p.channel, MakeError(ErrorCode::kInvalidArgument, why));
        continue;
      }
      Refused(p.channel, m_sim->SetNavSource(m.source == palace::nav_source_t::SOURCE_VISION
                                                 ? sim::NavSource::kVision
                                                 : sim::NavSource::kGps));
    } else if (p.channel == kEstimateChannel) {
      palace::position_estimate_t m{};
      if (!Decode(p.bytes, &m)) {
        malformed();
        continue;
      }
      Refused(p.channel, m_sim->SubmitPositionEstimate(
                             m.utime, Eigen::Vector3d(m.p_inertial_m[0], m.p_inertial_m[1],
                                                      m.p_inertial_m[2])));
    } else if (p.channel == kCameraControlChannel) {
      palace::camera_control_t m{};
      if (!Decode(p.bytes, &m)) {
        malformed();
        continue;
      }
      m_sim->SetCamerasStreaming(m.streaming);
    }
  }
  m_pending.clear();
}

void SimBus::PublishStatus(bool force) {
  const sim::VehicleStatus& s = m_sim->status();
  const int mode = ModeCode(s);
  const bool changed = mode != m_last_mode || s.rejected_count != m_last_rejected ||
                       s.touchdown.has_value() != m_last_touchdown;
  if (!force && !changed) return;
  m_last_mode = mode;
  m_last_rejected = s.rejected_count;
  m_last_touchdown = s.touchdown.has_value();
  palace::vehicle_status_t m;
  m.utime = s.t_us;
  m.seq = m_seq_status++;
  m.mode = static_cast<int8_t>(mode);
  m.nav_source = s.nav_source == sim::NavSource::kVision ? palace::nav_source_t::SOURCE_VISION
                                                         : palace::nav_source_t::SOURCE_GPS;
  m.waypoint_id = s.waypoint_id;
  m.waypoint_achieved = s.waypoint_achieved;
  m.touched_down = s.touchdown.has_value();
  if (s.touchdown) {
    m.touchdown_hazard = s.touchdown->hazard;
    for (int i = 0; i < 3; ++i)
      m.touchdown_p_inertial_m[i] = s.touchdown->pose.p_inertial_m[i];
    m.touchdown_speed_mps = s.touchdown->vertical_speed_mps;
  }
  m.rejected_count = s.rejected_count;
  m.last_rejection = s.last_rejection;
  m_lcm->publish("PALACE_VEHICLE_STATUS", &m);
}

Status SimBus::Publish() {
  const sim::Deliveries& d = m_sim->deliveries();
  for (const sim::StateSample& s : d.state) {
    palace::dynamic_state_t m;
    m.utime = s.t_us;
    m.seq = m_seq_state++;
    for (int i = 0; i < 3; ++i) {
      m.p_inertial_m[i] = s.p_inertial_m[i];
      m.v_inertial_mps[i] = s.v_inertial_mps[i];
      m.omega_body_radps[i] = s.omega_body_radps[i];
    }
    m.roll_rad = s.attitude.roll_rad;
    m.pitch_rad = s.attitude.pitch_rad;
    m.yaw_rad = s.attitude.yaw_rad;
    m_lcm->publish("PALACE_DYNAMIC_STATE", &m);
  }
  for (const sim::GpsSample& g : d.gps) {
    palace::gps_fix_t m;
    m.utime = g.t_us;
    m.seq = m_seq_gps++;
    m.valid = g.valid;
    m.fix_type = g.valid ? palace::gps_fix_t::FIX_DGPS : palace::gps_fix_t::FIX_NONE;
    if (g.valid) {
      m.latitude_rad = kOriginLatitudeRad + g.p_inertial_m.x() / kEarthRadiusM;
      m.longitude_rad =
          kOriginLongitudeRad + g.p_inertial_m.y() / (kEarthRadiusM * std::cos(kOriginLatitudeRad));
      m.altitude_m = kOriginAltitudeM - g.p_inertial_m.z();
      for (int i = 0; i < 3; ++i) {
        m.p_inertial_m[i] = g.p_inertial_m[i];
        m.v_inertial_mps[i] = g.v_inertial_mps[i];
      }
      m.num_satellites = 9;
    }
    m.sigma_horizontal_m = g.sigma_horizontal_m;
    m.sigma_vertical_m = g.sigma_vertical_m;
    m_lcm->publish("PALACE_GPS_FIX", &m);
  }
  for (const sim::LaserSample& l : d.laser) {
    palace::laser_range_t m;
    m.utime = l.t_us;
    m.seq = m_seq_laser++;
    m.valid = l.range_m.has_value();
    m.range_m = l.range_m.value_or(0.0);
    m.intensity = m.valid ? 1.0 : 0.0;
    m_lcm->publish("PALACE_LASER_RANGE", &m);
  }
  for (const sim::SonarSample& s : d.sonar) {
    palace::sonar_range_t m;
    m.utime = s.t_us;
    m.seq = m_seq_sonar++;
    m.valid = s.valid;
    m.range_m = s.range_m;
    m_lcm->publish("PALACE_SONAR_RANGE", &m);
  }
  for (const sim::SkidSample& s : d.skids) {
    palace::skid_switches_t m;
    m.utime = s.t_us;
    m.seq = m_seq_skids++;
    for (int i = 0; i < 4; ++i)
      m.contact[i] = s.contact[i];
    m_lcm->publish("PALACE_SKID_SWITCHES", &m);
  }
  for (const sim::CameraFrame& f : d.frames) {
    palace::stereo_image_pair_t& m = m_image_msg;  // kept: the codec reuses its buffers
    PALACE_RETURN_IF_ERROR(bus::EncodeStereoPair(f.left, f.right, m_options.image_encoding,
                                                 m_options.jpeg_quality, &m));
    m.utime = f.t_us;
    m.seq = f.seq;
    m.left_camera_id = "sim/left";
    m.right_camera_id = "sim/right";
    m_lcm->publish("PALACE_STEREO_IMAGES", &m);
    ++m_seq_images;
  }
  for (const sim::WaypointAchievedEvent& a : d.achieved) {
    palace::waypoint_achieved_t m;
    m.utime = a.t_us;
    m.seq = m_seq_achieved++;
    m.waypoint_id = a.waypoint_id;
    for (int i = 0; i < 3; ++i)
      m.p_inertial_m[i] = a.p_inertial_m[i];
    m_lcm->publish("PALACE_WAYPOINT_ACHIEVED", &m);
  }
  const auto status_period = static_cast<std::int64_t>(
      std::llround(1e6 / m_options.status_rate_hz / static_cast<double>(m_sim->options().step_us)));
  PublishStatus(m_sim->step() % std::max<std::int64_t>(1, status_period) == 0);
  return Status::Ok();
}

Status SimBus::RunStep() {
  const auto t0 = std::chrono::steady_clock::now();
  PALACE_RETURN_IF_ERROR(Publish());
  const auto t1 = std::chrono::steady_clock::now();
  m_timing.publish_us += UsSince(t0);
  PALACE_RETURN_IF_ERROR(m_server->Step(m_sim->step(), m_sim->t_us(), m_sim->options().step_us));
  // Whatever else has arrived (real time: everything since the last step; memq alone: our
  // own messages, which must not pile up).
  while (m_lcm->handleTimeout(0) > 0) {
  }
  m_timing.wait_us += UsSince(t1);
  ApplyRequests();
  return m_sim->Advance();
}

}  // namespace palace::sim_bus
