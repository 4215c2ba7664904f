#include "palace/drivers/stereo_pairing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace palace::drivers {
namespace {

struct Pairing {
  StereoPairer pairer;
  std::vector<StereoPair> pairs;
  std::vector<int> released;
  void Add(StereoSide side, TimeUs t_us, bool complete, int slot) {
    pairer.Add(side, {t_us, complete, slot}, &pairs, &released);
  }
};

Pairing MakePairing(StereoPairingOptions options = {}) {
  auto p = StereoPairer::Create(options);
  EXPECT_TRUE(p);
  return Pairing{std::move(*p), {}, {}};
}

TEST(StereoPairing, FramesWithinToleranceBecomePairsWithTheirSkew) {
  Pairing p = MakePairing();
  p.Add(StereoSide::kLeft, 1'000'000, true, 0);
  EXPECT_TRUE(p.pairs.empty());
  p.Add(StereoSide::kRight, 1'000'150, true, 10);
  ASSERT_EQ(p.pairs.size(), 1u);
  EXPECT_EQ(p.pairs[0].left.slot, 0);
  EXPECT_EQ(p.pairs[0].right.slot, 10);
  EXPECT_EQ(p.pairs[0].skew_us, 150);
  EXPECT_TRUE(p.released.empty());  // a pair's slots are the caller's to release
  EXPECT_EQ(p.pairer.counts().pairs, 1);
  EXPECT_DOUBLE_EQ(p.pairer.counts().abs_skew.max_us, 150.0);
}

// A pair with an incomplete frame is refused, and the complete partner is not paired with
// the next frame of the other camera instead.
TEST(StereoPairing, APairWithAnIncompleteFrameIsNeverEmitted) {
  Pairing p = MakePairing();
  p.Add(StereoSide::kLeft, 1'000'000, true, 0);
  p.Add(StereoSide::kRight, 1'000'100, /*complete=*/false, 10);
  EXPECT_TRUE(p.pairs.empty());
  EXPECT_EQ(p.pairer.counts().refused_incomplete, 1);
  std::sort(p.released.begin(), p.released.end());
  EXPECT_EQ(p.released, (std::vector<int>{0, 10}));
  p.Add(StereoSide::kRight, 1'100'100, true, 11);
  EXPECT_TRUE(p.pairs.empty());
  p.Add(StereoSide::kLeft, 1'100'000, true, 1);
  ASSERT_EQ(p.pairs.size(), 1u);
  EXPECT_EQ(p.pairs[0].left.slot, 1);
  EXPECT_EQ(p.pairs[0].right.slot, 11);
}

TEST(StereoPairing, AFrameWhosePartnerWasDroppedLeavesUnpaired) {
  Pairing p = MakePairing();
  p.Add(StereoSide::kLeft, 1'000'000, true, 0);
  p.Add(StereoSide::kLeft, 1'100'000, true, 1);  // the right's first frame never came
  p.Add(StereoSide::kRight, 1'100'200, true, 10);
  ASSERT_EQ(p.pairs.size(), 1u);
  EXPECT_EQ(p.pairs[0].left.slot, 1);
  EXPECT_EQ(p.released, std::vector<int>{0});
  EXPECT_EQ(p.pairer.counts().unpaired_left, 1);
  EXPECT_EQ(p.pairer.counts().unpaired_right, 0);
}

TEST(StereoPairing, FramesWaitingTooLongOrBeyondTheDepthAreLetGo) {
  StereoPairingOptions o;
  o.depth = 2;
  o.max_wait_us = 300'000;
  Pairing p = MakePairing(o);
  for (int i = 0; i < 3; ++i)
    p.Add(StereoSide::kLeft, 1'000'000 + i * 100'000, true, i);
  EXPECT_EQ(p.released, std::vector<int>{0});  // the depth: the oldest goes
  EXPECT_EQ(p.pairer.waiting(StereoSide::kLeft), 2);
  p.pairer.Expire(1'450'000, &p.released);  // 1.1 s is older than 0.3 s before 1.45 s
  EXPECT_EQ(p.released, (std::vector<int>{0, 1}));
  p.pairer.Clear(&p.released);
  EXPECT_EQ(p.released, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(p.pairer.counts().unpaired_left, 3);
}

// 2000 triggers, each camera dropping 3 % and corrupting 2 % of its frames at random, with
// 0–800 µs of skew and arrival order shuffled between the cameras: every pair emitted is one
// trigger's two complete frames, every trigger with two complete frames is a pair, and every
// slot comes back exactly once.
TEST(StereoPairing, RandomDropsAndCorruptionNeverMakeAWrongOrHalfPair) {
  Pairing p = MakePairing();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  long expected_pairs = 0, slots_out = 0;
  std::vector<int> paired_triggers;
  for (int k = 0; k < 2000; ++k) {
    const TimeUs t_us = 10'000'000 + TimeUs{k} * 100'000;
    bool sent[2], whole[2];
    for (int s = 0; s < 2; ++s) {
      sent[s] = u(rng) > 0.03;
      whole[s] = u(rng) > 0.02;
    }
    if (sent[0] && sent[1] && whole[0] && whole[1]) ++expected_pairs;
    const int first = u(rng) < 0.5 ? 0 : 1;
    for (int n = 0; n < 2; ++n) {
      const int s = n == 0 ? first : 1 - first;
      if (!sent[s]) continue;
      const TimeUs skew = s == 1 ? static_cast<TimeUs>(u(rng) * 800) : 0;
      p.Add(s == 0 ? StereoSide::kLeft : StereoSide::kRight, t_us + skew, whole[s], 2 * k + s);
      ++slots_out;
    }
    for (const StereoPair& pair : p.pairs) {
      ASSERT_EQ(pair.left.slot / 2, pair.right.slot / 2);  // one trigger's frames
      ASSERT_TRUE(pair.left.complete && pair.right.complete);
      paired_triggers.push_back(pair.left.slot / 2);
      p.released.push_back(pair.left.slot);
      p.released.push_back(pair.right.slot);
    }
    p.pairs.clear();
  }
  p.pairer.Clear(&p.released);
  EXPECT_EQ(static_cast<long>(paired_triggers.size()), expected_pairs);
  EXPECT_EQ(p.pairer.counts().pairs, expected_pairs);
  std::sort(p.released.begin(), p.released.end());
  EXPECT_EQ(static_cast<long>(p.released.size()), slots_out);
  EXPECT_EQ(std::adjacent_find(p.released.begin(), p.released.end()), p.released.end());
}

TEST(StereoPairing, BadOptionsAreNamed) {
  StereoPairingOptions o;
  o.depth = 0;
  EXPECT_FALSE(StereoPairer::Create(o));
  o = {};
  o.tolerance_us = -1;
  EXPECT_FALSE(StereoPairer::Create(o));
}

}  // namespace
}  // namespace palace::drivers
