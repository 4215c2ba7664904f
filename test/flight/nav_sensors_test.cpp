#include "palace/sim/nav_sensors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "palace/sim/auto_exposure.hpp"

namespace palace::sim {
namespace {

VehicleState Level(double yaw_rad) {
  VehicleState s;
  s.p_inertial_m = Eigen::Vector3d(3, -4, -12);
  s.q_inertial_from_body = Eigen::Quaterniond(RInertialFromBody(EulerAngles{0.1, -0.05, yaw_rad}));
  s.omega_body_radps = Eigen::Vector3d(0.01, 0.02, 0.3);
  return s;
}

TEST(Ahrs, ErrorIsTheSeededBiasPlusWhiteNoiseOfTheStatedSigma) {
  AhrsOptions o;
  auto ahrs = AhrsModel::Create(o, 11);
  ASSERT_TRUE(ahrs);
  const VehicleState s = Level(0.4);
  const int n = 20000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const AhrsSample a = ahrs->Measure(s, i * 10'000);
    EXPECT_EQ(a.t_us, i * 10'000);
    const Eigen::Vector3d e(a.attitude.roll_rad - 0.1, a.attitude.pitch_rad + 0.05,
                            a.attitude.yaw_rad - 0.4);
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  const Eigen::Vector3d mean = sum / n;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(mean[i], ahrs->angle_bias_rad()[i], 4 * o.angle_noise_sigma_rad / std::sqrt(n));
    const double sd = std::sqrt(sum2[i] / n - mean[i] * mean[i]);
    EXPECT_NEAR(sd, o.angle_noise_sigma_rad, 0.03 * o.angle_noise_sigma_rad);
  }
  // Another seed, another bias; the same seed, the same samples.
  auto other = AhrsModel::Create(o, 12);
  auto same = AhrsModel::Create(o, 11);
  ASSERT_TRUE(other && same);
  EXPECT_NE(other->angle_bias_rad(), ahrs->angle_bias_rad());
  EXPECT_EQ(same->angle_bias_rad(), ahrs->angle_bias_rad());
}

TEST(Gps, GaussMarkovErrorHasTheStatedSigmaAndCorrelation) {
  GpsOptions o;
  auto gps = GpsModel::Create(o, 3);
  ASSERT_TRUE(gps);
  const VehicleState s = Level(0);
  const double dt = 0.1;
  const int n = 200000;  // 20 000 s: ~670 correlation times
  std::vector<double> e(n);
  double sum2 = 0, sum2v = 0;
  for (int i = 0; i < n; ++i) {
    const GpsSample g = gps->Measure(s, TimeUs{i} * 100'000, dt);
    ASSERT_TRUE(g.valid);
    e[i] = g.p_inertial_m.x() - s.p_inertial_m.x();
    sum2 += e[i] * e[i];
    sum2v += (g.p_inertial_m.z() - s.p_inertial_m.z()) * (g.p_inertial_m.z() - s.p_inertial_m.z());
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), o.horizontal_sigma_m, 0.1 * o.horizontal_sigma_m);
  EXPECT_NEAR(std::sqrt(sum2v / n), o.vertical_sigma_m, 0.1 * o.vertical_sigma_m);
  // Autocorrelation at one correlation time: e^-1.
  const int lag = static_cast<int>(o.correlation_time_s / dt);
  double c = 0;
  for (int i = 0; i + lag < n; ++i)
    c += e[i] * e[i + lag];
  c /= (n - lag) * (sum2 / n);
  EXPECT_NEAR(c, std::exp(-1.0), 0.1);
}

TEST(Gps, DeniedReceiverReportsNoFix) {
  auto gps = GpsModel::Create(GpsOptions{}, 3);
  ASSERT_TRUE(gps);
  gps->set_denied(true);
  const GpsSample g = gps->Measure(Level(0), 5, 0.1);
  EXPECT_FALSE(g.valid);
  EXPECT_EQ(g.t_us, 5);
  gps->set_denied(false);
  EXPECT_TRUE(gps->Measure(Level(0), 6, 0.1).valid);
}

TEST(Sonar, NoEchoBeyondItsRange) {
  auto sonar = SonarModel::Create(SonarOptions{}, 1);
  ASSERT_TRUE(sonar);
  EXPECT_FALSE(sonar->Measure(std::nullopt, 0).valid);
  EXPECT_FALSE(sonar->Measure(5.2, 0).valid);
  const SonarSample s = sonar->Measure(1.5, 7);
  EXPECT_TRUE(s.valid);
  EXPECT_NEAR(s.range_m, 1.5, 0.06);
  EXPECT_EQ(s.t_us, 7);
}

TEST(SensorOptions, OutOfRangeValuesAreNamed) {
  GpsOptions g;
  g.correlation_time_s = 0;
  auto gps = GpsModel::Create(g, 1);
  ASSERT_FALSE(gps);
  EXPECT_NE(gps.error().message.find("correlation time"), std::string::npos);
  AhrsOptions a;
  a.angle_noise_sigma_rad = std::nan("");
  EXPECT_FALSE(AhrsModel::Create(a, 1));
  SonarOptions s;
  s.max_range_m = -1;
  EXPECT_FALSE(SonarModel::Create(s, 1));
  AutoExposureOptions e;
  e.initial_gain = 50;
  auto ae = AutoExposure::Create(e);
  ASSERT_FALSE(ae);
  EXPECT_NE(ae.error().message.find("initial gain"), std::string::npos);
}

// A scene of fixed radiance seen through the exposure: grey = min(255, gain × radiance).
cv::Mat Exposed(double radiance_dn, double gain) {
  return cv::Mat(48, 64, CV_8UC1, cv::Scalar(std::min(255.0, std::round(gain * radiance_dn))));
}

TEST(AutoExposure, DimAndBrightScenesConvergeToTheTargetWithinTheLimits) {
  for (const double radiance : {30.0, 110.0, 400.0}) {
    auto ae = AutoExposure::Create(AutoExposureOptions{});
    ASSERT_TRUE(ae);
    double mean = 0;
    for (int frame = 0; frame < 20; ++frame)
      mean = ae->Update(Exposed(radiance, ae->gain()));
    mean = ae->Update(Exposed(radiance, ae->gain()));
    EXPECT_NEAR(mean, 110.0, 4.0) << "radiance " << radiance << ", gain " << ae->gain();
  }
  // Too dim for the longest shutter: the gain stops at its limit.
  auto ae = AutoExposure::Create(AutoExposureOptions{});
  ASSERT_TRUE(ae);
  for (int frame = 0; frame < 30; ++frame)
    ae->Update(Exposed(5.0, ae->gain()));
  EXPECT_DOUBLE_EQ(ae->gain(), AutoExposureOptions{}.max_gain);
  // Off: the gain stays.
  AutoExposureOptions off;
  off.enabled = false;
  auto fixed = AutoExposure::Create(off);
  ASSERT_TRUE(fixed);
  fixed->Update(Exposed(5.0, 1.0));
  EXPECT_DOUBLE_EQ(fixed->gain(), 1.0);
}

}  // namespace
}  // namespace palace::sim
