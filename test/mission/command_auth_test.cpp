// Signed operator messages (command_auth.hpp): HMAC-SHA256 against RFC 4231, key files, and
// the verifier's refusals — forged, replayed, stale, unknown key, unsigned.
#include "palace/mission/command_auth.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace palace::mission {
namespace {

namespace fs = std::filesystem;

CommandKey TestKey(std::int8_t id = 0, std::uint8_t fill = 0x5a) {
  CommandKey k;
  k.id = id;
  k.secret.assign(32, fill);
  for (std::size_t i = 0; i < k.secret.size(); ++i)
    k.secret[i] = static_cast<std::uint8_t>(k.secret[i] + i);
  k.source = "test";
  return k;
}

constexpr std::int64_t kAuthNowUs = 1'800'000'000'000'000;  // 2027

palace::mission_command_t SignedCommand(std::int64_t timestamp_us, const CommandKey& key) {
  palace::mission_command_t c{};
  c.utime = 123'456;
  c.seq = 7;
  c.command = palace::mission_command_t::COMMAND_ABORT;
  c.timestamp_us = timestamp_us;
  SignCommand(key, &c);
  return c;
}

std::string Reason(const Status& s) {
  return s ? std::string("accepted") : s.error().message;
}

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.rfind(prefix, 0) == 0;
}

class MissionKeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    m_dir = fs::temp_directory_path() /
            ("palace_command_auth_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(m_dir);
  }
  void TearDown() override { fs::remove_all(m_dir); }
  std::string Write(const std::string& name, const std::string& content, mode_t mode = 0600) {
    const std::string path = (m_dir / name).string();
    std::ofstream(path, std::ios::binary) << content;
    ::chmod(path.c_str(), mode);
    return path;
  }
  fs::path m_dir;
};

TEST(MissionHmacSha256, MatchesRfc4231TestCase2) {
  const std::string key = "Jefe", data = "what do ya want for nothing?";
  const Signature s = HmacSha256({reinterpret_cast<const std::uint8_t*>(key.data()), key.size()},
                                 {reinterpret_cast<const std::uint8_t*>(data.data()), data.size()});
  const std::uint8_t expected[32] = {0x5b, 0xdc, 0xc1, 0x46, 0xbf, 0x60, 0x75, 0x4e,
                                     0x6a, 0x04, 0x24, 0x26, 0x08, 0x95, 0x75, 0xc7,
                                     0x5a, 0x00, 0x3f, 0x08, 0x9d, 0x27, 0x39, 0x83,
                                     0x9d, 0xec, 0x58, 0xb9, 0x64, 0xec, 0x38, 0x43};
  EXPECT_TRUE(std::equal(s.begin(), s.end(), expected));
}

TEST(MissionCommandAuth, CanonicalBytesOfACommandAreTheDocumentedLayout) {
  palace::mission_command_t c{};
  c.utime = 0x0102030405060708;
  c.seq = -1;
  c.command = 3;
  c.key_id = 2;
  c.timestamp_us = 0x1122;
  const std::vector<std::uint8_t> b = CanonicalBytes(c);
  const std::string tag = "palace/mission_command_t/1";
  ASSERT_EQ(b.size(), tag.size() + 1 + 8 + 8 + 1 + 1 + 8);
  EXPECT_EQ(std::string(b.begin(), b.begin() + static_cast<long>(tag.size())), tag);
  std::size_t i = tag.size();
  EXPECT_EQ(b[i++], 0);
  for (int k = 1; k <= 8; ++k)
    EXPECT_EQ(b[i++], k);
  for (int k = 0; k < 8; ++k)
    EXPECT_EQ(b[i++], 0xff);
  EXPECT_EQ(b[i++], 3);
  EXPECT_EQ(b[i++], 2);
  for (int k = 0; k < 6; ++k)
    EXPECT_EQ(b[i++], 0);
  EXPECT_EQ(b[i++], 0x11);
  EXPECT_EQ(b[i++], 0x22);
}

TEST(MissionCommandAuth, ASignedCommandVerifies) {
  const CommandKey key = TestKey();
  CommandVerifier v;
  ASSERT_TRUE(v.AddKey(key));
  EXPECT_EQ(Reason(v.Verify(SignedCommand(kAuthNowUs, key))), "accepted");
}

TEST(MissionCommandAuth, AFlippedBitInAnyFieldOrTheSignatureIsForged) {
  const CommandKey key = TestKey();
  const palace::mission_command_t good = SignedCommand(kAuthNowUs, key);
  std::vector<palace::mission_command_t> bad(5, good);
  bad[0].utime ^= 1;
  bad[1].seq ^= 1 << 20;
  bad[2].command ^= 1;
  bad[3].timestamp_us ^= 1;
  bad[4].signature[31] ^= 0x80;
  for (std::size_t i = 0; i < bad.size(); ++i) {
    CommandVerifier v;
    ASSERT_TRUE(v.AddKey(key));
    EXPECT_TRUE(StartsWith(Reason(v.Verify(bad[i])), "forged: bad signature")) << i;
  }
  // Every bit of the signature.
  for (int bit = 0; bit < 256; ++bit) {
    CommandVerifier v;
    ASSERT_TRUE(v.AddKey(key));
    palace::mission_command_t c = good;
    c.signature[bit / 8] ^= static_cast<std::uint8_t>(1 << (bit % 8));
    EXPECT_TRUE(StartsWith(Reason(v.Verify(c)), "forged:")) << bit;
  }
}

