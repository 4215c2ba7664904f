#include "palace/drivers/ground_stream.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace palace::drivers {
namespace {

TEST(GroundStream, TheRateGatePassesOneFrameAPeriodAndCountsTheRest) {
  GroundStreamOptions o;
  o.rate_hz = 2;
  auto g = GroundStreamPolicy::Create(o);
  ASSERT_TRUE(g);
  int due = 0;
  for (int i = 0; i < 100; ++i)
    due += g->Due(TimeUs{i} * 100'000);  // 10 s at 10 Hz
  EXPECT_EQ(due, 20);
  EXPECT_EQ(g->counts().skipped_rate, 80);
}

// An encoder whose size falls with quality and scale: the policy lowers quality, then halves
// the scale, until it fits; the next frame starts from what fitted.
TEST(GroundStream, QualityThenScaleAreLoweredUntilTheMessageFits) {
  GroundStreamOptions o;
  o.max_bytes = 5'000;
  o.quality = 60;
  auto g = GroundStreamPolicy::Create(o);
  ASSERT_TRUE(g);
  std::vector<GroundSetting> tried;
  auto encode = [&](const GroundSetting& s) -> Expected<std::size_t> {
    tried.push_back(s);
    return static_cast<std::size_t>(400 * s.quality / (s.scale_div * s.scale_div));
  };
  auto s = g->Encode(encode);
  ASSERT_TRUE(s);
  // 60 → 24 000, 50, 40, 30, 20 → 8000, 10 → 4000 fits at full scale.
  EXPECT_EQ(s->quality, 10);
  EXPECT_EQ(s->scale_div, 1);
  EXPECT_EQ(tried.size(), 6u);
  EXPECT_EQ(g->counts().reencodes, 5);
  tried.clear();
  ASSERT_TRUE(g->Encode(encode));
  EXPECT_EQ(tried.size(), 1u);  // started from quality 10
  // Nothing fits: refused and counted, never sent over the budget.
  auto huge = [&](const GroundSetting&) -> Expected<std::size_t> { return std::size_t{1} << 30; };
  EXPECT_FALSE(g->Encode(huge));
  EXPECT_EQ(g->counts().too_large, 1);
  EXPECT_EQ(g->counts().sent, 2);
}

TEST(GroundStream, BadOptionsAreNamed) {
  GroundStreamOptions o;
  o.rate_hz = 0;
  EXPECT_FALSE(GroundStreamPolicy::Create(o));
  o = {};
  o.max_bytes = 10;
  EXPECT_FALSE(GroundStreamPolicy::Create(o));
  o = {};
  o.min_quality = 90;
  EXPECT_FALSE(GroundStreamPolicy::Create(o));
}

}  // namespace
}  // namespace palace::drivers
