#include "palace/bus/lockstep.hpp"

#include <algorithm>
#include <chrono>

#include "palace/msgs/decode.hpp"

namespace palace::bus {
namespace {

constexpr TimeUs kRegisterPeriodUs = 100'000;

}  // namespace

bool HandleUntil(lcm::LCM* lcm, const std::function<bool()>& done, int timeout_ms) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (!done()) {
    const auto left_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                             end - std::chrono::steady_clock::now())
                             .count();
    if (left_ms <= 0) return false;
    if (lcm->handleTimeout(static_cast<int>(std::min<long long>(left_ms, 100))) < 0) return false;
  }
  return true;
}

Expected<std::unique_ptr<LockstepServer>> LockstepServer::Create(lcm::LCM* lcm,
                                                                 const Options& options) {
  if (lcm == nullptr || !lcm->good())
    return MakeError(ErrorCode::kFailedPrecondition, "lock-step server: LCM is not usable");
  if (!(options.answer_timeout_us > 0))
    return MakeError(ErrorCode::kInvalidArgument, "lock-step server: answer timeout must be > 0");
  std::unique_ptr<LockstepServer> s(new LockstepServer(lcm, options));
  s->m_subscriptions.push_back(
      lcm->subscribe(kSimClientChannel, &LockstepServer::OnClient, s.get()));
  s->m_subscriptions.push_back(lcm->subscribe(kSimAckChannel, &LockstepServer::OnAck, s.get()));
  return s;
}

LockstepServer::~LockstepServer() {
  for (lcm::Subscription* sub : m_subscriptions)
    m_lcm->unsubscribe(sub);
}

void LockstepServer::OnClient(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  palace::sim_client_t m;
  if (!msgs::DecodeMessage(rbuf->data, rbuf->data_size, &m)) return;
  const palace::sim_client_t* msg = &m;
  const auto it = std::find(m_clients.begin(), m_clients.end(), msg->client_id);
  if (msg->action == palace::sim_client_t::ACTION_REGISTER) {
    if (it == m_clients.end() && !msg->client_id.empty()) m_clients.push_back(msg->client_id);
  } else if (msg->action == palace::sim_client_t::ACTION_UNREGISTER && it != m_clients.end()) {
    m_clients.erase(it);
  }
}

void LockstepServer::OnAck(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  palace::sim_step_ack_t m;
  if (!msgs::DecodeMessage(rbuf->data, rbuf->data_size, &m)) return;
  const palace::sim_step_ack_t* msg = &m;
  if (msg->step == m_waiting_for) m_answered.insert(msg->client_id);
}

Status LockstepServer::Publish(std::int64_t seq, TimeUs t_us, TimeUs step_us) {
  palace::sim_step_t step;
  step.utime = t_us;
  step.seq = seq;
  step.step_us = step_us;
  step.lockstep = m_options.lockstep;
  step.clients = m_clients;
  step.num_clients = static_cast<std::int16_t>(m_clients.size());
  if (m_lcm->publish(kSimStepChannel, &step) != 0)
    return MakeError(ErrorCode::kIoError,
                     "lock-step server: publishing step " + std::to_string(seq) + " failed");
  return Status::Ok();
}

Status LockstepServer::WaitForClients(int count, TimeUs timeout_us) {
  const TimeUs end = MonotonicNowUs() + timeout_us;
  while (static_cast<int>(m_clients.size()) < count) {
    if (MonotonicNowUs() >= end) {
      std::string have;
      for (const auto& c : m_clients)
        have += " " + c;
      return MakeError(ErrorCode::kTimeout,
                       "lock-step: " + std::to_string(m_clients.size()) + " of " +
                           std::to_string(count) + " clients registered in " +
                           std::to_string(timeout_us / 1000) +
                           " ms (have:" + (have.empty() ? std::string(" none") : have) + ")");
    }
    PALACE_RETURN_IF_ERROR(Publish(-1, 0, 0));
    const TimeUs tick_end = MonotonicNowUs() + kRegisterPeriodUs;
    while (MonotonicNowUs() < tick_end) {
      if (m_lcm->handleTimeout(static_cast<int>((tick_end - MonotonicNowUs()) / 1000) + 1) < 0)
        return MakeError(ErrorCode::kIoError, "lock-step: LCM handle failed");
    }
  }
  // Tell them (a waiting step that lists everyone) before the first real step.
  return Publish(-1, 0, 0);
}

