#include "message_types.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>
#include <exception>
#include <type_traits>

#include "palace/autonomy_level_t.hpp"
#include "palace/camera_control_t.hpp"
#include "palace/dynamic_state_t.hpp"
#include "palace/gps_fix_t.hpp"
#include "palace/heading_fuzzy_t.hpp"
#include "palace/landing_request_t.hpp"
#include "palace/laser_range_t.hpp"
#include "palace/mission_command_t.hpp"
#include "palace/mission_status_t.hpp"
#include "palace/mission_waypoints_t.hpp"
#include "palace/nav_source_t.hpp"
#include "palace/position_estimate_t.hpp"
#include "palace/sim_client_t.hpp"
#include "palace/sim_step_ack_t.hpp"
#include "palace/sim_step_t.hpp"
#include "palace/skid_switches_t.hpp"
#include "palace/slad_result_t.hpp"
#include "palace/sonar_range_t.hpp"
#include "palace/stereo_image_pair_t.hpp"
#include "palace/tracker_status_t.hpp"
#include "palace/vehicle_command_t.hpp"
#include "palace/vehicle_heading_t.hpp"
#include "palace/vehicle_status_t.hpp"
#include "palace/vehicle_waypoint_t.hpp"
#include "palace/waypoint_achieved_t.hpp"
#include "palace/waypoint_t.hpp"

// PALACE_LOG_FOR_EACH(m, a, b, c) is m(a) m(b) m(c): __VA_OPT__ recursion, each
// PALACE_LOG_EXPAND level rescanning the list (4^4 = 256 rescans, far more than any type's
// fields).
#define PALACE_LOG_PARENS ()
#define PALACE_LOG_EXPAND(...) \
  PALACE_LOG_EXPAND3(PALACE_LOG_EXPAND3(PALACE_LOG_EXPAND3(PALACE_LOG_EXPAND3(__VA_ARGS__))))
#define PALACE_LOG_EXPAND3(...) \
  PALACE_LOG_EXPAND2(PALACE_LOG_EXPAND2(PALACE_LOG_EXPAND2(PALACE_LOG_EXPAND2(__VA_ARGS__))))
#define PALACE_LOG_EXPAND2(...) \
  PALACE_LOG_EXPAND1(PALACE_LOG_EXPAND1(PALACE_LOG_EXPAND1(PALACE_LOG_EXPAND1(__VA_ARGS__))))
#define PALACE_LOG_EXPAND1(...) __VA_ARGS__
#define PALACE_LOG_FOR_EACH(macro, ...) \
  __VA_OPT__(PALACE_LOG_EXPAND(PALACE_LOG_FOR_EACH_HELPER(macro, __VA_ARGS__)))
#define PALACE_LOG_FOR_EACH_HELPER(macro, a1, ...) \
  macro(a1) __VA_OPT__(PALACE_LOG_FOR_EACH_AGAIN PALACE_LOG_PARENS(macro, __VA_ARGS__))
#define PALACE_LOG_FOR_EACH_AGAIN() PALACE_LOG_FOR_EACH_HELPER

// A type's fields, in its .lcm's order: VisitFields(m, v) calls v("name", m.name) for each.
// (A variable-length array must follow its length field: MessageWalker reads the length from
// the integer just before it; the palace_log test checks every .lcm keeps to that.)
#define PALACE_LOG_FIELD(name) v(#name, m.name);
#define PALACE_LOG_TYPE(type, ...)                     \
  template <class V>                                   \
  void VisitFields(const palace::type& m, V& v) {      \
    PALACE_LOG_FOR_EACH(PALACE_LOG_FIELD, __VA_ARGS__) \
  }

