// palace_gcs: the operator's ground-station CLI on LCM — send a mission, signed operator
// commands, and read the mission's status. See kUsage and docs/mission.md, "Commands and
// signing".
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "cli.hpp"
#include "cli_args.hpp"
#include "palace/autonomy_level_t.hpp"
#include "palace/core/frames.hpp"
#include "palace/core/time.hpp"
#include "palace/heading_fuzzy_t.hpp"
#include "palace/mission/command_auth.hpp"
#include "palace/mission/mission_plan.hpp"
#include "palace/mission_command_t.hpp"
#include "palace/mission_status_t.hpp"
#include "palace/mission_waypoints_t.hpp"
#include "palace/msgs/decode.hpp"
#include "palace/msgs/lcm_url.hpp"

namespace {

using namespace palace;
using tools::Fail;
using json = nlohmann::json;

constexpr const char* kUsage = R"(usage: palace_gcs COMMAND [options]

The operator's ground station on the LCM bus (docs/mission.md, "Commands and signing").

  mission FILE   send a mission file's waypoints (PALACE_MISSION_WAYPOINTS, replace) and its
                 autonomy level (PALACE_AUTONOMY_LEVEL), signed
  begin          begin the mission, or resume where paused      (signed PALACE_MISSION_COMMAND)
  pause          abandon the current waypoint and hover
  abort          climb to the safe altitude and fly to the rally point
  approve        accept the landing site under review
  reject         reject it and keep searching
  heading        set step 4's fuzzy heading variables: wind, turbulence, sun, rule weights
                 (signed PALACE_HEADING_FUZZY_SET)
  status         wait for one PALACE_MISSION_STATUS and print it
  watch          print every status until Ctrl-C or --timeout
  keygen FILE    write a new key file (32 random bytes as hex, mode 0600)

Common options:
  --lcm URL      the bus palace_mission is on (udpm:// with ttl=0, or tcpq:// to localhost)
  --key FILE     the operator's key (required to send); the mission node must hold it too
  --key-id N     the key's id in the messages, 0..127 (default 0)
  --timeout S    wall-clock wait for the mission's status (default 5; watch: none)
  --json         machine-readable output (status, watch: one JSON object per status)
'palace_gcs COMMAND --help' describes one command.
Exit status: 0 done, 1 it failed (no status heard, a bad file), 2 bad arguments.
)";

constexpr const char* kMissionUsage =
    R"(usage: palace_gcs mission FILE --lcm URL --key FILE [options]

Read a mission file (docs/mission.md, "Mission file") and send its waypoints as
mission_waypoints_t MODE_REPLACE on PALACE_MISSION_WAYPOINTS, then its autonomy level and
approval timeout as autonomy_level_t on PALACE_AUTONOMY_LEVEL, both signed with the key. The
messages' utime is the mission's clock, from the first PALACE_MISSION_STATUS heard.

  --lcm URL      the bus palace_mission is on
  --key FILE     the operator's key file
  --key-id N     the key's id, 0..127 (default 0)
  --timeout S    wait this long for a status first (default 5)
  --utime US     the messages' utime instead of the mission's clock (sends without waiting)
)";

constexpr const char* kCommandUsage =
    R"(usage: palace_gcs begin|pause|abort|approve|reject --lcm URL --key FILE [options]

Send one signed mission_command_t on PALACE_MISSION_COMMAND:
  begin    COMMAND_BEGIN: begin the mission, or resume where paused
  pause    COMMAND_PAUSE: abandon the current waypoint, hover
  abort    COMMAND_ABORT: climb to the safe altitude, fly to the rally point
  approve  COMMAND_APPROVE_SITE: accept the landing site under review
  reject   COMMAND_REJECT_SITE: reject it, keep searching
The command's utime is the mission's clock, from the first PALACE_MISSION_STATUS heard;
timestamp_us is this machine's clock (palace_mission refuses one more than 30 s off its own).

  --lcm URL      the bus palace_mission is on
  --key FILE     the operator's key file
  --key-id N     the key's id, 0..127 (default 0)
  --timeout S    wait this long for a status first (default 5)
  --utime US     the command's utime instead of the mission's clock (sends without waiting)
)";

