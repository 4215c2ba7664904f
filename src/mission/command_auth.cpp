#include "palace/mission/command_auth.hpp"

#include <fcntl.h>
#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

namespace palace::mission {
namespace {

class Canonical {
 public:
  explicit Canonical(const char* type) {
    const std::string tag = std::string("palace/") + type + "/1";
    m_bytes.assign(tag.begin(), tag.end());
    m_bytes.push_back(0);
  }
  void I8(std::int8_t v) { m_bytes.push_back(static_cast<std::uint8_t>(v)); }
  void I32(std::int32_t v) { Big(static_cast<std::uint32_t>(v), 4); }
  void I64(std::int64_t v) { Big(static_cast<std::uint64_t>(v), 8); }
  void F64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    Big(bits, 8);
  }
  std::vector<std::uint8_t> Take() { return std::move(m_bytes); }

 private:
  void Big(std::uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i)
      m_bytes.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t> m_bytes;
};

bool IsHex(char c) {
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
}
int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return c - 'A' + 10;
}

Error KeyError(const std::string& path, const std::string& what) {
  return Error{ErrorCode::kInvalidArgument, "key file " + path + ": " + what};
}

template <typename Message>
void SignWith(const CommandKey& key, Message* m) {
  m->key_id = key.id;
  const Signature s = HmacSha256(key.secret, CanonicalBytes(*m));
  std::copy(s.begin(), s.end(), m->signature);
}

}  // namespace

Signature HmacSha256(std::span<const std::uint8_t> key, std::span<const std::uint8_t> data) {
  Signature out{};
  unsigned int length = 0;
  static const std::uint8_t kNone = 0;
  // OpenSSL wants non-null pointers even for empty inputs.
  HMAC(EVP_sha256(), key.empty() ? &kNone : key.data(), static_cast<int>(key.size()),
       data.empty() ? &kNone : data.data(), data.size(), out.data(), &length);
  return out;
}

Expected<CommandKey> LoadKey(const std::string& path, std::int8_t id) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    return KeyError(path, std::string("cannot be read (") + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) return KeyError(path, "is not a regular file");
  if ((st.st_mode & S_IRWXO) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return KeyError(
        path, std::string("is accessible by other users (mode ") + mode + "); chmod 600 " + path);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return KeyError(path, "cannot be opened");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return KeyError(path, "read failed");
  if (text.empty())
    return KeyError(path, "is empty (a key is at least 32 random bytes, raw or hex)");
  const auto first = text.find_first_not_of(" \t\r\n");
  const auto last = text.find_last_not_of(" \t\r\n");
  const std::string trimmed =
      first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
  CommandKey key;
  key.id = id;
  key.source = path;
  if (!trimmed.empty() && trimmed.size() % 2 == 0 &&
      std::all_of(trimmed.begin(), trimmed.end(), IsHex)) {
    for (std::size_t i = 0; i < trimmed.size(); i += 2)
      key.secret.push_back(
          static_cast<std::uint8_t>(HexValue(trimmed[i]) * 16 + HexValue(trimmed[i + 1])));
  } else {
    key.secret.assign(text.begin(), text.end());
  }
  if (key.secret.size() < kMinKeyBytes)
    return KeyError(path, "holds " + std::to_string(key.secret.size()) +
                              " bytes; a key is at least 32 random bytes (palace_gcs keygen "
                              "FILE writes one)");
  return key;
}

Status WriteNewKey(const std::string& path) {
  std::uint8_t bytes[32];
  if (RAND_bytes(bytes, sizeof bytes) != 1)
    return MakeError(ErrorCode::kIoError, "key file " + path + ": no random bytes from OpenSSL");
  static const char kDigits[] = "0123456789abcdef";
  std::string hex;
  for (std::uint8_t b : bytes) {
    hex += kDigits[b >> 4];
    hex += kDigits[b & 15];
  }
  hex += '\n';
  OPENSSL_cleanse(bytes, sizeof bytes);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0)
    return MakeError(ErrorCode::kInvalidArgument,
                     "key file " + path + ": cannot be created (" + std::strerror(errno) + ")");
  const bool ok = ::write(fd, hex.data(), hex.size()) == static_cast<ssize_t>(hex.size());
  const bool closed = ::close(fd) == 0;
  OPENSSL_cleanse(hex.data(), hex.size());
  if (!ok || !closed) return MakeError(ErrorCode::kIoError, "key file " + path + ": write failed");
  return {};
}

std::vector<std::uint8_t> CanonicalBytes(const palace::mission_command_t& m) {
  Canonical c("mission_command_t");
  c.I64(m.utime);
  c.I64(m.seq);
  c.I8(m.command);
  c.I8(m.key_id);
  c.I64(m.timestamp_us);
  return c.Take();
}

std::vector<std::uint8_t> CanonicalBytes(const palace::mission_waypoints_t& m) {
  Canonical c("mission_waypoints_t");
  c.I64(m.utime);
  c.I64(m.seq);
  c.I8(m.mode);
  c.I32(m.num_waypoints);
  for (const palace::waypoint_t& w : m.waypoints) {
    c.I32(w.id);
    for (double p : w.p_inertial_m)
      c.F64(p);
    c.F64(w.yaw_rad);
    c.F64(w.speed_mps);
    c.F64(w.hover_s);
    c.I8(w.action);
  }
  c.I8(m.key_id);
  c.I64(m.timestamp_us);
  return c.Take();
}

