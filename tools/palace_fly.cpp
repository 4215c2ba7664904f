// palace_fly: a scripted flight through palace_sim (or a vehicle) on LCM — take-off, the
// waypoints of a CSV, hover, land — no vision. See kUsage and docs/flight_sim.md.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <string>

#include "build_info.hpp"
#include "cli.hpp"
#include "cli_args.hpp"
#include "palace/msgs/lcm_url.hpp"
#include "palace/sim_bus/waypoint_flier.hpp"

namespace {

using namespace palace;
using tools::Fail;
using json = nlohmann::json;

constexpr const char* kUsage = R"(usage: palace_fly --plan CSV --lcm URL [options]

Fly a waypoint plan on the LCM bus: take off vertically to the first waypoint's height, fly
each waypoint (vehicle_waypoint_t; the next is sent when PALACE_WAYPOINT_ACHIEVED reports it)
and hold it for its hover time, then land at the last one (vehicle_command_t LAND) and wait
for the touchdown in PALACE_VEHICLE_STATUS. A refused request ends the flight with its reason.

  --plan CSV            north_m,east_m,down_m[,yaw_deg[,hover_s[,speed_mps]]] per line (NED
                        metres from the take-off point, D < 0 above it; '#' comments and one
                        header line allowed)
  --lcm URL             the bus palace_sim is on (udpm:// with ttl=0, or tcpq:// to localhost)
  --lockstep            register with palace_sim's lock-step and answer every step (default)
  --realtime            follow the steps without answering (palace_sim --realtime)
  --id NAME             lock-step client name (default palace_fly)
  --takeoff-d M         take-off height as D, m (default: the first waypoint's D)
  --waypoint-timeout S  vehicle seconds allowed per leg (default 180)
  --no-land             end hovering at the last waypoint
  --timeout S           wall-clock limit for the whole flight (default 3600)
  --summary FILE        JSON result (also printed on stdout): legs with request and achieved
                        times, the touchdown
  -q                    no progress on stderr
Exit status: 0 flown (and landed), 1 the flight failed, 2 bad arguments.
)";

json ResultJson(const sim_bus::FlightResult& r) {
  json legs = json::array();
  for (const auto& leg : r.legs)
    legs.push_back({{"waypoint_id", leg.waypoint_id},
                    {"requested_s", leg.requested_s},
                    {"achieved_s", leg.achieved_s},
                    {"achieved_p_inertial_m",
                     {leg.achieved_p_inertial_m.x(), leg.achieved_p_inertial_m.y(),
                      leg.achieved_p_inertial_m.z()}}});
  json j = {{"version", tools::BuildVersion()},
            {"done", r.done},
            {"failed", r.failed},
            {"failure", r.failure},
            {"end_s", r.end_s},
            {"legs", legs}};
  if (r.touchdown)
    j["touchdown"] = {
        {"t_s", UsToSeconds(r.touchdown->utime)},
        {"p_inertial_m",
         {r.touchdown->touchdown_p_inertial_m[0], r.touchdown->touchdown_p_inertial_m[1],
          r.touchdown->touchdown_p_inertial_m[2]}},
        {"vertical_speed_mps", r.touchdown->touchdown_speed_mps},
        {"hazard", static_cast<bool>(r.touchdown->touchdown_hazard)}};
  return j;
}

int Run(int argc, char** argv) {
  auto tool_args = tools::ParseToolArgs(
      argc, argv, kUsage,
      {"plan", "lcm", "id", "takeoff-d", "waypoint-timeout", "timeout", "summary"},
      {"help", "quiet", "lockstep", "realtime", "no-land"});
  if (tool_args.exit_code) return *tool_args.exit_code;
  const tools::CliArgs& args = tool_args.args;
  const bool quiet = args.Has("quiet");
  if (!args.Has("plan")) return Fail("a flight plan is required (--plan CSV)", 2);
  if (!args.Has("lcm")) return Fail("the bus is required (--lcm URL, where palace_sim is)", 2);
  if (args.Has("lockstep") && args.Has("realtime"))
    return Fail("give one of --lockstep and --realtime", 2);
  auto takeoff = args.Number("takeoff-d", 0, -1000, 0);
  auto leg_timeout = args.Number("waypoint-timeout", 180, 1, 1e5);
  auto timeout = args.Number("timeout", 3600, 1, 1e6);
  for (const auto* e : {&takeoff, &leg_timeout, &timeout})
    if (!*e) return Fail(e->error().message, 2);
  PALACE_TOOL_ASSIGN_OR_FAIL(const auto plan, sim_bus::ReadFlightPlan(args.Get("plan")),
                             tools::kExitUsage);

  const std::string url = args.Get("lcm");
  if (url.rfind("memq", 0) == 0)
    return Fail("--lcm memq:// is private to one process; give palace_sim's udpm:// URL", 2);
  if (const std::string problem = msgs::LcmUrlProblem(url); !problem.empty())
    return Fail("--lcm: " + problem, 2);
  lcm::LCM lcm(url);
  if (!lcm.good()) return Fail("--lcm " + url + ": LCM could not open the provider");

  sim_bus::FlierOptions fo;
  fo.client_id = args.Get("id", "palace_fly");
  fo.lockstep = !args.Has("realtime");
  fo.takeoff_d_m = *takeoff;
  fo.waypoint_timeout_s = *leg_timeout;
  fo.land = !args.Has("no-land");
  PALACE_TOOL_ASSIGN_OR_FAIL(auto flier, sim_bus::WaypointFlier::Create(&lcm, plan, fo),
                             tools::kExitUsage);

  const TimeUs deadline = MonotonicNowUs() + SecondsToUs(*timeout);
  std::size_t reported_legs = 0;
  while (!flier->finished()) {
    if (MonotonicNowUs() > deadline)
      return Fail("no end of the flight in " + args.Get("timeout", "3600") +
                  " s of wall time (is palace_sim running on " + url + "?)");
    flier->Poll();
    if (lcm.handleTimeout(100) < 0) return Fail("LCM handle failed on " + url);
    const auto& legs = flier->result().legs;
    if (!quiet && legs.size() > reported_legs) {
      for (; reported_legs < legs.size(); ++reported_legs)
        std::fprintf(stderr, "palace_fly: t = %.1f s: waypoint %d requested\n",
                     legs[reported_legs].requested_s, legs[reported_legs].waypoint_id);
    }
  }
  const json result = ResultJson(flier->result());
  std::cout << result.dump(2) << "\n";
  if (args.Has("summary"))
    PALACE_TOOL_CHECK(tools::WriteJsonFile(args.Get("summary"), result), tools::kExitFailure);
  // Leave the lock-step (the client unregisters) so that palace_sim does not wait for us.
  flier.reset();
  if (result["failed"].get<bool>()) return Fail(result["failure"].get<std::string>());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return palace::tools::RunTool("palace_fly", argc, argv, Run);
}
