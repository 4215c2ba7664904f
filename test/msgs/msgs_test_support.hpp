#pragma once
// Test helpers for the LCM types: a non-default sample of each, a member-handler catcher,
// and a bounded handle loop (LCM 1.3.1 has no lambda subscribe).
#include <chrono>
#include <cmath>
#include <cstdint>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "palace/autonomy_level_t.hpp"
#include "palace/camera_control_t.hpp"
#include "palace/dynamic_state_t.hpp"
#include "palace/gps_fix_t.hpp"
#include "palace/heading_fuzzy_t.hpp"
#include "palace/landing_request_t.hpp"
#include "palace/laser_range_t.hpp"
#include "palace/mission_command_t.hpp"
#include "palace/mission_status_t.hpp"
#include "palace/mission_waypoints_t.hpp"
#include "palace/nav_source_t.hpp"
#include "palace/position_estimate_t.hpp"
#include "palace/sim_client_t.hpp"
#include "palace/sim_step_ack_t.hpp"
#include "palace/sim_step_t.hpp"
#include "palace/skid_switches_t.hpp"
#include "palace/slad_result_t.hpp"
#include "palace/sonar_range_t.hpp"
#include "palace/stereo_image_pair_t.hpp"
#include "palace/tracker_status_t.hpp"
#include "palace/vehicle_command_t.hpp"
#include "palace/vehicle_heading_t.hpp"
#include "palace/vehicle_status_t.hpp"
#include "palace/vehicle_waypoint_t.hpp"
#include "palace/waypoint_achieved_t.hpp"
#include "palace/waypoint_t.hpp"

namespace palace::msgs::testing_support {

template <typename T>
std::vector<std::uint8_t> Encode(const T& msg) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(msg.getEncodedSize()));
  const int n = msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  bytes.resize(n < 0 ? 0 : static_cast<std::size_t>(n));
  return bytes;
}

template <typename T>
struct Catcher {
  int count = 0;
  std::string channel;
  T last{};
  void Handle(const lcm::ReceiveBuffer*, const std::string& chan, const T* msg) {
    ++count;
    channel = chan;
    last = *msg;
  }
};

// Handles messages until done() or timeout_ms has passed in all (each wait bounded).
template <typename Done>
bool HandleUntil(lcm::LCM& lcm, Done done, int timeout_ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!done()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          end - std::chrono::steady_clock::now())
                          .count();
    if (left <= 0) return false;
    if (lcm.handleTimeout(static_cast<int>(left)) < 0) return false;
  }
  return true;
}

inline palace::stereo_image_pair_t StereoPair(int width, int height, std::int64_t seq) {
  palace::stereo_image_pair_t pair;
  pair.utime = 1'700'000'000'000'000 + seq * 33'333;
  pair.seq = seq;
  pair.left_camera_id = "sim/left";
  pair.right_camera_id = "sim/right";
  pair.width = width;
  pair.height = height;
  pair.encoding = palace::stereo_image_pair_t::ENCODING_GRAY8;
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  pair.left_data.resize(n);
  pair.right_data.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    pair.left_data[i] = static_cast<std::uint8_t>((i * 7 + static_cast<std::size_t>(seq)) & 0xff);
    pair.right_data[i] = static_cast<std::uint8_t>((i * 13 + 5) & 0xff);
  }
  pair.left_size = static_cast<std::int32_t>(n);
  pair.right_size = static_cast<std::int32_t>(n);
  return pair;
}

inline palace::waypoint_t Waypoint(std::int32_t id) {
  palace::waypoint_t w;
  w.id = id;
  w.p_inertial_m[0] = 10.0 * id;
  w.p_inertial_m[1] = -5.0;
  w.p_inertial_m[2] = -30.5;
  w.yaw_rad = 0.25;
  w.speed_mps = 3.0;
  w.hover_s = 30.0;
  w.action = palace::waypoint_t::ACTION_POINT_CAMERA;
  return w;
}

template <typename T>
T Stamped() {
  T m{};
  m.utime = 1'234'567'890'123;
  m.seq = 42;
  return m;
}

template <typename T>
T Sample();

