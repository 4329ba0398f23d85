#include "exif.h"

#include <fstream>
#include <iterator>
#include <mutex>

// exiv2 0.27's API hands out std::auto_ptr, deprecated in C++11 and kept by libstdc++.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>

namespace cib::capture {
namespace {

using Finder = Exiv2::ExifData::const_iterator (*)(const Exiv2::ExifData&);

// The tag as exiv2 prints it for a person (a lens id becomes its name), trimmed.
std::string Text(const Exiv2::ExifData& ed, Finder find) {
  auto it = find(ed);
  if (it == ed.end()) return "";
  std::string s = it->print(&ed);
  const size_t b = s.find_first_not_of(" \t\r\n"), e = s.find_last_not_of(" \t\r\n");
  s = b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  // exiv2 prints an id it has no name for as "(123)" or "Unknown ...": not a lens name.
  if (s.empty() || s.front() == '(' || s.rfind("Unknown", 0) == 0 || s == "n/a") return "";
  return s;
}

std::optional<double> Number(const Exiv2::ExifData& ed, Finder find) {
  auto it = ed.end();
  it = find(ed);
  if (it == ed.end() || it->count() == 0) return std::nullopt;
  const float v = it->toFloat(0);
  if (!(v > 0) || !std::isfinite(v)) return std::nullopt;
  return static_cast<double>(v);
}

// "2026:12:18 10:00:00" -> "2026-12-18T10:00:00"
std::string IsoTime(std::string t) {
  if (t.size() >= 19 && t[4] == ':' && t[7] == ':' && t[10] == ' ') {
    t[4] = t[7] = '-';
    t[10] = 'T';
  }
  return t;
}

std::string RawString(const Exiv2::ExifData& ed, const char* key) {
  auto it = ed.findKey(Exiv2::ExifKey(key));
  return it == ed.end() ? std::string() : it->toString();
}

CameraFacts FactsOf(const Exiv2::ExifData& ed) {
  CameraFacts f;
  f.make = Text(ed, Exiv2::make);
  f.model = Text(ed, Exiv2::model);
  f.serial = Text(ed, Exiv2::serialNumber);
  f.lens = Text(ed, Exiv2::lensName);
  if (f.lens.empty()) f.lens = RawString(ed, "Exif.Photo.LensModel");
  f.focal_length_mm = Number(ed, Exiv2::focalLength);
  f.exposure_s = Number(ed, Exiv2::exposureTime);
  f.f_number = Number(ed, Exiv2::fNumber);
  f.iso = Number(ed, Exiv2::isoSpeed);
  auto t = Exiv2::dateTimeOriginal(ed);
  if (t != ed.end()) {
    f.time = IsoTime(t->toString());
    const std::string sub = RawString(ed, "Exif.Photo.SubSecTimeOriginal");
    if (!sub.empty() && sub.find_first_not_of("0123456789 ") == std::string::npos && f.time.size() == 19)
      f.time += "." + sub.substr(0, sub.find(' '));
  }
  if (!f.empty()) f.source = "exif";
  return f;
}

void QuietExiv2() {
  static std::once_flag once;
  std::call_once(once, [] {
    Exiv2::XmpParser::initialize();
    Exiv2::LogMsg::setLevel(Exiv2::LogMsg::mute);  // its warnings would go to stderr; we report ourselves
  });
}

}  // namespace

ExifRead ReadExif(const std::vector<uint8_t>& bytes) {
  QuietExiv2();
  ExifRead r;
  if (bytes.empty()) {
    r.error = "empty file";
    return r;
  }
  try {
    Exiv2::Image::AutoPtr image = Exiv2::ImageFactory::open(bytes.data(), static_cast<long>(bytes.size()));
    image->readMetadata();
    r.ok = true;
    r.facts = FactsOf(image->exifData());
  } catch (const Exiv2::AnyError& e) {
    r.error = e.what();
  }
  return r;
}

ExifRead ReadExifFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ExifRead r;
    r.error = path + ": cannot be read";
    return r;
  }
  return ReadExif(std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()));
}

}  // namespace cib::capture

#pragma GCC diagnostic pop