constexpr const char* kHeadingUsage =
    R"(usage: palace_gcs heading --lcm URL --key FILE [variables] [options]

Send step 4's fuzzy-logic heading variables (thesis Tables 3.1/3.2, "Fuzzy Logic Variables")
as a signed heading_fuzzy_t on PALACE_HEADING_FUZZY_SET. The mission uses them when the LAND
waypoint gives no heading: it faces into the wind when windy or turbulent and keeps the
helicopter's shadow out of the cameras' view (docs/mission.md, step 4). A variable left out is
not known: without a wind direction the mission reads it from its hover's tilt; without the
sun, no shadow rule. Each message replaces the last.

  --wind-from-deg D      the direction the wind blows from, degrees from north (east = 90)
  --wind-mps V           its speed, m/s (windy from 1 to 5 m/s)
  --turbulence T         0 (calm) .. 1 (severe), default 0
  --sun-azimuth-deg A    the sun's azimuth, degrees from north
  --sun-elevation-deg E  its elevation, degrees (<= 0: no shadow)
  --weights W,T,S        the wind, turbulence and sun rules' weights, each 0..1 (default 1,1,1)
  --lcm URL              the bus palace_mission is on
  --key FILE             the operator's key file
  --key-id N             the key's id, 0..127 (default 0)
  --timeout S            wait this long for a status first (default 5)
  --utime US             the message's utime instead of the mission's clock (sends without
                         waiting)
)";

constexpr const char* kStatusUsage =
    R"(usage: palace_gcs status|watch --lcm URL [--json] [--timeout S]

status: wait for one PALACE_MISSION_STATUS (at most --timeout, default 5 s) and print it:
the mission's state, current waypoint, height above ground and its status text.
watch: print every status as it comes (on a terminal, refreshing one screen) until Ctrl-C,
or --timeout seconds (default: no limit).

  --lcm URL      the bus palace_mission is on
  --json         one JSON object per status
  --timeout S    wall-clock limit
)";

constexpr const char* kKeygenUsage = R"(usage: palace_gcs keygen FILE

Write a new key: 32 bytes from OpenSSL's random generator as 64 hex digits, in a file only its
owner may read (mode 0600). An existing file is never overwritten. Give the same file to
palace_gcs --key and palace_mission --key.
)";

volatile std::sig_atomic_t g_interrupted = 0;
void OnInterrupt(int) {
  g_interrupted = 1;
}

const char* StateName(std::int8_t state) {
  using S = palace::mission_status_t;
  switch (state) {
    case S::STATE_IDLE:
      return "idle";
    case S::STATE_FLYING:
      return "flying";
    case S::STATE_PAUSED:
      return "paused";
    case S::STATE_REVIEW_SITE:
      return "review_site";
    case S::STATE_SEARCHING:
      return "searching";
    case S::STATE_DESCENDING:
      return "descending";
    case S::STATE_LANDED:
      return "landed";
    case S::STATE_ABORTED:
      return "aborted";
    default:
      return "unknown";
  }
}

json StatusJson(const palace::mission_status_t& s) {
  json j = {{"utime", s.utime},
            {"t_s", UsToSeconds(s.utime)},
            {"seq", s.seq},
            {"state", StateName(s.state)},
            {"state_code", s.state},
            {"current_waypoint_id", s.current_waypoint_id},
            {"height_above_ground_m", nullptr},
            {"text", s.text}};
  if (std::isfinite(s.height_above_ground_m)) j["height_above_ground_m"] = s.height_above_ground_m;
  return j;
}

std::string StatusScreen(const palace::mission_status_t& s) {
  char height[32] = "unknown";
  if (std::isfinite(s.height_above_ground_m))
    std::snprintf(height, sizeof height, "%.1f m", s.height_above_ground_m);
  char waypoint[32] = "none";
  if (s.current_waypoint_id >= 0)
    std::snprintf(waypoint, sizeof waypoint, "%d", s.current_waypoint_id);
  char text[512];
  std::snprintf(text, sizeof text,
                "mission    t = %.1f s (status %lld)\nstate      %s\nwaypoint   %s\n"
                "height     %s above ground\nstatus     %s\n",
                UsToSeconds(s.utime), static_cast<long long>(s.seq), StateName(s.state), waypoint,
                height, s.text.c_str());
  return text;
}