template <>
inline palace::dynamic_state_t Sample() {
  auto m = Stamped<palace::dynamic_state_t>();
  for (int i = 0; i < 3; ++i) {
    m.p_inertial_m[i] = 1.5 + i;
    m.v_inertial_mps[i] = -0.5 * i;
    m.omega_body_radps[i] = 0.01 * (i + 1);
  }
  m.roll_rad = 0.05;
  m.pitch_rad = -0.02;
  m.yaw_rad = 1.2;
  return m;
}
template <>
inline palace::mission_waypoints_t Sample() {
  auto m = Stamped<palace::mission_waypoints_t>();
  m.mode = palace::mission_waypoints_t::MODE_APPEND;
  m.waypoints = {Waypoint(1), Waypoint(2), Waypoint(3)};
  m.num_waypoints = 3;
  return m;
}
template <>
inline palace::autonomy_level_t Sample() {
  auto m = Stamped<palace::autonomy_level_t>();
  m.level = palace::autonomy_level_t::LEVEL_APPROVE_SITE;
  m.approval_timeout_s = 30.0;
  return m;
}
template <>
inline palace::heading_fuzzy_t Sample() {
  auto m = Stamped<palace::heading_fuzzy_t>();
  m.wind_from_rad = 0.7;
  m.wind_speed_mps = 6.0;
  m.turbulence = 0.3;
  m.sun_azimuth_rad = 2.5;
  m.sun_elevation_rad = 0.9;
  m.weight_wind = 0.5;
  m.weight_turbulence = 0.3;
  m.weight_sun = 0.2;
  m.has_result = true;
  m.best_heading_rad = 3.8;
  return m;
}
template <>
inline palace::mission_command_t Sample() {
  auto m = Stamped<palace::mission_command_t>();
  m.command = palace::mission_command_t::COMMAND_ABORT;
  m.key_id = 3;  // the signature fields (docs/mission.md, "Commands and signing")
  m.timestamp_us = 1'800'000'000'000'000;
  for (int i = 0; i < 32; ++i)
    m.signature[i] = static_cast<std::uint8_t>(0xa0 + i);
  return m;
}
template <>
inline palace::waypoint_achieved_t Sample() {
  auto m = Stamped<palace::waypoint_achieved_t>();
  m.waypoint_id = 17;
  m.p_inertial_m[0] = 100.0;
  m.p_inertial_m[2] = -30.0;
  return m;
}
template <>
inline palace::laser_range_t Sample() {
  auto m = Stamped<palace::laser_range_t>();
  m.valid = true;
  m.range_m = 31.25;
  m.intensity = 0.8;
  return m;
}
template <>
inline palace::position_estimate_t Sample() {
  auto m = Stamped<palace::position_estimate_t>();
  m.p_inertial_m[0] = 3.0;
  m.p_inertial_m[1] = 4.0;
  m.p_inertial_m[2] = -12.0;
  m.sigma_inertial_m[0] = m.sigma_inertial_m[1] = 0.2;
  m.sigma_inertial_m[2] = 0.4;
  m.source = palace::position_estimate_t::SOURCE_VISION;
  return m;
}
template <>
inline palace::vehicle_waypoint_t Sample() {
  auto m = Stamped<palace::vehicle_waypoint_t>();
  m.waypoint_id = 5;
  m.p_inertial_m[0] = -20.0;
  m.speed_mps = 2.0;
  m.yaw_rad = std::nan("");
  return m;
}
template <>
inline palace::vehicle_heading_t Sample() {
  auto m = Stamped<palace::vehicle_heading_t>();
  m.yaw_rad = -1.0;
  m.yaw_rate_max_radps = 0.3;
  return m;
}
template <>
inline palace::mission_status_t Sample() {
  auto m = Stamped<palace::mission_status_t>();
  m.state = palace::mission_status_t::STATE_SEARCHING;
  m.current_waypoint_id = 2;
  m.height_above_ground_m = 30.5;
  m.text = "spiral search, ring 2";
  m.waypoints = {Waypoint(2), Waypoint(3)};
  m.num_waypoints = 2;
  return m;
}
template <>
inline palace::slad_result_t Sample() {
  auto m = Stamped<palace::slad_result_t>();
  m.image_seq = 400;
  m.found = true;
  m.p_inertial_m[0] = 50.0;
  m.p_inertial_m[1] = 12.0;
  m.site_radius_m = 2.5;
  m.cost = 0.12;
  m.pixel_left_px[0] = 320.5;
  m.pixel_left_px[1] = 200.0;
  m.processing_s = 0.8;
  return m;
}
template <>
inline palace::stereo_image_pair_t Sample() {
  auto m = StereoPair(8, 4, 42);
  m.utime = Stamped<palace::stereo_image_pair_t>().utime;
  m.encoding = palace::stereo_image_pair_t::ENCODING_PNG;
  return m;
}
template <>
inline palace::sonar_range_t Sample() {
  auto m = Stamped<palace::sonar_range_t>();
  m.valid = true;
  m.range_m = 1.75;
  return m;
}
template <>
inline palace::skid_switches_t Sample() {
  auto m = Stamped<palace::skid_switches_t>();
  m.contact[0] = true;
  m.contact[3] = true;
  return m;
}
template <>
inline palace::gps_fix_t Sample() {
  auto m = Stamped<palace::gps_fix_t>();
  m.valid = true;
  m.fix_type = palace::gps_fix_t::FIX_DGPS;
  m.latitude_rad = 0.7069;
  m.longitude_rad = -1.9561;
  m.altitude_m = 1400.0;
  m.p_inertial_m[0] = 1.0;
  m.v_inertial_mps[1] = 0.5;
  m.sigma_horizontal_m = 1.5;
  m.sigma_vertical_m = 3.0;
  m.num_satellites = 9;
  return m;
}
template <>
inline palace::tracker_status_t Sample() {
  auto m = Stamped<palace::tracker_status_t>();
  m.image_seq = 401;
  m.state = palace::tracker_status_t::STATE_TRACKING;
  m.pixel_px[0] = 319.25;
  m.pixel_px[1] = 241.5;
  m.correlation = 0.93;
  m.num_features = 21;
  m.processing_s = 0.003;
  return m;
}
template <>
inline palace::nav_source_t Sample() {
  auto m = Stamped<palace::nav_source_t>();
  m.source = palace::nav_source_t::SOURCE_VISION;
  m.reason = "descent begun";
  return m;
}
template <>
inline palace::camera_control_t Sample() {
  auto m = Stamped<palace::camera_control_t>();
  m.streaming = true;
  m.reason = "survey_settle";
  return m;
}
template <>
inline palace::landing_request_t Sample() {
  auto m = Stamped<palace::landing_request_t>();
  m.request = palace::landing_request_t::REQUEST_LAND_AT;
  m.p_inertial_m[0] = 48.0;
  m.p_inertial_m[1] = 10.0;
  m.search_radius_m = 100.0;
  return m;
}

