// A camera setting as station.toml gives it (`[camera] exposure_us`, `gain`): not given (the camera
// keeps its own), "auto" (the camera's automatic control), or a value in the setting's unit.
#ifndef CIB_CAPTURE_CAMERA_SETTING_H
#define CIB_CAPTURE_CAMERA_SETTING_H

namespace cib::capture {

struct CameraSetting {
  enum class Kind { kCamera, kAuto, kValue } kind = Kind::kCamera;
  double value = 0;
  bool operator==(const CameraSetting& o) const { return kind == o.kind && (kind != Kind::kValue || value == o.value); }
};

}  // namespace cib::capture

#endif
