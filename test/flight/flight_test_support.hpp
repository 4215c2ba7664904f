// Helpers for the flight tests: a Simulation without cameras, flown until a condition
// (the flat world is the vehicle tests' FlatWorld()).
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>

#include "palace/sim/simulation.hpp"
#include "vehicle/closed_loop.hpp"  // FlatWorld()

namespace palace::sim::testing {

inline SimulationOptions NoCameraOptions(std::uint32_t seed) {
  SimulationOptions o;
  o.seed = seed;
  o.camera_rate_hz = 0;
  return o;
}

inline std::unique_ptr<Simulation> MakeSimulation(const World& world,
                                                  const SimulationOptions& options) {
  auto sim = Simulation::Create(world, options);
  EXPECT_TRUE(sim) << (sim ? "" : sim.error().message);
  return sim ? std::move(*sim) : nullptr;
}

// Advances until done() or max_s of simulated time; false on timeout or error.
inline bool FlyUntil(Simulation* sim, double max_s, const std::function<bool()>& done) {
  const TimeUs end = sim->t_us() + SecondsToUs(max_s);
  while (!done()) {
    if (sim->t_us() >= end) return false;
    const Status st = sim->Advance();
    EXPECT_TRUE(st.ok()) << (st.ok() ? std::string() : st.error().message);
    if (!st.ok()) return false;
  }
  return true;
}

}  // namespace palace::sim::testing
