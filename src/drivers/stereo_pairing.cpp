#include "palace/drivers/stereo_pairing.hpp"

#include <cstdlib>
#include <string>

namespace palace::drivers {

Expected<StereoPairer> StereoPairer::Create(const StereoPairingOptions& options) {
  if (options.tolerance_us < 0)
    return MakeError(ErrorCode::kInvalidArgument, "pairing tolerance_us must be ≥ 0");
  if (options.max_wait_us <= 0)
    return MakeError(ErrorCode::kInvalidArgument, "pairing max_wait_us must be positive");
  if (options.depth < 1 || options.depth > 1024)
    return MakeError(ErrorCode::kInvalidArgument,
                     "pairing depth must be 1 .. 1024, got " + std::to_string(options.depth));
  return StereoPairer(options);
}

StereoPairer::StereoPairer(const StereoPairingOptions& options) : m_options(options) {
  for (Queue& q : m_queue)
    q.ring.resize(static_cast<std::size_t>(options.depth));
}

PairingFrame& StereoPairer::Front(int side) {
  Queue& q = m_queue[side];
  return q.ring[static_cast<std::size_t>(q.head)];
}

void StereoPairer::Pop(int side) {
  Queue& q = m_queue[side];
  q.head = (q.head + 1) % m_options.depth;
  --q.size;
}

void StereoPairer::PopUnpaired(int side, std::vector<int>* released) {
  released->push_back(Front(side).slot);
  Pop(side);
  ++(side == 0 ? m_counts.unpaired_left : m_counts.unpaired_right);
}

int StereoPairer::waiting(StereoSide side) const {
  return m_queue[static_cast<int>(side)].size;
}

void StereoPairer::Add(StereoSide side, const PairingFrame& frame, std::vector<StereoPair>* pairs,
                       std::vector<int>* released) {
  const int s = static_cast<int>(side);
  Queue& q = m_queue[s];
  if (q.size == m_options.depth) PopUnpaired(s, released);  // the oldest waited too long
  q.ring[static_cast<std::size_t>((q.head + q.size) % m_options.depth)] = frame;
  ++q.size;
  Match(pairs, released);
}

void StereoPairer::Match(std::vector<StereoPair>* pairs, std::vector<int>* released) {
  while (m_queue[0].size > 0 && m_queue[1].size > 0) {
    const PairingFrame l = Front(0);
    const PairingFrame r = Front(1);
    const TimeUs skew_us = r.t_us - l.t_us;
    if (std::llabs(skew_us) > m_options.tolerance_us) {
      // The older head's partner would have come before the other side's head: it is lost.
      PopUnpaired(skew_us > 0 ? 0 : 1, released);
      continue;
    }
    Pop(0);
    Pop(1);
    if (!l.complete || !r.complete) {
      ++m_counts.refused_incomplete;
      released->push_back(l.slot);
      released->push_back(r.slot);
      continue;
    }
    ++m_counts.pairs;
    m_counts.abs_skew.Add(static_cast<double>(std::llabs(skew_us)));
    pairs->push_back({l, r, skew_us});
  }
}

void StereoPairer::Expire(TimeUs now_us, std::vector<int>* released) {
  for (int s = 0; s < 2; ++s)
    while (m_queue[s].size > 0 && Front(s).t_us < now_us - m_options.max_wait_us)
      PopUnpaired(s, released);
}

void StereoPairer::Clear(std::vector<int>* released) {
  for (int s = 0; s < 2; ++s)
    while (m_queue[s].size > 0)
      PopUnpaired(s, released);
}

}  // namespace palace::drivers
