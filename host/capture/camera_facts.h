// What a frame says of the camera that took it, the same for every source, stored with the frame
// as metadata["camera"] in frames.jsonl: read from the camera's files (EXIF and maker notes,
// exif.h) or asked of the camera itself (GenICam features, aravis_source.h). Every field is
// optional: what the camera did not say is absent, never guessed.
//
//   {"make": "NIKON CORPORATION", "model": "NIKON D850", "serial": "3012345",
//    "lens": "AF-S Nikkor 24mm f/1.8G ED", "focal_length_mm": 24, "exposure_s": 0.004,
//    "f_number": 8, "iso": 200, "gain": 0, "time": "2026-12-18T10:00:00", "source": "exif"}
//
// A calibration holds for one body, one lens and one focal length (a zoom, or a prime refocused,
// is another camera): CalibrationKey is that triple, how calibrations are kept and found
// (calibration_library.h) and what a session watches for changes (CameraChanges).
#ifndef CIB_CAPTURE_CAMERA_FACTS_H
#define CIB_CAPTURE_CAMERA_FACTS_H

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cib::capture {

struct CameraFacts {
  std::string make, model, serial;       // the body ("" not said)
  std::string lens;                      // the lens as the camera names it
  std::optional<double> focal_length_mm;
  std::optional<double> exposure_s;
  std::optional<double> f_number;
  std::optional<double> iso;             // photographic cameras
  std::optional<double> gain;            // machine-vision cameras, in the camera's unit (dB on most)
  std::string time;                      // of the exposure, "YYYY-MM-DDThh:mm:ss[.fff]" camera local time
  std::string source;                    // "exif" (the file) or "genicam" (the camera)
  bool empty() const;
};

nlohmann::json CameraFactsToJson(const CameraFacts& facts);
CameraFacts CameraFactsFromJson(const nlohmann::json& j);  // tolerant: a missing or odd field is absent

// The key of a calibration: body serial + lens + focal length (to 0.1 mm).
struct CalibrationKey {
  std::string serial, lens;
  double focal_length_mm = 0;  // 0: not said (a machine-vision camera)
  bool usable() const { return !serial.empty(); }
  std::string Text() const;    // "body 3012345, lens AF-S Nikkor 24mm f/1.8G ED, 24 mm"
  bool operator==(const CalibrationKey& o) const;
  bool operator!=(const CalibrationKey& o) const { return !(*this == o); }
};
CalibrationKey KeyOf(const CameraFacts& facts);

// A frame whose camera differs from the frame before it in lens or focal length (or body): the
// calibration no longer holds from there on.
struct CameraChange {
  std::string image;           // the first frame of the new camera, "I-07"
  CalibrationKey before, after;
  std::string Text() const;    // one line for the report
};
// frames: (image id, metadata) in the order they were taken; frames without camera facts are skipped.
std::vector<CameraChange> CameraChanges(const std::vector<std::pair<std::string, nlohmann::json>>& frames);

}  // namespace cib::capture

#endif
