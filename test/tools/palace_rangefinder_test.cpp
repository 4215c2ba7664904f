// palace_rangefinder end to end: a simulated laser on a pseudo-terminal pair, the tool reading
// its slave and publishing on a file:// LCM log, the log read back.
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <chrono>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "palace/laser_range_t.hpp"
#include "support/tool_run.hpp"

namespace {

using palace::test::CliTest;
using palace::test::Tool;
using palace::test::ToolRun;

// The laser's stream: 30 results at 50 Hz with a garbage line, an out-of-range result and a
// no-return among them, starting once the tool has had time to open the port.
void Laser(int master) {
  using namespace std::chrono_literals;
  std::this_thread::sleep_for(400ms);
  for (int k = 0; k < 30; ++k) {
    const std::string line = "r" + std::to_string(5.0 + 0.25 * k) + ";a77\r\n";
    (void)!::write(master, line.data(), line.size());
    if (k == 10) (void)!::write(master, "\x01\x02zz\r\nr400.0\r\nrNO_TARGET\r\n", 26);
    std::this_thread::sleep_for(20ms);
  }
}

TEST_F(CliTest, RangefinderPublishesStampedRangesFromAPtyAndCountsTheRest) {
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  const std::string log = Path("laser.lcmlog");
  std::thread laser(Laser, master);
  const ToolRun run = Tool("palace_rangefinder --device " + std::string(name) + " --lcm file://" +
                           log + "?mode=w --duration 1.6 -q --counts " + Path("counts.json"));
  laser.join();
  ::close(master);
  ::close(slave);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto counts = nlohmann::json::parse(run.output.substr(run.output.find('{')));
  EXPECT_EQ(counts.at("ranges"), 30) << counts.dump();
  EXPECT_EQ(counts.at("no_returns"), 2);
  EXPECT_EQ(counts.at("out_of_range"), 1);
  EXPECT_EQ(counts.at("malformed"), 1);
  EXPECT_EQ(counts.at("published"), 32);
  lcm::LogFile file(log, "r");
  ASSERT_TRUE(file.good());
  std::vector<palace::laser_range_t> valid;
  int invalid = 0;
  long long last_utime = 0;
  for (const lcm::LogEvent* e = file.readNextEvent(); e != nullptr; e = file.readNextEvent()) {
    ASSERT_EQ(e->channel, "PALACE_LASER_RANGE");
    palace::laser_range_t m;
    ASSERT_GT(m.decode(e->data, 0, static_cast<int>(e->datalen)), 0);
    EXPECT_GE(m.utime, last_utime);  // stamped at measurement, in order
    last_utime = m.utime;
    if (m.valid) {
      valid.push_back(m);
    } else {
      ++invalid;
    }
  }
  ASSERT_EQ(valid.size(), 30u);
  EXPECT_EQ(invalid, 2);
  for (int k = 0; k < 30; ++k) {
    EXPECT_DOUBLE_EQ(valid[static_cast<std::size_t>(k)].range_m, 5.0 + 0.25 * k) << k;
    EXPECT_DOUBLE_EQ(valid[static_cast<std::size_t>(k)].intensity, 77.0 / 255.0);
    EXPECT_EQ(valid[static_cast<std::size_t>(k)].seq, k < 11 ? k : k + 2);
  }
}

TEST_F(CliTest, RangefinderBadCommandLinesAndDevicesAreNamed) {
  const ToolRun no_bus = Tool("palace_rangefinder --device /dev/null");
  EXPECT_EQ(no_bus.exit_code, 2);
  EXPECT_NE(no_bus.output.find("--lcm is required"), std::string::npos) << no_bus.output;
  const ToolRun udpm =
      Tool("palace_rangefinder --device /dev/null --lcm udpm://239.255.76.67:7667");
  EXPECT_EQ(udpm.exit_code, 2);
  EXPECT_NE(udpm.output.find("ttl"), std::string::npos) << udpm.output;
  const ToolRun missing =
      Tool("palace_rangefinder --device /nonexistent/ttyS9 --lcm memq:// --duration 1");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("/nonexistent/ttyS9: cannot open"), std::string::npos)
      << missing.output;
  const ToolRun baud = Tool("palace_rangefinder --device /dev/null --lcm memq:// --baud 2000000");
  EXPECT_EQ(baud.exit_code, 2);
  EXPECT_NE(baud.output.find("--baud"), std::string::npos) << baud.output;
}

}  // namespace
