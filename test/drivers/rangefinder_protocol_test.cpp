#include "palace/drivers/rangefinder_protocol.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace palace::drivers {
namespace {

std::vector<RangefinderReading> FeedText(RangefinderParser* parser, const std::string& text) {
  std::vector<RangefinderReading> readings;
  parser->Feed(reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), &readings);
  return readings;
}

TEST(RangefinderProtocol, ResultLinesBecomeReadingsWithAmplitudeAndTheirPlaceOnTheWire) {
  auto parser = RangefinderParser::Create();
  ASSERT_TRUE(parser);
  const auto r = FeedText(&*parser, "r12.345;a138\r\nr+7.5\nr30.000;q12;a0\r");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_TRUE(r[0].valid);
  EXPECT_DOUBLE_EQ(r[0].range_m, 12.345);
  EXPECT_DOUBLE_EQ(r[0].intensity, 138.0 / 255.0);
  EXPECT_EQ(r[0].end, 12u);  // the CR
  EXPECT_EQ(r[0].line_bytes, 13);
  EXPECT_DOUBLE_EQ(r[1].range_m, 7.5);
  EXPECT_DOUBLE_EQ(r[1].intensity, 0.0);
  EXPECT_DOUBLE_EQ(r[2].range_m, 30.0);
  EXPECT_EQ(parser->counts().ranges, 3);
  EXPECT_EQ(parser->counts().malformed, 0);
}

// A line split across reads (the serial driver returns whatever has arrived) is put together.
TEST(RangefinderProtocol, ALineSplitAcrossChunksIsKeptForTheNext) {
  auto parser = RangefinderParser::Create();
  ASSERT_TRUE(parser);
  EXPECT_TRUE(FeedText(&*parser, "r1").empty());
  EXPECT_TRUE(FeedText(&*parser, "0.2").empty());
  const auto r = FeedText(&*parser, "5;a9\r\n");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_DOUBLE_EQ(r[0].range_m, 10.25);
  EXPECT_EQ(r[0].end, 4u);
}

// No return, out of range, device messages: no range is published for any of them; no-returns
// and out-of-range results are readings marked invalid (the vehicle must know the laser sees
// nothing), messages are only counted.
TEST(RangefinderProtocol, StatusOutOfRangeAndMessagesAreNeverRanges) {
  auto parser = RangefinderParser::Create();
  ASSERT_TRUE(parser);
  const auto r = FeedText(&*parser, "rNO_TARGET\r\nr0.2\r\nr999.0;a3\r\nmERROR:LOW_BATT\r\n");
  ASSERT_EQ(r.size(), 3u);
  for (const auto& reading : r)
    EXPECT_FALSE(reading.valid);
  EXPECT_DOUBLE_EQ(r[2].intensity, 3.0 / 255.0);
  const RangefinderCounts& c = parser->counts();
  EXPECT_EQ(c.ranges, 0);
  EXPECT_EQ(c.no_returns, 3);
  EXPECT_EQ(c.out_of_range, 2);
  EXPECT_EQ(c.messages, 1);
  EXPECT_EQ(c.malformed, 0);
}

// Every malformed class is counted and publishes nothing: bad numbers, bytes that are not
// printable, blocks without an identifier, two ranges, an amplitude out of 0..255, no range at
// all, an 'm' line without a message; a line with no terminator within the limit is discarded
// whole (an overlong line), and the parser takes up again at the next line.
TEST(RangefinderProtocol, EveryMalformedClassIsCountedAndNothingIsPublished) {
  auto parser = RangefinderParser::Create();
  ASSERT_TRUE(parser);
  const std::string bad[] = {"r12.3.4", "r1e",     std::string("r1\x01") + "2",
                             "12.5",    "r12;r13", "r5;a300",
                             "a12",     "m",       "r5;",
                             "R5",      "r5;;a1",  "r-"};
  for (const std::string& line : bad) {
    const auto r = FeedText(&*parser, line + "\r\n");
    EXPECT_TRUE(r.empty()) << line;
  }
  EXPECT_EQ(parser->counts().malformed, static_cast<long>(std::size(bad)));
  EXPECT_TRUE(FeedText(&*parser, std::string(200, '7') + "\r\n").empty());
  EXPECT_EQ(parser->counts().overlong, 1);
  const auto after = FeedText(&*parser, "r4.0\r\n");
  ASSERT_EQ(after.size(), 1u);
  EXPECT_DOUBLE_EQ(after[0].range_m, 4.0);
  EXPECT_EQ(parser->counts().ranges, 1);
}

// A device reset or a stalled line mid-frame: the partial line is dropped and counted, and the
// next complete line parses.
TEST(RangefinderProtocol, AResetMidFrameDropsThePartialLine) {
  auto parser = RangefinderParser::Create();
  ASSERT_TRUE(parser);
  EXPECT_TRUE(FeedText(&*parser, "r12.").empty());
  parser->Resynchronise();
  EXPECT_EQ(parser->counts().malformed, 1);
  const auto r = FeedText(&*parser, "345\r\nr8.5\r\n");  // the tail of the lost line, then one
  ASSERT_EQ(r.size(), 1u);
  EXPECT_DOUBLE_EQ(r[0].range_m, 8.5);
  EXPECT_EQ(parser->counts().malformed, 2);  // "345": no identifier
}

// Good lines among random noise (any byte but the terminators, in bursts that may reach past
// the line limit) fed in random chunk sizes: exactly the good lines' ranges come out, in order.
TEST(RangefinderProtocol, GoodLinesAmongNoiseComeOutExactly) {
  auto parser = RangefinderParser::Create();
  ASSERT_TRUE(parser);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> byte(0, 255), burst(0, 100), chunk(1, 40);
  std::string stream;
  std::vector<double> sent;
  for (int k = 0; k < 500; ++k) {
    const int n = burst(rng);
    for (int i = 0; i < n; ++i) {
      char c = static_cast<char>(byte(rng));
      if (c == '\r' || c == '\n') c = 'x';
      stream += c;
    }
    stream += "\r\n";  // the noise ends as a line of its own
    const double range = 1.0 + 0.01 * k;
    sent.push_back(range);
    stream += "r" + std::to_string(range) + ";a" + std::to_string(k % 256) + "\r\n";
  }
  std::vector<double> got;
  std::vector<RangefinderReading> readings;
  readings.reserve(64);
  for (std::size_t at = 0; at < stream.size();) {
    const std::size_t n =
        std::min<std::size_t>(static_cast<std::size_t>(chunk(rng)), stream.size() - at);
    parser->Feed(reinterpret_cast<const std::uint8_t*>(stream.data() + at), n, &readings);
    for (const auto& r : readings)
      if (r.valid) got.push_back(r.range_m);
    at += n;
  }
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i)
    EXPECT_NEAR(got[i], sent[i], 1e-9) << i;
  EXPECT_EQ(parser->counts().bytes, static_cast<long>(stream.size()));
  EXPECT_GT(parser->counts().malformed + parser->counts().overlong, 400);
}

TEST(RangefinderProtocol, BadOptionsAreRefusedByName) {
  RangefinderProtocolOptions o;
  o.max_range_m = 0.1;
  EXPECT_FALSE(RangefinderParser::Create(o));
  o = {};
  o.max_line_bytes = 4;
  auto r = RangefinderParser::Create(o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("max line bytes"), std::string::npos);
}

}  // namespace
}  // namespace palace::drivers
