// palace_sim's LCM handlers (palace/sim_bus/sim_bus.hpp) on hostile client messages: a
// simulator without cameras and its bus on memq://. The first byte picks a channel the
// simulator subscribes to (the vehicle requests, then the lock-step registrations and
// acknowledgements), the rest is published on it raw, and one step runs: the requests are
// decoded and applied. The simulator is made once and flies on from input to input (making it
// takes 20 ms, which would hold the fuzzer to 40 inputs a second), and afresh every 1000 steps
// so that its clock and a vehicle sent far away stay within what a flight reaches.
#include <lcm/lcm-cpp.hpp>
#include <memory>

#include "fuzz_support.hpp"
#include "palace/bus/lockstep.hpp"
#include "palace/sim_bus/sim_bus.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace palace;
  if (size < 1) return 0;
  static const std::vector<std::string> channels = [] {
    std::vector<std::string> c = sim_bus::RequestChannels();
    c.emplace_back(bus::kSimClientChannel);
    c.emplace_back(bus::kSimAckChannel);
    return c;
  }();
  struct Bus {
    lcm::LCM lcm{"memq://"};
    std::unique_ptr<sim::Simulation> simulation;
    std::unique_ptr<sim_bus::SimBus> sim_bus;
    int steps = 0;
  };
  static std::unique_ptr<Bus> b;
  if (!b || b->steps == 1000) {
    b.reset();
    b = std::make_unique<Bus>();
    PALACE_FUZZ_CHECK(b->lcm.good());
    sim::World world;
    world.name = "flat";
    sim::SimulationOptions so;
    so.camera_rate_hz = 0;  // no rendering, no GL
    auto simulation = sim::Simulation::Create(world, so);
    PALACE_FUZZ_CHECK(simulation.has_value());
    b->simulation = std::move(*simulation);
    sim_bus::SimBusOptions bo;
    bo.answer_timeout_us = 1000;  // a client the bytes register never answers: 1 ms, not 10 s
    auto created = sim_bus::SimBus::Create(&b->lcm, b->simulation.get(), bo);
    PALACE_FUZZ_CHECK(created.has_value());
    b->sim_bus = std::move(*created);
  }
  lcm::LCM& lcm = b->lcm;
  lcm.publish(channels[data[0] % channels.size()], data + 1, static_cast<unsigned>(size - 1));
  for (int i = 0; i < 16 && lcm.handleTimeout(0) > 0; ++i) {
  }
  (void)b->sim_bus->RunStep();
  ++b->steps;
  return 0;
}
