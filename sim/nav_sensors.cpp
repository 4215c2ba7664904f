#include "palace/sim/nav_sensors.hpp"

#include <cmath>
#include <string>

#include "deterministic_random.hpp"
#include "format_number.hpp"

namespace palace::sim {
namespace {

// Each sample draws from its own stream (seed, sample number): samples do not depend on how
// many draws an earlier one made, and a model's first draws (its biases) use stream 0.
internal::DeterministicRandom SampleRandom(std::uint32_t seed, std::uint64_t* count) {
  return internal::DeterministicRandom(internal::MixSeed(seed, ++*count));
}

Status CheckNonNegative(const char* what, double v, double max) {
  if (std::isfinite(v) && v >= 0.0 && v <= max) return Status::Ok();
  return MakeError(ErrorCode::kInvalidArgument, std::string(what) + " must be in [0, " +
                                                    internal::FormatNumber(max) + "], got " +
                                                    internal::FormatNumber(v));
}

double WrapPi(double a) {
  return std::remainder(a, 2.0 * 3.14159265358979323846);
}

}  // namespace

Status ValidateAhrsOptions(const AhrsOptions& o) {
  PALACE_RETURN_IF_ERROR(CheckNonNegative("ahrs: angle noise sigma", o.angle_noise_sigma_rad, 0.2));
  PALACE_RETURN_IF_ERROR(CheckNonNegative("ahrs: angle bias sigma", o.angle_bias_sigma_rad, 0.2));
  PALACE_RETURN_IF_ERROR(CheckNonNegative("ahrs: rate noise sigma", o.rate_noise_sigma_radps, 1.0));
  return CheckNonNegative("ahrs: rate bias sigma", o.rate_bias_sigma_radps, 1.0);
}

Status ValidateGpsOptions(const GpsOptions& o) {
  PALACE_RETURN_IF_ERROR(CheckNonNegative("gps: horizontal sigma", o.horizontal_sigma_m, 100.0));
  PALACE_RETURN_IF_ERROR(CheckNonNegative("gps: vertical sigma", o.vertical_sigma_m, 100.0));
  PALACE_RETURN_IF_ERROR(
      CheckNonNegative("gps: velocity noise sigma", o.velocity_noise_sigma_mps, 10.0));
  if (!(o.correlation_time_s > 0.0 && o.correlation_time_s <= 3600.0))
    return MakeError(ErrorCode::kInvalidArgument,
                     "gps: correlation time must be in (0, 3600] s, got " +
                         internal::FormatNumber(o.correlation_time_s));
  return Status::Ok();
}

Status ValidateSonarOptions(const SonarOptions& o) {
  if (!(o.max_range_m > 0.0 && o.max_range_m <= 20.0))
    return MakeError(ErrorCode::kInvalidArgument, "sonar: max range must be in (0, 20] m, got " +
                                                      internal::FormatNumber(o.max_range_m));
  return CheckNonNegative("sonar: noise sigma", o.noise_sigma_m, 1.0);
}

AhrsModel::AhrsModel(const AhrsOptions& options, std::uint32_t seed)
    : m_options(options), m_seed(seed) {
  internal::DeterministicRandom random(internal::MixSeed(seed, 0));
  for (int i = 0; i < 3; ++i)
    m_angle_bias_rad[i] = options.angle_bias_sigma_rad * random.Normal();
  for (int i = 0; i < 3; ++i)
    m_rate_bias_radps[i] = options.rate_bias_sigma_radps * random.Normal();
}

Expected<AhrsModel> AhrsModel::Create(const AhrsOptions& options, std::uint32_t seed) {
  PALACE_RETURN_IF_ERROR(ValidateAhrsOptions(options));
  return AhrsModel(options, seed);
}

AhrsSample AhrsModel::Measure(const VehicleState& truth, TimeUs t_us) {
  internal::DeterministicRandom random = SampleRandom(m_seed, &m_count);
  const EulerAngles e = EulerFromRInertialFromBody(truth.q_inertial_from_body.toRotationMatrix());
  AhrsSample s;
  s.t_us = t_us;
  const double n = m_options.angle_noise_sigma_rad;
  s.attitude.roll_rad = WrapPi(e.roll_rad + m_angle_bias_rad[0] + n * random.Normal());
  s.attitude.pitch_rad = e.pitch_rad + m_angle_bias_rad[1] + n * random.Normal();
  s.attitude.yaw_rad = WrapPi(e.yaw_rad + m_angle_bias_rad[2] + n * random.Normal());
  for (int i = 0; i < 3; ++i)
    s.omega_body_radps[i] = truth.omega_body_radps[i] + m_rate_bias_radps[i] +
                            m_options.rate_noise_sigma_radps * random.Normal();
  return s;
}

GpsModel::GpsModel(const GpsOptions& options, std::uint32_t seed)
    : m_options(options), m_seed(seed) {
  // Start in the error's steady state, so the first minutes are not better than the rest.
  internal::DeterministicRandom random(internal::MixSeed(seed, 0));
  m_error_m = Eigen::Vector3d(options.horizontal_sigma_m * random.Normal(),
                              options.horizontal_sigma_m * random.Normal(),
                              options.vertical_sigma_m * random.Normal());
}

Expected<GpsModel> GpsModel::Create(const GpsOptions& options, std::uint32_t seed) {
  PALACE_RETURN_IF_ERROR(ValidateGpsOptions(options));
  return GpsModel(options, seed);
}

GpsSample GpsModel::Measure(const VehicleState& truth, TimeUs t_us, double dt_s) {
  internal::DeterministicRandom random = SampleRandom(m_seed, &m_count);
  // Exact discretisation of the Gauss–Markov process: e ← a e + σ √(1 − a²) n.
  const double a = std::exp(-std::max(dt_s, 0.0) / m_options.correlation_time_s);
  const double k = std::sqrt(1.0 - a * a);
  const Eigen::Vector3d sigma(m_options.horizontal_sigma_m, m_options.horizontal_sigma_m,
                              m_options.vertical_sigma_m);
  for (int i = 0; i < 3; ++i)
    m_error_m[i] = a * m_error_m[i] + sigma[i] * k * random.Normal();
  GpsSample s;
  s.t_us = t_us;
  s.valid = !m_denied;
  s.sigma_horizontal_m = m_options.horizontal_sigma_m;
  s.sigma_vertical_m = m_options.vertical_sigma_m;
  if (!s.valid) return s;  // the error process runs on: denial does not reset it
  s.p_inertial_m = truth.p_inertial_m + m_error_m;
  for (int i = 0; i < 3; ++i)
    s.v_inertial_mps[i] =
        truth.v_inertial_mps[i] + m_options.velocity_noise_sigma_mps * random.Normal();
  return s;
}

Expected<SonarModel> SonarModel::Create(const SonarOptions& options, std::uint32_t seed) {
  PALACE_RETURN_IF_ERROR(ValidateSonarOptions(options));
  return SonarModel(options, seed);
}

SonarSample SonarModel::Measure(std::optional<double> true_height_m, TimeUs t_us) {
  internal::DeterministicRandom random = SampleRandom(m_seed, &m_count);
  SonarSample s;
  s.t_us = t_us;
  if (!true_height_m || *true_height_m > m_options.max_range_m) return s;
  s.valid = true;
  s.range_m = std::max(0.0, *true_height_m + m_options.noise_sigma_m * random.Normal());
  return s;
}

}  // namespace palace::sim
