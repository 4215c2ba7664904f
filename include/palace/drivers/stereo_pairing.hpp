// Left and right frames into stereo pairs by their exposure stamps (host clock, µs).
//
// Each camera's frames arrive in their own order and at their own time; a frame is one of a
// pair when the other camera has a frame within `tolerance_us` of its stamp. The pairer keeps
// at most `depth` frames a side waiting for their partner: the older of two heads that do not
// match has lost its partner (dropped, or never triggered) and leaves unpaired; a frame that
// waits longer than `max_wait_us` (the other camera silent) leaves unpaired too. A frame that
// came incomplete (missing packets, a short buffer) still takes part with its stamp so that
// its partner is not paired with the next frame, but a pair that holds one is refused, never
// emitted. Frames are the caller's: the pairer holds their slot numbers and stamps only, so
// nothing is allocated after Create.
#pragma once

#include <cstdint>
#include <vector>

#include "palace/core/expected.hpp"
#include "palace/core/time.hpp"
#include "palace/drivers/camera_clock.hpp"

namespace palace::drivers {

enum class StereoSide { kLeft = 0, kRight = 1 };

struct StereoPairingOptions {
  TimeUs tolerance_us = 2'000;   // |t_left − t_right| of one pair at most
  TimeUs max_wait_us = 500'000;  // a frame whose partner has not come by then is unpaired
  int depth = 4;                 // frames a side waiting at most (slots the caller keeps)
};

// A frame as the pairer sees it: its stamp, whether it is whole, and the caller's slot.
struct PairingFrame {
  TimeUs t_us = 0;
  bool complete = true;
  int slot = -1;  // the caller's buffer holding the frame
};

struct StereoPair {
  PairingFrame left, right;
  TimeUs skew_us = 0;  // t_right − t_left
};

struct StereoPairingCounts {
  long pairs = 0;               // emitted (both frames complete)
  long refused_incomplete = 0;  // matched, but a frame was incomplete: not emitted
  long unpaired_left = 0, unpaired_right = 0;
  RunningStatsUs abs_skew;  // |skew| of the emitted pairs
};

class StereoPairer {
 public:
  static Expected<StereoPairer> Create(const StereoPairingOptions& options);

  // Adds a frame; pairs it completes go to *pairs (appended), and every slot the pairer lets
  // go of (paired, refused, unpaired, evicted) to *released (appended) unless it is in a pair,
  // whose slots the caller releases after publishing.
  void Add(StereoSide side, const PairingFrame& frame, std::vector<StereoPair>* pairs,
           std::vector<int>* released);
  // Lets go of frames waiting since before now_us − max_wait_us (unpaired, slots released).
  void Expire(TimeUs now_us, std::vector<int>* released);
  // Everything waiting let go (a reconnect: the frames' clock restarts); counted unpaired.
  void Clear(std::vector<int>* released);
  int waiting(StereoSide side) const;
  const StereoPairingCounts& counts() const { return m_counts; }
  const StereoPairingOptions& options() const { return m_options; }

 private:
  explicit StereoPairer(const StereoPairingOptions& options);
  struct Queue {
    std::vector<PairingFrame> ring;
    int head = 0, size = 0;
  };
  void Match(std::vector<StereoPair>* pairs, std::vector<int>* released);
  void PopUnpaired(int side, std::vector<int>* released);
  PairingFrame& Front(int side);
  void Pop(int side);
  StereoPairingOptions m_options;
  Queue m_queue[2];
  StereoPairingCounts m_counts;
};

}  // namespace palace::drivers
