#include "palace/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <map>
#include <sstream>

#include "flight/flight_test_support.hpp"

namespace palace::sim {
namespace {

using testing::FlatWorld;
using testing::FlyUntil;
using testing::MakeSimulation;
using testing::NoCameraOptions;

TEST(Simulation, OnTheGroundWithoutRequestsNothingMoves) {
  auto sim = MakeSimulation(FlatWorld(), NoCameraOptions(1));
  ASSERT_TRUE(sim);
  const Eigen::Vector3d p0 = sim->truth().p_inertial_m;
  EXPECT_NEAR(p0.z(), -0.9, 1e-9);  // the skids on the ground
  EXPECT_TRUE(sim->status().on_ground);
  ASSERT_FALSE(FlyUntil(sim.get(), 10, [] { return false; }));
  EXPECT_EQ(sim->truth().p_inertial_m, p0);
  EXPECT_TRUE(sim->status().on_ground);
  EXPECT_FALSE(sim->status().touchdown);
  EXPECT_EQ(sim->step(), 1000);
  EXPECT_EQ(sim->t_us(), 10'000'000);
}

TEST(Simulation, TakesOffFliesAWaypointOnGpsAndLandsSoftly) {
  SimulationOptions o = NoCameraOptions(2);
  o.wind.steady_inertial_mps = Eigen::Vector3d(0, 3, 0);
  o.wind.level = TurbulenceLevel::kLight;
  o.wind.w20_override_mps = 2.0;
  auto sim = MakeSimulation(FlatWorld(), o);
  ASSERT_TRUE(sim);
  ASSERT_TRUE(sim->RequestWaypoint(7, Eigen::Vector3d(0, 0, -12), 0.0, 0).ok());
  int achieved = -1;
  ASSERT_TRUE(FlyUntil(sim.get(), 60, [&] {
    for (const auto& a : sim->deliveries().achieved)
      achieved = a.waypoint_id;
    return achieved == 7;
  }));
  EXPECT_FALSE(sim->status().on_ground);
  EXPECT_NEAR(sim->truth().p_inertial_m.z(), -12, 1.5);
  ASSERT_TRUE(sim->RequestWaypoint(8, Eigen::Vector3d(20, 10, -12), DegToRad(90), 0).ok());
  ASSERT_TRUE(FlyUntil(sim.get(), 60, [&] {
    for (const auto& a : sim->deliveries().achieved)
      achieved = a.waypoint_id;
    return achieved == 8;
  }));
  EXPECT_LT((sim->truth().p_inertial_m - Eigen::Vector3d(20, 10, -12)).norm(), 2.5);
  ASSERT_TRUE(sim->RequestLanding(Eigen::Vector2d(20, 10), DegToRad(90)).ok());
  ASSERT_TRUE(FlyUntil(sim.get(), 90, [&] { return sim->status().touchdown.has_value(); }));
  const TouchdownReport& td = *sim->status().touchdown;
  std::printf(
      "[flight] take-off, waypoint, landing on GPS: touchdown %.3f m/s at (%.2f, %.2f), "
      "%.2f m from the request\n",
      td.vertical_speed_mps, td.pose.p_inertial_m.x(), td.pose.p_inertial_m.y(),
      (td.pose.p_inertial_m.head<2>() - Eigen::Vector2d(20, 10)).norm());
  EXPECT_LT(td.vertical_speed_mps, 0.8);
  EXPECT_FALSE(td.hazard);
  EXPECT_LT((td.pose.p_inertial_m.head<2>() - Eigen::Vector2d(20, 10)).norm(), 2.5);
  EXPECT_EQ(sim->status().mode, FlightMode::kLanded);
  // Landed: it stays.
  const Eigen::Vector3d landed = sim->truth().p_inertial_m;
  ASSERT_FALSE(FlyUntil(sim.get(), 2, [] { return false; }));
  EXPECT_EQ(sim->truth().p_inertial_m, landed);
}

std::string TruthLog(std::uint32_t seed) {
  SimulationOptions o = NoCameraOptions(seed);
  o.start_d_m = -12.0;
  o.wind.level = TurbulenceLevel::kModerate;
  auto sim = MakeSimulation(FlatWorld(), o);
  if (!sim) return "";
  std::ostringstream out;
  Simulation::WriteTruthHeader(out);
  sim->WriteTruthRow(out);
  EXPECT_TRUE(sim->RequestWaypoint(1, Eigen::Vector3d(10, 5, -15), 1.0, 0).ok());
  for (int i = 0; i < 3000; ++i) {
    EXPECT_TRUE(sim->Advance().ok());
    sim->WriteTruthRow(out);
  }
  return out.str();
}

TEST(Simulation, SameSeedGivesAByteIdenticalTruthLog) {
  const std::string a = TruthLog(5), b = TruthLog(5), c = TruthLog(6);
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b) << "two runs of seed 5 differ";
  EXPECT_NE(a, c);
  // One header and a row per step, every row with the header's columns.
  std::istringstream in(a);
  std::string line;
  int rows = 0;
  std::getline(in, line);
  const auto columns = std::count(line.begin(), line.end(), ',');
  while (std::getline(in, line)) {
    ++rows;
    ASSERT_EQ(std::count(line.begin(), line.end(), ','), columns) << "row " << rows << ": " << line;
  }
  EXPECT_EQ(rows, 3001);
}

// Time honesty: whatever the latency, every state sample's attitude is the true attitude at
// its utime (within the AHRS's noise and bias), not the attitude when it arrives.
TEST(Simulation, EverySampleIsStampedWithItsMeasurementTime) {
  SimulationOptions o = NoCameraOptions(3);
  o.start_d_m = -12.0;
  o.latency.state_us = 130'000;  // thesis §3.4: 0.13 s each way
  o.latency.gps_us = 200'000;
  o.latency.sonar_us = 50'000;
  auto sim = MakeSimulation(FlatWorld(), o);
  ASSERT_TRUE(sim);
  // A yaw slew at 30°/s and a climb, so the attitude and position change between stamp and
  // arrival.
  ASSERT_TRUE(sim->RequestWaypoint(1, Eigen::Vector3d(0, 0, -14), DegToRad(170), 0).ok());
  std::map<TimeUs, VehicleState> truth;
  truth[sim->t_us()] = sim->truth();
  const double bound_rad = 4 * (o.ahrs.angle_noise_sigma_rad + o.ahrs.angle_bias_sigma_rad);
  int checked = 0, would_fail_on_arrival = 0, gps_checked = 0;
  for (int i = 0; i < 600; ++i) {
    ASSERT_TRUE(sim->Advance().ok());
    truth[sim->t_us()] = sim->truth();
    for (const StateSample& s : sim->deliveries().state) {
      ASSERT_TRUE(truth.count(s.t_us)) << "stamp " << s.t_us << " is not a step time";
      EXPECT_EQ(s.t_us + o.latency.state_us, sim->t_us());
      const double yaw_true =
          EulerFromRInertialFromBody(truth[s.t_us].q_inertial_from_body.toRotationMatrix()).yaw_rad;
      const double yaw_now =
          EulerFromRInertialFromBody(sim->truth().q_inertial_from_body.toRotationMatrix()).yaw_rad;
      EXPECT_LT(std::abs(std::remainder(s.attitude.yaw_rad - yaw_true, 2 * M_PI)), bound_rad);
      if (std::abs(std::remainder(s.attitude.yaw_rad - yaw_now, 2 * M_PI)) > bound_rad)
        ++would_fail_on_arrival;
      ++checked;
    }
    for (const GpsSample& g : sim->deliveries().gps) {
      EXPECT_EQ(g.t_us + o.latency.gps_us, sim->t_us());
      EXPECT_LT((g.p_inertial_m - truth[g.t_us].p_inertial_m).norm(), 4 * 1.2);
      ++gps_checked;
    }
  }
  EXPECT_EQ(checked, 600 - 13 + 1);  // 100 Hz, the first 0.13 s still in flight
  EXPECT_GT(gps_checked, 50);
  // The slew is fast enough that the arrival time's attitude would fail most samples.
  EXPECT_GT(would_fail_on_arrival, checked / 2);
}

struct HoverFigures {
  double rms_h_m, rms_v_m, rms_att_deg, rms_nav_m, max_tilt_deg;
};

// 300 s of hover at 12 m on GPS after 20 s of settling, facing north, wind from the south.
HoverFigures Hover(double steady_mps, TurbulenceLevel level, double w20_mps) {
  SimulationOptions o = NoCameraOptions(3);
  o.start_d_m = -12.0;
  o.wind.steady_inertial_mps = Eigen::Vector3d(-steady_mps, 0, 0);
  o.wind.level = level;
  o.wind.w20_override_mps = w20_mps;
  auto sim = MakeSimulation(FlatWorld(), o);
  EXPECT_TRUE(sim);
  if (!sim) return {};
  const Eigen::Vector3d hold(0, 0, -12);
  EXPECT_TRUE(sim->RequestWaypoint(1, hold, 0.0, 0).ok());
  EXPECT_FALSE(FlyUntil(sim.get(), 20, [] { return false; }));
  double sum2_h = 0, sum2_v = 0, sum2_att = 0, sum2_nav = 0, max_tilt = 0;
  int n = 0;
  EXPECT_FALSE(FlyUntil(sim.get(), 300, [&] {
    const VehicleState& s = sim->truth();
    const Eigen::Vector3d e = s.p_inertial_m - hold;
    sum2_h += e.head<2>().squaredNorm();
    sum2_v += e.z() * e.z();
    const EulerAngles a = EulerFromRInertialFromBody(s.q_inertial_from_body.toRotationMatrix());
    sum2_att += a.roll_rad * a.roll_rad + a.pitch_rad * a.pitch_rad;
    max_tilt = std::max(
        max_tilt,
        std::acos(std::clamp((s.q_inertial_from_body * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0)));
    sum2_nav += (sim->navigation().p_inertial_m - s.p_inertial_m).squaredNorm();
    ++n;
    return false;
  }));
  return {std::sqrt(sum2_h / n), std::sqrt(sum2_v / n), RadToDeg(std::sqrt(sum2_att / n)),
          std::sqrt(sum2_nav / n), RadToDeg(max_tilt)};
}

// MIL-F-8785C moderate, and the thesis's §4.2 levels: 10, 50, 90 % of the RMAX's 4.5 m/s
// maximum safe wind as the steady wind, with Dryden gusts of W20 equal to it.
TEST(Simulation, HoverOnGpsInTurbulence) {
  struct Case {
    const char* name;
    double steady_mps;
    TurbulenceLevel level;
    double w20_mps;
  };
  const Case cases[] = {
      {"MIL moderate (W20 15.4 m/s), calm mean", 0.0, TurbulenceLevel::kModerate, -1},
      {"thesis low (0.45 m/s)", 0.45, TurbulenceLevel::kLight, 0.45},
      {"thesis medium (2.25 m/s)", 2.25, TurbulenceLevel::kLight, 2.25},
      {"thesis high (4.05 m/s)", 4.05, TurbulenceLevel::kLight, 4.05}};
  for (const Case& c : cases) {
    const HoverFigures f = Hover(c.steady_mps, c.level, c.w20_mps);
    std::printf(
        "[flight] hover on GPS, %s, 300 s: position rms horizontal %.3f m, vertical "
        "%.3f m; attitude (roll, pitch) rms %.2f deg, max tilt %.1f deg; navigation "
        "error rms %.3f m\n",
        c.name, f.rms_h_m, f.rms_v_m, f.rms_att_deg, f.max_tilt_deg, f.rms_nav_m);
    EXPECT_LT(f.rms_h_m, 2.0) << c.name;
    EXPECT_LT(f.rms_v_m, 2.0) << c.name;
    EXPECT_LT(f.rms_att_deg, 10.0) << c.name;
    EXPECT_LT(f.max_tilt_deg, 30.5) << c.name;
    EXPECT_GT(f.rms_h_m, 0.01) << c.name;  // the gusts and the GPS error do move it
  }
}

TEST(Simulation, RefusedRequestsAreCountedNamedAndChangeNothing) {
  auto sim = MakeSimulation(FlatWorld(), NoCameraOptions(1));
  ASSERT_TRUE(sim);
  const Status below = sim->RequestWaypoint(1, Eigen::Vector3d(0, 0, -0.5), 0, 0);
  ASSERT_FALSE(below.ok());
  EXPECT_NE(below.error().message.find("below the ground"), std::string::npos);
  const Status nan = sim->RequestWaypoint(2, Eigen::Vector3d(std::nan(""), 0, -10), 0, 0);
  ASSERT_FALSE(nan.ok());
  EXPECT_FALSE(sim->RequestWaypoint(3, Eigen::Vector3d(1e6, 0, -10), 0, 0).ok());   // off world
  EXPECT_FALSE(sim->RequestWaypoint(4, Eigen::Vector3d(0, 0, -10), 0, 11.0).ok());  // speed
  EXPECT_FALSE(sim->RequestHeading(std::nan("")).ok());
  sim->Reject("PALACE_VEHICLE_WAYPOINT: message does not decode");
  EXPECT_EQ(sim->status().rejected_count, 6);
  EXPECT_NE(sim->status().last_rejection.find("does not decode"), std::string::npos);
  EXPECT_EQ(sim->status().waypoint_id, -1);
  ASSERT_FALSE(FlyUntil(sim.get(), 2, [] { return false; }));
  EXPECT_TRUE(sim->status().on_ground);
}

TEST(Simulation, BadOptionsAreRefusedWithTheReason) {
  SimulationOptions o = NoCameraOptions(1);
  o.start_d_m = 3.0;
  auto below = Simulation::Create(FlatWorld(), o);
  ASSERT_FALSE(below);
  EXPECT_NE(below.error().message.find("below the ground"), std::string::npos);
  o = NoCameraOptions(1);
  o.start_ne_m = Eigen::Vector2d(1e5, 0);
  auto off = Simulation::Create(FlatWorld(), o);
  ASSERT_FALSE(off);
  EXPECT_NE(off.error().message.find("off the world"), std::string::npos);
  o = NoCameraOptions(1);
  o.gps_rate_hz = 7;  // 142.86 ms: not a whole number of 10 ms steps
  auto rate = Simulation::Create(FlatWorld(), o);
  ASSERT_FALSE(rate);
  EXPECT_NE(rate.error().message.find("gps period"), std::string::npos);
  o = NoCameraOptions(1);
  o.latency.images_us = -5;
  EXPECT_FALSE(Simulation::Create(FlatWorld(), o));
}

TEST(Simulation, GpsDenialLeavesTheVehicleOnItsInertialEstimate) {
  SimulationOptions o = NoCameraOptions(4);
  o.start_d_m = -12.0;
  auto sim = MakeSimulation(FlatWorld(), o);
  ASSERT_TRUE(sim);
  ASSERT_FALSE(FlyUntil(sim.get(), 5, [] { return false; }));
  sim->SetGpsDenied(true);
  int invalid = 0, valid = 0;
  for (int i = 0; i < 500; ++i) {
    ASSERT_TRUE(sim->Advance().ok());
    for (const auto& g : sim->deliveries().gps)
      (g.valid ? valid : invalid)++;
  }
  EXPECT_EQ(valid, 0);
  EXPECT_EQ(invalid, 50);
  // Without fixes the estimate drifts on the accelerometer alone, but stays near for 5 s.
  EXPECT_LT((sim->navigation().p_inertial_m - sim->truth().p_inertial_m).norm(), 5.0);
}

// Thesis step 7: GPS given up, the vehicle navigates on palace's position estimate alone. Fed
// estimates stamped at their exposure and arriving 250 ms late (§3.4), it holds; fed none, it
// drifts on its accelerometer.
double HoverOnVision(bool feed, double* nav_error_m) {
  SimulationOptions o = NoCameraOptions(6);
  o.start_d_m = -12.0;
  o.wind.level = TurbulenceLevel::kLight;
  o.wind.w20_override_mps = 2.25;
  o.accelerometer_noise_sigma_mps2 = 0.05;
  auto sim = MakeSimulation(FlatWorld(), o);
  if (!sim) return 1e9;
  const Eigen::Vector3d hold(0, 0, -12);
  EXPECT_TRUE(sim->RequestWaypoint(1, hold, 0.0, 0).ok());
  EXPECT_FALSE(FlyUntil(sim.get(), 15, [] { return false; }));
  EXPECT_TRUE(sim->SetNavSource(NavSource::kVision).ok());
  sim->SetGpsDenied(true);
  std::deque<std::pair<TimeUs, Eigen::Vector3d>> in_flight;  // (exposure, estimate)
  double sum2 = 0, sum2_nav = 0;
  int n = 0;
  EXPECT_FALSE(FlyUntil(sim.get(), 120, [&] {
    if (feed && sim->t_us() % 100'000 == 0)  // a 10 Hz estimate, 0.2 m of noise-free bias
      in_flight.emplace_back(sim->t_us(), sim->truth().p_inertial_m + Eigen::Vector3d(0.2, 0, 0));
    while (!in_flight.empty() && in_flight.front().first + 250'000 <= sim->t_us()) {
      EXPECT_TRUE(
          sim->SubmitPositionEstimate(in_flight.front().first, in_flight.front().second).ok());
      in_flight.pop_front();
    }
    sum2 += (sim->truth().p_inertial_m - hold).head<2>().squaredNorm();
    sum2_nav += (sim->navigation().p_inertial_m - sim->truth().p_inertial_m).squaredNorm();
    ++n;
    return false;
  }));
  *nav_error_m = std::sqrt(sum2_nav / n);
  return std::sqrt(sum2 / n);
}

TEST(Simulation, AfterTheSwitchItNavigatesOnPositionEstimatesAlone) {
  double nav_fed = 0, nav_blind = 0;
  const double fed = HoverOnVision(true, &nav_fed);
  const double blind = HoverOnVision(false, &nav_blind);
  std::printf(
      "[flight] 120 s hover on vision, GPS denied: horizontal rms %.3f m (navigation error "
      "%.3f m) fed 10 Hz estimates 250 ms late; %.3f m (%.3f m) fed none\n",
      fed, nav_fed, blind, nav_blind);
  EXPECT_LT(fed, 0.6);  // the estimates' 0.2 m bias and the gusts
  EXPECT_LT(nav_fed, 0.4);
  EXPECT_GT(blind, 2 * fed);  // inertial only: it wanders
}

TEST(Simulation, PositionEstimatesAreIgnoredUntilTheSwitch) {
  SimulationOptions o = NoCameraOptions(6);
  o.start_d_m = -12.0;
  auto sim = MakeSimulation(FlatWorld(), o);
  ASSERT_TRUE(sim);
  ASSERT_TRUE(sim->Advance().ok());
  const Eigen::Vector3d before = sim->navigation().p_inertial_m;
  EXPECT_TRUE(sim->SubmitPositionEstimate(sim->t_us(), Eigen::Vector3d(50, 50, -12)).ok());
  EXPECT_EQ(sim->navigation().p_inertial_m, before);
  ASSERT_TRUE(sim->SetNavSource(NavSource::kVision).ok());
  const Status future = sim->SubmitPositionEstimate(sim->t_us() + 1'000'000, before);
  ASSERT_FALSE(future.ok());
  EXPECT_NE(future.error().message.find("future"), std::string::npos);
  EXPECT_EQ(sim->status().rejected_count, 1);
}

}  // namespace
}  // namespace palace::sim
