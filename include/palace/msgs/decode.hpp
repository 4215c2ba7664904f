#pragma once
// Decoding palace's LCM messages from hostile bytes (the network, a log file). Header-only; part
// of palace::msgs.
//
// lcm-gen's C++ decoders (LCM 1.3.1) trust two things on the wire that a hostile sender sets:
//  - a string's length: 0 or negative makes std::string::assign(p, length − 1) throw
//    std::length_error (a 72-byte nav_source_t does it);
//  - a variable-length array's count: the vector is resized to it before the bytes are checked,
//    so a negative count throws std::length_error and a large one allocates up to 2 GiB
//    (stereo_image_pair_t's left_size) or 2³¹ elements (mission_waypoints_t's num_waypoints)
//    before the message is refused.
// Thrown inside an LCM handler, the exception ends the process (std::terminate through
// liblcm's C frames): one bad message stopped palace_mission or palace_sim (test/fuzz found
// both; docs/fuzzing.md). DecodeMessage first walks the wire form of every type that has a
// string or an array, refusing a string length below 1 and any length or count beyond the bytes
// left, and only then decodes with lcm-gen's code: it never throws for hostile bytes and
// allocates no more than the message's size. Every LCM handler in palace decodes through it.
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "palace/camera_control_t.hpp"
#include "palace/mission_status_t.hpp"
#include "palace/mission_waypoints_t.hpp"
#include "palace/nav_source_t.hpp"
#include "palace/sim_client_t.hpp"
#include "palace/sim_step_ack_t.hpp"
#include "palace/sim_step_t.hpp"
#include "palace/stereo_image_pair_t.hpp"
#include "palace/vehicle_status_t.hpp"
#include "palace/waypoint_t.hpp"

namespace palace::msgs {
namespace wire {

// A read-only cursor over LCM's big-endian wire form; a read past the end clears ok().
class Cursor {
 public:
  Cursor(const void* data, std::size_t size)
      : m_data(static_cast<const std::uint8_t*>(data)), m_size(size) {}
  bool ok() const { return m_ok; }
  std::size_t used() const { return m_pos; }
  std::size_t left() const { return m_ok ? m_size - m_pos : 0; }
  void Skip(std::size_t n) {
    if (n > left()) m_ok = false;
    if (m_ok) m_pos += n;
  }
  // A big-endian two's-complement integer of 1, 2, 4 or 8 bytes.
  std::int64_t Int(std::size_t bytes) {
    if (bytes > left()) {
      m_ok = false;
      return 0;
    }
    std::uint64_t u = 0;
    for (std::size_t i = 0; i < bytes; ++i)
      u = (u << 8) | m_data[m_pos + i];
    m_pos += bytes;
    const auto shift = static_cast<unsigned>(64 - 8 * bytes);
    return static_cast<std::int64_t>(u << shift) >> shift;
  }
  // A string: its int32 length, which counts the terminating NUL, then that many bytes.
  void SkipString() {
    const std::int64_t n = Int(4);
    if (n < 1) m_ok = false;
    if (m_ok) Skip(static_cast<std::size_t>(n));
  }
  // An array's count (of count_bytes), which must be 0 … the elements of at least
  // min_element_bytes each that the bytes left can hold.
  std::size_t Count(std::size_t count_bytes, std::size_t min_element_bytes) {
    const std::int64_t n = Int(count_bytes);
    if (n < 0 || static_cast<std::uint64_t>(n) > left() / min_element_bytes) m_ok = false;
    return m_ok ? static_cast<std::size_t>(n) : 0;
  }