namespace palace::tools::log {
namespace {

// Adding a type: its header above, a line here, and a line in MessageTypes().
PALACE_LOG_TYPE(autonomy_level_t, utime, seq, level, approval_timeout_s, key_id, timestamp_us,
                signature)
PALACE_LOG_TYPE(camera_control_t, utime, seq, streaming, reason)
PALACE_LOG_TYPE(dynamic_state_t, utime, seq, p_inertial_m, v_inertial_mps, roll_rad, pitch_rad,
                yaw_rad, omega_body_radps)
PALACE_LOG_TYPE(gps_fix_t, utime, seq, valid, fix_type, latitude_rad, longitude_rad, altitude_m,
                p_inertial_m, v_inertial_mps, sigma_horizontal_m, sigma_vertical_m, num_satellites)
PALACE_LOG_TYPE(heading_fuzzy_t, utime, seq, wind_from_rad, wind_speed_mps, turbulence,
                sun_azimuth_rad, sun_elevation_rad, weight_wind, weight_turbulence, weight_sun,
                has_result, best_heading_rad, key_id, timestamp_us, signature)
PALACE_LOG_TYPE(landing_request_t, utime, seq, request, p_inertial_m, search_radius_m)
PALACE_LOG_TYPE(laser_range_t, utime, seq, valid, range_m, intensity)
PALACE_LOG_TYPE(mission_command_t, utime, seq, command, key_id, timestamp_us, signature)
PALACE_LOG_TYPE(mission_status_t, utime, seq, state, current_waypoint_id, height_above_ground_m,
                text, num_waypoints, waypoints)
PALACE_LOG_TYPE(mission_waypoints_t, utime, seq, mode, num_waypoints, waypoints, key_id,
                timestamp_us, signature)
PALACE_LOG_TYPE(nav_source_t, utime, seq, source, reason)
PALACE_LOG_TYPE(position_estimate_t, utime, seq, p_inertial_m, sigma_inertial_m, source)
PALACE_LOG_TYPE(sim_client_t, utime, seq, client_id, action)
PALACE_LOG_TYPE(sim_step_ack_t, utime, seq, client_id, step)
PALACE_LOG_TYPE(sim_step_t, utime, seq, step_us, lockstep, num_clients, clients)
PALACE_LOG_TYPE(skid_switches_t, utime, seq, contact)
PALACE_LOG_TYPE(slad_result_t, utime, seq, image_seq, found, p_inertial_m, site_radius_m, cost,
                pixel_left_px, processing_s)
PALACE_LOG_TYPE(sonar_range_t, utime, seq, valid, range_m)
PALACE_LOG_TYPE(stereo_image_pair_t, utime, seq, left_camera_id, right_camera_id, width, height,
                encoding, left_size, left_data, right_size, right_data)
PALACE_LOG_TYPE(tracker_status_t, utime, seq, image_seq, state, pixel_px, correlation, num_features,
                processing_s)
PALACE_LOG_TYPE(vehicle_command_t, utime, seq, command, p_inertial_m, yaw_rad)
PALACE_LOG_TYPE(vehicle_heading_t, utime, seq, yaw_rad, yaw_rate_max_radps)
PALACE_LOG_TYPE(vehicle_status_t, utime, seq, mode, nav_source, waypoint_id, waypoint_achieved,
                touched_down, touchdown_hazard, touchdown_p_inertial_m, touchdown_speed_mps,
                rejected_count, last_rejection)
PALACE_LOG_TYPE(vehicle_waypoint_t, utime, seq, waypoint_id, p_inertial_m, speed_mps, yaw_rad)
PALACE_LOG_TYPE(waypoint_achieved_t, utime, seq, waypoint_id, p_inertial_m)
PALACE_LOG_TYPE(waypoint_t, id, p_inertial_m, yaw_rad, speed_mps, hover_s, action)

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

// The top-level field names.
struct FieldNames {
  template <class T>
  void operator()(const char* name, const T&) {
    names.emplace_back(name);
  }
  std::vector<std::string> names;
};

// Walks a message's encoded bytes by its type's fields (the fields' values unused), checking
// each length against the bytes left: what LCM's decode then reads is known to be there.
class MessageWalker {
 public:
  MessageWalker(const std::uint8_t* data, std::size_t size) : m_data(data), m_size(size) {}
  template <class T>
  void operator()(const char* name, const T& value) {
    Field(name, value);
  }
  std::size_t pos() const { return m_pos; }
  const std::string& error() const { return m_error; }

