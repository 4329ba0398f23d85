// The station's bus key: 32 random bytes that every command on CIB_COMMAND is signed with
// (command_auth.h). It lives in a file of its own, 64 hex digits on one line, readable by the
// station's user only (mode 0600); the station configuration names it ([bus] key_file), else
// $CIB_BUS_KEY_FILE, else ~/.config/cib/bus.key. cibd and `cib run` create it on their first start;
// clients (`cib home`, tools/scripts/acquire.py, the web page's server) read the same file.
#ifndef CIB_BUS_BUS_KEY_H
#define CIB_BUS_BUS_KEY_H

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace cib::bus {

// The key file cannot be used: what() names the file and the fix.
class BusKeyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BusKey {
  std::array<uint8_t, 32> bytes{};
  std::string path;  // where it was read from
};

// $CIB_BUS_KEY_FILE, else $XDG_CONFIG_HOME/cib/bus.key, else $HOME/.config/cib/bus.key.
std::string DefaultBusKeyPath();
// "~/x" with $HOME; "" becomes DefaultBusKeyPath().
std::string ExpandKeyPath(const std::string& path);
// Reads a key file. Throws BusKeyError: missing, readable or writable by group or others ("chmod
// 600 PATH"), not 64 hex digits.
BusKey LoadBusKey(const std::string& path);
// LoadBusKey, or, when the file does not exist, makes it (its folder 0700 if new, the file 0600,
// from /dev/urandom; two processes racing end with the same key).
BusKey LoadOrCreateBusKey(const std::string& path);

}  // namespace cib::bus

#endif
