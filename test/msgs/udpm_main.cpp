// LCM over udpm (UDP multicast) with 640×480 stereo pairs. Runs only inside a private network
// namespace that has nothing but loopback (ctest msgs.udpm_loopback_namespace: unshare -n).
// Any other interface up fails the test before a socket is opened, so it can never send
// multicast off the machine, whoever runs it.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>
#include <string>

#include "msgs/msgs_test_support.hpp"
#include "palace/bus/network_check.hpp"
#include "palace/msgs/lcm_url.hpp"

namespace palace::msgs {
namespace {

struct Counter {
  int count = 0;
  std::set<long long> seqs;
  bool intact = true;
  void Handle(const lcm::ReceiveBuffer*, const std::string&,
              const palace::stereo_image_pair_t* msg) {
    ++count;
    seqs.insert(msg->seq);
    const auto expected = testing_support::StereoPair(640, 480, msg->seq);
    intact = intact && msg->utime == expected.utime && msg->left_data == expected.left_data &&
             msg->right_data == expected.right_data;
  }
};

TEST(UdpmLoopbackOnly, TwentyStereoPairsArrive) {
  const Status loopback_only = bus::RequireLoopbackOnlyNetwork();
  ASSERT_TRUE(loopback_only.ok()) << loopback_only.error().message;
  ASSERT_EQ(LcmUrlProblem(kLocalUdpmUrl), "");

  lcm::LCM lcm{std::string(kLocalUdpmUrl)};
  ASSERT_TRUE(lcm.good()) << "udpm provider failed: is 224.0.0.0/4 routed to lo?";
  Counter counter;
  lcm.subscribe("PALACE_STEREO_IMAGES", &Counter::Handle, &counter);
  constexpr int kPairs = 20;
  for (int i = 0; i < kPairs; ++i) {
    const auto pair = testing_support::StereoPair(640, 480, i);
    ASSERT_EQ(lcm.publish("PALACE_STEREO_IMAGES", &pair), 0);
    // Receive as we go (one thread): a subscriber that keeps up, as a real one must.
    testing_support::HandleUntil(
        lcm, [&] { return counter.count > i; }, 200);
  }
  testing_support::HandleUntil(
      lcm, [&] { return counter.count >= kPairs; }, 1000);
  std::printf("udpm: %d of %d stereo pairs (640x480x2) arrived\n", counter.count, kPairs);
  EXPECT_GE(counter.count, 18);
  EXPECT_LE(counter.count, kPairs);
  EXPECT_TRUE(counter.intact);
}

}  // namespace
}  // namespace palace::msgs
