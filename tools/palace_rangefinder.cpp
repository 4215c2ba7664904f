// palace_rangefinder: the laser rangefinder on its serial line, publishing laser_range_t
// (PALACE_LASER_RANGE) stamped at measurement (docs/drivers.md).
#include <csignal>
#include <cstdio>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "cli_args.hpp"
#include "palace/core/time.hpp"
#include "palace/drivers/rangefinder_driver.hpp"
#include "palace/laser_range_t.hpp"
#include "palace/msgs/lcm_url.hpp"

namespace {

using namespace palace;
using json = nlohmann::json;
using tools::Fail;

constexpr const char* kUsage = R"(usage: palace_rangefinder --device PATH --lcm URL [options]

The laser rangefinder (thesis §3.1: a Riegl LD90-3) on a serial line: its ASCII result
strings parsed from untrusted bytes, each range published as laser_range_t on
PALACE_LASER_RANGE, stamped at measurement on CLOCK_MONOTONIC (the line's arrival less its
time on the wire and the device's latency); no returns published as valid = false; malformed,
overlong and stalled frames counted, never published. A lost device is reopened.

  --device PATH        the serial device (/dev/ttyS0, /dev/ttyUSB0, /dev/serial/by-id/...)
  --lcm URL            the bus (udpm:// with ttl=0, tcpq:// to localhost, memq://, file://)
  --channel NAME       (default PALACE_LASER_RANGE)
  --baud N             1200 .. 921600 (default 9600), 8N1
  --min-range M        (default 0.5)       --max-range M   (default 150)
  --stall S            silence that drops a partial frame, counted (default 0.5)
  --latency S          the device's delay from measurement to its first byte (default 0)
  --duration S         stop after S seconds (default: run until SIGINT or SIGTERM)
  --counts FILE        write the counts as JSON when stopping (they go to stdout too)
  -q, --quiet          no messages on stderr
  -h, --help
Exit status: 0 stopped as asked, 1 the device or the bus could not be opened, 2 bad command
line.
)";

volatile std::sig_atomic_t g_stop = 0;
void OnSignal(int) {
  g_stop = 1;
}

struct RangefinderCommand {
  drivers::RangefinderDriverOptions driver;
  std::string url, channel = "PALACE_LASER_RANGE", counts_path;
  double duration_s = 0;
  bool quiet = false;
};

int ParseCommand(const tools::CliArgs& args, RangefinderCommand* c) {
  for (const char* required : {"device", "lcm"})
    if (!args.Has(required)) return Fail(std::string("--") + required + " is required", 2);
  c->driver.device = args.Get("device");
  c->url = args.Get("lcm");
  if (const std::string problem = msgs::LcmUrlProblem(c->url); !problem.empty())
    return Fail("--lcm: " + problem, 2);
  if (args.Has("channel")) c->channel = args.Get("channel");
  auto baud = args.Number("baud", 9600, 1200, 921600);
  auto lo = args.Number("min-range", 0.5, 0, 1e4);
  auto hi = args.Number("max-range", 150, 0, 1e4);
  auto stall = args.Number("stall", 0.5, 1e-3, 60);
  auto latency = args.Number("latency", 0, 0, 10);
  auto duration = args.Number("duration", 0, 0, 1e7);
  for (const auto* e : {&baud, &lo, &hi, &stall, &latency, &duration})
    if (!*e) return Fail(e->error().message, 2);
  c->driver.serial.baud = static_cast<int>(*baud);
  c->driver.protocol.min_range_m = *lo;
  c->driver.protocol.max_range_m = *hi;
  c->driver.stall_s = *stall;
  c->driver.latency_s = *latency;
  c->duration_s = *duration;
  c->counts_path = args.Get("counts");
  c->quiet = args.Has("quiet");
  if (Status st = drivers::ValidateRangefinderProtocolOptions(c->driver.protocol); !st)
    return Fail(st.error().message, 2);
  return tools::kExitOk;
}

json CountsJson(const drivers::RangefinderDriver& d, long published) {
  const drivers::RangefinderCounts& p = d.protocol_counts();
  return {{"published", published},
          {"ranges", p.ranges},
          {"no_returns", p.no_returns},
          {"out_of_range", p.out_of_range},
          {"messages", p.messages},
          {"malformed", p.malformed},
          {"overlong", p.overlong},
          {"lines", p.lines},
          {"bytes", p.bytes},
          {"stalls", d.counts().stalls},
          {"disconnects", d.counts().disconnects},
          {"reconnects", d.counts().reconnects}};
}

int Run(int argc, char** argv) {
  auto tool_args = tools::ParseToolArgs(argc, argv, kUsage,
                                        {"device", "lcm", "channel", "baud", "min-range",
                                         "max-range", "stall", "latency", "duration", "counts"},
                                        {"help", "quiet"});
  if (tool_args.exit_code) return *tool_args.exit_code;
  RangefinderCommand c;
  if (const int code = ParseCommand(tool_args.args, &c); code != tools::kExitOk) return code;
  lcm::LCM lcm(c.url);
  if (!lcm.good()) return Fail("--lcm " + c.url + ": LCM could not open the provider");
  PALACE_TOOL_ASSIGN_OR_FAIL(auto driver, drivers::RangefinderDriver::Open(c.driver),
                             tools::kExitFailure);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  const TimeUs start = MonotonicNowUs();
  std::vector<drivers::StampedRangeReading> readings;
  readings.reserve(256);
  long published = 0, seq = 0;
  TimeUs next_retry = 0;
  while (!g_stop && (c.duration_s <= 0 || UsToSeconds(MonotonicNowUs() - start) < c.duration_s)) {
    if (!driver.connected()) {  // a lost device: try again every half second
      if (MonotonicNowUs() >= next_retry) {
        if (driver.Reconnect() && !c.quiet)
          std::cerr << "palace_rangefinder: " << c.driver.device << " reconnected\n";
        next_retry = MonotonicNowUs() + SecondsToUs(0.5);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    if (Status st = driver.Poll(100, &readings); !st) {
      if (!c.quiet) std::cerr << "palace_rangefinder: " << st.error().message << "\n";
      continue;
    }
    for (const auto& r : readings) {
      palace::laser_range_t m{};
      m.utime = r.t_us;
      m.seq = seq++;
      m.valid = r.reading.valid;
      m.range_m = r.reading.valid ? r.reading.range_m : 0.0;
      m.intensity = r.reading.intensity;
      lcm.publish(c.channel, &m);
      ++published;
    }
  }
  const json counts = CountsJson(driver, published);
  if (!c.counts_path.empty())
    PALACE_TOOL_CHECK(tools::WriteJsonFile(c.counts_path, counts), tools::kExitFailure);
  std::cout << counts.dump(2) << "\n";
  return tools::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_rangefinder", argc, argv, Run);
}
