// What a "gphoto2:" camera source names, read without opening anything: station_config.cc checks
// station.toml with it, gphoto2_session.cc finds the camera with it. Header-only (no libgphoto2).
//
//   gphoto2:               the first camera libgphoto2 detects
//   gphoto2:MODEL          the first of that model ("Nikon DSC D750", as `cib ports` lists it)
//   gphoto2:usb:BUS,DEV    the one at that USB port ("usb:001,007")
#ifndef CIB_CAPTURE_GPHOTO2_SPEC_H
#define CIB_CAPTURE_GPHOTO2_SPEC_H

#include <regex>
#include <string>

namespace cib::capture {

// What to look for; both empty: the first camera found.
struct Gphoto2Spec {
  std::string model;  // libgphoto2's model name
  std::string port;   // "usb:BUS,DEV"
};

// Parses the source into *spec; returns "" or why it is not a gphoto2 source.
inline std::string ParseGphoto2Spec(const std::string& source, Gphoto2Spec* spec) {
  const std::string prefix = "gphoto2:";
  if (source.rfind(prefix, 0) != 0) return "not a gphoto2: source";
  const std::string rest = source.substr(prefix.size());
  *spec = Gphoto2Spec{};
  if (rest.rfind("usb:", 0) == 0) {
    if (!std::regex_match(rest, std::regex("usb:[0-9]{3},[0-9]{3}")))
      return "the port must be usb:BUS,DEV with three digits each, as `cib ports` lists it (e.g. gphoto2:usb:001,007)";
    spec->port = rest;
  } else {
    spec->model = rest;
  }
  return "";
}

}  // namespace cib::capture

#endif