TEST(MissionCommandAuth, AForgedCommandDoesNotMoveTheReplayWindow) {
  const CommandKey key = TestKey();
  CommandVerifier v;
  ASSERT_TRUE(v.AddKey(key));
  palace::mission_command_t forged = SignedCommand(kAuthNowUs + 10, key);
  forged.signature[0] ^= 1;
  EXPECT_FALSE(v.Verify(forged));
  EXPECT_TRUE(v.Verify(SignedCommand(kAuthNowUs, key)));
}

TEST(MissionCommandAuth, TheSameCommandAgainIsReplayed) {
  const CommandKey key = TestKey();
  CommandVerifier v;
  ASSERT_TRUE(v.AddKey(key));
  const palace::mission_command_t c = SignedCommand(kAuthNowUs, key);
  ASSERT_TRUE(v.Verify(c));
  const std::string reason = Reason(v.Verify(c));
  EXPECT_TRUE(StartsWith(reason, "replayed: timestamp " + std::to_string(kAuthNowUs) +
                                     " µs not after " + std::to_string(kAuthNowUs)))
      << reason;
  // An older one too; a newer one is accepted.
  EXPECT_TRUE(StartsWith(Reason(v.Verify(SignedCommand(kAuthNowUs - 1, key))), "replayed:"));
  EXPECT_EQ(Reason(v.Verify(SignedCommand(kAuthNowUs + 1, key))), "accepted");
}

TEST(MissionCommandAuth, TheReplayWindowIsSharedByEverySignedType) {
  const CommandKey key = TestKey();
  CommandVerifier v;
  ASSERT_TRUE(v.AddKey(key));
  palace::autonomy_level_t a{};
  a.level = palace::autonomy_level_t::LEVEL_APPROVE_SITE;
  a.approval_timeout_s = 30;
  a.timestamp_us = kAuthNowUs;
  SignCommand(key, &a);
  ASSERT_EQ(Reason(v.Verify(a)), "accepted");
  EXPECT_TRUE(StartsWith(Reason(v.Verify(SignedCommand(kAuthNowUs, key))), "replayed:"));
}

TEST(MissionCommandAuth, AnOldOrFutureTimestampIsStaleWhenTheReceiverHasAClock) {
  const CommandKey key = TestKey();
  VerifierOptions o;
  o.clock = [] { return kAuthNowUs; };
  o.max_skew_s = 30;
  CommandVerifier v(o);
  ASSERT_TRUE(v.AddKey(key));
  const std::string old = Reason(v.Verify(SignedCommand(kAuthNowUs - 31'000'000, key)));
  EXPECT_TRUE(StartsWith(old, "stale: timestamp")) << old;
  EXPECT_NE(old.find("31.0 s behind"), std::string::npos) << old;
  EXPECT_TRUE(StartsWith(Reason(v.Verify(SignedCommand(kAuthNowUs + 31'000'000, key))), "stale:"));
  EXPECT_EQ(Reason(v.Verify(SignedCommand(kAuthNowUs - 29'000'000, key))), "accepted");
}

TEST(MissionCommandAuth, AWrongKeyIsForgedAndAnUnknownKeyIdIsRefused) {
  CommandVerifier v;
  ASSERT_TRUE(v.AddKey(TestKey(0)));
  EXPECT_TRUE(StartsWith(Reason(v.Verify(SignedCommand(kAuthNowUs, TestKey(0, 0x33)))), "forged:"));
  EXPECT_EQ(
      Reason(v.Verify(SignedCommand(kAuthNowUs, TestKey(5)))).rfind("unknown key: key_id 5", 0),
      0u);
  // key_id is signed too: a command of key 1 relabelled as key 0 is forged.
  ASSERT_TRUE(v.AddKey(TestKey(1, 0x77)));
  palace::mission_command_t c = SignedCommand(kAuthNowUs, TestKey(1, 0x77));
  c.key_id = 0;
  EXPECT_TRUE(StartsWith(Reason(v.Verify(c)), "forged:"));
  EXPECT_FALSE(v.AddKey(TestKey(1)));  // a second key 1
}

TEST(MissionCommandAuth, AnUnsignedCommandIsRefused) {
  CommandVerifier v;
  ASSERT_TRUE(v.AddKey(TestKey()));
  palace::mission_command_t c{};
  c.command = palace::mission_command_t::COMMAND_BEGIN;
  EXPECT_TRUE(StartsWith(Reason(v.Verify(c)), "unsigned:"));
}