// The bus, with the last PALACE_MISSION_STATUS heard.
class Bus {
 public:
  static Expected<std::unique_ptr<Bus>> Open(const tools::CliArgs& args) {
    if (!args.Has("lcm")) return Usage("the bus is required (--lcm URL, where palace_mission is)");
    const std::string url = args.Get("lcm");
    if (url.rfind("memq", 0) == 0)
      return Usage("--lcm memq:// is private to one process; give palace_mission's URL");
    if (const std::string problem = msgs::LcmUrlProblem(url); !problem.empty())
      return Usage("--lcm: " + problem);
    std::unique_ptr<Bus> bus(new Bus(url));
    if (!bus->m_lcm.good())
      return MakeError(ErrorCode::kFailedPrecondition,
                       "--lcm " + url + ": LCM could not open the provider");
    bus->m_lcm.subscribeFunction("PALACE_MISSION_STATUS", &Bus::OnStatus, bus.get());
    return bus;
  }
  // The next status within timeout_s (< 0: no limit); none after Ctrl-C or the timeout.
  std::optional<palace::mission_status_t> Next(double timeout_s) {
    const TimeUs deadline = MonotonicNowUs() + SecondsToUs(timeout_s);
    m_fresh = false;
    while (!m_fresh && !g_interrupted) {
      const TimeUs left = deadline - MonotonicNowUs();
      if (timeout_s >= 0 && left <= 0) return std::nullopt;
      const int wait_ms =
          timeout_s < 0 ? 200 : static_cast<int>(std::min<TimeUs>(left / 1000 + 1, 200));
      if (m_lcm.handleTimeout(wait_ms) < 0) {
        m_ended = true;  // an error, or the end of a log (file://)
        return std::nullopt;
      }
    }
    if (!m_fresh) return std::nullopt;
    return m_last;
  }
  bool ended() const { return m_ended; }
  lcm::LCM& lcm() { return m_lcm; }
  const std::string& url() const { return m_url; }
  static bool usage_error(const Error& e) { return e.code == ErrorCode::kInvalidArgument; }

 private:
  explicit Bus(std::string url) : m_url(std::move(url)), m_lcm(m_url) {}
  static Error Usage(const std::string& message) {
    return Error{ErrorCode::kInvalidArgument, message};
  }
  // Raw, decoded by msgs::DecodeMessage: LCM's typed decode throws on a hostile string length.
  static void OnStatus(const lcm::ReceiveBuffer* rbuf, const std::string&, Bus* self) {
    palace::mission_status_t s;
    if (!msgs::DecodeMessage(rbuf->data, rbuf->data_size, &s)) return;
    self->m_last = std::move(s);
    self->m_fresh = true;
  }
  std::string m_url;
  lcm::LCM m_lcm;
  palace::mission_status_t m_last{};
  bool m_fresh = false;
  bool m_ended = false;
};

int FailOpen(const Error& e) {
  return Fail(e, Bus::usage_error(e) ? tools::kExitUsage : 1);
}

Expected<mission::CommandSigner> Signer(const tools::CliArgs& args) {
  if (!args.Has("key"))
    return Error{ErrorCode::kInvalidArgument,
                 "the operator's key is required (--key FILE; palace_gcs keygen FILE makes one)"};
  auto id = args.Number("key-id", 0, 0, 127);
  if (!id) return id.error();
  if (*id != std::floor(*id))
    return Error{ErrorCode::kInvalidArgument, "--key-id must be a whole number"};
  auto key = mission::LoadKey(args.Get("key"), static_cast<std::int8_t>(*id));
  if (!key) return Error{ErrorCode::kNotFound, key.error().message};  // exit 1, not 2
  return mission::CommandSigner(std::move(*key));
}

