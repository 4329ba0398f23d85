#include "bus_key.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cib::bus {

namespace fs = std::filesystem;

namespace {

std::string Env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string Hex(const std::array<uint8_t, 32>& b) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (uint8_t v : b) s += d[v >> 4], s += d[v & 15];
  return s;
}

}  // namespace

std::string DefaultBusKeyPath() {
  if (!Env("CIB_BUS_KEY_FILE").empty()) return Env("CIB_BUS_KEY_FILE");
  if (!Env("XDG_CONFIG_HOME").empty()) return Env("XDG_CONFIG_HOME") + "/cib/bus.key";
  return (Env("HOME").empty() ? std::string("/root") : Env("HOME")) + "/.config/cib/bus.key";
}

std::string ExpandKeyPath(const std::string& path) {
  if (path.empty()) return DefaultBusKeyPath();
  if (path.rfind("~/", 0) == 0) return Env("HOME") + path.substr(1);
  return path;
}

BusKey LoadBusKey(const std::string& path_in) {
  const std::string path = ExpandKeyPath(path_in);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw BusKeyError("bus key " + path + ": " + std::strerror(errno) +
                      " (cibd makes it at its first start; or name the station's with --config)");
  if (!S_ISREG(st.st_mode)) throw BusKeyError("bus key " + path + ": not a regular file");
  if (st.st_mode & (S_IRWXG | S_IRWXO))
    throw BusKeyError("bus key " + path + ": readable or writable by others than its owner (mode " +
                      [&] {
                        char m[8];
                        std::snprintf(m, sizeof m, "%03o", st.st_mode & 0777);
                        return std::string(m);
                      }() +
                      "): chmod 600 " + path);
  std::ifstream f(path);
  std::string text;
  std::getline(f, text);
  while (!text.empty() && (text.back() == '\r' || text.back() == ' ')) text.pop_back();
  BusKey key;
  key.path = path;
  if (text.size() != 64) throw BusKeyError("bus key " + path + ": must be one line of 64 hex digits");
  for (size_t i = 0; i < 32; ++i) {
    const int hi = HexDigit(text[2 * i]), lo = HexDigit(text[2 * i + 1]);
    if (hi < 0 || lo < 0) throw BusKeyError("bus key " + path + ": must be one line of 64 hex digits");
    key.bytes[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  return key;
}

BusKey LoadOrCreateBusKey(const std::string& path_in) {
  const std::string path = ExpandKeyPath(path_in);
  if (fs::exists(path)) return LoadBusKey(path);
  const fs::path dir = fs::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !fs::exists(dir)) {
    fs::create_directories(dir, ec);
    if (ec) throw BusKeyError("bus key " + path + ": cannot make its folder: " + ec.message());
    fs::permissions(dir, fs::perms::owner_all, ec);
  }
  BusKey key;
  std::ifstream rnd("/dev/urandom", std::ios::binary);
  rnd.read(reinterpret_cast<char*>(key.bytes.data()), key.bytes.size());
  if (!rnd) throw BusKeyError("bus key " + path + ": cannot read /dev/urandom");
  // Written beside it, then linked into place: a racing process either wins or reads the winner's.
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) throw BusKeyError("bus key " + path + ": cannot write " + tmp + ": " + std::strerror(errno));
  const std::string line = Hex(key.bytes) + "\n";
  const bool wrote = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
  ::close(fd);
  const int linked = wrote ? ::link(tmp.c_str(), path.c_str()) : -1;
  const int err = errno;
  ::unlink(tmp.c_str());
  if (!wrote) throw BusKeyError("bus key " + path + ": cannot write it");
  if (linked != 0 && err != EEXIST) throw BusKeyError("bus key " + path + ": " + std::strerror(err));
  return LoadBusKey(path);
}

}  // namespace cib::bus