template <>
inline palace::sim_client_t Sample() {
  auto m = Stamped<palace::sim_client_t>();
  m.client_id = "palace_fly";
  m.action = palace::sim_client_t::ACTION_UNREGISTER;
  return m;
}
template <>
inline palace::sim_step_t Sample() {
  auto m = Stamped<palace::sim_step_t>();
  m.step_us = 10000;
  m.lockstep = true;
  m.clients = {"palace_fly", "palace_mission"};
  m.num_clients = 2;
  return m;
}
template <>
inline palace::sim_step_ack_t Sample() {
  auto m = Stamped<palace::sim_step_ack_t>();
  m.client_id = "palace_mission";
  m.step = 1234;
  return m;
}
template <>
inline palace::vehicle_command_t Sample() {
  auto m = Stamped<palace::vehicle_command_t>();
  m.command = palace::vehicle_command_t::COMMAND_LAND;
  m.p_inertial_m[0] = 12.5;
  m.p_inertial_m[1] = -3.0;
  m.yaw_rad = 0.5;
  return m;
}
template <>
inline palace::vehicle_status_t Sample() {
  auto m = Stamped<palace::vehicle_status_t>();
  m.mode = palace::vehicle_status_t::MODE_LANDED;
  m.nav_source = 1;
  m.waypoint_id = 4;
  m.waypoint_achieved = true;
  m.touched_down = true;
  m.touchdown_hazard = true;
  m.touchdown_p_inertial_m[2] = -0.9;
  m.touchdown_speed_mps = 0.34;
  m.rejected_count = 2;
  m.last_rejection = "waypoint below ground";
  return m;
}

}  // namespace palace::msgs::testing_support