// The mission's clock: the utime of the first status heard, or --utime.
Expected<TimeUs> MissionClock(const tools::CliArgs& args, Bus* bus, double timeout_s) {
  if (args.Has("utime")) {
    auto u = args.Number("utime", 0, 0, 9.2e18);
    if (!u) return u.error();
    return static_cast<TimeUs>(*u);
  }
  const auto s = bus->Next(timeout_s);
  if (!s)
    return MakeError(ErrorCode::kTimeout, "no PALACE_MISSION_STATUS on " + bus->url() + " within " +
                                              std::to_string(timeout_s) +
                                              " s (is palace_mission running?)");
  return s->utime;
}

// What every sending command opens, in this order: the signer (the key), the bus and the
// mission's clock. nullopt after the message (exit code in *code) when one fails.
struct Sender {
  mission::CommandSigner signer;
  std::unique_ptr<Bus> bus;
  TimeUs utime = 0;
};

std::optional<Sender> OpenSender(const tools::CliArgs& args, double timeout_s, int* code) {
  auto signer = Signer(args);
  if (!signer) {
    *code = FailOpen(signer.error());
    return std::nullopt;
  }
  auto bus = Bus::Open(args);
  if (!bus) {
    *code = FailOpen(bus.error());
    return std::nullopt;
  }
  auto utime = MissionClock(args, bus->get(), timeout_s);
  if (!utime) {
    *code = FailOpen(utime.error());
    return std::nullopt;
  }
  return Sender{std::move(*signer), std::move(*bus), *utime};
}

int RunCommand(const std::string& name, std::int8_t command, int argc, char** argv) {
  auto ta = tools::ParseToolArgs(argc, argv, kCommandUsage,
                                 {"lcm", "key", "key-id", "timeout", "utime"}, {"help"});
  if (ta.exit_code) return *ta.exit_code;
  auto timeout = ta.args.Number("timeout", 5, 0, 1e6);
  if (!timeout) return Fail(timeout.error(), 2);
  int code = 0;
  auto sender = OpenSender(ta.args, *timeout, &code);
  if (!sender) return code;
  palace::mission_command_t c{};
  c.utime = sender->utime;
  c.seq = 1;
  c.command = command;
  sender->signer.Sign(&c);
  if (sender->bus->lcm().publish("PALACE_MISSION_COMMAND", &c) != 0)
    return Fail("publish on " + sender->bus->url() + " failed");
  std::fprintf(stderr, "palace_gcs: sent %s (key_id %d, timestamp %lld µs)\n", name.c_str(),
               c.key_id, static_cast<long long>(c.timestamp_us));
  return 0;
}

int RunHeading(int argc, char** argv) {
  auto ta =
      tools::ParseToolArgs(argc, argv, kHeadingUsage,
                           {"lcm", "key", "key-id", "timeout", "utime", "wind-from-deg", "wind-mps",
                            "turbulence", "sun-azimuth-deg", "sun-elevation-deg", "weights"},
                           {"help"});
  if (ta.exit_code) return *ta.exit_code;
  const tools::CliArgs& a = ta.args;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  auto wind_from = a.Number("wind-from-deg", kNaN, -360, 360);
  auto wind = a.Number("wind-mps", kNaN, 0, 99);
  auto turbulence = a.Number("turbulence", 0, 0, 1);
  auto sun_az = a.Number("sun-azimuth-deg", kNaN, -360, 360);
  auto sun_el = a.Number("sun-elevation-deg", kNaN, -90, 90);
  auto timeout = a.Number("timeout", 5, 0, 1e6);
  for (const auto* v : {&wind_from, &wind, &turbulence, &sun_az, &sun_el, &timeout})
    if (!*v) return Fail(v->error(), 2);
  double weights[3] = {1, 1, 1};
  if (a.Has("weights")) {
    const std::string text = a.Get("weights");
    char tail = 0;
    if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &weights[0], &weights[1], &weights[2], &tail) !=
            3 ||
        !std::all_of(weights, weights + 3, [](double w) { return w >= 0 && w <= 1; }))
      return Fail("--weights: '" + text + "' is not three weights W,T,S each in [0, 1]", 2);
  }
  int code = 0;
  auto sender = OpenSender(a, *timeout, &code);
  if (!sender) return code;
  palace::heading_fuzzy_t h{};
  h.utime = sender->utime;
  h.seq = 1;
  h.wind_from_rad = DegToRad(*wind_from);
  h.wind_speed_mps = *wind;
  h.turbulence = *turbulence;
  h.sun_azimuth_rad = DegToRad(*sun_az);
  h.sun_elevation_rad = DegToRad(*sun_el);
  h.weight_wind = weights[0];
  h.weight_turbulence = weights[1];
  h.weight_sun = weights[2];
  h.has_result = false;
  h.best_heading_rad = kNaN;
  sender->signer.Sign(&h);
  if (sender->bus->lcm().publish("PALACE_HEADING_FUZZY_SET", &h) != 0)
    return Fail("publish on " + sender->bus->url() + " failed");
  std::fprintf(stderr, "palace_gcs: sent the heading variables (key_id %d)\n", h.key_id);
  return 0;
}

