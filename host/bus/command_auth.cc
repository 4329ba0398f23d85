#include "command_auth.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <chrono>
#include <random>
#include <vector>

namespace cib::bus {

int64_t EpochNowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::array<uint8_t, 32> CommandMac(const cib::station_command& c, const BusKey& key) {
  cib::station_command zeroed = c;
  for (auto& b : zeroed.mac) b = 0;
  std::vector<uint8_t> bytes(static_cast<size_t>(zeroed.getEncodedSize()));
  zeroed.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  std::array<uint8_t, 32> mac{};
  unsigned int n = 0;
  HMAC(EVP_sha256(), key.bytes.data(), static_cast<int>(key.bytes.size()), bytes.data(), bytes.size(), mac.data(), &n);
  return mac;
}

void SignCommand(cib::station_command* c, const BusKey& key) {
  static thread_local std::mt19937_64 rng{std::random_device{}() ^ static_cast<uint64_t>(EpochNowUs())};
  c->utime = EpochNowUs();
  c->nonce = static_cast<int64_t>(rng() >> 1);
  const std::array<uint8_t, 32> mac = CommandMac(*c, key);
  for (size_t i = 0; i < mac.size(); ++i) c->mac[i] = static_cast<int8_t>(mac[i]);
}

AuthCheck CommandVerifier::Verify(const cib::station_command& c, int64_t now_us) {
  AuthCheck r;
  bool empty = true;
  for (int8_t b : c.mac) empty = empty && b == 0;
  if (empty) {
    r.reason = "no proof of the station's key (mac is empty): sign it with the bus key (docs/daemon.md)";
    return r;
  }
  const std::array<uint8_t, 32> want = CommandMac(c, key_);
  if (CRYPTO_memcmp(want.data(), c.mac, want.size()) != 0) {
    r.reason = "mac does not match: signed with another key than the station's (" + key_.path + ")";
    return r;
  }
  if (c.utime < now_us - window_us_ || c.utime > now_us + window_us_) {
    r.reason = "utime is " + std::to_string((c.utime - now_us) / 1000000) + " s from the station's clock (at most " +
               std::to_string(window_us_ / 1000000) + " s)";
    return r;
  }
  std::lock_guard<std::mutex> l(mu_);
  while (!by_age_.empty() && by_age_.front().first < now_us - 2 * window_us_) {
    seen_.erase(by_age_.front());
    by_age_.pop_front();
  }
  if (!seen_.insert({c.utime, c.nonce}).second) {
    r.reason = "replayed: this command (utime, nonce) was taken already";
    return r;
  }
  by_age_.push_back({c.utime, c.nonce});
  r.ok = true;
  return r;
}

}  // namespace cib::bus
