// A downstream program built against the installed package through palace::palace alone: it
// calls into every component (core, camera, calib, sim, stereo, slad, msgs, drivers, ...) and
// checks the answers, so a component missing from palace::palace, or a dependency missing from
// palaceConfig.cmake, fails to build or link here. Exits 1 on the first wrong answer, naming it.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <lcm/lcm-cpp.hpp>
#include <limits>
#include <string>
#include <vector>

#include "palace/bus/image_codec.hpp"
#include "palace/calib/board.hpp"
#include "palace/camera/cahvor_model.hpp"
#include "palace/core/data_dir.hpp"
#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"
#include "palace/drivers/rangefinder_protocol.hpp"
#include "palace/drivers/v4l2_camera.hpp"
#include "palace/dynamic_state_t.hpp"
#include "palace/mission/command_auth.hpp"
#include "palace/mission/mission_plan.hpp"
#include "palace/msgs/lcm_url.hpp"
#include "palace/sim/stereo_renderer.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "palace/sim/world.hpp"
#include "palace/sim_bus/sim_bus.hpp"
#include "palace/sim_mission/mission_run.hpp"
#include "palace/slad/slad.hpp"
#include "palace/stereo/stereo_pipeline.hpp"
#include "palace/stereo_image_pair_t.hpp"

