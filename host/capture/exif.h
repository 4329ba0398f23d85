// EXIF and maker notes of a camera's file (JPEG, TIFF, DNG and the makers' RAW formats) through
// exiv2, read from the bytes as they came from the camera.
//
// The body serial, lens and focal length are looked for where each maker keeps them — the standard
// tags (Exif.Photo.BodySerialNumber, LensModel, FocalLength) and the maker notes
// (Exif.Nikon3.SerialNumber, Exif.Canon.SerialNumber, Exif.CanonCs.LensType, ...) — by exiv2's own
// "easy access" functions (exiv2/easyaccess.hpp), which know that list, and a lens id is printed
// as its name by exiv2's lens tables. What the file does not say stays absent (camera_facts.h).
#ifndef CIB_CAPTURE_EXIF_H
#define CIB_CAPTURE_EXIF_H

#include <cstdint>
#include <string>
#include <vector>

#include "camera_facts.h"

namespace cib::capture {

struct ExifRead {
  bool ok = false;      // exiv2 could read the file's metadata (it may still hold no EXIF)
  std::string error;    // why not: exiv2's message, one line
  CameraFacts facts;    // source "exif"; empty when the file has no EXIF
};

ExifRead ReadExif(const std::vector<uint8_t>& bytes);
ExifRead ReadExifFile(const std::string& path);

}  // namespace cib::capture

#endif
