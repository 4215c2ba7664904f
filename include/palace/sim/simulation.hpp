// The flying simulator's core: world, wind, vehicle, flight controller, navigation,
// sensors and cameras advanced together at a fixed step, with no bus, no clock and no threads:
// the same options give the same samples, bit for bit. palace_sim (sim_bus.hpp) puts it on LCM
// in real time or lock-step; tests and campaigns drive it directly.
//
// A step k (time t_k = t0 + k·step_us):
//   1. the sensors due at t_k sample the true state at t_k (stamp t_k); the camera renders it;
//   2. every sample whose delivery time (stamp + the channel's latency) is ≤ t_k is delivered;
//   3. the caller publishes them, collects requests and applies them (Request*);
//   4. Advance(): the vehicle flies t_k → t_k+1 (controller, wind, touchdown at its own step).
// Latency never touches a stamp: a sample says when it was measured.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"
#include "palace/sim/auto_exposure.hpp"
#include "palace/sim/flight_controller.hpp"
#include "palace/sim/gl_context.hpp"
#include "palace/sim/nav_sensors.hpp"
#include "palace/sim/navigation_filter.hpp"
#include "palace/sim/rangefinder.hpp"
#include "palace/sim/stereo_renderer.hpp"
#include "palace/sim/stereo_rig.hpp"
#include "palace/sim/touchdown.hpp"
#include "palace/sim/vehicle_model.hpp"
#include "palace/sim/wind.hpp"
#include "palace/sim/world.hpp"

namespace palace::sim {

enum class NavSource { kGps, kVision };
const char* NavSourceName(NavSource source);

// Transport latency per channel, added to the delivery time only.
struct ChannelLatencies {
  TimeUs state_us = 0;  // dynamic state (AHRS attitude + navigation position)
  TimeUs gps_us = 0;
  TimeUs laser_us = 0;
  TimeUs sonar_us = 0;
  TimeUs skids_us = 0;
  TimeUs images_us = 0;
};

// A fault over [from_s, from_s + duration_s) of simulated time (duration 0: none).
struct FaultWindow {
  double from_s = 0, duration_s = 0;
  bool Active(TimeUs t_us) const {
    const double t_s = UsToSeconds(t_us);
    return duration_s > 0 && t_s >= from_s && t_s < from_s + duration_s;
  }
};

// Sensor faults for the mission manager's tests: the laser returns nothing, the cameras deliver
// no frame, the dynamic state (attitude) stops coming.
struct SensorFaults {
  FaultWindow laser_dropout, camera_stall, state_stall;
  // The cameras deliver frames of a flat grey (a lens covered, the view washed out): the
  // tracker finds nothing to match and loses the feature.
  FaultWindow camera_blind;
  // The GPS fixes jump by gps_step_m (NED) while the window lasts (multipath, a constellation
  // change): the navigation follows, and a point chosen on GPS before it is off by the step.
  FaultWindow gps_step;
  Eigen::Vector3d gps_step_m = Eigen::Vector3d::Zero();
};

struct SimulationOptions {
  std::uint32_t seed = 1;  // wind, sensor errors, image noise; one seed, one run
  Eigen::Vector2d start_ne_m = Eigen::Vector2d::Zero();
  std::optional<double> start_d_m;  // nullopt: on the ground (skids on the surface)
  double start_yaw_rad = 0.0;
  TimeUs step_us = 10'000;  // the bus step (100 Hz); a multiple of the vehicle's step

  VehicleParameters vehicle;
  FlightControllerOptions controller;
  WindOptions wind;  // its seed is derived from `seed`; its step is the vehicle's
  TouchdownOptions touchdown;
  NavigationFilterOptions navigation;
  double accelerometer_noise_sigma_mps2 = 0.05;

  AhrsOptions ahrs;
  GpsOptions gps;
  SonarOptions sonar;
  RangefinderErrorModel laser;
  bool gps_denied = false;

