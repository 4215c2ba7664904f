#include "palace/core/expected.hpp"

#include <gtest/gtest.h>

#include "palace/core/time.hpp"

namespace palace {
namespace {

Expected<int> Half(int x) {
  if (x % 2 != 0) return MakeError(ErrorCode::kInvalidArgument, "odd: " + std::to_string(x));
  return x / 2;
}

Expected<int> Quarter(int x) {
  auto h = Half(x);
  if (!h) return h.error().WithContext("quarter");
  return Half(*h);
}

Status CheckPositive(int x) {
  if (x <= 0) return MakeError(ErrorCode::kInvalidArgument, "not positive");
  return Status::Ok();
}

Status Both(int x) {
  PALACE_RETURN_IF_ERROR(CheckPositive(x));
  PALACE_RETURN_IF_ERROR(Half(x));
  return Status::Ok();
}

TEST(Expected, CarriesValueOrError) {
  EXPECT_EQ(*Quarter(8), 2);
  auto e = Quarter(6);
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(e.error().message, "odd: 3");
  auto f = Quarter(5);
  ASSERT_FALSE(f);
  EXPECT_EQ(f.error().message, "quarter: odd: 5");
  EXPECT_STREQ(ToString(ErrorCode::kParseError), "parse error");
}

TEST(Expected, ReturnIfErrorPropagates) {
  EXPECT_TRUE(Both(4));
  EXPECT_EQ(Both(-2).error().message, "not positive");
  EXPECT_EQ(Both(3).error().message, "odd: 3");
}

TEST(Time, ConversionsAndMonotonicClock) {
  EXPECT_EQ(SecondsToUs(1.5), 1'500'000);
  EXPECT_EQ(SecondsToUs(-0.0000015), -2);
  EXPECT_DOUBLE_EQ(UsToSeconds(250'000), 0.25);
  const TimeUs a = MonotonicNowUs();
  const TimeUs b = MonotonicNowUs();
  EXPECT_GE(b, a);
  EXPECT_GT(WallClockNowUs(), SecondsToUs(1.6e9));  // after 2020
}

}  // namespace
}  // namespace palace
