// palace::msgs::DecodeMessage (palace/msgs/decode.hpp): every type's sample decodes through it,
// each walk covers its type's whole encoding (so that a changed .lcm fails here, not in the
// field), and the hostile lengths that made lcm-gen's decode throw or allocate are refused.
#include "palace/msgs/decode.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "msgs/msgs_test_support.hpp"

namespace palace::msgs {
namespace {

using testing_support::Encode;
using testing_support::Sample;

template <typename T>
class MsgsDecodeMessage : public ::testing::Test {};

using DecodedTypes = ::testing::Types<
    palace::dynamic_state_t, palace::mission_waypoints_t, palace::autonomy_level_t,
    palace::heading_fuzzy_t, palace::mission_command_t, palace::waypoint_achieved_t,
    palace::laser_range_t, palace::position_estimate_t, palace::vehicle_waypoint_t,
    palace::vehicle_heading_t, palace::mission_status_t, palace::slad_result_t,
    palace::stereo_image_pair_t, palace::sonar_range_t, palace::skid_switches_t, palace::gps_fix_t,
    palace::tracker_status_t, palace::nav_source_t, palace::landing_request_t, palace::sim_client_t,
    palace::sim_step_t, palace::sim_step_ack_t, palace::vehicle_command_t, palace::vehicle_status_t,
    palace::camera_control_t>;
TYPED_TEST_SUITE(MsgsDecodeMessage, DecodedTypes);

TYPED_TEST(MsgsDecodeMessage, DecodesTheSampleAndItsWalkCoversIt) {
  const TypeParam sent = Sample<TypeParam>();
  const std::vector<std::uint8_t> bytes = Encode(sent);
  ASSERT_FALSE(bytes.empty());
  TypeParam got;
  std::size_t used = 0;
  ASSERT_TRUE(DecodeMessage(bytes.data(), bytes.size(), &got, &used));
  EXPECT_EQ(used, bytes.size());
  EXPECT_EQ(got.utime, sent.utime);
  if constexpr (wire::kWalked<TypeParam>) {
    EXPECT_EQ(wire::WalkedBytes<TypeParam>(bytes.data(), bytes.size()),
              static_cast<std::int64_t>(bytes.size()));
    // Cut short anywhere, it is refused without throwing.
    for (std::size_t n = 0; n < bytes.size(); ++n)
      EXPECT_FALSE(DecodeMessage(bytes.data(), n, &got)) << n;
  } else {
    // Not walked: a fixed-size type, no string or array (the sample's size is a default's).
    EXPECT_EQ(bytes.size(), Encode(TypeParam{}).size());
  }
}

void PutInt32(std::vector<std::uint8_t>* bytes, std::size_t at, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i)
    (*bytes)[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(u >> (24 - 8 * i));
}

TEST(MsgsDecodeMessageHostile, StringLengthsBelowOneOrPastTheEndAreRefused) {
  palace::nav_source_t m = Sample<palace::nav_source_t>();
  std::vector<std::uint8_t> bytes = Encode(m);
  constexpr std::size_t kReasonLength = 8 + 8 + 8 + 1;  // hash, utime, seq, source
  for (const std::int32_t length : {0, -1, -1000, INT32_MAX, 1 << 20}) {
    PutInt32(&bytes, kReasonLength, length);
    EXPECT_NO_THROW(EXPECT_FALSE(DecodeMessage(bytes.data(), bytes.size(), &m))) << length;
  }
}

TEST(MsgsDecodeMessageHostile, ArrayCountsBeyondTheBytesAreRefused) {
  palace::stereo_image_pair_t pair = Sample<palace::stereo_image_pair_t>();
  std::vector<std::uint8_t> bytes = Encode(pair);
  const std::size_t left_size = 8 + 8 + 8 + (4 + pair.left_camera_id.size() + 1) +
                                (4 + pair.right_camera_id.size() + 1) + 4 + 4 + 1;
  for (const std::int32_t count : {-1, INT32_MIN, INT32_MAX, 1 << 24}) {
    PutInt32(&bytes, left_size, count);
    EXPECT_NO_THROW(EXPECT_FALSE(DecodeMessage(bytes.data(), bytes.size(), &pair))) << count;
  }

  palace::mission_waypoints_t w = Sample<palace::mission_waypoints_t>();
  bytes = Encode(w);
  constexpr std::size_t kNumWaypoints = 8 + 8 + 8 + 1;
  for (const std::int32_t count : {-1, 1 << 30, w.num_waypoints + 1}) {
    PutInt32(&bytes, kNumWaypoints, count);
    EXPECT_NO_THROW(EXPECT_FALSE(DecodeMessage(bytes.data(), bytes.size(), &w))) << count;
  }

  palace::sim_step_t step = Sample<palace::sim_step_t>();
  ASSERT_GT(step.num_clients, 0);
  bytes = Encode(step);
  constexpr std::size_t kNumClients = 8 + 8 + 8 + 8 + 1;
  bytes[kNumClients] = 0xff;  // int16 −1 … −256
  EXPECT_NO_THROW(EXPECT_FALSE(DecodeMessage(bytes.data(), bytes.size(), &step)));
}

TEST(MsgsDecodeMessageHostile, AnotherTypesBytesAreRefused) {
  const std::vector<std::uint8_t> bytes = Encode(Sample<palace::vehicle_status_t>());
  palace::stereo_image_pair_t pair;
  EXPECT_FALSE(DecodeMessage(bytes.data(), bytes.size(), &pair));
  EXPECT_FALSE(DecodeMessage(static_cast<const void*>(nullptr), 0, &pair));
}

}  // namespace
}  // namespace palace::msgs
