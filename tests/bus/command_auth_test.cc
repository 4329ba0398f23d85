// Who may command the station (host/bus/command_auth.h, bus_key.h), without a network: a signed
// command passes once; no mac, another key, a changed field, a stale or future utime and a replay
// are each refused with their reason; the replay memory forgets after twice the window. The key
// file: made 0600 once (two makers agree), refused when others may read it or it is not 64 hex
// digits, each with the file named and the fix.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "bus/bus_key.h"
#include "bus/command_auth.h"

using namespace cib::bus;
using cib::station_command;

namespace {

BusKey Key(uint8_t fill) {
  BusKey k;
  k.bytes.fill(fill);
  k.path = "test-key-" + std::to_string(fill);
  return k;
}

station_command Jog(double deg) {
  station_command c{};
  c.request_id = 42;
  c.client = "test";
  c.action = station_command::JOG;
  c.angle_deg = deg;
  c.mask = -1;
  return c;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("cib-auth-test-" + std::to_string(::getpid()) + "-" + name)).string();
}

}  // namespace

TEST(CommandAuth, ASignedCommandPassesOnceAndItsReplayIsRefused) {
  CommandVerifier v(Key(1));
  station_command c = Jog(10);
  SignCommand(&c, Key(1));
  const AuthCheck first = v.Verify(c, c.utime + 1000);
  EXPECT_TRUE(first.ok) << first.reason;
  const AuthCheck again = v.Verify(c, c.utime + 2000);
  EXPECT_FALSE(again.ok);
  EXPECT_NE(again.reason.find("replayed"), std::string::npos) << again.reason;
  // The same command signed again (new nonce) is a new command.
  SignCommand(&c, Key(1));
  EXPECT_TRUE(v.Verify(c, c.utime).ok);
}

TEST(CommandAuth, RefusesNoProofAnotherKeyAndAChangedField) {
  CommandVerifier v(Key(1));
  station_command none = Jog(10);
  none.utime = EpochNowUs();
  const AuthCheck a = v.Verify(none, none.utime);
  EXPECT_FALSE(a.ok);
  EXPECT_NE(a.reason.find("no proof"), std::string::npos) << a.reason;

  station_command other = Jog(10);
  SignCommand(&other, Key(2));
  const AuthCheck b = v.Verify(other, other.utime);
  EXPECT_FALSE(b.ok);
  EXPECT_NE(b.reason.find("mac does not match"), std::string::npos) << b.reason;

  // A recorded command with its angle changed on the way: the mac covers every field.
  station_command changed = Jog(10);
  SignCommand(&changed, Key(1));
  changed.angle_deg = 90;
  EXPECT_FALSE(v.Verify(changed, changed.utime).ok);
  changed.angle_deg = 10;
  changed.action = station_command::HOME;
  EXPECT_FALSE(v.Verify(changed, changed.utime).ok);
}

TEST(CommandAuth, RefusesAUtimeOutsideTheWindowEitherWay) {
  CommandVerifier v(Key(1), 30'000'000);
  station_command c = Jog(1);
  SignCommand(&c, Key(1));
  const AuthCheck late = v.Verify(c, c.utime + 31'000'000);
  EXPECT_FALSE(late.ok);
  EXPECT_NE(late.reason.find("-31 s from the station's clock"), std::string::npos) << late.reason;
  const AuthCheck early = v.Verify(c, c.utime - 31'000'000);
  EXPECT_FALSE(early.ok);
  EXPECT_NE(early.reason.find("31 s"), std::string::npos) << early.reason;
  EXPECT_TRUE(v.Verify(c, c.utime + 29'000'000).ok) << "inside the window";
}

// A command signed as if sent at utime (SignCommand takes the clock's time).
station_command SignedAt(station_command c, const BusKey& key, int64_t utime) {
  SignCommand(&c, key);
  c.utime = utime;
  const auto mac = CommandMac(c, key);
  for (size_t i = 0; i < mac.size(); ++i) c.mac[i] = static_cast<int8_t>(mac[i]);
  return c;
}

TEST(CommandAuth, ForgetsTakenCommandsAfterTwiceTheWindowWhenTheyAreStaleAnyway) {
  CommandVerifier v(Key(1), 1'000'000);
  const int64_t t0 = 1'800'000'000'000'000;
  const station_command c = SignedAt(Jog(1), Key(1), t0);
  ASSERT_TRUE(v.Verify(c, t0).ok);
  EXPECT_NE(v.Verify(c, t0 + 500'000).reason.find("replayed"), std::string::npos);
  // 3 s later a new command makes the verifier forget c; c is then refused for its age.
  ASSERT_TRUE(v.Verify(SignedAt(Jog(2), Key(1), t0 + 3'000'000), t0 + 3'000'000).ok);
  const AuthCheck old = v.Verify(c, t0 + 3'000'000);
  EXPECT_FALSE(old.ok);
  EXPECT_NE(old.reason.find("from the station's clock"), std::string::npos) << old.reason;
}

TEST(BusKey, MadeOnceReadableByItsOwnerOnlyAndTheSameForTwoMakers) {
  const std::string path = TempPath("made/bus.key");
  std::filesystem::remove_all(std::filesystem::path(path).parent_path());
  std::vector<BusKey> keys(4);
  std::vector<std::thread> makers;
  for (auto& k : keys) makers.emplace_back([&k, &path] { k = LoadOrCreateBusKey(path); });
  for (auto& t : makers) t.join();
  for (const BusKey& k : keys) EXPECT_EQ(k.bytes, keys[0].bytes);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(LoadBusKey(path).bytes, keys[0].bytes);
  BusKey zero;
  EXPECT_NE(keys[0].bytes, zero.bytes) << "random, not zero";
  std::filesystem::remove_all(std::filesystem::path(path).parent_path());
}

TEST(BusKey, RefusesAFileOthersMayReadOrThatIsNotAKey) {
  const std::string path = TempPath("bad.key");
  std::ofstream(path) << std::string(64, 'a') << "\n";
  ::chmod(path.c_str(), 0644);
  try {
    LoadBusKey(path);
    ADD_FAILURE() << "a world-readable key was taken";
  } catch (const BusKeyError& e) {
    EXPECT_NE(std::string(e.what()).find("chmod 600 " + path), std::string::npos) << e.what();
  }
  ::chmod(path.c_str(), 0600);
  EXPECT_NO_THROW(LoadBusKey(path));
  std::ofstream(path) << "not a key\n";
  try {
    LoadBusKey(path);
    ADD_FAILURE() << "garbage taken as a key";
  } catch (const BusKeyError& e) {
    EXPECT_NE(std::string(e.what()).find("64 hex digits"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
  try {
    LoadBusKey(path);
    ADD_FAILURE() << "a missing key was taken";
  } catch (const BusKeyError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}
