// palace_sim and palace_fly as separate processes on udpm (UDP multicast). Runs only inside a
// private network namespace that has nothing but loopback (ctest flight.udpm_loopback_namespace:
// unshare -n); any other interface up fails the test before a process starts.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "palace/bus/network_check.hpp"
#include "palace/msgs/lcm_url.hpp"

namespace palace {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct Flight {
  int sim_exit = -1, fly_exit = -1;
  json sim, fly;
  std::string truth, output;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int ExitCode(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// palace_sim (waiting for one lock-step client) and palace_fly started together by one shell;
// each bounded by timeout(1).
Flight Fly(const fs::path& dir, const std::string& name) {
  const std::string tools = PALACE_TOOLS_DIR;
  const std::string url = std::string(msgs::kLocalUdpmUrl);
  const fs::path plan = dir / "plan.csv";
  std::ofstream(plan) << "# 4 waypoints, 12 m up, holds at the first and last\n"
                         "north_m,east_m,down_m,yaw_deg,hover_s\n"
                         "15,0,-12,0,3\n15,15,-12,90,0\n0,15,-12,180,0\n0,0,-12,270,3\n";
  const fs::path out = dir / name;
  fs::create_directories(out);
  const std::string cmd =
      "cd '" + out.string() + "' && { (timeout 300 '" + tools + "/palace_sim' --lcm '" + url +
      "' --clients 1 --duration 200 --until-landed --wind 0,4,0 --turbulence light --w20 2"
      " --seed 21 --camera-rate 10 --image-size 320x240 --image-encoding jpeg"
      " --latency state=20,images=50 --truth-log truth.csv --summary sim.json -q > sim.out 2>&1;"
      " echo $? > sim.rc) & (timeout 300 '" +
      tools + "/palace_fly' --plan '" + plan.string() + "' --lcm '" + url +
      "' --summary fly.json -q > fly.out 2>&1; echo $? > fly.rc); wait; }";
  Flight f;
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(ExitCode(status), 0) << cmd;
  f.sim_exit = std::atoi(Slurp(out / "sim.rc").c_str());
  f.fly_exit = std::atoi(Slurp(out / "fly.rc").c_str());
  f.output = Slurp(out / "sim.out") + Slurp(out / "fly.out");
  f.truth = Slurp(out / "truth.csv");
  try {
    f.sim = json::parse(Slurp(out / "sim.json"));
    f.fly = json::parse(Slurp(out / "fly.json"));
  } catch (const std::exception& e) {
    ADD_FAILURE() << name << ": " << e.what() << "\n" << f.output;
  }
  return f;
}

class FlightUdpm : public ::testing::Test {
 protected:
  void SetUp() override {
    const Status loopback_only = bus::RequireLoopbackOnlyNetwork();
    ASSERT_TRUE(loopback_only.ok()) << loopback_only.error().message;
    m_dir = fs::temp_directory_path() / ("palace_flight_udpm_" + std::to_string(::getpid()));
    fs::remove_all(m_dir);
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }
  fs::path m_dir;
};

TEST_F(FlightUdpm, PalaceFlyFliesFourWaypointsInWindAndLandsTwiceTheSame) {
  const Flight a = Fly(m_dir, "a");
  ASSERT_EQ(a.sim_exit, 0) << a.output;
  ASSERT_EQ(a.fly_exit, 0) << a.output;
  ASSERT_TRUE(a.fly["done"].get<bool>()) << a.fly.dump(2);
  ASSERT_EQ(a.fly["legs"].size(), 5u) << a.fly.dump(2);  // take-off and four waypoints
  for (const auto& leg : a.fly["legs"]) {
    EXPECT_GE(leg["achieved_s"].get<double>(), leg["requested_s"].get<double>()) << leg.dump();
    std::printf("[flight] udpm waypoint %d: requested %.2f s, achieved %.2f s\n",
                leg["waypoint_id"].get<int>(), leg["requested_s"].get<double>(),
                leg["achieved_s"].get<double>());
  }
  ASSERT_TRUE(a.fly.contains("touchdown")) << a.fly.dump(2);
  EXPECT_FALSE(a.fly["touchdown"]["hazard"].get<bool>());
  EXPECT_LT(a.fly["touchdown"]["vertical_speed_mps"].get<double>(), 0.8);
  ASSERT_TRUE(a.sim.contains("touchdown")) << a.sim.dump(2);
  EXPECT_GT(a.sim["frames"].get<int>(), 300);
  EXPECT_EQ(a.sim["rejected_requests"].get<int>(), 0);
  std::printf(
      "[flight] udpm mission: %.1f s simulated in %.1f s wall, %d frames, touchdown "
      "%.3f m/s\n",
      a.sim["sim_s"].get<double>(), a.sim["wall_s"].get<double>(), a.sim["frames"].get<int>(),
      a.fly["touchdown"]["vertical_speed_mps"].get<double>());

  // Across processes, lock-step: the same seed and arguments, the same truth, byte for byte.
  const Flight b = Fly(m_dir, "b");
  ASSERT_EQ(b.sim_exit, 0) << b.output;
  EXPECT_GT(a.truth.size(), 100000u);
  EXPECT_TRUE(a.truth == b.truth) << "two udpm runs gave different truth logs";
}

// Real time: steps at the wall clock, requests taken from another process as they come.
TEST_F(FlightUdpm, RealTimeRunsAtTheWallClockAndTakesRequests) {
  const std::string tools = PALACE_TOOLS_DIR;
  const std::string url = std::string(msgs::kLocalUdpmUrl);
  std::ofstream(m_dir / "plan.csv") << "0,0,-10\n";
  const std::string cmd =
      "cd '" + m_dir.string() + "' && { (timeout 60 '" + tools + "/palace_sim' --lcm '" + url +
      "' --realtime --duration 4 --camera-rate 0 --summary sim.json -q > sim.out 2>&1;"
      " echo $? > sim.rc) & (timeout 60 '" +
      tools +
      "/palace_fly' --realtime --plan plan.csv"
      " --lcm '" +
      url + "' --timeout 3 -q > fly.out 2>&1; echo $? > fly.rc); wait; }";
  ASSERT_EQ(ExitCode(std::system(cmd.c_str())), 0);
  ASSERT_EQ(std::atoi(Slurp(m_dir / "sim.rc").c_str()), 0) << Slurp(m_dir / "sim.out");
  // palace_fly gives up after 3 s (the climb to 10 m takes longer): exit 1, with the reason.
  EXPECT_EQ(std::atoi(Slurp(m_dir / "fly.rc").c_str()), 1) << Slurp(m_dir / "fly.out");
  const json sim = json::parse(Slurp(m_dir / "sim.json"));
  std::printf("[flight] real time: %.2f s simulated in %.2f s wall, final D %.2f m\n",
              sim["sim_s"].get<double>(), sim["wall_s"].get<double>(),
              sim["final_p_inertial_m"][2].get<double>());
  EXPECT_EQ(sim["pacing"], "realtime");
  EXPECT_NEAR(sim["wall_s"].get<double>(), 4.0, 0.5);
  EXPECT_LT(sim["final_p_inertial_m"][2].get<double>(), -1.5);  // it took off on the request
  EXPECT_TRUE(sim["clients"].empty());                          // nobody held it in lock-step
}

}  // namespace
}  // namespace palace