  // Rates; each period must be a whole number of steps. 0 switches a sensor off.
  double state_rate_hz = 100;
  double gps_rate_hz = 10;
  double laser_rate_hz = 10;
  double sonar_rate_hz = 10;
  double skids_rate_hz = 10;
  double camera_rate_hz = 10;  // 0: no rendering (and no GL)

  // Cameras: the rig (DefaultStereoRig() when empty), read noise, auto-exposure.
  std::optional<StereoRig> rig;
  double camera_noise_sigma_dn = 2.0;
  AutoExposureOptions auto_exposure;
  GlBackend gl_backend = GlBackend::kAuto;

  ChannelLatencies latency;
  SensorFaults faults;
};

Status ValidateSimulationOptions(const SimulationOptions& options);

// The dynamic state the vehicle reports (dynamic_state_t): attitude and rates from the AHRS,
// position and velocity from its navigation, all at t_us.
struct StateSample {
  TimeUs t_us = 0;
  EulerAngles attitude;
  Eigen::Vector3d omega_body_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_inertial_mps = Eigen::Vector3d::Zero();
};

struct LaserSample {
  TimeUs t_us = 0;
  std::optional<double> range_m;  // nullopt: no return
};

struct SkidSample {
  TimeUs t_us = 0;
  std::array<bool, 4> contact{};
};

struct CameraFrame {
  TimeUs t_us = 0;  // exposure (both cameras)
  std::int64_t seq = 0;
  cv::Mat left, right;  // CV_8UC1
  double exposure_gain = 1;
  double mean_dn = 0;  // the left image's mean, which set the next exposure
};

struct WaypointAchievedEvent {
  TimeUs t_us = 0;
  int waypoint_id = -1;
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Zero();  // navigation position at arrival
};

// What one step delivers (cleared at each Advance; vectors keep their capacity).
struct Deliveries {
  std::vector<StateSample> state;
  std::vector<GpsSample> gps;
  std::vector<LaserSample> laser;
  std::vector<SonarSample> sonar;
  std::vector<SkidSample> skids;
  std::vector<CameraFrame> frames;
  std::vector<WaypointAchievedEvent> achieved;
  std::optional<TouchdownReport> touchdown;  // set on the step of contact
};

// The vehicle as a status message (vehicle_status_t).
struct VehicleStatus {
  TimeUs t_us = 0;
  FlightMode mode = FlightMode::kHold;
  bool on_ground = false;  // before take-off
  NavSource nav_source = NavSource::kGps;
  int waypoint_id = -1;
  bool waypoint_achieved = false;
  std::optional<TouchdownReport> touchdown;
  std::int64_t rejected_count = 0;
  std::string last_rejection;
};

class Simulation {
 public:
  static Expected<std::unique_ptr<Simulation>> Create(const World& world,
                                                      const SimulationOptions& options);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Flies one step, then samples and delivers step k + 1. An error is fatal to the run
  // (a non-finite state); after touchdown the vehicle stays where it landed.
  Status Advance();

  std::int64_t step() const { return m_step; }
  TimeUs t_us() const { return m_t_us; }
  const Deliveries& deliveries() const { return m_deliveries; }
  const VehicleState& truth() const { return m_vehicle->state(); }
  Eigen::Vector3d wind_inertial_mps() const { return m_wind->wind_inertial_mps(); }
  const NavigationEstimate& navigation() const { return m_nav->estimate(); }
  const VehicleStatus& status() const { return m_status; }
  const SimulationOptions& options() const { return m_options; }
  // D of the surface under (N, E) (the highest hit from above; nullopt: off the world).
  std::optional<double> SurfaceD(const Eigen::Vector2d& ne_m) const;

