// The flying simulator's navigation sensors: attitude (AHRS), GPS, sonar.
// Each takes the true state at its measurement time and returns what the instrument would
// report, stamped with that time; transport latency is the caller's (it delays delivery, never
// the stamp). Errors are seeded and drawn with DeterministicRandom, so one seed gives the same
// samples on every platform. The laser rangefinder is rangefinder.hpp's SimulatedRangefinder.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "palace/core/expected.hpp"
#include "palace/core/frames.hpp"
#include "palace/core/time.hpp"
#include "palace/sim/vehicle_model.hpp"

namespace palace::sim {

// Attitude and heading reference: Euler angles (eq. 2.11) and body rates with a constant bias
// per axis (drawn once from the seed: the residual misalignment an AHRS keeps after its
// filters settle) and white noise per sample. Defaults are those of a tactical-grade AHRS of
// the RMAX's era (0.1° noise, 0.2° bias 1 σ); the thesis does not state its unit's figures.
struct AhrsOptions {
  double angle_noise_sigma_rad = DegToRad(0.1);
  double angle_bias_sigma_rad = DegToRad(0.2);
  double rate_noise_sigma_radps = DegToRad(0.3);
  double rate_bias_sigma_radps = DegToRad(0.05);
};

struct AhrsSample {
  TimeUs t_us = 0;  // measurement time
  EulerAngles attitude;
  Eigen::Vector3d omega_body_radps = Eigen::Vector3d::Zero();
};

// GPS: a first-order Gauss–Markov position error (GPS errors are correlated over tens of
// seconds: multipath, atmosphere), white velocity noise, and a denial switch (no fix at all,
// `valid` false — thesis step 7 gives GPS up; a denied receiver reports so).
struct GpsOptions {
  double horizontal_sigma_m = 0.5;  // the Gauss–Markov error's steady 1 σ, per axis
  double vertical_sigma_m = 1.0;
  double correlation_time_s = 30.0;
  double velocity_noise_sigma_mps = 0.05;
};

struct GpsSample {
  TimeUs t_us = 0;
  bool valid = false;
  Eigen::Vector3d p_inertial_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_inertial_mps = Eigen::Vector3d::Zero();
  double sigma_horizontal_m = 0, sigma_vertical_m = 0;
};

// Sonar altimeter under the reference point: the skids' height above the surface below, plus
// white noise, no return beyond its range.
struct SonarOptions {
  double max_range_m = 5.0;
  double noise_sigma_m = 0.01;
};

struct SonarSample {
  TimeUs t_us = 0;
  bool valid = false;
  double range_m = 0;
};

Status ValidateAhrsOptions(const AhrsOptions& options);
Status ValidateGpsOptions(const GpsOptions& options);
Status ValidateSonarOptions(const SonarOptions& options);

class AhrsModel {
 public:
  static Expected<AhrsModel> Create(const AhrsOptions& options, std::uint32_t seed);
  AhrsSample Measure(const VehicleState& truth, TimeUs t_us);
  const Eigen::Vector3d& angle_bias_rad() const { return m_angle_bias_rad; }  // roll, pitch, yaw

 private:
  AhrsModel(const AhrsOptions& options, std::uint32_t seed);
  AhrsOptions m_options;
  std::uint32_t m_seed;
  std::uint64_t m_count = 0;
  Eigen::Vector3d m_angle_bias_rad, m_rate_bias_radps;
};

class GpsModel {
 public:
  static Expected<GpsModel> Create(const GpsOptions& options, std::uint32_t seed);
  // dt_s: time since the previous measurement (the Gauss–Markov error's step).
  GpsSample Measure(const VehicleState& truth, TimeUs t_us, double dt_s);
  void set_denied(bool denied) { m_denied = denied; }
  bool denied() const { return m_denied; }
  const Eigen::Vector3d& error_m() const { return m_error_m; }

 private:
  GpsModel(const GpsOptions& options, std::uint32_t seed);
  GpsOptions m_options;
  std::uint32_t m_seed;
  std::uint64_t m_count = 0;
  Eigen::Vector3d m_error_m;
  bool m_denied = false;
};

class SonarModel {
 public:
  static Expected<SonarModel> Create(const SonarOptions& options, std::uint32_t seed);
  // true_height_m: TouchdownDetector::SonarHeight (nullopt: nothing below).
  SonarSample Measure(std::optional<double> true_height_m, TimeUs t_us);

 private:
  SonarModel(const SonarOptions& options, std::uint32_t seed) : m_options(options), m_seed(seed) {}
  SonarOptions m_options;
  std::uint32_t m_seed;
  std::uint64_t m_count = 0;
};

}  // namespace palace::sim
