#include "palace/sim/navigation_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>

namespace palace::sim {
namespace {

// Truth: a circle at 2 m/s (centripetal 0.4 m/s²), radius 10 m.
Eigen::Vector3d P(double t) {
  return Eigen::Vector3d(10 * std::cos(0.2 * t), 10 * std::sin(0.2 * t), -12);
}
Eigen::Vector3d A(double t) {
  return -0.04 * Eigen::Vector3d(10 * std::cos(0.2 * t), 10 * std::sin(0.2 * t), 0);
}

// Flies 60 s with a 0.1 m/s² accelerometer bias and fixes at 10 Hz that arrive latency_us
// late; returns the RMS error of the estimate over the last 30 s.
double RmsError(TimeUs latency_us, bool stamp_honestly) {
  auto f = NavigationFilter::Create(NavigationFilterOptions{}, P(0), 0);
  EXPECT_TRUE(f);
  f->Reset(P(0), Eigen::Vector3d(0, 2, 0), 0);
  std::deque<TimeUs> in_flight;
  double sum2 = 0;
  int n = 0;
  for (TimeUs t = 5'000; t <= 60'000'000; t += 5'000) {
    f->Predict(A(UsToSeconds(t)) + Eigen::Vector3d(0.1, 0, 0), t);
    if (t % 100'000 == 0) in_flight.push_back(t);
    while (!in_flight.empty() && in_flight.front() + latency_us <= t) {
      const TimeUs measured = in_flight.front();
      in_flight.pop_front();
      // A dishonest stamp is the arrival time (the §3.4 failure).
      EXPECT_TRUE(
          f->Correct(stamp_honestly ? measured : t, P(UsToSeconds(measured)), nullptr, 0.1).ok());
    }
    if (t > 30'000'000) {
      sum2 += (f->estimate().p_inertial_m - P(UsToSeconds(t))).squaredNorm();
      ++n;
    }
  }
  return std::sqrt(sum2 / n);
}

TEST(NavigationFilter, LateFixesStampedAtMeasurementDoNotBiasTheEstimate) {
  const double prompt = RmsError(0, true);
  const double late_honest = RmsError(250'000, true);
  const double late_dishonest = RmsError(250'000, false);
  std::printf(
      "[flight] nav filter rms: prompt %.3f m, 250 ms late stamped honestly %.3f m, "
      "stamped on arrival %.3f m\n",
      prompt, late_honest, late_dishonest);
  EXPECT_LT(prompt, 0.05);
  EXPECT_LT(late_honest, 0.1);
  // Stamped on arrival, the fix is 0.5 m behind (2 m/s × 0.25 s): the estimate lags.
  EXPECT_GT(late_dishonest, 3 * late_honest);
}

TEST(NavigationFilter, RefusesFixesFromTheFutureOrBeyondItsHistory) {
  auto f = NavigationFilter::Create(NavigationFilterOptions{}, P(0), 0);
  ASSERT_TRUE(f);
  for (TimeUs t = 5'000; t <= 10'000'000; t += 5'000)
    f->Predict(Eigen::Vector3d::Zero(), t);
  const Status future = f->Correct(10'000'001, P(0), nullptr, 0.1);
  ASSERT_FALSE(future.ok());
  EXPECT_NE(future.error().message.find("future"), std::string::npos);
  const Status old = f->Correct(1'000'000, P(0), nullptr, 0.1);
  ASSERT_FALSE(old.ok());
  EXPECT_NE(old.error().message.find("history"), std::string::npos);
  const Eigen::Vector3d nan(std::nan(""), 0, 0);
  EXPECT_FALSE(f->Correct(9'000'000, nan, nullptr, 0.1).ok());
  // Nothing refused moved the estimate.
  EXPECT_EQ(f->estimate().p_inertial_m, P(0));
}

}  // namespace
}  // namespace palace::sim