std::vector<std::uint8_t> CanonicalBytes(const palace::autonomy_level_t& m) {
  Canonical c("autonomy_level_t");
  c.I64(m.utime);
  c.I64(m.seq);
  c.I8(m.level);
  c.F64(m.approval_timeout_s);
  c.I8(m.key_id);
  c.I64(m.timestamp_us);
  return c.Take();
}

std::vector<std::uint8_t> CanonicalBytes(const palace::heading_fuzzy_t& m) {
  Canonical c("heading_fuzzy_t");
  c.I64(m.utime);
  c.I64(m.seq);
  for (const double v : {m.wind_from_rad, m.wind_speed_mps, m.turbulence, m.sun_azimuth_rad,
                         m.sun_elevation_rad, m.weight_wind, m.weight_turbulence, m.weight_sun})
    c.F64(v);
  c.I8(m.has_result ? 1 : 0);
  c.F64(m.best_heading_rad);
  c.I8(m.key_id);
  c.I64(m.timestamp_us);
  return c.Take();
}

void SignCommand(const CommandKey& key, palace::mission_command_t* m) {
  SignWith(key, m);
}
void SignCommand(const CommandKey& key, palace::mission_waypoints_t* m) {
  SignWith(key, m);
}
void SignCommand(const CommandKey& key, palace::autonomy_level_t* m) {
  SignWith(key, m);
}
void SignCommand(const CommandKey& key, palace::heading_fuzzy_t* m) {
  SignWith(key, m);
}

std::int64_t WallClockUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::int64_t CommandSigner::NextTimestamp() {
  m_last = std::max(m_last + 1, m_clock());
  return m_last;
}

Status CommandVerifier::AddKey(CommandKey key) {
  if (key.secret.size() < kMinKeyBytes)
    return MakeError(ErrorCode::kInvalidArgument, "key " + std::to_string(key.id) + " (" +
                                                      key.source + ") is shorter than " +
                                                      std::to_string(kMinKeyBytes) + " bytes");
  if (m_keys.count(key.id))
    return MakeError(ErrorCode::kInvalidArgument,
                     "a second key with id " + std::to_string(key.id) + " (" + key.source + ")");
  const std::int8_t id = key.id;
  m_keys.emplace(id, std::move(key));
  return {};
}

Status CommandVerifier::Verify(const palace::mission_command_t& m) {
  return Check(m.key_id, m.timestamp_us, CanonicalBytes(m), m.signature);
}

Status CommandVerifier::Verify(const palace::mission_waypoints_t& m) {
  if (m.num_waypoints < 0 || static_cast<std::size_t>(m.num_waypoints) != m.waypoints.size())
    return MakeError(ErrorCode::kInvalidArgument,
                     "malformed: num_waypoints " + std::to_string(m.num_waypoints) + " but " +
                         std::to_string(m.waypoints.size()) + " waypoints");
  return Check(m.key_id, m.timestamp_us, CanonicalBytes(m), m.signature);
}

Status CommandVerifier::Verify(const palace::autonomy_level_t& m) {
  return Check(m.key_id, m.timestamp_us, CanonicalBytes(m), m.signature);
}

Status CommandVerifier::Verify(const palace::heading_fuzzy_t& m) {
  return Check(m.key_id, m.timestamp_us, CanonicalBytes(m), m.signature);
}

Status CommandVerifier::Check(std::int8_t key_id, std::int64_t timestamp_us,
                              const std::vector<std::uint8_t>& canonical,
                              const std::uint8_t* signature) {
  const auto refuse = [](const std::string& why) {
    return MakeError(ErrorCode::kInvalidArgument, why);
  };
  if (std::all_of(signature, signature + 32, [](std::uint8_t b) { return b == 0; }))
    return refuse("unsigned: no signature (palace_gcs --key signs)");
  const auto key = m_keys.find(key_id);
  if (key == m_keys.end()) return refuse("unknown key: key_id " + std::to_string(key_id));
  const Signature expected = HmacSha256(key->second.secret, canonical);
  if (CRYPTO_memcmp(expected.data(), signature, expected.size()) != 0)
    return refuse("forged: bad signature for key_id " + std::to_string(key_id));
  const auto last = m_last_us.find(key_id);
  if (last != m_last_us.end() && timestamp_us <= last->second)
    return refuse("replayed: timestamp " + std::to_string(timestamp_us) + " µs not after " +
                  std::to_string(last->second) + " µs, the last accepted with key_id " +
                  std::to_string(key_id));
  if (m_options.clock) {
    // In double: a hostile timestamp (INT64_MIN) minus the clock overflows int64_t.
    const double skew_s =
        (static_cast<double>(timestamp_us) - static_cast<double>(m_options.clock())) * 1e-6;
    if (std::abs(skew_s) > m_options.max_skew_s) {
      char text[160];
      std::snprintf(text, sizeof text,
                    "stale: timestamp %lld µs is %.1f s %s the receiver's clock (limit %.1f s)",
                    static_cast<long long>(timestamp_us), std::abs(skew_s),
                    skew_s < 0 ? "behind" : "ahead of", m_options.max_skew_s);
      return refuse(text);
    }
  }
  m_last_us[key_id] = timestamp_us;
  return {};
}

Expected<std::shared_ptr<CommandVerifier>> VerifierForKeyFile(const std::string& path,
                                                              std::int8_t key_id,
                                                              double max_skew_s) {
  auto key = LoadKey(path, key_id);
  if (!key) return key.error();
  VerifierOptions o;
  o.clock = WallClockUs;
  o.max_skew_s = max_skew_s;
  auto v = std::make_shared<CommandVerifier>(o);
  if (Status st = v->AddKey(std::move(*key)); !st) return st.error();
  return v;
}

}  // namespace palace::mission
