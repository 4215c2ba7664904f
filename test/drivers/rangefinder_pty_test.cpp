// The rangefinder driver against a simulated device on a pseudo-terminal pair (openpty): the
// device's side writes what a laser would, and worse; the driver reads the pty's slave as it
// would a serial port.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "palace/drivers/rangefinder_driver.hpp"

namespace palace::drivers {
namespace {

namespace fs = std::filesystem;

// One simulated device: the pty's master (the device's end) and the slave's path.
struct PtyDevice {
  int master = -1, slave = -1;
  std::string path;
  PtyDevice() {
    char name[256] = {};
    if (::openpty(&master, &slave, name, nullptr, nullptr) == 0) path = name;
  }
  ~PtyDevice() { Close(); }
  void Close() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
    master = slave = -1;
  }
  void Send(const std::string& bytes) const {
    ASSERT_EQ(::write(master, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
};

// The driver on the device's slave (an error when the pty could not be made).
Expected<RangefinderDriver> OpenOn(const PtyDevice& device, double stall_s, double latency_s) {
  if (device.path.empty()) return Error{ErrorCode::kIoError, "openpty failed"};
  RangefinderDriverOptions o;
  o.device = device.path;
  o.stall_s = stall_s;
  o.latency_s = latency_s;
  return RangefinderDriver::Open(o);
}

// Polls the driver until `until` and keeps every reading.
std::vector<StampedRangeReading> Drain(RangefinderDriver* driver,
                                       std::chrono::steady_clock::time_point until) {
  std::vector<StampedRangeReading> all, some;
  while (std::chrono::steady_clock::now() < until) {
    if (!driver->Poll(20, &some)) break;
    all.insert(all.end(), some.begin(), some.end());
  }
  return all;
}

// A normal stream, garbage bytes, partial frames, a stall mid-frame and a device reset message:
// exactly the good results come out as valid ranges, the stalled frame's two halves are never
// joined into one, and each class is counted.
TEST(RangefinderPty, EveryMalformedInputIsCountedAndOnlyGoodRangesPublished) {
  PtyDevice device;
  auto driver = OpenOn(device, /*stall_s=*/0.3, /*latency_s=*/0);
  ASSERT_TRUE(driver) << driver.error().message;
  std::thread laser([&] {
    using namespace std::chrono_literals;
    for (int k = 0; k < 20; ++k) {
      device.Send("r" + std::to_string(10 + k) + ".125;a100\r\n");
      if (k == 5) device.Send(std::string("\x00\xff\x13garbage\x7f", 11) + "\r\n");
      if (k == 8) device.Send("r3.5;a");  // a frame cut short, then the next one
      if (k == 11) {
        device.Send("r12.");  // a frame stalls mid-way ...
        std::this_thread::sleep_for(500ms);
        device.Send("345\r\n");  // ... and its tail arrives much later
      }
      if (k == 14) device.Send("mRESET\r\nrNO_TARGET\r\n");
      std::this_thread::sleep_for(10ms);
    }
  });
  const auto all = Drain(&*driver, std::chrono::steady_clock::now() + std::chrono::seconds(2));
  laser.join();
  std::vector<double> valid;
  for (const auto& s : all)
    if (s.reading.valid) valid.push_back(s.reading.range_m);
  // k = 9's line follows the cut frame "r3.5;a" on the same line: it is lost with it.
  std::vector<double> expected;
  for (int k = 0; k < 20; ++k)
    if (k != 9) expected.push_back(10 + k + 0.125);
  ASSERT_EQ(valid.size(), expected.size());
  for (std::size_t i = 0; i < valid.size(); ++i)
    EXPECT_DOUBLE_EQ(valid[i], expected[i]);
  for (const double r : valid)
    EXPECT_NE(r, 12.345);  // the stalled frame, never joined
  const RangefinderCounts& c = driver->protocol_counts();
  EXPECT_EQ(c.ranges, 19);
  EXPECT_EQ(c.no_returns, 1);
  EXPECT_EQ(c.messages, 1);
  EXPECT_GE(c.malformed, 3);  // the garbage, the cut frame's line, the stalled half and its tail
  EXPECT_EQ(driver->counts().stalls, 2);  // mid-frame, and once the device has stopped
  EXPECT_EQ(driver->counts().disconnects, 0);
}

// A reading is stamped at its measurement: before the read returned, by its line's time on the
// wire (13 bytes at 9600 baud: 13.5 ms).
TEST(RangefinderPty, AReadingIsStampedAtMeasurementNotAtArrival) {
  PtyDevice device;
  auto driver = OpenOn(device, /*stall_s=*/0.5, /*latency_s=*/0.002);
  ASSERT_TRUE(driver) << driver.error().message;
  const TimeUs sent = MonotonicNowUs();
  device.Send("r12.345;a138\r");
  std::vector<StampedRangeReading> got;
  for (int i = 0; i < 50 && got.empty(); ++i)
    ASSERT_TRUE(driver->Poll(20, &got));
  ASSERT_EQ(got.size(), 1u);
  const double wire_us = 13 * driver->byte_us();
  EXPECT_NEAR(wire_us, 13541.7, 1);
  // The stamp is the arrival less 15.5 ms; the arrival is within a few ms of the send.
  const double early_us = static_cast<double>(sent - got[0].t_us);
  EXPECT_GT(early_us, wire_us + 2000 - 1000);
  EXPECT_LT(early_us, wire_us + 2000 + 1000);
}

// The device unplugged (its pty closed) is a disconnect; plugged in again under the same name
// (here a symlink, as udev's /dev/serial/by-id names are), the driver reconnects and reads on.
TEST(RangefinderPty, ALostDeviceIsCountedAndReconnected) {
  const fs::path link = fs::temp_directory_path() / ("palace_laser_" + std::to_string(::getpid()));
  fs::remove(link);
  auto first = std::make_unique<PtyDevice>();
  fs::create_symlink(first->path, link);
  RangefinderDriverOptions o;
  o.device = link.string();
  auto driver = RangefinderDriver::Open(o);
  ASSERT_TRUE(driver) << driver.error().message;
  first->Send("r5.0\r\n");
  std::vector<StampedRangeReading> got;
  for (int i = 0; i < 50 && got.empty(); ++i)
    ASSERT_TRUE(driver->Poll(20, &got));
  ASSERT_EQ(got.size(), 1u);
  ::close(first->master);  // unplugged: the slave's reads fail
  first->master = -1;
  Status lost = Status::Ok();
  for (int i = 0; i < 50 && lost; ++i)
    lost = driver->Poll(20, &got);
  ASSERT_FALSE(lost);
  EXPECT_NE(lost.error().message.find(link.string()), std::string::npos) << lost.error().message;
  EXPECT_EQ(driver->counts().disconnects, 1);
  EXPECT_FALSE(driver->connected());
  first.reset();
  fs::remove(link);
  EXPECT_FALSE(driver->Reconnect());  // still unplugged
  PtyDevice second;
  fs::create_symlink(second.path, link);
  ASSERT_TRUE(driver->Reconnect());
  EXPECT_EQ(driver->counts().reconnects, 1);
  second.Send("r6.5\r\n");
  got.clear();
  for (int i = 0; i < 50 && got.empty(); ++i)
    ASSERT_TRUE(driver->Poll(20, &got));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_DOUBLE_EQ(got[0].reading.range_m, 6.5);
  fs::remove(link);
}

TEST(RangefinderPty, BadDevicesAndRatesAreNamed) {
  RangefinderDriverOptions o;
  o.device = "/nonexistent/ttyS9";
  auto missing = RangefinderDriver::Open(o);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/ttyS9: cannot open"), std::string::npos);
  o.device = "/dev/null";
  auto not_tty = RangefinderDriver::Open(o);
  ASSERT_FALSE(not_tty);
  EXPECT_NE(not_tty.error().message.find("not a serial line"), std::string::npos)
      << not_tty.error().message;
  PtyDevice device;
  o.device = device.path;
  o.serial.baud = 12345;
  auto rate = RangefinderDriver::Open(o);
  ASSERT_FALSE(rate);
  EXPECT_NE(rate.error().message.find("baud 12345"), std::string::npos);
}

}  // namespace
}  // namespace palace::drivers