  // Requests (the vehicle's inputs). A refused one returns its error, counts in status()
  // and changes nothing.
  Status RequestWaypoint(int waypoint_id, const Eigen::Vector3d& p_inertial_m, double yaw_rad,
                         double speed_mps);
  Status RequestHeading(double yaw_rad);
  Status RequestHold();
  Status RequestLanding(const Eigen::Vector2d& ne_m, double yaw_rad);
  Status SetNavSource(NavSource source);
  // palace's position estimate (position_estimate_t): a navigation fix when on vision.
  Status SubmitPositionEstimate(TimeUs t_us, const Eigen::Vector3d& p_inertial_m);
  void SetGpsDenied(bool denied) { m_gps->set_denied(denied); }
  // camera_control_t: while off the cameras take no frames (and nothing is rendered); on by
  // default, as a camera that is never told otherwise streams.
  void SetCamerasStreaming(bool on) { m_cameras_streaming = on; }
  bool cameras_streaming() const { return m_cameras_streaming; }
  // A request that could not even be decoded (a malformed message): counted and reported.
  void Reject(const std::string& why);

  // Truth log (CSV, one row per step): header, then the current step's row.
  static void WriteTruthHeader(std::ostream& out);
  void WriteTruthRow(std::ostream& out) const;

  // Wall time spent per part (µs, cumulative), for the speed benchmark.
  struct Timing {
    double render_us = 0, dynamics_us = 0, sensors_us = 0;
  };
  const Timing& timing() const { return m_timing; }

 private:
  Simulation() = default;
  Status Sample();
  Status Refuse(Status st);
  bool Due(double rate_hz) const;

  SimulationOptions m_options;
  StereoRig m_rig;
  std::unique_ptr<WorldRayCaster> m_caster;
  std::optional<VehicleModel> m_vehicle;
  std::optional<FlightController> m_controller;
  std::optional<WindModel> m_wind;
  std::optional<TouchdownDetector> m_touchdown;
  std::optional<NavigationFilter> m_nav;
  std::optional<AhrsModel> m_ahrs;
  std::optional<GpsModel> m_gps;
  std::optional<SonarModel> m_sonar;
  std::optional<SimulatedRangefinder> m_laser;
  std::optional<AutoExposure> m_exposure;
  std::unique_ptr<StereoRenderer> m_renderer;

  std::int64_t m_step = 0;
  TimeUs m_t_us = 0;
  double m_rest_d_m = 0;      // D of the reference point at rest on the ground
  double m_skid_depth_m = 0;  // the skids below the reference point (wind height above ground)
  bool m_cameras_streaming = true;
  bool m_armed = false;  // touchdown detection: after a climb clear of the ground
  Eigen::Vector3d m_accel_inertial_mps2 = Eigen::Vector3d::Zero();
  TimeUs m_last_gps_fix_us = -1, m_last_vision_fix_us = -1;
  std::uint64_t m_accel_count = 0;
  std::int64_t m_frame_seq = 0;
  bool m_measured_sonar_valid = false;  // the last sonar measurement, which the controller uses
  double m_measured_sonar_m = 0;
  StereoFrame m_render_buffer;
  std::vector<float> m_noise_table;  // N(0, 1) draws for the cameras' read noise  // reused: the
                                     // renderer's truth images stay allocated

  // Samples in flight: stamped, not yet delivered (per channel, in time order).
  std::deque<StateSample> m_state_q;
  std::deque<GpsSample> m_gps_q;
  std::deque<LaserSample> m_laser_q;
  std::deque<SonarSample> m_sonar_q;
  std::deque<SkidSample> m_skids_q;
  std::deque<CameraFrame> m_frames_q;
  Deliveries m_deliveries;

  // This step's measurements, for the truth log (whether delivered yet or not).
  struct Measured {
    std::optional<StateSample> state;
    std::optional<GpsSample> gps;
    std::optional<LaserSample> laser;
    std::optional<SonarSample> sonar;
    std::optional<SkidSample> skids;
    std::int64_t frame_seq = -1;
    double exposure_gain = 0, mean_dn = 0;
  } m_measured;

  VehicleStatus m_status;
  Timing m_timing;
};

}  // namespace palace::sim