TEST(MissionCommandAuth, WaypointsAreSignedOverEveryWaypointField) {
  const CommandKey key = TestKey();
  palace::mission_waypoints_t w{};
  w.mode = palace::mission_waypoints_t::MODE_REPLACE;
  w.waypoints.resize(2);
  w.waypoints[1].p_inertial_m[2] = -30;
  w.waypoints[1].action = palace::waypoint_t::ACTION_LAND;
  w.num_waypoints = 2;
  w.timestamp_us = kAuthNowUs;
  SignCommand(key, &w);
  {
    CommandVerifier v;
    ASSERT_TRUE(v.AddKey(key));
    EXPECT_EQ(Reason(v.Verify(w)), "accepted");
  }
  palace::mission_waypoints_t moved = w;
  moved.waypoints[1].p_inertial_m[2] = -3;
  palace::mission_waypoints_t short_list = w;
  short_list.waypoints.pop_back();
  CommandVerifier v;
  ASSERT_TRUE(v.AddKey(key));
  EXPECT_TRUE(StartsWith(Reason(v.Verify(moved)), "forged:"));
  EXPECT_TRUE(StartsWith(Reason(v.Verify(short_list)), "malformed:"));
}

TEST(MissionCommandAuth, TheSignerStampsStrictlyIncreasingTimestamps) {
  CommandSigner signer(TestKey(), [] { return kAuthNowUs; });  // a clock that stands still
  CommandVerifier v;
  ASSERT_TRUE(v.AddKey(TestKey()));
  for (int i = 0; i < 3; ++i) {
    palace::mission_command_t c{};
    signer.Sign(&c);
    EXPECT_EQ(c.timestamp_us, kAuthNowUs + i);
    EXPECT_TRUE(v.Verify(c)) << i;
  }
}

TEST_F(MissionKeyFile, HexAndRawKeyFilesLoad) {
  const std::string hex =
      Write("hex.key", "  00112233445566778899aabbccddeeff00112233445566778899AABBCCDDEEFF\n");
  auto k = LoadKey(hex, 3);
  ASSERT_TRUE(k) << k.error().message;
  EXPECT_EQ(k->id, 3);
  ASSERT_EQ(k->secret.size(), 32u);
  EXPECT_EQ(k->secret[1], 0x11);
  EXPECT_EQ(k->secret[31], 0xff);
  const std::string raw = Write("raw.key", std::string(40, '\x01') + "zz");
  auto r = LoadKey(raw);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->secret.size(), 42u);
}

TEST_F(MissionKeyFile, KeyFileErrorsNameTheFile) {
  const auto error = [](const std::string& path) {
    auto k = LoadKey(path);
    return k ? std::string("loaded") : k.error().message;
  };
  const std::string missing = (m_dir / "missing.key").string();
  EXPECT_TRUE(StartsWith(error(missing), "key file " + missing + ": cannot be read"))
      << error(missing);
  const std::string empty = Write("empty.key", "");
  EXPECT_EQ(error(empty).find("key file " + empty + ": is empty"), 0u) << error(empty);
  const std::string short_hex = Write("short.key", "00112233445566778899aabbccddeeff\n");
  EXPECT_EQ(error(short_hex).find("key file " + short_hex + ": holds 16 bytes"), 0u)
      << error(short_hex);
  const std::string open = Write("open.key", std::string(64, 'a'), 0644);
  EXPECT_EQ(error(open).find("key file " + open + ": is accessible by other users (mode 0644)"), 0u)
      << error(open);
  EXPECT_TRUE(StartsWith(error(m_dir.string()), "key file " + m_dir.string() + ": is not a"));
}

TEST_F(MissionKeyFile, ANewKeyFileIsPrivateLoadsAndIsNeverOverwritten) {
  const std::string path = (m_dir / "new.key").string();
  ASSERT_TRUE(WriteNewKey(path));
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  auto k = LoadKey(path);
  ASSERT_TRUE(k) << k.error().message;
  EXPECT_EQ(k->secret.size(), 32u);
  EXPECT_FALSE(WriteNewKey(path));
  auto again = LoadKey(path);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->secret, k->secret);
}

TEST_F(MissionKeyFile, TheVehicleVerifierTakesTheKeyFileAndTheWallClock) {
  const std::string path = (m_dir / "vehicle.key").string();
  ASSERT_TRUE(WriteNewKey(path));
  auto v = VerifierForKeyFile(path, 2);
  ASSERT_TRUE(v) << v.error().message;
  auto key = LoadKey(path, 2);
  ASSERT_TRUE(key);
  CommandSigner signer(*key);
  palace::mission_command_t c{};
  signer.Sign(&c);
  const palace::mission_command_t old = SignedCommand(WallClockUs() - 3'600'000'000, *key);
  EXPECT_TRUE(StartsWith(Reason((*v)->Verify(old)), "stale:"));  // an hour behind the clock
  EXPECT_EQ(Reason((*v)->Verify(c)), "accepted");
  EXPECT_FALSE(VerifierForKeyFile((m_dir / "none.key").string()));
}

}  // namespace
}  // namespace palace::mission
