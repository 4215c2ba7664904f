// palace_sim on the bus: a Simulation's deliveries published as palace's LCM messages, the
// vehicle's requests taken from it, and steps paced in real time or in lock-step
// (palace/bus/lockstep.hpp). Channels and types are docs/messages.md's.
#pragma once

#include <cstdint>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>
#include <vector>

#include "palace/bus/image_codec.hpp"
#include "palace/bus/lockstep.hpp"
#include "palace/core/expected.hpp"
#include "palace/sim/simulation.hpp"
#include "palace/stereo_image_pair_t.hpp"

namespace palace::sim_bus {

enum class Pacing { kLockstep, kRealtime };

struct SimBusOptions {
  Pacing pacing = Pacing::kLockstep;
  TimeUs answer_timeout_us = 10'000'000;  // lock-step: per step
  bus::ImageEncoding image_encoding = bus::ImageEncoding::kGray8;
  int jpeg_quality = 90;
  double status_rate_hz = 10;  // vehicle_status_t, and on every change
};

// Per-step wall time spent on the bus (publishing, waiting for answers), for the benchmark.
struct BusTiming {
  double publish_us = 0, wait_us = 0;
};

class SimBus {
 public:
  static Expected<std::unique_ptr<SimBus>> Create(lcm::LCM* lcm, sim::Simulation* sim,
                                                  const SimBusOptions& options);
  ~SimBus();

  bus::LockstepServer& server() { return *m_server; }
  // One step: publish what the simulation delivered at t_k and the step itself; in lock-step
  // wait for every client's answer (real time: take what has arrived); apply the requests in
  // the order received; fly to t_k+1.
  Status RunStep();
  const BusTiming& timing() const { return m_timing; }
  std::int64_t published_frames() const { return m_seq_images; }

 private:
  SimBus(lcm::LCM* lcm, sim::Simulation* sim, const SimBusOptions& options)
      : m_lcm(lcm), m_sim(sim), m_options(options) {}
  Status Publish();
  void PublishStatus(bool force);
  void OnRequest(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void ApplyRequests();
  void Refused(const std::string& channel, const Status& st);

  lcm::LCM* m_lcm;
  sim::Simulation* m_sim;
  SimBusOptions m_options;
  std::unique_ptr<bus::LockstepServer> m_server;
  std::vector<lcm::Subscription*> m_subscriptions;

  struct Pending {
    std::string channel;
    std::vector<std::uint8_t> bytes;
  };
  std::vector<Pending> m_pending;  // requests received during this step, in arrival order

  std::int64_t m_seq_state = 0, m_seq_gps = 0, m_seq_laser = 0, m_seq_sonar = 0, m_seq_skids = 0,
               m_seq_images = 0, m_seq_achieved = 0, m_seq_status = 0;
  std::int64_t m_last_rejected = 0;
  int m_last_mode = -1;
  bool m_last_touchdown = false;
  BusTiming m_timing;
  palace::stereo_image_pair_t m_image_msg;  // reused frame to frame
};

// The channels SimBus subscribes to (vehicle requests) and publishes (sensors, status).
std::vector<std::string> RequestChannels();

}  // namespace palace::sim_bus
