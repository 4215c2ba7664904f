// Signed operator messages (docs/mission.md, "Commands and signing"; MAVLink 2 signing is the
// model): the ground station signs mission_command_t, mission_waypoints_t and autonomy_level_t
// with HMAC-SHA256 under a shared key; the mission manager accepts one only if the key is
// known, the signature matches, its timestamp is after the last one it accepted with that key
// (replay) and, when it has a clock, near the receiver's time (stale).
//
// The signature covers a canonical serialisation of the message's other fields (CanonicalBytes:
// a type tag, then each field big-endian in the .lcm's order), never LCM's encoding, so that
// any implementation can compute it from the documented byte order.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "palace/autonomy_level_t.hpp"
#include "palace/core/expected.hpp"
#include "palace/heading_fuzzy_t.hpp"
#include "palace/mission_command_t.hpp"
#include "palace/mission_waypoints_t.hpp"

namespace palace::mission {

using Signature = std::array<std::uint8_t, 32>;

// HMAC-SHA256 (RFC 2104 with FIPS 180-4's SHA-256), by OpenSSL's libcrypto. Any key length.
Signature HmacSha256(std::span<const std::uint8_t> key, std::span<const std::uint8_t> data);

inline constexpr std::size_t kMinKeyBytes = 32;

struct CommandKey {
  std::int8_t id = 0;                // key_id in the messages
  std::vector<std::uint8_t> secret;  // at least kMinKeyBytes
  std::string source;                // where it came from (the file), for messages
};

// A key file: at least 32 random bytes, raw, or as hex digits (whitespace around them allowed).
// Refused, with an error naming the file: unreadable, not a regular file, accessible by other
// users (mode & 007: chmod 600), empty, or shorter than 32 bytes.
Expected<CommandKey> LoadKey(const std::string& path, std::int8_t id = 0);
// A new key file: 32 bytes from OpenSSL's RAND_bytes as 64 hex digits, mode 0600. Refuses to
// overwrite an existing file.
Status WriteNewKey(const std::string& path);

// The bytes the signature covers (docs/mission.md has the layout): the ASCII tag
// "palace/<type>/1" and a 0 byte, then every field but `signature` in the .lcm's order,
// integers big-endian two's complement, doubles as their IEEE-754 bits big-endian, a waypoint
// list as its int32 count then each waypoint_t's fields.
std::vector<std::uint8_t> CanonicalBytes(const palace::mission_command_t& m);
std::vector<std::uint8_t> CanonicalBytes(const palace::mission_waypoints_t& m);
std::vector<std::uint8_t> CanonicalBytes(const palace::autonomy_level_t& m);
std::vector<std::uint8_t> CanonicalBytes(const palace::heading_fuzzy_t& m);

// Sets key_id to key.id and signature to the HMAC of the canonical bytes; timestamp_us is the
// caller's (CommandSigner stamps it).
void SignCommand(const CommandKey& key, palace::mission_command_t* m);
void SignCommand(const CommandKey& key, palace::mission_waypoints_t* m);
void SignCommand(const CommandKey& key, palace::autonomy_level_t* m);
void SignCommand(const CommandKey& key, palace::heading_fuzzy_t* m);

// µs since the Unix epoch (the system clock): the timestamps' clock.
std::int64_t WallClockUs();

// Stamps and signs: each timestamp_us is the clock's time, or the last one + 1 µs if the clock
// has not moved on, so that they strictly increase.
class CommandSigner {
 public:
  explicit CommandSigner(CommandKey key, std::function<std::int64_t()> clock = WallClockUs)
      : m_key(std::move(key)), m_clock(std::move(clock)) {}
  template <typename Message>
  void Sign(Message* m) {
    m->timestamp_us = NextTimestamp();
    SignCommand(m_key, m);
  }
  const CommandKey& key() const { return m_key; }

 private:
  std::int64_t NextTimestamp();
  CommandKey m_key;
  std::function<std::int64_t()> m_clock;
  std::int64_t m_last = 0;
};

struct VerifierOptions {
  // The receiver's clock, µs since the Unix epoch (WallClockUs on a vehicle). Empty: no
  // staleness check, replay only (a restarted receiver then accepts an old message once).
  std::function<std::int64_t()> clock;
  double max_skew_s = 30;  // a timestamp further than this from the clock is stale
};

// Accepts a message or says why not: the error's message starts with "unsigned:",
// "unknown key:", "forged:", "replayed:", "stale:" or "malformed:". Only an accepted message
// moves the key's last timestamp on.
class CommandVerifier {
 public:
  explicit CommandVerifier(VerifierOptions options = {}) : m_options(std::move(options)) {}
  Status AddKey(CommandKey key);  // refuses a second key with the same id, or a short one
  Status Verify(const palace::mission_command_t& m);
  Status Verify(const palace::mission_waypoints_t& m);
  Status Verify(const palace::autonomy_level_t& m);
  Status Verify(const palace::heading_fuzzy_t& m);

 private:
  Status Check(std::int8_t key_id, std::int64_t timestamp_us,
               const std::vector<std::uint8_t>& canonical, const std::uint8_t* signature);
  VerifierOptions m_options;
  std::map<std::int8_t, CommandKey> m_keys;
  std::map<std::int8_t, std::int64_t> m_last_us;
};

// The verifier a vehicle runs (palace_mission --key FILE): the key file's key as `key_id`, the
// wall clock, stale past max_skew_s. For MissionNodeOptions::verifier.
Expected<std::shared_ptr<CommandVerifier>> VerifierForKeyFile(const std::string& path,
                                                              std::int8_t key_id = 0,
                                                              double max_skew_s = 30);

}  // namespace palace::mission