 private:
  bool Need(const std::string& name, std::uint64_t bytes) {
    if (!m_error.empty()) return false;
    if (bytes <= m_size - m_pos) return true;
    m_error = "cut short in '" + name + "' (it needs " + std::to_string(bytes) + " bytes, " +
              std::to_string(m_size - m_pos) + " are left)";
    return false;
  }
  std::int64_t ReadInteger(std::size_t bytes) {
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < bytes; ++i)
      v = (v << 8) | m_data[m_pos + i];
    m_pos += bytes;
    const int unused_bits = static_cast<int>(64 - 8 * bytes);  // sign-extend
    return unused_bits == 0 ? static_cast<std::int64_t>(v)
                            : static_cast<std::int64_t>(v << unused_bits) >> unused_bits;
  }
  template <class T>
  void Field(const std::string& name, const T& value) {
    if (!m_error.empty()) return;
    if constexpr (std::is_arithmetic_v<T>) {
      if (!Need(name, sizeof(T))) return;
      if constexpr (std::is_integral_v<T>) {
        m_last_integer = ReadInteger(sizeof(T));
      } else {
        m_pos += sizeof(T);
      }
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!Need(name, 4)) return;
      const std::int64_t length = ReadInteger(4);  // with its terminating NUL
      if (length < 1)
        m_error = "'" + name + "' has an impossible string length " + std::to_string(length);
      else if (Need(name, static_cast<std::uint64_t>(length)))
        m_pos += static_cast<std::size_t>(length);
    } else if constexpr (std::is_array_v<T>) {
      for (std::size_t i = 0; i < std::extent_v<T>; ++i)
        Field(name, value[i]);
    } else if constexpr (IsVector<T>::value) {
      const std::int64_t count = m_last_integer;
      // Every element takes at least a byte: a longer count is a lie, refused before LCM's
      // decode would allocate it.
      if (count < 0 || static_cast<std::uint64_t>(count) > m_size - m_pos) {
        m_error = "'" + name + "' claims " + std::to_string(count) + " elements in " +
                  std::to_string(m_size - m_pos) + " bytes";
        return;
      }
      using E = typename T::value_type;
      if constexpr (std::is_arithmetic_v<E>) {  // image data: one check, not one a byte
        if (Need(name, static_cast<std::uint64_t>(count) * sizeof(E)))
          m_pos += static_cast<std::size_t>(count) * sizeof(E);
      } else {
        const E element{};
        for (std::int64_t i = 0; i < count && m_error.empty(); ++i)
          Field(name, element);
      }
    } else {
      VisitFields(value, *this);
    }
  }
  const std::uint8_t* m_data;
  std::size_t m_size, m_pos = 0;
  std::int64_t m_last_integer = 0;
  std::string m_error;
};

template <class T>
std::string Number(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    std::array<char, 64> text{};
    const auto end = std::to_chars(text.data(), text.data() + text.size(), v).ptr;
    return std::string(text.data(), end);
  } else {
    return std::to_string(static_cast<long long>(v));
  }
}

// Flattens a decoded message into cells: arrays as name_0, name_1, ..., nested messages as
// name_field, byte arrays as their length (name_bytes).
class Flattener {
 public:
  Flattener(const ArrayShape* pad_to, ArrayShape* seen) : m_pad_to(pad_to), m_seen(seen) {}
  template <class T>
  void operator()(const char* name, const T& value) {
    Field(name, value);
  }
  void set_blank(bool blank) { m_blank = blank; }
  Row row;

 private:
  void Put(const std::string& name, std::string value) {
    row.push_back({m_prefix + name, m_blank ? std::string() : std::move(value)});
  }
  template <class T>
  void Field(const std::string& name, const T& value) {
    if constexpr (std::is_arithmetic_v<T>) {
      Put(name, Number(value));
    } else if constexpr (std::is_same_v<T, std::string>) {
      Put(name, CsvField(value));
    } else if constexpr (std::is_array_v<T>) {
      if constexpr (std::is_same_v<std::remove_extent_t<T>, std::uint8_t>) {
        Put(name + "_bytes", std::to_string(std::extent_v<T>));
      } else {
        for (std::size_t i = 0; i < std::extent_v<T>; ++i)
          Field(name + "_" + std::to_string(i), value[i]);
      }
    } else if constexpr (IsVector<T>::value) {
      if constexpr (std::is_same_v<typename T::value_type, std::uint8_t>) {
        Put(name + "_bytes", std::to_string(value.size()));
      } else {
        Elements(name, value);
      }
    } else {
      const std::string outer = m_prefix;
      m_prefix += name + "_";
      VisitFields(value, *this);
      m_prefix = outer;
    }
  }
  // A variable-length array's elements, then blank ones up to the channel's longest.
  template <class E>
  void Elements(const std::string& name, const std::vector<E>& elements) {
    const std::string path = m_prefix + name;
    std::size_t n = elements.size();
    if (m_seen) (*m_seen)[path] = std::max((*m_seen)[path], n);
    if (m_pad_to)
      if (const auto it = m_pad_to->find(path); it != m_pad_to->end()) n = std::max(n, it->second);
    const bool outer_blank = m_blank;
    const E blank{};
    for (std::size_t i = 0; i < n; ++i) {
      m_blank = outer_blank || i >= elements.size();
      Field(name + "_" + std::to_string(i), i < elements.size() ? elements[i] : blank);
    }
    m_blank = outer_blank;
  }
  const ArrayShape* m_pad_to;
  ArrayShape* m_seen;
  std::string m_prefix;
  bool m_blank = false;
};

