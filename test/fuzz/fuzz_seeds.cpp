// palace_fuzz_seeds OUTDIR: writes the fuzz targets' generated seeds, OUTDIR/<target>/<name>
// (docs/fuzzing.md): camera models, PFMs and trajectories written by palace's own writers, and
// every LCM message encoded, each behind the selector byte its target reads. scripts/fuzz.sh
// adds the repository's files (data/**/*.yaml); the committed hand-written seeds are in
// test/fuzz/seeds/. Generated rather than committed: a changed .lcm changes the encodings.
#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "lcm_types.hpp"
#include "palace/bus/image_codec.hpp"
#include "palace/camera/model_conversion.hpp"
#include "palace/camera/model_io.hpp"
#include "palace/core/pfm.hpp"
#include "palace/mission/command_auth.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "palace/sim/trajectory.hpp"

namespace {

using namespace palace;
namespace fs = std::filesystem;

fs::path g_out;
int g_written = 0;

void Write(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = g_out / target;
  fs::create_directories(dir);
  std::ofstream out(dir / name, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "palace_fuzz_seeds: cannot write %s\n", (dir / name).c_str());
    std::exit(1);
  }
  ++g_written;
}

// The selector byte, then the message's encoding.
template <typename T>
std::string Encoded(const T& m, int selector = -1) {
  std::string bytes(static_cast<std::size_t>(m.getEncodedSize()), '\0');
  const int n = m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  bytes.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  return selector < 0 ? bytes : std::string(1, static_cast<char>(selector)) + bytes;
}

mission::CommandKey FuzzKey() {  // the targets' key
  return mission::CommandKey{0, std::vector<std::uint8_t>(32, 0x5a), "fuzz key"};
}

palace::stereo_image_pair_t Pair(int width, int height, bus::ImageEncoding encoding) {
  cv::Mat left(height, width, CV_8UC1), right(height, width, CV_8UC1);
  cv::randu(left, 0, 255);
  cv::randu(right, 0, 255);
  palace::stereo_image_pair_t m{};
  m.utime = 1'000'000;
  m.seq = 1;
  m.left_camera_id = "sim/left";
  m.right_camera_id = "sim/right";
  if (!bus::EncodeStereoPair(left, right, encoding, 90, &m)) std::exit(1);
  return m;
}

palace::waypoint_t Waypoint(int id, double n, double e, bool land) {
  palace::waypoint_t w{};
  w.id = id;
  w.p_inertial_m[0] = n;
  w.p_inertial_m[1] = e;
  w.p_inertial_m[2] = -15;
  w.speed_mps = 3;
  w.action = land ? palace::waypoint_t::ACTION_LAND : palace::waypoint_t::ACTION_CONTINUE;
  return w;
}

// A representative message of each type: arrays and strings filled, operator messages signed.
template <typename T>
T Sample() {
  T m{};
  if constexpr (requires { m.utime; }) m.utime = 1'000'000;
  if constexpr (std::is_same_v<T, palace::stereo_image_pair_t>) {
    m = Pair(8, 6, bus::ImageEncoding::kGray8);
  } else if constexpr (std::is_same_v<T, palace::sim_step_t>) {
    m.seq = 1;
    m.utime = 100'000;
    m.step_us = 10'000;
    m.lockstep = true;
    m.clients = {"palace_mission", "palace_mission_signed"};
    m.num_clients = 2;
  } else if constexpr (std::is_same_v<T, palace::mission_waypoints_t>) {
    m.waypoints = {Waypoint(10, 5, 5, false), Waypoint(11, -13, 9, true)};
    m.num_waypoints = 2;
    m.mode = palace::mission_waypoints_t::MODE_APPEND;
  } else if constexpr (std::is_same_v<T, palace::mission_status_t>) {
    m.text = "flying to waypoint 2";
    m.waypoints = {Waypoint(1, 0, 0, false)};
    m.num_waypoints = 1;
  } else if constexpr (std::is_same_v<T, palace::vehicle_status_t>) {
    m.mode = palace::vehicle_status_t::MODE_ON_GROUND;
    m.last_rejection = "waypoint 3: below the ground";
  } else if constexpr (std::is_same_v<T, palace::sim_client_t> ||
                       std::is_same_v<T, palace::sim_step_ack_t>) {
    m.client_id = "palace_fly";
  } else if constexpr (requires { m.reason; }) {
    m.reason = "tracker lost";
  } else if constexpr (std::is_same_v<T, palace::dynamic_state_t>) {
    m.p_inertial_m[2] = -15;
  } else if constexpr (std::is_same_v<T, palace::laser_range_t>) {
    m.valid = true;
    m.range_m = 14.5;
  } else if constexpr (std::is_same_v<T, palace::mission_command_t>) {
    m.command = palace::mission_command_t::COMMAND_BEGIN;
  } else if constexpr (std::is_same_v<T, palace::autonomy_level_t>) {
    m.level = palace::autonomy_level_t::LEVEL_APPROVE_SITE;
    m.approval_timeout_s = 30;
  } else if constexpr (std::is_same_v<T, palace::heading_fuzzy_t>) {
    m.wind_speed_mps = 4;
    m.weight_wind = 1;
  }
  if constexpr (requires { m.signature; }) {
    m.timestamp_us = 1'767'225'600'000'000;  // the targets' clock
    mission::SignCommand(FuzzKey(), &m);
  }
  return m;
}

