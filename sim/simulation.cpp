#include "palace/sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "deterministic_random.hpp"
#include "format_number.hpp"
#include "palace/sim/stereo_renderer.hpp"

namespace palace::sim {
namespace {

using internal::FormatNumber;
using internal::MixSeed;

// Seed streams: one per random process, so adding a sensor does not change another's draws.
enum SeedStream : std::uint64_t {
  kWindStream = 1,
  kAhrsStream,
  kGpsStream,
  kSonarStream,
  kLaserStream,
  kCameraStream,
  kAccelStream
};

constexpr double kArmClearanceM = 0.3;  // climb this far off the ground before contact counts
constexpr double kLiftOffM = 0.05;

// Gaussian read noise at a table lookup per pixel: the renderer's Box–Muller per pixel was a
// quarter of a 320×240 frame's time. A table of 2^16 N(0, 1) draws from the seed, indexed by a
// xorshift stream per image (seed, frame, camera): deterministic, and no visible pattern at
// 8 bits (the index repeats only after 2^64 pixels).
void AddReadNoise(const std::vector<float>& table, double sigma_dn, std::uint64_t stream,
                  cv::Mat* grey_u8) {
  if (sigma_dn <= 0) return;
  std::uint64_t x = stream | 1u;
  const auto sigma = static_cast<float>(sigma_dn);
  for (int y = 0; y < grey_u8->rows; ++y) {
    unsigned char* row = grey_u8->ptr<unsigned char>(y);
    for (int c = 0; c < grey_u8->cols; ++c) {
      x ^= x >> 12;
      x ^= x << 25;
      x ^= x >> 27;
      const auto index = static_cast<std::size_t>((x * 2685821657736338717ull) >> 48);
      const float v = static_cast<float>(row[c]) + sigma * table[index] + 0.5f;
      row[c] = static_cast<unsigned char>(std::clamp(v, 0.0f, 255.0f));
    }
  }
}

double UsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

Status CheckRate(const char* what, double rate_hz, TimeUs step_us) {
  if (rate_hz == 0) return Status::Ok();
  if (!(rate_hz > 0 && rate_hz <= 1e6 / static_cast<double>(step_us)))
    return MakeError(ErrorCode::kInvalidArgument,
                     std::string("simulation: ") + what + " rate must be in (0, " +
                         FormatNumber(1e6 / static_cast<double>(step_us)) + "] Hz or 0, got " +
                         FormatNumber(rate_hz));
  const double steps = 1e6 / (rate_hz * static_cast<double>(step_us));
  if (std::abs(steps - std::round(steps)) > 1e-9)
    return MakeError(ErrorCode::kInvalidArgument,
                     std::string("simulation: ") + what + " period (1/" + FormatNumber(rate_hz) +
                         " Hz) is not a whole number of " + std::to_string(step_us) + " us steps");
  return Status::Ok();
}

Status CheckLatency(const char* what, TimeUs latency_us) {
  // The navigation filter's history bounds how late a fix may be; 2 s is far beyond any link.
  if (latency_us >= 0 && latency_us <= 2'000'000) return Status::Ok();
  return MakeError(ErrorCode::kInvalidArgument, std::string("simulation: ") + what +
                                                    " latency must be in [0, 2000000] us, got " +
                                                    std::to_string(latency_us));
}

// Pops every sample of a channel that has arrived by now.
template <typename T>
void DeliverArrived(std::deque<T>* queue, TimeUs latency_us, TimeUs now_us, std::vector<T>* out) {
  while (!queue->empty() && queue->front().t_us + latency_us <= now_us) {
    out->push_back(std::move(queue->front()));
    queue->pop_front();
  }
}

void AppendNumber(std::string* row, double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  row->append(buf);
}

}  // namespace

const char* NavSourceName(NavSource source) {
  return source == NavSource::kGps ? "gps" : "vision";
}

Status ValidateSimulationOptions(const SimulationOptions& o) {
  PALACE_RETURN_IF_ERROR(ValidateVehicleParameters(o.vehicle));
  if (!(o.step_us > 0 && o.step_us <= 100'000 && o.step_us % o.vehicle.step_us == 0))
    return MakeError(ErrorCode::kInvalidArgument,
                     "simulation: step must be a multiple of the vehicle's " +
                         std::to_string(o.vehicle.step_us) + " us, at most 0.1 s; got " +
                         std::to_string(o.step_us) + " us");
  if (!o.start_ne_m.allFinite() || !std::isfinite(o.start_yaw_rad) ||
      (o.start_d_m && !std::isfinite(*o.start_d_m)))
    return MakeError(ErrorCode::kInvalidArgument, "simulation: start has a NaN or inf component");
  PALACE_RETURN_IF_ERROR(CheckRate("state", o.state_rate_hz, o.step_us));
  PALACE_RETURN_IF_ERROR(CheckRate("gps", o.gps_rate_hz, o.step_us));
  PALACE_RETURN_IF_ERROR(CheckRate("laser", o.laser_rate_hz, o.step_us));
  PALACE_RETURN_IF_ERROR(CheckRate("sonar", o.sonar_rate_hz, o.step_us));
  PALACE_RETURN_IF_ERROR(CheckRate("skids", o.skids_rate_hz, o.step_us));
  PALACE_RETURN_IF_ERROR(CheckRate("camera", o.camera_rate_hz, o.step_us));
  PALACE_RETURN_IF_ERROR(CheckLatency("state", o.latency.state_us));
  PALACE_RETURN_IF_ERROR(CheckLatency("gps", o.latency.gps_us));
  PALACE_RETURN_IF_ERROR(CheckLatency("laser", o.latency.laser_us));
  PALACE_RETURN_IF_ERROR(CheckLatency("sonar", o.latency.sonar_us));
  PALACE_RETURN_IF_ERROR(CheckLatency("skids", o.latency.skids_us));
  PALACE_RETURN_IF_ERROR(CheckLatency("images", o.latency.images_us));
  if (!(o.accelerometer_noise_sigma_mps2 >= 0 && o.accelerometer_noise_sigma_mps2 <= 5))
    return MakeError(ErrorCode::kInvalidArgument,
                     "simulation: accelerometer noise must be in [0, 5] m/s^2");
  PALACE_RETURN_IF_ERROR(ValidateFlightControllerOptions(o.controller));
  PALACE_RETURN_IF_ERROR(ValidateNavigationFilterOptions(o.navigation));
  PALACE_RETURN_IF_ERROR(ValidateAhrsOptions(o.ahrs));
  PALACE_RETURN_IF_ERROR(ValidateGpsOptions(o.gps));
  PALACE_RETURN_IF_ERROR(ValidateSonarOptions(o.sonar));
  PALACE_RETURN_IF_ERROR(ValidateAutoExposureOptions(o.auto_exposure));
  if (!o.faults.gps_step_m.allFinite())
    return MakeError(ErrorCode::kInvalidArgument, "simulation: the GPS step fault is not finite");
  if (!(o.camera_noise_sigma_dn >= 0 && o.camera_noise_sigma_dn <= 64))
    return MakeError(ErrorCode::kInvalidArgument, "simulation: camera noise must be in [0, 64] DN");
  return Status::Ok();
}

Simulation::~Simulation() = default;

std::optional<double> Simulation::SurfaceD(const Eigen::Vector2d& ne_m) const {
  constexpr double kAboveM = 1000.0;
  const auto d =
      m_caster->Cast(Eigen::Vector3d(ne_m.x(), ne_m.y(), -kAboveM), Eigen::Vector3d(0, 0, 1));
  if (!d) return std::nullopt;
  return *d - kAboveM;
}

Expected<std::unique_ptr<Simulation>> Simulation::Create(const World& world,
                                                         const SimulationOptions& options) {
  PALACE_RETURN_IF_ERROR(ValidateSimulationOptions(options));
  std::unique_ptr<Simulation> sim(new Simulation());
  Simulation& s = *sim;
  s.m_options = options;
  s.m_rig = options.rig ? *options.rig : DefaultStereoRig();
  s.m_caster = std::make_unique<WorldRayCaster>(world);
  if (s.m_caster->triangle_count() == 0)
    return MakeError(ErrorCode::kInvalidArgument, "simulation: the world has no triangles");

  // Rest height: the reference point with every skid corner on (or above) the surface.
  double highest_surface_d = std::numeric_limits<double>::infinity();
  double skid_depth_m = 0;
  const Eigen::Matrix3d R_yaw = RInertialFromBody(EulerAngles{0, 0, options.start_yaw_rad});
  for (const Eigen::Vector3d& c_body : options.touchdown.skid_corners_body_m) {
    const Eigen::Vector3d c = R_yaw * c_body;
    const auto d = s.SurfaceD(options.start_ne_m + c.head<2>());
    if (!d)
      return MakeError(ErrorCode::kInvalidArgument,
                       "simulation: start (" + FormatNumber(options.start_ne_m.x()) + ", " +
                           FormatNumber(options.start_ne_m.y()) + ") is off the world");
    highest_surface_d = std::min(highest_surface_d, *d);
    skid_depth_m = std::max(skid_depth_m, c_body.z());
  }
  s.m_rest_d_m = highest_surface_d - skid_depth_m;
  s.m_skid_depth_m = skid_depth_m;
  VehicleState s0;
  s0.p_inertial_m = Eigen::Vector3d(options.start_ne_m.x(), options.start_ne_m.y(), s.m_rest_d_m);
  s0.q_inertial_from_body = Eigen::Quaterniond(R_yaw);
  s.m_status.on_ground = true;
  if (options.start_d_m) {
    if (*options.start_d_m > s.m_rest_d_m + 1e-9)
      return MakeError(ErrorCode::kInvalidArgument,
                       "simulation: start D = " + FormatNumber(*options.start_d_m) +
                           " m is below the ground (the skids rest at D = " +
                           FormatNumber(s.m_rest_d_m) + " m there)");
    s0.p_inertial_m.z() = *options.start_d_m;
    s.m_status.on_ground = *options.start_d_m > s.m_rest_d_m - kLiftOffM;
  }
  s.m_armed = s0.p_inertial_m.z() < s.m_rest_d_m - kArmClearanceM;

  auto vehicle = VehicleModel::Create(options.vehicle, s0);
  if (!vehicle) return vehicle.error();
  s.m_vehicle.emplace(std::move(*vehicle));
  auto controller = FlightController::Create(options.controller, options.vehicle);
  if (!controller) return controller.error();
  s.m_controller.emplace(std::move(*controller));
  WindOptions wind = options.wind;
  wind.seed = MixSeed(options.seed, kWindStream);
  wind.step_us = options.vehicle.step_us;
  auto wind_model = WindModel::Create(wind);
  if (!wind_model) return wind_model.error();
  s.m_wind.emplace(std::move(*wind_model));
  auto touchdown = TouchdownDetector::Create(world, options.touchdown);
  if (!touchdown) return touchdown.error();
  s.m_touchdown.emplace(std::move(*touchdown));
  auto nav = NavigationFilter::Create(options.navigation, s0.p_inertial_m, 0);
  if (!nav) return nav.error();
  s.m_nav.emplace(std::move(*nav));
  auto ahrs = AhrsModel::Create(options.ahrs, MixSeed(options.seed, kAhrsStream));
  if (!ahrs) return ahrs.error();
  s.m_ahrs.emplace(std::move(*ahrs));
  auto gps = GpsModel::Create(options.gps, MixSeed(options.seed, kGpsStream));
  if (!gps) return gps.error();
  s.m_gps.emplace(std::move(*gps));
  s.m_gps->set_denied(options.gps_denied);
  auto sonar = SonarModel::Create(options.sonar, MixSeed(options.seed, kSonarStream));
  if (!sonar) return sonar.error();
  s.m_sonar.emplace(std::move(*sonar));
  s.m_laser.emplace(options.laser, MixSeed(options.seed, kLaserStream));
  auto exposure = AutoExposure::Create(options.auto_exposure);
  if (!exposure) return exposure.error();
  s.m_exposure.emplace(std::move(*exposure));
  if (options.camera_rate_hz > 0) {
    StereoRenderer::Options ro;
    ro.backend = options.gl_backend;
    ro.sensor.noise_sigma_dn = 0;  // read noise: AddReadNoise, a table lookup per pixel
    ro.laser = options.laser;
    ro.seed = MixSeed(options.seed, kCameraStream);
    ro.truth = false;  // the flying cameras need grey images only
    auto renderer = StereoRenderer::Create(world, s.m_rig, ro);
    if (!renderer) return renderer.error().WithContext("simulation cameras");
    s.m_renderer = std::move(*renderer);
    internal::DeterministicRandom random(MixSeed(options.seed, kCameraStream + 100));
    s.m_noise_table.resize(1u << 16);
    for (float& v : s.m_noise_table)
      v = static_cast<float>(random.Normal());
  }
  s.m_status.mode = s.m_controller->mode();
  PALACE_RETURN_IF_ERROR(s.Sample());
  return sim;
}

bool Simulation::Due(double rate_hz) const {
  if (rate_hz <= 0) return false;
  const auto period = static_cast<std::int64_t>(
      std::llround(1e6 / (rate_hz * static_cast<double>(m_options.step_us))));
  return m_step % period == 0;
}

Status Simulation::Advance() {
  m_deliveries.state.clear();
  m_deliveries.gps.clear();
  m_deliveries.laser.clear();
  m_deliveries.sonar.clear();
  m_deliveries.skids.clear();
  m_deliveries.frames.clear();
  m_deliveries.achieved.clear();
  m_deliveries.touchdown.reset();

  const auto t0 = std::chrono::steady_clock::now();
  const TimeUs dt_us = m_options.vehicle.step_us;
  const double dt_s = UsToSeconds(dt_us);
  const int substeps = static_cast<int>(m_options.step_us / dt_us);
  for (int i = 0; i < substeps && !m_status.touchdown; ++i) {
    const VehicleState before = m_vehicle->state();
    const double height_m = std::max(0.5, m_rest_d_m + m_skid_depth_m - before.p_inertial_m.z());
    const double airspeed = (before.v_inertial_mps - m_wind->wind_inertial_mps()).norm();
    PALACE_RETURN_IF_ERROR(m_wind->Step(height_m, airspeed));
    // The controller's sonar is the sonar it has: the last measurement, at the sonar's rate.
    std::optional<double> sonar_m;
    if (m_measured_sonar_valid) sonar_m = m_measured_sonar_m;
    auto u = m_controller->Step(m_nav->estimate(), Eigen::Quaterniond(before.q_inertial_from_body),
                                before.omega_body_radps, sonar_m);
    if (!u) return u.error().WithContext("simulation t = " + std::to_string(m_t_us) + " us");
    PALACE_RETURN_IF_ERROR(m_vehicle->Step(*u, m_wind->wind_inertial_mps()));
    VehicleState after = m_vehicle->state();
    if (!after.p_inertial_m.allFinite() || !after.v_inertial_mps.allFinite())
      return MakeError(ErrorCode::kNumericalFailure, "simulation: the vehicle state is not finite");

    if (m_status.on_ground) {
      // The ground holds the vehicle until the rotor lifts it.
      if (after.p_inertial_m.z() >= m_rest_d_m) {
        after.p_inertial_m.z() = m_rest_d_m;
        after.v_inertial_mps.setZero();
        after.omega_body_radps.setZero();
        after.q_inertial_from_body = before.q_inertial_from_body;
        m_vehicle->SetState(after);
      } else if (after.p_inertial_m.z() < m_rest_d_m - kLiftOffM) {
        m_status.on_ground = false;
      }
    }
    if (!m_armed && after.p_inertial_m.z() < m_rest_d_m - kArmClearanceM) m_armed = true;

    // The accelerometer (gravity removed): this step's mean acceleration, with white noise.
    internal::DeterministicRandom random(
        MixSeed(m_options.seed, kAccelStream + 16 * ++m_accel_count));
    const double sigma = m_options.accelerometer_noise_sigma_mps2;
    m_accel_inertial_mps2 = (after.v_inertial_mps - before.v_inertial_mps) / dt_s;
    for (int k = 0; k < 3; ++k)
      m_accel_inertial_mps2[k] += sigma * random.Normal();
    const TimeUs t_us = m_t_us + (i + 1) * dt_us;
    if (m_status.on_ground)
      m_nav->Reset(after.p_inertial_m, Eigen::Vector3d::Zero(), t_us);
    else
      m_nav->Predict(m_accel_inertial_mps2, t_us);

    if (m_armed) {
      if (auto contact = m_touchdown->Check(after, t_us)) {
        m_controller->NotifyContact();
        m_status.touchdown = contact;
        m_deliveries.touchdown = contact;
      }
    }
    if (m_controller->waypoint_achieved() && !m_status.waypoint_achieved &&
        m_controller->mode() == FlightMode::kWaypoint) {
      m_status.waypoint_achieved = true;
      m_deliveries.achieved.push_back({t_us, m_status.waypoint_id, m_nav->estimate().p_inertial_m});
    }
  }
  if (m_status.touchdown) {
    // Landed: nothing moves any more (no ground-reaction model); time goes on.
    VehicleState rest = m_vehicle->state();
    rest.v_inertial_mps.setZero();
    rest.omega_body_radps.setZero();
    m_vehicle->SetState(rest);
    m_nav->Predict(Eigen::Vector3d::Zero(), m_t_us + m_options.step_us);
  }
  m_timing.dynamics_us += UsSince(t0);
  m_t_us += m_options.step_us;
  ++m_step;
  return Sample();
}

Status Simulation::Sample() {
  const auto t0 = std::chrono::steady_clock::now();
  const VehicleState& truth = m_vehicle->state();
  m_measured = Measured{};
  if (Due(m_options.state_rate_hz)) {
    const AhrsSample a = m_ahrs->Measure(truth, m_t_us);
    const NavigationEstimate& nav = m_nav->estimate();
    m_measured.state =
        StateSample{m_t_us, a.attitude, a.omega_body_radps, nav.p_inertial_m, nav.v_inertial_mps};
    if (!m_options.faults.state_stall.Active(m_t_us)) m_state_q.push_back(*m_measured.state);
  }
  if (Due(m_options.gps_rate_hz)) {
    m_measured.gps = m_gps->Measure(truth, m_t_us, 1.0 / m_options.gps_rate_hz);
    if (m_options.faults.gps_step.Active(m_t_us) && m_measured.gps->valid)
      m_measured.gps->p_inertial_m += m_options.faults.gps_step_m;
    m_gps_q.push_back(*m_measured.gps);
  }
  if (Due(m_options.laser_rate_hz)) {
    const PosedRig posed = PoseRig(m_rig, m_vehicle->pose());
    const auto range = m_caster->Cast(posed.laser_origin_ned_m, posed.laser_direction_ned);
    m_measured.laser = LaserSample{m_t_us, m_options.faults.laser_dropout.Active(m_t_us)
                                               ? std::nullopt
                                               : m_laser->Measure(range)};
    m_laser_q.push_back(*m_measured.laser);
  }
  if (Due(m_options.sonar_rate_hz)) {
    // Far above everything the sonar has no echo; no need to cast.
    std::optional<double> height;
    if (m_caster->top_d_m() - truth.p_inertial_m.z() < m_options.sonar.max_range_m + 2.0)
      height = m_touchdown->SonarHeight(truth);
    m_measured.sonar = m_sonar->Measure(height, m_t_us);
    m_measured_sonar_valid = m_measured.sonar->valid;
    m_measured_sonar_m = m_measured.sonar->range_m;
    m_sonar_q.push_back(*m_measured.sonar);
  }
  if (Due(m_options.skids_rate_hz)) {
    m_measured.skids = SkidSample{m_t_us, m_touchdown->SkidContacts(truth)};
    if (m_status.on_ground || m_status.touchdown)
      m_measured.skids->contact = {true, true, true, true};
    m_skids_q.push_back(*m_measured.skids);
  }
  m_timing.sensors_us += UsSince(t0);
  if (m_renderer && m_cameras_streaming && Due(m_options.camera_rate_hz) &&
      !m_options.faults.camera_stall.Active(m_t_us)) {
    const auto t1 = std::chrono::steady_clock::now();
    CameraFrame frame;
    frame.t_us = m_t_us;
    frame.seq = m_frame_seq++;
    frame.exposure_gain = m_exposure->gain();
    PALACE_RETURN_IF_ERROR(m_renderer->SetExposureGain(frame.exposure_gain));
    if (Status st = m_renderer->RenderInto(m_vehicle->pose(), static_cast<std::uint64_t>(frame.seq),
                                           &m_render_buffer);
        !st)
      return st.error().WithContext("simulation camera frame " + std::to_string(frame.seq));
    frame.left = m_render_buffer.left.grey_u8.clone();
    frame.right = m_render_buffer.right.grey_u8.clone();
    if (m_options.faults.camera_blind.Active(m_t_us)) {
      frame.left.setTo(128);
      frame.right.setTo(128);
    }
    const std::uint64_t stream = MixSeed(m_options.seed, 2 * static_cast<std::uint64_t>(frame.seq));
    AddReadNoise(m_noise_table, m_options.camera_noise_sigma_dn, stream << 32 | (2 * frame.seq),
                 &frame.left);
    AddReadNoise(m_noise_table, m_options.camera_noise_sigma_dn,
                 (stream << 32 | (2 * frame.seq + 1)) ^ 0x9E3779B97F4A7C15ull, &frame.right);
    frame.mean_dn = m_exposure->Update(frame.left);
    m_measured.frame_seq = frame.seq;
    m_measured.exposure_gain = frame.exposure_gain;
    m_measured.mean_dn = frame.mean_dn;
    m_frames_q.push_back(std::move(frame));
    m_timing.render_us += UsSince(t1);
  }

  const ChannelLatencies& l = m_options.latency;
  DeliverArrived(&m_state_q, l.state_us, m_t_us, &m_deliveries.state);
  DeliverArrived(&m_gps_q, l.gps_us, m_t_us, &m_deliveries.gps);
  DeliverArrived(&m_laser_q, l.laser_us, m_t_us, &m_deliveries.laser);
  DeliverArrived(&m_sonar_q, l.sonar_us, m_t_us, &m_deliveries.sonar);
  DeliverArrived(&m_skids_q, l.skids_us, m_t_us, &m_deliveries.skids);
  DeliverArrived(&m_frames_q, l.images_us, m_t_us, &m_deliveries.frames);

  // GPS fixes reach the vehicle's navigation on the same link (and latency) as the bus's.
  if (m_status.nav_source == NavSource::kGps && !m_status.on_ground) {
    for (const GpsSample& fix : m_deliveries.gps) {
      if (!fix.valid) continue;
      const double interval_s = m_last_gps_fix_us < 0 ? 1.0 / m_options.gps_rate_hz
                                                      : UsToSeconds(fix.t_us - m_last_gps_fix_us);
      m_last_gps_fix_us = fix.t_us;
      PALACE_RETURN_IF_ERROR(
          m_nav->Correct(fix.t_us, fix.p_inertial_m, &fix.v_inertial_mps, interval_s));
    }
  }
  m_status.t_us = m_t_us;
  m_status.mode = m_controller->mode();
  return Status::Ok();
}

Status Simulation::Refuse(Status st) {
  if (!st.ok()) {
    ++m_status.rejected_count;
    m_status.last_rejection = st.error().message;
  }
  return st;
}

void Simulation::Reject(const std::string& why) {
  (void)Refuse(MakeError(ErrorCode::kParseError, why));
}

Status Simulation::RequestWaypoint(int waypoint_id, const Eigen::Vector3d& p_inertial_m,
                                   double yaw_rad, double speed_mps) {
  if (!p_inertial_m.allFinite())
    return Refuse(MakeError(ErrorCode::kInvalidArgument, "waypoint request: NaN or inf position"));
  // Below the world's surface (its geometry, not D = 0): refused with the surface named. The
  // request is in the vehicle's navigation frame, which it will fly: the point it would reach
  // is the request less the navigation's error (on vision the navigation follows the site's
  // frame, which keeps the GPS error of the site's picture, metres in D).
  const Eigen::Vector3d nav_error_m =
      m_nav->estimate().p_inertial_m - m_vehicle->state().p_inertial_m;
  const Eigen::Vector3d p_reached_m = p_inertial_m - nav_error_m;
  const auto surface = SurfaceD(p_reached_m.head<2>());
  if (!surface)
    return Refuse(MakeError(ErrorCode::kInvalidArgument,
                            "waypoint request: (" + FormatNumber(p_inertial_m.x()) + ", " +
                                FormatNumber(p_inertial_m.y()) + ") is off the world"));
  constexpr double kMinClearanceM = 1.0;  // the skids' 0.9 m and a margin
  if (p_reached_m.z() > *surface - kMinClearanceM)
    return Refuse(MakeError(ErrorCode::kInvalidArgument,
                            "waypoint request: D = " + FormatNumber(p_inertial_m.z()) +
                                " m (navigation; " + FormatNumber(p_reached_m.z()) +
                                " m where the vehicle would fly) is below the ground or within " +
                                FormatNumber(kMinClearanceM) +
                                " m of it (surface at D = " + FormatNumber(*surface) + " m)"));
  if (std::isnan(yaw_rad))
    yaw_rad = EulerFromRInertialFromBody(m_vehicle->state().q_inertial_from_body.toRotationMatrix())
                  .yaw_rad;
  // The speed is checked before the waypoint is taken, and set only after: a refusal of either
  // leaves the previous request whole.
  if (!(speed_mps >= 0.0 && speed_mps <= 10.0))
    return Refuse(MakeError(
        ErrorCode::kInvalidArgument,
        "waypoint request: speed must be in [0, 10] m/s, got " + FormatNumber(speed_mps)));
  PALACE_RETURN_IF_ERROR(Refuse(m_controller->RequestWaypoint(p_inertial_m, yaw_rad)));
  PALACE_RETURN_IF_ERROR(Refuse(m_controller->SetHorizontalSpeedLimit(speed_mps)));
  m_status.waypoint_id = waypoint_id;
  m_status.waypoint_achieved = false;
  m_status.mode = m_controller->mode();
  return Status::Ok();
}

Status Simulation::RequestHeading(double yaw_rad) {
  return Refuse(m_controller->RequestHeading(yaw_rad));
}

Status Simulation::RequestHold() {
  if (m_status.on_ground) return Status::Ok();  // already holding, on the ground
  const double yaw =
      EulerFromRInertialFromBody(m_vehicle->state().q_inertial_from_body.toRotationMatrix())
          .yaw_rad;
  return Refuse(m_controller->RequestWaypoint(m_nav->estimate().p_inertial_m, yaw));
}

Status Simulation::RequestLanding(const Eigen::Vector2d& ne_m, double yaw_rad) {
  if (std::isnan(yaw_rad))
    yaw_rad = EulerFromRInertialFromBody(m_vehicle->state().q_inertial_from_body.toRotationMatrix())
                  .yaw_rad;
  if (!ne_m.allFinite())
    return Refuse(MakeError(ErrorCode::kInvalidArgument, "landing request: NaN or inf position"));
  if (!SurfaceD(ne_m))
    return Refuse(MakeError(ErrorCode::kInvalidArgument,
                            "landing request: (" + FormatNumber(ne_m.x()) + ", " +
                                FormatNumber(ne_m.y()) + ") is off the world"));
  PALACE_RETURN_IF_ERROR(Refuse(m_controller->RequestLanding(ne_m, yaw_rad)));
  m_status.mode = m_controller->mode();
  return Status::Ok();
}

Status Simulation::SetNavSource(NavSource source) {
  m_status.nav_source = source;
  m_last_vision_fix_us = -1;
  return Status::Ok();
}

Status Simulation::SubmitPositionEstimate(TimeUs t_us, const Eigen::Vector3d& p_inertial_m) {
  if (m_status.nav_source != NavSource::kVision) return Status::Ok();  // the vehicle flies on GPS
  const double interval_s =
      m_last_vision_fix_us < 0 ? 0.1 : UsToSeconds(t_us - m_last_vision_fix_us);
  if (Status st = m_nav->Correct(t_us, p_inertial_m, nullptr, interval_s); !st)
    return Refuse(st.error().WithContext("position estimate"));
  m_last_vision_fix_us = t_us;
  return Status::Ok();
}

void Simulation::WriteTruthHeader(std::ostream& out) {
  out << "t_us,step,p_n_m,p_e_m,p_d_m,v_n_mps,v_e_mps,v_d_mps,roll_rad,pitch_rad,yaw_rad,"
         "p_radps,q_radps,r_radps,wind_n_mps,wind_e_mps,wind_d_mps,mode,on_ground,nav_source,"
         "nav_n_m,nav_e_m,nav_d_m,ahrs_roll_rad,ahrs_pitch_rad,ahrs_yaw_rad,gps_valid,gps_n_m,"
         "gps_e_m,gps_d_m,laser_m,sonar_m,skids,frame_seq,exposure_gain,frame_mean_dn\n";
}

void Simulation::WriteTruthRow(std::ostream& out) const {
  std::string row;
  row.reserve(512);
  auto num = [&](double v) {
    AppendNumber(&row, v);
    row.push_back(',');
  };
  auto text = [&](const std::string& v) {
    row.append(v);
    row.push_back(',');
  };
  const VehicleState& s = m_vehicle->state();
  const EulerAngles e = EulerFromRInertialFromBody(s.q_inertial_from_body.toRotationMatrix());
  text(std::to_string(m_t_us));
  text(std::to_string(m_step));
  for (int i = 0; i < 3; ++i)
    num(s.p_inertial_m[i]);
  for (int i = 0; i < 3; ++i)
    num(s.v_inertial_mps[i]);
  num(e.roll_rad);
  num(e.pitch_rad);
  num(e.yaw_rad);
  for (int i = 0; i < 3; ++i)
    num(s.omega_body_radps[i]);
  const Eigen::Vector3d w = m_wind->wind_inertial_mps();
  for (int i = 0; i < 3; ++i)
    num(w[i]);
  text(m_status.on_ground ? "on_ground" : FlightModeName(m_status.mode));
  text(m_status.on_ground ? "1" : "0");
  text(NavSourceName(m_status.nav_source));
  for (int i = 0; i < 3; ++i)
    num(m_nav->estimate().p_inertial_m[i]);
  if (m_measured.state) {
    num(m_measured.state->attitude.roll_rad);
    num(m_measured.state->attitude.pitch_rad);
    num(m_measured.state->attitude.yaw_rad);
  } else {
    row.append(",,,");
  }
  if (m_measured.gps) {
    text(m_measured.gps->valid ? "1" : "0");
    for (int i = 0; i < 3; ++i)
      num(m_measured.gps->p_inertial_m[i]);
  } else {
    row.append(",,,,");
  }
  if (m_measured.laser && m_measured.laser->range_m)
    num(*m_measured.laser->range_m);
  else
    row.append(m_measured.laser ? "none," : ",");
  if (m_measured.sonar && m_measured.sonar->valid)
    num(m_measured.sonar->range_m);
  else
    row.append(m_measured.sonar ? "none," : ",");
  if (m_measured.skids) {
    int mask = 0;
    for (int i = 0; i < 4; ++i)
      mask |= m_measured.skids->contact[i] ? 1 << i : 0;
    text(std::to_string(mask));
  } else {
    row.append(",");
  }
  if (m_measured.frame_seq >= 0) {
    text(std::to_string(m_measured.frame_seq));
    num(m_measured.exposure_gain);
    AppendNumber(&row, m_measured.mean_dn);
  } else {
    row.append(",,");
  }
  row.push_back('\n');
  out << row;
}

}  // namespace palace::sim