template <class T>
Status Decode(const std::uint8_t* data, std::size_t size, T* out) {
  if (size < 8) return MakeError(ErrorCode::kParseError, "shorter than a fingerprint");
  MessageWalker walker(data + 8, size - 8);
  VisitFields(T{}, walker);
  if (!walker.error().empty()) return MakeError(ErrorCode::kParseError, walker.error());
  if (walker.pos() != size - 8)
    return MakeError(ErrorCode::kParseError,
                     std::to_string(size - 8 - walker.pos()) + " bytes after the message");
  try {  // the walk bounds what decode allocates; this is for what it cannot foresee
    if (out->decode(data, 0, static_cast<int>(size)) != static_cast<int>(size))
      return MakeError(ErrorCode::kParseError, "LCM's decode refused it");
  } catch (const std::exception& e) {
    return MakeError(ErrorCode::kParseError, std::string("LCM's decode failed: ") + e.what());
  }
  return Status::Ok();
}

template <class T>
Expected<Row> FlattenMessage(const std::uint8_t* data, std::size_t size, const ArrayShape* pad_to,
                             ArrayShape* seen) {
  T m{};
  if (Status st = Decode(data, size, &m); !st) return st.error();
  Flattener f(pad_to, seen);
  VisitFields(m, f);
  return std::move(f.row);
}

template <class T>
Row BlankMessage(const ArrayShape& pad_to) {
  Flattener f(&pad_to, nullptr);
  f.set_blank(true);
  VisitFields(T{}, f);
  return std::move(f.row);
}

template <class T>
MessageType Entry() {
  FieldNames names;
  VisitFields(T{}, names);
  return {T::getTypeName(), T::getHash(), std::move(names.names), &FlattenMessage<T>,
          &BlankMessage<T>};
}

}  // namespace

const std::vector<MessageType>& MessageTypes() {
  static const std::vector<MessageType> types = {
      Entry<palace::autonomy_level_t>(),    Entry<palace::camera_control_t>(),
      Entry<palace::dynamic_state_t>(),     Entry<palace::gps_fix_t>(),
      Entry<palace::heading_fuzzy_t>(),     Entry<palace::landing_request_t>(),
      Entry<palace::laser_range_t>(),       Entry<palace::mission_command_t>(),
      Entry<palace::mission_status_t>(),    Entry<palace::mission_waypoints_t>(),
      Entry<palace::nav_source_t>(),        Entry<palace::position_estimate_t>(),
      Entry<palace::sim_client_t>(),        Entry<palace::sim_step_ack_t>(),
      Entry<palace::sim_step_t>(),          Entry<palace::skid_switches_t>(),
      Entry<palace::slad_result_t>(),       Entry<palace::sonar_range_t>(),
      Entry<palace::stereo_image_pair_t>(), Entry<palace::tracker_status_t>(),
      Entry<palace::vehicle_command_t>(),   Entry<palace::vehicle_heading_t>(),
      Entry<palace::vehicle_status_t>(),    Entry<palace::vehicle_waypoint_t>(),
      Entry<palace::waypoint_achieved_t>(), Entry<palace::waypoint_t>(),
  };
  return types;
}

const MessageType* FindMessageType(std::int64_t fingerprint) {
  for (const MessageType& t : MessageTypes())
    if (t.fingerprint == fingerprint) return &t;
  return nullptr;
}

std::optional<std::int64_t> Fingerprint(const std::vector<std::uint8_t>& data) {
  if (data.size() < 8) return std::nullopt;
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i)
    v = (v << 8) | data[static_cast<std::size_t>(i)];
  return static_cast<std::int64_t>(v);
}

std::string FingerprintHex(std::int64_t fingerprint) {
  char text[24];
  std::snprintf(text, sizeof text, "0x%016llx",
                static_cast<unsigned long long>(static_cast<std::uint64_t>(fingerprint)));
  return text;
}

Status DecodeStereoPairMessage(const std::vector<std::uint8_t>& data,
                               palace::stereo_image_pair_t* out) {
  return Decode(data.data(), data.size(), out);
}

std::string CsvField(std::string_view text) {
  const bool quote = text.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  if (!quote) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace palace::tools::log