int RunMission(int argc, char** argv) {
  auto ta = tools::ParseToolArgs(argc, argv, kMissionUsage,
                                 {"lcm", "key", "key-id", "timeout", "utime"}, {"help"}, true);
  if (ta.exit_code) return *ta.exit_code;
  if (ta.args.positional().size() != 1)
    return Fail("give one mission file (palace_gcs mission FILE)", 2);
  auto timeout = ta.args.Number("timeout", 5, 0, 1e6);
  if (!timeout) return Fail(timeout.error(), 2);
  auto plan = mission::ReadMissionPlan(ta.args.positional()[0]);
  if (!plan) return Fail(plan.error());
  int code = 0;
  auto sender = OpenSender(ta.args, *timeout, &code);
  if (!sender) return code;
  palace::mission_waypoints_t w{};
  w.utime = sender->utime;
  w.seq = 1;
  w.mode = palace::mission_waypoints_t::MODE_REPLACE;
  for (const mission::MissionWaypoint& mw : plan->waypoints) {
    palace::waypoint_t x{};
    x.id = mw.id;
    for (int i = 0; i < 3; ++i)
      x.p_inertial_m[i] = mw.p_inertial_m[i];
    x.yaw_rad = mw.yaw_rad;
    x.speed_mps = mw.speed_mps;
    x.hover_s = mw.hover_s;
    x.action = mw.land            ? palace::waypoint_t::ACTION_LAND
               : mw.hover_s > 0.0 ? palace::waypoint_t::ACTION_HOVER
                                  : palace::waypoint_t::ACTION_CONTINUE;
    w.waypoints.push_back(x);
  }
  w.num_waypoints = static_cast<std::int32_t>(w.waypoints.size());
  sender->signer.Sign(&w);
  palace::autonomy_level_t a{};
  a.utime = sender->utime;
  a.seq = 1;
  a.level = static_cast<std::int8_t>(plan->autonomy);
  a.approval_timeout_s = plan->approval_timeout_s;
  sender->signer.Sign(&a);
  if (sender->bus->lcm().publish("PALACE_MISSION_WAYPOINTS", &w) != 0 ||
      sender->bus->lcm().publish("PALACE_AUTONOMY_LEVEL", &a) != 0)
    return Fail("publish on " + sender->bus->url() + " failed");
  std::fprintf(stderr, "palace_gcs: sent %d waypoints and autonomy %s (key_id %d)\n",
               w.num_waypoints, mission::AutonomyLevelName(plan->autonomy), w.key_id);
  return 0;
}

