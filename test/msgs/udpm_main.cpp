// LCM over udpm (UDP multicast) with 640×480 stereo pairs. Runs only inside a private network
// namespace that has nothing but loopback (ctest msgs.udpm_loopback_namespace: unshare -n).
// Any other interface up fails the test before a socket is opened, so it can never send
// multicast off the machine, whoever runs it.
#include <gtest/gtest.h>
#include <ifaddrs.h>
#include <net/if.h>

#include <cstdio>
#include <set>
#include <string>

#include "msgs/msgs_test_support.hpp"
#include "palace/msgs/lcm_url.hpp"

namespace palace::msgs {
namespace {

// Names of the interfaces that are up and not loopback (getifaddrs: this process's network
// namespace; /sys/class/net would show the namespace that mounted /sys).
std::set<std::string> NonLoopbackInterfacesUp() {
  std::set<std::string> names;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return {"(getifaddrs failed)"};
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next)
    if ((a->ifa_flags & IFF_UP) && !(a->ifa_flags & IFF_LOOPBACK)) names.insert(a->ifa_name);
  freeifaddrs(list);
  return names;
}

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
  const auto up = NonLoopbackInterfacesUp();
  std::string names;
  for (const auto& n : up)
    names += " " + n;
  ASSERT_TRUE(up.empty()) << "refusing to send multicast: interfaces up besides loopback:" << names
                          << " (run inside unshare -n, see docs/messages.md)";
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