 private:
  const std::uint8_t* m_data;
  std::size_t m_size;
  std::size_t m_pos = 0;
  bool m_ok = true;
};

// waypoint_t inside an array: no hash, fixed size.
inline std::size_t WaypointBytes() {
  return static_cast<std::size_t>(palace::waypoint_t{}._getEncodedSizeNoHash());
}

// The types whose wire form has a string or a variable-length array: walked before decoding.
// (test/msgs/decode_test.cpp checks that each walk covers its type's whole encoding, and that
// every other type has neither.)
template <typename T>
inline constexpr bool kWalked =
    std::is_same_v<T, palace::camera_control_t> || std::is_same_v<T, palace::mission_status_t> ||
    std::is_same_v<T, palace::mission_waypoints_t> || std::is_same_v<T, palace::nav_source_t> ||
    std::is_same_v<T, palace::sim_client_t> || std::is_same_v<T, palace::sim_step_ack_t> ||
    std::is_same_v<T, palace::sim_step_t> || std::is_same_v<T, palace::stereo_image_pair_t> ||
    std::is_same_v<T, palace::vehicle_status_t>;

// Walks a T's fields after its 8-byte hash, in the .lcm's order.
template <typename T>
void Walk(Cursor& c) {
  using namespace palace;
  if constexpr (std::is_same_v<T, stereo_image_pair_t>) {
    c.Skip(8 + 8);          // utime, seq
    c.SkipString();         // left_camera_id
    c.SkipString();         // right_camera_id
    c.Skip(4 + 4 + 1);      // width, height, encoding
    c.Skip(c.Count(4, 1));  // left_size, left_data
    c.Skip(c.Count(4, 1));  // right_size, right_data
  } else if constexpr (std::is_same_v<T, sim_step_t>) {
    c.Skip(8 + 8 + 8 + 1);  // utime, seq, step_us, lockstep
    for (std::size_t n = c.Count(2, 4 + 1), i = 0; i < n && c.ok(); ++i)
      c.SkipString();  // clients
  } else if constexpr (std::is_same_v<T, mission_waypoints_t>) {
    c.Skip(8 + 8 + 1);  // utime, seq, mode
    c.Skip(c.Count(4, WaypointBytes()) * WaypointBytes());
    c.Skip(1 + 8 + 32);  // key_id, timestamp_us, signature
  } else if constexpr (std::is_same_v<T, mission_status_t>) {
    c.Skip(8 + 8 + 1 + 4 + 8);  // utime, seq, state, current_waypoint_id, height
    c.SkipString();             // text
    c.Skip(c.Count(4, WaypointBytes()) * WaypointBytes());
  } else if constexpr (std::is_same_v<T, vehicle_status_t>) {
    // utime, seq, mode, nav_source, waypoint_id, waypoint_achieved, touched_down,
    // touchdown_hazard, touchdown_p_inertial_m, touchdown_speed_mps, rejected_count
    c.Skip(8 + 8 + 1 + 1 + 4 + 1 + 1 + 1 + 3 * 8 + 8 + 8);
    c.SkipString();  // last_rejection
  } else if constexpr (std::is_same_v<T, sim_client_t>) {
    c.Skip(8 + 8);   // utime, seq
    c.SkipString();  // client_id
    c.Skip(1);       // action
  } else if constexpr (std::is_same_v<T, sim_step_ack_t>) {
    c.Skip(8 + 8);   // utime, seq
    c.SkipString();  // client_id
    c.Skip(8);       // step
  } else if constexpr (std::is_same_v<T, camera_control_t> || std::is_same_v<T, nav_source_t>) {
    c.Skip(8 + 8 + 1);  // utime, seq, streaming / source
    c.SkipString();     // reason
  }
}

// The bytes a T's walk covers (its hash included), or -1 if the bytes are refused.
template <typename T>
std::int64_t WalkedBytes(const void* data, std::size_t size) {
  Cursor c(data, size);
  c.Skip(8);
  Walk<T>(c);
  return c.ok() ? static_cast<std::int64_t>(c.used()) : -1;
}

}  // namespace wire

// Decodes a T (with its type hash) from the first bytes of data[0, size) into *msg; false when
// they are not one (*msg is then unspecified). *used, when given, is set to the bytes decoded.
// Never throws for hostile bytes and allocates no more than about `size` bytes.
template <typename T>
bool DecodeMessage(const void* data, std::size_t size, T* msg, std::size_t* used = nullptr) {
  if (data == nullptr || size > static_cast<std::size_t>(INT32_MAX)) return false;
  if constexpr (wire::kWalked<T>) {
    wire::Cursor hash(data, size);
    if (hash.Int(8) != T::getHash() || wire::WalkedBytes<T>(data, size) < 0) return false;
  }
  const int n = msg->decode(data, 0, static_cast<int>(size));
  if (n < 0) return false;
  if (used != nullptr) *used = static_cast<std::size_t>(n);
  return true;
}

}  // namespace palace::msgs