int RunStatus(bool watch, int argc, char** argv) {
  auto ta = tools::ParseToolArgs(argc, argv, kStatusUsage, {"lcm", "timeout"}, {"help", "json"});
  if (ta.exit_code) return *ta.exit_code;
  auto timeout = ta.args.Number("timeout", watch ? -1 : 5, 0, 1e6);
  if (!timeout) return Fail(timeout.error(), 2);
  const bool as_json = ta.args.Has("json");
  auto bus = Bus::Open(ta.args);
  if (!bus) return FailOpen(bus.error());
  if (!watch) {
    const auto s = (*bus)->Next(*timeout);
    if (!s)
      return Fail("no PALACE_MISSION_STATUS on " + (*bus)->url() + " within " +
                  ta.args.Get("timeout", "5") + " s (is palace_mission running?)");
    std::cout << (as_json ? StatusJson(*s).dump(2) + "\n" : StatusScreen(*s)) << std::flush;
    return 0;
  }
  std::signal(SIGINT, OnInterrupt);
  std::signal(SIGTERM, OnInterrupt);
  const bool screen = !as_json && ::isatty(STDOUT_FILENO);
  const TimeUs deadline = MonotonicNowUs() + SecondsToUs(*timeout);
  int heard = 0;
  while (!g_interrupted) {
    const double left = *timeout < 0 ? -1 : UsToSeconds(deadline - MonotonicNowUs());
    if (*timeout >= 0 && left <= 0) break;
    const auto s = (*bus)->Next(left);
    if (!s && (*bus)->ended()) {
      if (heard == 0) return Fail("LCM on " + (*bus)->url() + " ended before any status");
      break;
    }
    if (!s) continue;
    ++heard;
    if (as_json)
      std::cout << StatusJson(*s).dump() << "\n";
    else
      std::cout << (screen ? "\033[H\033[2J" : heard > 1 ? "\n" : "") << StatusScreen(*s);
    std::cout << std::flush;
  }
  if (heard == 0 && !g_interrupted)
    return Fail("no PALACE_MISSION_STATUS on " + (*bus)->url() + " within " +
                ta.args.Get("timeout") + " s (is palace_mission running?)");
  return 0;
}

int RunKeygen(int argc, char** argv) {
  auto ta = tools::ParseToolArgs(argc, argv, kKeygenUsage, {}, {"help"}, true);
  if (ta.exit_code) return *ta.exit_code;
  if (ta.args.positional().size() != 1) return Fail("give the new key file (keygen FILE)", 2);
  PALACE_TOOL_CHECK(mission::WriteNewKey(ta.args.positional()[0]), tools::kExitFailure);
  std::fprintf(stderr, "palace_gcs: wrote %s\n", ta.args.positional()[0].c_str());
  return 0;
}

int Run(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]).rfind("-", 0) == 0) {
    // No command: --help, or a usage error.
    auto ta = tools::ParseToolArgs(argc, argv, kUsage, {}, {"help"});
    if (ta.exit_code) return *ta.exit_code;
    return Fail(
        "give a command (mission, begin, pause, abort, approve, reject, heading, status, "
        "watch, keygen; see --help)",
        2);
  }
  const std::string name = argv[1];
  // The command's own arguments, with the command in argv[0]'s place.
  const int sub_argc = argc - 1;
  char** sub_argv = argv + 1;
  static const std::map<std::string, std::int8_t> kCommands = {
      {"begin", palace::mission_command_t::COMMAND_BEGIN},
      {"pause", palace::mission_command_t::COMMAND_PAUSE},
      {"abort", palace::mission_command_t::COMMAND_ABORT},
      {"approve", palace::mission_command_t::COMMAND_APPROVE_SITE},
      {"reject", palace::mission_command_t::COMMAND_REJECT_SITE}};
  if (const auto it = kCommands.find(name); it != kCommands.end())
    return RunCommand(name, it->second, sub_argc, sub_argv);
  if (name == "mission") return RunMission(sub_argc, sub_argv);
  if (name == "heading") return RunHeading(sub_argc, sub_argv);
  if (name == "status") return RunStatus(false, sub_argc, sub_argv);
  if (name == "watch") return RunStatus(true, sub_argc, sub_argv);
  if (name == "keygen") return RunKeygen(sub_argc, sub_argv);
  return Fail("unknown command '" + name + "' (see --help)", 2);
}

}  // namespace

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_gcs", argc, argv, Run, true);
}