Status LockstepServer::Step(std::int64_t seq, TimeUs t_us, TimeUs step_us) {
  m_waiting_for = seq;
  m_answered.clear();
  PALACE_RETURN_IF_ERROR(Publish(seq, t_us, step_us));
  if (!m_options.lockstep) return Status::Ok();
  // Those listed in this step must answer it (a client that registers meanwhile joins at the
  // next step; one that unregisters is released).
  const std::vector<std::string> expected = m_clients;
  auto all_answered = [&] {
    for (const auto& c : expected)
      if (!m_answered.count(c) &&
          std::find(m_clients.begin(), m_clients.end(), c) != m_clients.end())
        return false;
    return true;
  };
  const int timeout_ms = static_cast<int>(m_options.answer_timeout_us / 1000);
  if (!HandleUntil(m_lcm, all_answered, timeout_ms)) {
    std::string missing;
    for (const auto& c : expected)
      if (!m_answered.count(c)) missing += " " + c;
    return MakeError(ErrorCode::kTimeout, "lock-step: step " + std::to_string(seq) +
                                              " not answered within " + std::to_string(timeout_ms) +
                                              " ms by:" + missing);
  }
  return Status::Ok();
}

Expected<std::unique_ptr<LockstepClient>> LockstepClient::Create(lcm::LCM* lcm,
                                                                 std::string client_id,
                                                                 StepHandler on_step) {
  if (lcm == nullptr || !lcm->good())
    return MakeError(ErrorCode::kFailedPrecondition, "lock-step client: LCM is not usable");
  if (client_id.empty() || client_id.size() > 64)
    return MakeError(ErrorCode::kInvalidArgument,
                     "lock-step client: the id must be 1 to 64 characters");
  std::unique_ptr<LockstepClient> c(
      new LockstepClient(lcm, std::move(client_id), std::move(on_step)));
  c->m_subscription = lcm->subscribe(kSimStepChannel, &LockstepClient::OnStep, c.get());
  c->Poll();
  return c;
}

LockstepClient::~LockstepClient() {
  if (m_registered) Unregister();
  m_lcm->unsubscribe(m_subscription);
}

void LockstepClient::Send(std::int8_t action) {
  palace::sim_client_t msg;
  msg.utime = MonotonicNowUs();
  msg.seq = m_seq++;
  msg.client_id = m_id;
  msg.action = action;
  m_lcm->publish(kSimClientChannel, &msg);
}

void LockstepClient::Poll() {
  if (m_registered || m_left) return;
  const TimeUs now = MonotonicNowUs();
  if (m_last_register_us >= 0 && now - m_last_register_us < kRegisterPeriodUs) return;
  m_last_register_us = now;
  Send(palace::sim_client_t::ACTION_REGISTER);
}

void LockstepClient::Unregister() {
  if (m_left) return;
  m_left = true;
  m_registered = false;
  Send(palace::sim_client_t::ACTION_UNREGISTER);
}

void LockstepClient::OnStep(const lcm::ReceiveBuffer* rbuf, const std::string&) {
  palace::sim_step_t m;
  if (!msgs::DecodeMessage(rbuf->data, rbuf->data_size, &m)) return;
  const palace::sim_step_t* msg = &m;
  const bool listed =
      std::find(msg->clients.begin(), msg->clients.end(), m_id) != msg->clients.end();
  if (listed && !m_left) m_registered = true;
  if (msg->seq < 0) return;  // waiting for clients
  m_last_step = msg->seq;
  if (m_on_step) m_on_step(*msg);
  if (!msg->lockstep || !listed || m_left) return;
  palace::sim_step_ack_t ack;
  ack.utime = msg->utime;
  ack.seq = m_ack_seq++;
  ack.client_id = m_id;
  ack.step = msg->seq;
  m_lcm->publish(kSimAckChannel, &ack);
}

}  // namespace palace::bus
