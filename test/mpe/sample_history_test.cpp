// Time synchronisation histories: insertion policy and its counters, interpolation and its
// refusals, attitude slerp through the yaw wrap.
#include "palace/mpe/sample_history.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace palace::mpe {
namespace {

SampleHistoryOptions SmallOptions() {
  SampleHistoryOptions o;
  o.capacity = 8;
  o.window_us = 100'000;
  o.max_gap_us = 20'000;
  o.max_extrapolation_us = 2'000;
  return o;
}

TEST(SampleHistory, InOrderOutOfOrderDuplicateStaleInvalidAreCounted) {
  RangeHistory h(SmallOptions());
  EXPECT_EQ(h.Add(10'000, 1.0), SampleInsert::kAccepted);
  EXPECT_EQ(h.Add(30'000, 3.0), SampleInsert::kAccepted);
  EXPECT_EQ(h.Add(20'000, 2.0), SampleInsert::kOutOfOrder);  // inserted in time order
  EXPECT_EQ(h.Add(20'000, 9.0), SampleInsert::kDuplicate);   // first kept
  EXPECT_EQ(h.Add(30'000, 9.0), SampleInsert::kDuplicate);   // the newest too
  EXPECT_EQ(h.Add(40'000, std::nan("")), SampleInsert::kInvalid);
  EXPECT_EQ(h.Add(40'000, -1.0), SampleInsert::kInvalid);
  EXPECT_EQ(h.Add(200'000, 5.0), SampleInsert::kAccepted);  // a 170 ms gap
  EXPECT_EQ(h.Add(50'000, 9.0), SampleInsert::kStale);      // older than newest − 100 ms
  const SampleCounters& c = h.counters();
  EXPECT_EQ(c.accepted, 4);
  EXPECT_EQ(c.out_of_order, 1);
  EXPECT_EQ(c.duplicate, 2);
  EXPECT_EQ(c.invalid, 2);
  EXPECT_EQ(c.stale, 1);
  EXPECT_EQ(c.gaps, 1);
  ASSERT_EQ(h.size(), 4);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(h.at(i).value, static_cast<double>(i + 1));
}

TEST(SampleHistory, FullRingDropsTheOldestAndRefusesOlderStill) {
  RangeHistory h(SmallOptions());
  for (int i = 0; i < 12; ++i)
    ASSERT_EQ(h.Add(i * 2'000, i), SampleInsert::kAccepted);
  ASSERT_EQ(h.size(), 8);
  EXPECT_EQ(h.at(0).t_us, 8'000);
  EXPECT_EQ(h.Add(7'000, 0.0), SampleInsert::kStale);       // older than all of a full ring
  EXPECT_EQ(h.Add(9'000, 4.5), SampleInsert::kOutOfOrder);  // the oldest makes room
  EXPECT_EQ(h.at(0).t_us, 9'000);
  for (int i = 1; i < h.size(); ++i)
    EXPECT_LT(h.at(i - 1).t_us, h.at(i).t_us);
  EXPECT_EQ(h.at(h.size() - 1).t_us, 22'000);
}

TEST(SampleHistory, InterpolatesLinearlyAndRefusesGapsAndExtrapolation) {
  RangeHistory h(SmallOptions());
  EXPECT_EQ(h.Interpolate(0).status, SampleQuery::kEmpty);
  ASSERT_EQ(h.Add(100'000, 10.0), SampleInsert::kAccepted);
  ASSERT_EQ(h.Add(110'000, 11.0), SampleInsert::kAccepted);
  ASSERT_EQ(h.Add(150'000, 15.0), SampleInsert::kAccepted);  // 40 ms after: a gap
  RangeHistory::Result r = h.Interpolate(102'500);
  EXPECT_EQ(r.status, SampleQuery::kInterpolated);
  EXPECT_DOUBLE_EQ(r.value, 10.25);
  EXPECT_EQ(r.before_t_us, 100'000);
  EXPECT_EQ(r.after_t_us, 110'000);
  EXPECT_DOUBLE_EQ(h.Interpolate(110'000).value, 11.0);  // exactly at a sample
  EXPECT_EQ(h.Interpolate(120'000).status, SampleQuery::kGap);
  EXPECT_EQ(h.Interpolate(153'000).status, SampleQuery::kNotYetAvailable);
  EXPECT_EQ(h.Interpolate(97'000).status, SampleQuery::kTooOld);
  r = h.Interpolate(99'000);  // 1 ms before the oldest: extrapolated along the first pair
  EXPECT_EQ(r.status, SampleQuery::kExtrapolated);
  EXPECT_DOUBLE_EQ(r.value, 9.9);
  r = h.Interpolate(151'000);  // the last pair spans a gap: the newest is held
  EXPECT_EQ(r.status, SampleQuery::kExtrapolated);
  EXPECT_DOUBLE_EQ(r.value, 15.0);
  const SampleCounters& c = h.counters();
  EXPECT_EQ(c.refused_gap, 1);
  EXPECT_EQ(c.refused_not_yet, 1);
  EXPECT_EQ(c.refused_too_old, 1);
  EXPECT_EQ(c.extrapolated, 2);
  EXPECT_EQ(h.Latest().value, 15.0);
}

TEST(SampleHistory, AttitudeSlerpsThroughTheYawWrap) {
  AttitudeHistory h(SmallOptions());
  ASSERT_EQ(h.Add(0, EulerAngles{0.1, -0.05, DegToRad(179)}), SampleInsert::kAccepted);
  ASSERT_EQ(h.Add(10'000, EulerAngles{0.1, -0.05, DegToRad(-179)}), SampleInsert::kAccepted);
  const AttitudeHistory::Result r = h.Interpolate(5'000);
  ASSERT_TRUE(r.usable());
  EXPECT_NEAR(std::abs(r.value.yaw_rad), kPi, 1e-9);  // 180°, not 0°
  EXPECT_NEAR(r.value.roll_rad, 0.1, 1e-9);
  EXPECT_NEAR(r.value.pitch_rad, -0.05, 1e-9);
  const AttitudeHistory::Result q = h.Interpolate(2'500);
  EXPECT_NEAR(q.value.yaw_rad, DegToRad(179.5), 1e-9);
  EXPECT_EQ(h.Add(20'000, EulerAngles{std::nan(""), 0, 0}), SampleInsert::kInvalid);
}

// Slerp and the angles' own midpoint differ at second order in the step (2.5e-5 rad for these
// 10–20 mrad steps; 100 Hz attitude steps are about 1 mrad).
TEST(SampleHistory, SlerpMatchesAngleInterpolationForSmallSteps) {
  AttitudeHistory h(SmallOptions());
  const EulerAngles a{0.05, 0.02, 1.0}, b{0.06, 0.01, 1.02};
  ASSERT_EQ(h.Add(0, a), SampleInsert::kAccepted);
  ASSERT_EQ(h.Add(10'000, b), SampleInsert::kAccepted);
  const EulerAngles m = h.Interpolate(5'000).value;
  EXPECT_NEAR(m.roll_rad, 0.055, 5e-5);
  EXPECT_NEAR(m.pitch_rad, 0.015, 5e-5);
  EXPECT_NEAR(m.yaw_rad, 1.01, 5e-5);
}

TEST(SampleHistory, OptionsAreValidated) {
  SampleHistoryOptions o;
  EXPECT_TRUE(o.Validate().ok());
  o.capacity = 1;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.max_gap_us = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.max_extrapolation_us = -1;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace palace::mpe