// One event of an LCM log file (bus/event_log.hpp has the layout), big-endian.
std::string LogEvent(std::int64_t eventnum, const std::string& channel, const std::string& data) {
  std::string bytes;
  const auto put = [&bytes](std::uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i)
      bytes += static_cast<char>((v >> (8 * i)) & 0xff);
  };
  put(0xEDA1DA01u, 4);
  put(static_cast<std::uint64_t>(eventnum), 8);
  put(1'767'225'600'000'000u + static_cast<std::uint64_t>(eventnum) * 100'000u, 8);
  put(channel.size(), 4);
  put(data.size(), 4);
  return bytes + channel + data;
}

void LcmSeeds() {
  int i = 0;
#define PALACE_FUZZ_SEED(type) Write("lcm_messages", #type, Encoded(Sample<palace::type>(), i++));
  PALACE_FUZZ_LCM_TYPES(PALACE_FUZZ_SEED)
#undef PALACE_FUZZ_SEED

  // mission_node_fuzz.cpp's channels, in its order.
  int c = 0;
  Write("mission_node", "dynamic_state", Encoded(Sample<palace::dynamic_state_t>(), c++));
  Write("mission_node", "laser_range", Encoded(Sample<palace::laser_range_t>(), c++));
  Write("mission_node", "stereo_images", Encoded(Pair(64, 48, bus::ImageEncoding::kGray8), c++));
  palace::waypoint_achieved_t achieved{};
  achieved.waypoint_id = 1;
  Write("mission_node", "waypoint_achieved", Encoded(achieved, c++));
  Write("mission_node", "vehicle_status", Encoded(Sample<palace::vehicle_status_t>(), c++));
  Write("mission_node", "mission_command", Encoded(Sample<palace::mission_command_t>(), c++));
  Write("mission_node", "mission_waypoints", Encoded(Sample<palace::mission_waypoints_t>(), c++));
  Write("mission_node", "autonomy_level", Encoded(Sample<palace::autonomy_level_t>(), c++));
  Write("mission_node", "heading_fuzzy", Encoded(Sample<palace::heading_fuzzy_t>(), c++));
  Write("mission_node", "sim_step", Encoded(Sample<palace::sim_step_t>(), c++));

  // sim_bus_fuzz.cpp's channels: sim_bus::RequestChannels(), then the lock-step ones.
  palace::vehicle_waypoint_t wp{};
  wp.waypoint_id = 1;
  wp.p_inertial_m[2] = -12;
  wp.speed_mps = 2;
  Write("sim_bus", "vehicle_waypoint", Encoded(wp, 0));
  Write("sim_bus", "vehicle_heading", Encoded(Sample<palace::vehicle_heading_t>(), 1));
  palace::vehicle_command_t land{};
  land.command = palace::vehicle_command_t::COMMAND_LAND;
  Write("sim_bus", "vehicle_command", Encoded(land, 2));
  palace::nav_source_t nav = Sample<palace::nav_source_t>();
  nav.source = palace::nav_source_t::SOURCE_VISION;
  Write("sim_bus", "nav_source", Encoded(nav, 3));
  Write("sim_bus", "position_estimate", Encoded(Sample<palace::position_estimate_t>(), 4));
  Write("sim_bus", "camera_control", Encoded(Sample<palace::camera_control_t>(), 5));
  Write("sim_bus", "sim_client", Encoded(Sample<palace::sim_client_t>(), 6));
  Write("sim_bus", "sim_step_ack", Encoded(Sample<palace::sim_step_ack_t>(), 7));

  // lcm_log_fuzz.cpp's: logs of a few events, every type once.
  std::string log =
      LogEvent(0, "PALACE_SIM_STEP", Encoded(Sample<palace::sim_step_t>())) +
      LogEvent(1, "PALACE_STEREO_IMAGES", Encoded(Pair(8, 6, bus::ImageEncoding::kPng))) +
      LogEvent(2, "PALACE_MISSION_STATUS", Encoded(Sample<palace::mission_status_t>()));
  Write("lcm_log", "three_events.lcmlog", log);
  std::string every;
  std::int64_t n = 0;
#define PALACE_FUZZ_LOG_EVENT(type) \
  every += LogEvent(n++, "PALACE_" #type, Encoded(Sample<palace::type>()));
  PALACE_FUZZ_LCM_TYPES(PALACE_FUZZ_LOG_EVENT)
#undef PALACE_FUZZ_LOG_EVENT
  Write("lcm_log", "every_type.lcmlog", every);

  Write("stereo_image", "gray8", Encoded(Pair(8, 6, bus::ImageEncoding::kGray8)));
  Write("stereo_image", "png", Encoded(Pair(8, 6, bus::ImageEncoding::kPng)));
  Write("stereo_image", "jpeg", Encoded(Pair(16, 8, bus::ImageEncoding::kJpeg)));
}

// camera_frame_fuzz.cpp's layout: width, height (int32), stride, payload (int64), format,
// status (bytes), a V4L2 readout (int64), then the frame's block; little-endian.
std::string Frame(std::int32_t width, std::int32_t height, std::int64_t stride, int format,
                  std::size_t block_bytes) {
  std::string bytes;
  const auto put = [&bytes](const auto v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
  };
  put(width);
  put(height);
  put(stride);
  put(static_cast<std::int64_t>(block_bytes));
  put(static_cast<std::uint8_t>(format));
  put(std::uint8_t{0});  // complete
  put(std::int64_t{33'000});
  for (std::size_t i = 0; i < block_bytes; ++i)
    bytes += static_cast<char>(i * 37);
  return bytes;
}

void FileSeeds() {
  Write("camera_frame", "mono8_4x2", Frame(4, 2, 0, 1, 8));
  Write("camera_frame", "mono16_3x2_padded", Frame(3, 2, 8, 2, 14));
  Write("camera_frame", "yuyv_4x2", Frame(4, 2, 8, 3, 16));
  // v4l2_logic_fuzz.cpp's: a stamp (tv_sec, tv_usec, flags, readout), offered formats, a ring.
  std::string stamp(1, '\0');
  const auto put = [](std::string* s, const auto v) {
    s->append(reinterpret_cast<const char*>(&v), sizeof v);
  };
  put(&stamp, std::int64_t{86'400});
  put(&stamp, std::int64_t{250'000});
  put(&stamp, std::uint32_t{0x00012000});  // monotonic, start of exposure
  put(&stamp, std::uint32_t{33'000});
  Write("v4l2_logic", "stamp", stamp);
  std::string formats(1, '\1');
  put(&formats, std::uint32_t{0x56595559});  // YUYV
  put(&formats, std::uint32_t{0x59455247});  // GREY
  Write("v4l2_logic", "formats", formats);
  Write("v4l2_logic", "ring", std::string("\2\3\x11\0\0\0\0\x10\x13\1\0\0\0\x12", 14));
  auto rig = sim::DefaultStereoRigOfSize(64, 48);
  if (!rig) std::exit(1);
  const camera::CameraModel cahvor = rig->left;
  Write("camera_model", "left.cahvor", *camera::ToJplText(cahvor));
  Write("camera_model", "left_cahvor.yaml", camera::ToYaml(cahvor));
  if (auto cahv = camera::CahvorToCahv(rig->left, 10.0)) {
    Write("camera_model", "left.cahv", *camera::ToJplText(*cahv));
    Write("camera_model", "left_cahv.yaml", camera::ToYaml(*cahv));
  }
  camera::TsaiModel tsai;
  tsai.fx_px = tsai.fy_px = 52;
  tsai.cx_px = 32;
  tsai.cy_px = 24;
  tsai.kappa = -0.01;
  tsai.size = rig->left.size();
  Write("camera_model", "tsai.yaml", camera::ToYaml(tsai));

  const fs::path pfm = g_out / "pfm";
  fs::create_directories(pfm);
  const float grey[] = {0.f, 1.5f, -2.f, NAN, INFINITY, 1e-3f};
  const float rgb[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  if (!WritePfm((pfm / "grey_3x2.pfm").string(), grey, 3, 2, 1) ||
      !WritePfm((pfm / "rgb_2x2.pfm").string(), rgb, 2, 2, 3))
    std::exit(1);
  g_written += 2;
  std::string big_endian = "Pf\n2 1\n1.0\n";
  big_endian += std::string("\x3f\x80\x00\x00\x40\x00\x00\x00", 8);  // 1.0f, 2.0f
  Write("pfm", "big_endian_2x1.pfm", big_endian);

  sim::HoverOptions hover;
  hover.duration_s = 1;
  hover.rate_hz = 5;
  if (auto t = sim::HoverTrajectory(hover)) Write("trajectory", "hover.csv", TrajectoryToCsv(*t));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: palace_fuzz_seeds OUTDIR\n");
    return 2;
  }
  g_out = argv[1];
  LcmSeeds();
  FileSeeds();
  std::printf("palace_fuzz_seeds: %d seeds in %s\n", g_written, g_out.c_str());
  return 0;
}