namespace {

namespace fs = std::filesystem;
using namespace palace;

bool Fail(const std::string& what) {
  std::fprintf(stderr, "palace consumer: %s\n", what.c_str());
  return false;
}

// core: DataDir() and its errors. PALACE_CONSUMER_DATA_DIR is palaceConfig.cmake's
// palace_DATA_DIR (the installed data); this program lives outside the install prefix, so it
// names the data through PALACE_DATA_DIR.
bool CheckCore(fs::path* data_dir) {
  ::setenv("PALACE_DATA_DIR", "/nonexistent/palace-data", 1);
  auto missing = DataDir();
  if (missing || missing.error().code != ErrorCode::kNotFound ||
      std::string(ToString(missing.error().code)) != "not found")
    return Fail("DataDir() accepted a PALACE_DATA_DIR that is not a folder");
  ::setenv("PALACE_DATA_DIR", PALACE_CONSUMER_DATA_DIR, 1);
  auto found = DataDir();
  if (!found) return Fail(found.error().message);
  if (!fs::exists(*found / "worlds" / "parking_lot.yaml"))
    return Fail("no worlds/parking_lot.yaml in the installed data " + found->string());
  *data_dir = *found;
  return true;
}

// camera: a CAHVOR model's projection and unprojection agree.
bool CheckCamera() {
  const auto model =
      camera::CahvorModel::FromIntrinsics({500, 500, 320, 240, 0, 0, 0, -0.1, 0}, {}, {640, 480});
  const Eigen::Vector3d p(0.1, 0.2, 2.0);
  Eigen::Vector2d q;
  camera::Ray ray;
  if (!model.Project(p, &q) || !model.Unproject(q, &ray)) return Fail("CAHVOR projection failed");
  if ((ray.direction - p.normalized()).norm() > 1e-9)
    return Fail("CAHVOR unprojection is not the inverse of projection");
  return true;
}

// calib: a board spec.
bool CheckCalib() {
  auto board = calib::ParseBoardSpec("dots:10x7:0.04");
  if (!board) return Fail(board.error().message);
  if (board->feature_count() != 70) return Fail("dots:10x7 has not 70 features");
  return true;
}

// sim: the installed parking lot rendered from its first viewpoint (headless GL).
bool CheckSim(const fs::path& data_dir, sim::StereoRig* rig, sim::StereoFrame* frame) {
  auto world = sim::ReadWorld((data_dir / "worlds" / "parking_lot.yaml").string());
  if (!world) return Fail(world.error().message);
  if (world->cars.empty() || world->viewpoints.empty())
    return Fail("the installed parking lot has no cars or no viewpoint");
  const sim::ViewpointSpec& view = world->viewpoints.front();
  *rig = sim::DefaultStereoRig();
  rig->camera_pitch_rad = view.camera_pitch_rad;
  auto renderer = sim::StereoRenderer::Create(*world, *rig, {});
  if (!renderer) return Fail(renderer.error().message);
  auto rendered = (*renderer)->Render({view.position_ned_m, view.attitude}, 0);
  if (!rendered) return Fail(rendered.error().message);
  *frame = std::move(*rendered);
  if (frame->left.grey_u8.cols != 640 || frame->right.grey_u8.rows != 480)
    return Fail("the rendered images are not 640x480");
  return true;
}

// stereo: the pipeline on the rendered pair finds most of the scene.
bool CheckStereo(const sim::StereoRig& rig, const sim::StereoFrame& frame) {
  auto pipeline = stereo::StereoPipeline::Create(rig.left, rig.right, {});
  if (!pipeline) return Fail(pipeline.error().message);
  stereo::StereoResult result;
  if (auto s = pipeline->Compute(frame.left.grey_u8, frame.right.grey_u8, &result); !s)
    return Fail(s.error().message);
  if (result.density < 0.5)
    return Fail("stereo density " + std::to_string(result.density) + " on the rendered lot");
  return true;
}

// slad: flat ground 12 m below the default rig's left camera has a site on it.
bool CheckSlad(const sim::StereoRig& rig) {
  slad::ViewGeometry view;
  view.camera_pitch_rad = DegToRad(-60);
  const Eigen::Matrix3d R = view.RLevelFromRig();
  const double height_m = 12;
  cv::Mat range(480, 640, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  for (int y = 0; y < range.rows; ++y)
    for (int x = 0; x < range.cols; ++x) {
      camera::Ray ray;
      if (!rig.left.Unproject(Eigen::Vector2d(x, y), &ray)) continue;
      const double down = (R * ray.direction).z();
      if (down > 1e-3 && height_m / down < 150)
        range.at<float>(y, x) = static_cast<float>(height_m / down);
    }
  auto detector = slad::Slad::Create({});
  if (!detector) return Fail(detector.error().message);
  auto site = detector->Run(range, rig.left, view);
  if (!site) return Fail(site.error().message);
  if (!site->found) return Fail("no site on flat ground: " + site->reason);
  if (std::abs(site->point_level.z() - height_m) > 0.05)
    return Fail("the site is " + std::to_string(site->point_level.z()) + " m down, not 12");
  return true;
}

void OnPair(const lcm::ReceiveBuffer*, const std::string&, const stereo_image_pair_t* m,
            int* count) {
  *count += m->seq == 3 && m->left_data.size() == 4 ? 1 : 0;
}

// msgs: the installed generated headers, LCM itself (memq, no network) and the URL check.
bool CheckMsgs() {
  if (!msgs::LcmUrlProblem(msgs::kLocalUdpmUrl).empty() ||
      msgs::LcmUrlProblem("udpm://239.255.76.67:7667?ttl=1").empty())
    return Fail("LcmUrlProblem misjudged a udpm URL");
  // subscribeFunction, not a member handler: the consumer may be built with -fsanitize=vptr,
  // which GCC 12 miscompiles in LCM's member-handler dispatch (lcmtypes/CMakeLists.txt).
  int count = 0;
  lcm::LCM lcm("memq://");
  if (!lcm.good()) return Fail("lcm::LCM(memq://) failed");
  lcm.subscribeFunction("PALACE_STEREO_IMAGES", &OnPair, &count);
  stereo_image_pair_t pair{};
  pair.utime = 1;
  pair.seq = 3;
  pair.left_data.assign(4, 7);
  pair.left_size = 4;
  lcm.publish("PALACE_STEREO_IMAGES", &pair);
  if (lcm.handleTimeout(1000) <= 0 || count != 1)
    return Fail("a stereo_image_pair_t did not round-trip on memq://");
  return true;
}

void OnState(const lcm::ReceiveBuffer*, const std::string&, const dynamic_state_t*, int* count) {
  ++*count;
}

// bus and sim_bus: a PNG pair through the codec; the flying simulator (no cameras) on memq://
// for 0.1 s publishes its 100 Hz dynamic state.
bool CheckBus() {
  const cv::Mat left(24, 32, CV_8UC1, cv::Scalar(90)), right(24, 32, CV_8UC1, cv::Scalar(160));
  stereo_image_pair_t pair{};
  if (Status st = bus::EncodeStereoPair(left, right, bus::ImageEncoding::kPng, 90, &pair); !st)
    return Fail(st.error().message);
  cv::Mat l, r;
  if (Status st = bus::DecodeStereoPair(pair, &l, &r); !st) return Fail(st.error().message);
  if (cv::norm(l, left, cv::NORM_INF) != 0 || cv::norm(r, right, cv::NORM_INF) != 0)
    return Fail("a PNG stereo pair did not round-trip");
  sim::World world;
  sim::SimulationOptions options;
  options.camera_rate_hz = 0;
  auto simulation = sim::Simulation::Create(world, options);
  if (!simulation) return Fail(simulation.error().message);
  lcm::LCM lcm("memq://");
  int states = 0;
  lcm.subscribeFunction("PALACE_DYNAMIC_STATE", &OnState, &states);
  auto simbus = sim_bus::SimBus::Create(&lcm, simulation->get(), {});
  if (!simbus) return Fail(simbus.error().message);
  for (int i = 0; i < 10; ++i)
    if (Status st = (*simbus)->RunStep(); !st) return Fail(st.error().message);
  if (states != 10) return Fail(std::to_string(states) + " dynamic states in 10 steps, not 10");
  return true;
}

// mission and sim_mission: the installed bundled mission reads; a signature verifies; a
// simulated mission over an empty world without cameras runs its cycle until its time-out.
bool CheckMission(const fs::path& data_dir) {
  auto plan = mission::ReadMissionPlan((data_dir / "missions" / "parking_lot.yaml").string());
  if (!plan) return Fail(plan.error().message);
  if (!plan->waypoints.back().land) return Fail("the bundled mission has no landing waypoint");
  const std::vector<std::uint8_t> key(32, 7), data = {'p', 'a', 'l', 'a', 'c', 'e'};
  const mission::Signature mac = mission::HmacSha256(key, data);
  if (mac == mission::Signature{}) return Fail("HMAC-SHA256 gave all zeros");
  sim::World world;
  sim_mission::MissionRunOptions options;
  options.simulation.camera_rate_hz = 0;
  options.timeout_s = 1;
  auto run = sim_mission::RunSimulatedMission(world, *plan, options);
  if (!run) return Fail(run.error().message);
  if (!run->timed_out) return Fail("a 1 s mission over an empty world did not time out");
  return true;
}

// drivers: the rangefinder's result string parses; camera_io links.
bool CheckDrivers() {
  auto parser = drivers::RangefinderParser::Create();
  if (!parser) return Fail(parser.error().message);
  const std::string line = "r12.5;a100\r\n";
  std::vector<drivers::RangefinderReading> readings;
  parser->Feed(reinterpret_cast<const std::uint8_t*>(line.data()), line.size(), &readings);
  if (readings.size() != 1 || !readings[0].valid || readings[0].range_m != 12.5)
    return Fail("the rangefinder parser did not read r12.5");
  // camera_io (Aravis and V4L2, static, their libraries found by the package): a device that
  // is not there is an error naming it (V4L2: no network, unlike Aravis's discovery).
  drivers::CameraConfig camera;
  camera.id = "/dev/palace-package-test-no-such-video";
  camera.trigger = drivers::TriggerMode::kFreeRun;  // V4L2 has no trigger
  auto v4l2 = drivers::V4l2Camera::Open(camera);
  if (v4l2 || v4l2.error().message.find(camera.id) == std::string::npos)
    return Fail("V4L2 opened a device that does not exist, or did not name it");
  return true;
}

}  // namespace

int main() {
  fs::path data_dir;
  sim::StereoRig rig;
  sim::StereoFrame frame;
  if (!CheckCore(&data_dir) || !CheckCamera() || !CheckCalib() ||
      !CheckSim(data_dir, &rig, &frame) || !CheckStereo(rig, frame) || !CheckSlad(rig) ||
      !CheckMsgs() || !CheckBus() || !CheckMission(data_dir) || !CheckDrivers())
    return 1;
  std::printf("palace consumer: every component answered (data: %s)\n", data_dir.c_str());
  return 0;
}
