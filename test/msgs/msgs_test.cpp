// Every palace LCM type round-trips through lcm::LCM on memq:// (no network), utime and seq
// preserved; a 640×480 stereo pair too. Also palace::msgs::LcmUrlProblem.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <lcm/lcm-cpp.hpp>
#include <string>
#include <vector>

#include "msgs/msgs_test_support.hpp"
#include "palace/msgs/lcm_url.hpp"

namespace palace::msgs {
namespace {

template <typename T>
class MsgsRoundTrip : public ::testing::Test {};

using AllTypes = ::testing::Types<
    palace::dynamic_state_t, palace::mission_waypoints_t, palace::autonomy_level_t,
    palace::heading_fuzzy_t, palace::mission_command_t, palace::waypoint_achieved_t,
    palace::laser_range_t, palace::position_estimate_t, palace::vehicle_waypoint_t,
    palace::vehicle_heading_t, palace::mission_status_t, palace::slad_result_t,
    palace::stereo_image_pair_t, palace::sonar_range_t, palace::skid_switches_t, palace::gps_fix_t,
    palace::tracker_status_t, palace::nav_source_t, palace::landing_request_t, palace::sim_client_t,
    palace::sim_step_t, palace::sim_step_ack_t, palace::vehicle_command_t, palace::vehicle_status_t,
    palace::camera_control_t>;
TYPED_TEST_SUITE(MsgsRoundTrip, AllTypes);

TYPED_TEST(MsgsRoundTrip, EncodesAndDecodesThroughMemq) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  const TypeParam sent = testing_support::Sample<TypeParam>();
  // The sample is not the default value, so a decode that dropped fields would show.
  const TypeParam defaults{};
  ASSERT_NE(testing_support::Encode(sent), testing_support::Encode(defaults));

  testing_support::Catcher<TypeParam> catcher;
  lcm.subscribe("PALACE_TEST", &testing_support::Catcher<TypeParam>::Handle, &catcher);
  ASSERT_EQ(lcm.publish("PALACE_TEST", &sent), 0);
  ASSERT_TRUE(testing_support::HandleUntil(
      lcm, [&] { return catcher.count >= 1; }, 1000));
  EXPECT_EQ(catcher.count, 1);
  EXPECT_EQ(catcher.channel, "PALACE_TEST");
  EXPECT_EQ(catcher.last.utime, sent.utime);
  EXPECT_EQ(catcher.last.seq, sent.seq);
  // Every field: the re-encoded bytes are the sent ones.
  EXPECT_EQ(testing_support::Encode(catcher.last), testing_support::Encode(sent));
}

TEST(MsgsStereo, PairOf640x480RoundTripsOnMemq) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  const palace::stereo_image_pair_t sent = testing_support::StereoPair(640, 480, 7);
  ASSERT_EQ(sent.left_data.size() + sent.right_data.size(), 640u * 480u * 2u);
  testing_support::Catcher<palace::stereo_image_pair_t> catcher;
  lcm.subscribe("PALACE_STEREO_IMAGES",
                &testing_support::Catcher<palace::stereo_image_pair_t>::Handle, &catcher);
  ASSERT_EQ(lcm.publish("PALACE_STEREO_IMAGES", &sent), 0);
  ASSERT_TRUE(testing_support::HandleUntil(
      lcm, [&] { return catcher.count >= 1; }, 1000));
  const auto& got = catcher.last;
  EXPECT_EQ(got.utime, sent.utime);
  EXPECT_EQ(got.seq, 7);
  EXPECT_EQ(got.width, 640);
  EXPECT_EQ(got.height, 480);
  EXPECT_EQ(got.encoding, palace::stereo_image_pair_t::ENCODING_GRAY8);
  EXPECT_EQ(got.left_camera_id, "sim/left");
  EXPECT_EQ(got.right_camera_id, "sim/right");
  EXPECT_EQ(got.left_data, sent.left_data);
  EXPECT_EQ(got.right_data, sent.right_data);
}

TEST(MsgsStereo, TruncatedBufferIsRefused) {
  const palace::stereo_image_pair_t pair = testing_support::StereoPair(4, 2, 1);
  const std::vector<std::uint8_t> bytes = testing_support::Encode(pair);
  palace::stereo_image_pair_t decoded;
  EXPECT_EQ(decoded.decode(bytes.data(), 0, static_cast<int>(bytes.size())),
            static_cast<int>(bytes.size()));
  EXPECT_LT(decoded.decode(bytes.data(), 0, static_cast<int>(bytes.size()) - 3), 0);
}

TEST(MsgsLcmUrl, AcceptsOnlyLocalUrls) {
  EXPECT_EQ(LcmUrlProblem(kLocalUdpmUrl), "");
  EXPECT_EQ(LcmUrlProblem("udpm://239.255.76.67:7667?ttl=0"), "");
  EXPECT_EQ(LcmUrlProblem("udpm://239.255.76.67:7667?recv_buf_size=4194304&ttl=0"), "");
  EXPECT_EQ(LcmUrlProblem("memq://"), "");
  EXPECT_EQ(LcmUrlProblem("file:///tmp/log.lcm?mode=w"), "");
  EXPECT_EQ(LcmUrlProblem("tcpq://127.0.0.1:7700"), "");
  EXPECT_NE(LcmUrlProblem("udpm://239.255.76.67:7667"), "");        // no ttl
  EXPECT_NE(LcmUrlProblem("udpm://239.255.76.67:7667?ttl=1"), "");  // leaves the host
  EXPECT_NE(LcmUrlProblem("udpm://239.255.76.67:7667?ttl=0&ttl=1"), "");
  EXPECT_NE(LcmUrlProblem("udpm://239.255.76.67:7667?ttl=00"), "");
  EXPECT_NE(LcmUrlProblem(""), "");
  EXPECT_NE(LcmUrlProblem("239.255.76.67"), "");
  EXPECT_NE(LcmUrlProblem("tcpq://10.0.0.2:7700"), "");
  EXPECT_NE(LcmUrlProblem("mpudpm://239.255.76.67?ttl=0"), "");
}

}  // namespace
}  // namespace palace::msgs
