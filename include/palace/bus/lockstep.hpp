// palace_sim's lock-step protocol on LCM (docs/flight_sim.md, "Lock-step protocol").
//
//   client → PALACE_SIM_CLIENT  sim_client_t REGISTER, every 100 ms until a step lists it
//   sim    → (sensor messages of step k, stamped ≤ t_k)
//   sim    → PALACE_SIM_STEP    sim_step_t {seq k, utime t_k, clients}
//   client → (its requests for step k)
//   client → PALACE_SIM_ACK     sim_step_ack_t {step k}
//   sim    applies the requests, flies t_k → t_k+1, and publishes step k + 1
//
// LCM delivers one sender's messages on one provider in order, so a client's requests are in
// before its answer, and a step's sensor messages before the step. Every wait is bounded: a
// client that does not answer within the timeout is an error naming it, never a hang. Both
// ends are callback-driven on the caller's lcm::LCM, so a client and the simulator can share
// one memq:// instance in one thread (the campaigns' fast path) or sit in separate processes.
#pragma once

#include <cstdint>
#include <functional>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"
#include "palace/sim_client_t.hpp"
#include "palace/sim_step_ack_t.hpp"
#include "palace/sim_step_t.hpp"

namespace palace::bus {

inline constexpr const char* kSimClientChannel = "PALACE_SIM_CLIENT";
inline constexpr const char* kSimStepChannel = "PALACE_SIM_STEP";
inline constexpr const char* kSimAckChannel = "PALACE_SIM_ACK";

// Handles LCM messages for up to timeout_ms, or until done(); false on timeout or an LCM error.
bool HandleUntil(lcm::LCM* lcm, const std::function<bool()>& done, int timeout_ms);

class LockstepServer {
 public:
  struct Options {
    bool lockstep = true;                   // false: steps are ticks nobody answers
    TimeUs answer_timeout_us = 10'000'000;  // per step, for all clients together
  };
  static Expected<std::unique_ptr<LockstepServer>> Create(lcm::LCM* lcm, const Options& options);
  ~LockstepServer();

  // Waits until `count` clients have registered, publishing a waiting step (seq −1) every
  // 100 ms so that they learn they are registered. Bounded by timeout_us.
  Status WaitForClients(int count, TimeUs timeout_us);
  // Publishes step `seq` at simulated time t_us; in lock-step, handles messages until every
  // registered client has answered it. Registrations that arrive meanwhile count from the next
  // step; an UNREGISTER releases its client at once.
  Status Step(std::int64_t seq, TimeUs t_us, TimeUs step_us);

  const std::vector<std::string>& clients() const { return m_clients; }

 private:
  LockstepServer(lcm::LCM* lcm, const Options& options) : m_lcm(lcm), m_options(options) {}
  // Raw subscriptions, decoded by msgs::DecodeMessage (LCM's typed ones throw on hostile bytes).
  void OnClient(const lcm::ReceiveBuffer* rbuf, const std::string&);
  void OnAck(const lcm::ReceiveBuffer* rbuf, const std::string&);
  Status Publish(std::int64_t seq, TimeUs t_us, TimeUs step_us);

  lcm::LCM* m_lcm;
  Options m_options;
  std::vector<std::string> m_clients;  // in registration order
  std::set<std::string> m_answered;    // for m_waiting_for
  std::int64_t m_waiting_for = -1;
  std::vector<lcm::Subscription*> m_subscriptions;
};

class LockstepClient {
 public:
  using StepHandler = std::function<void(const palace::sim_step_t& step)>;
  // on_step runs for every step (seq ≥ 0); when this client is listed in it, the answer is
  // published after on_step returns, so whatever on_step publishes precedes it.
  static Expected<std::unique_ptr<LockstepClient>> Create(lcm::LCM* lcm, std::string client_id,
                                                          StepHandler on_step);
  ~LockstepClient();

  // Re-sends REGISTER at most every 100 ms (wall clock) until registered; call it in the
  // handle loop.
  void Poll();
  bool registered() const { return m_registered; }
  // The last step seen (−1: none yet).
  std::int64_t last_step() const { return m_last_step; }
  void Unregister();

 private:
  LockstepClient(lcm::LCM* lcm, std::string client_id, StepHandler on_step)
      : m_lcm(lcm), m_id(std::move(client_id)), m_on_step(std::move(on_step)) {}
  void OnStep(const lcm::ReceiveBuffer* rbuf, const std::string&);  // raw, as the server's
  void Send(std::int8_t action);

  lcm::LCM* m_lcm;
  std::string m_id;
  StepHandler m_on_step;
  bool m_registered = false;
  bool m_left = false;
  std::int64_t m_last_step = -1;
  std::int64_t m_seq = 0, m_ack_seq = 0;
  TimeUs m_last_register_us = -1;
  lcm::Subscription* m_subscription = nullptr;
};

}  // namespace palace::bus
