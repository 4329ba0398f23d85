#include "web_auth.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>
#include <stdexcept>

#include <openssl/crypto.h>

namespace cib::web {

std::string LoadOrCreateToken(const std::string& path, bool* made) {
  *made = false;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    std::random_device rd;
    static const char* hex = "0123456789abcdef";
    std::string t;
    for (int i = 0; i < 32; ++i) t += hex[rd() % 16];
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    if (fd >= 0) {
      const std::string line = t + "\n";
      const bool ok = ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
      ::close(fd);
      if (!ok) throw std::runtime_error("web token " + path + ": cannot write it");
      *made = true;
      return t;
    }
    if (errno != EEXIST) throw std::runtime_error("web token " + path + ": " + std::strerror(errno));
    ::stat(path.c_str(), &st);
  }
  if (st.st_mode & (S_IRWXG | S_IRWXO))
    throw std::runtime_error("web token " + path + ": readable by others than its owner: chmod 600 " + path);
  std::ifstream f(path);
  std::string t;
  std::getline(f, t);
  if (t.size() < 16) throw std::runtime_error("web token " + path + ": too short (16 characters at least)");
  return t;
}

bool TokenMatches(const std::string& given, const std::string& token) {
  if (given.empty() || token.empty() || given.size() != token.size()) return false;
  return CRYPTO_memcmp(given.data(), token.data(), token.size()) == 0;
}

bool LoopbackHost(const std::string& host_header) {
  std::string h = host_header;
  if (!h.empty() && h[0] == '[') {
    const size_t close = h.find(']');
    return close != std::string::npos && h.substr(1, close - 1) == "::1";
  }
  const size_t colon = h.find(':');
  if (colon != std::string::npos) h = h.substr(0, colon);
  return h == "localhost" || h == "127.0.0.1";
}

bool LoopbackAddress(const std::string& a) { return a == "127.0.0.1" || a == "localhost" || a == "::1"; }

}  // namespace cib::web
