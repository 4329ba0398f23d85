// What the measurement knows about a session before it sees a frame: the calibrated camera, the
// station's nominal block geometry (initial values), the stops of every block, the targets
// (point id, kind, ArUco code) and the calibrated distances. Read from DIR/session.json
// ("cib-session/1", written by the station or by `cib render`; docs/measure.md).
#ifndef CIB_MEASURE_SESSION_META_H
#define CIB_MEASURE_SESSION_META_H

#include <nlohmann/json.hpp>

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "adjust/camera_model.h"

namespace cib::measure {

class MeasureError : public std::runtime_error {
 public:
  MeasureError(const std::string& field, const std::string& problem) : std::runtime_error(field + ": " + problem) {}
};

struct ImageMeta {
  std::string id;       // "I-00"
  int stop = 0;
  double alpha_deg = 0; // nominal alpha reported by the station
  std::string file;     // frame file, relative to the session folder
};

struct BlockMeta {
  std::string id;
  double omega_deg = 0, phi_deg = 0, kappa_deg = 0, radius_m = 0.5;  // nominal
  double height_m = 0;
  std::vector<ImageMeta> images;  // in shooting order
};

struct TargetMeta {
  std::string point;
  std::string kind;     // "coded", "uncoded", "retro"
  int code = -1;
  double diameter_m = 0;
};

struct DistanceMeta {
  std::string from, to;
  double d_m = 0, sigma_m = 0;
};

struct SessionMeta {
  adjust::CameraIntrinsics camera;
  std::vector<BlockMeta> blocks;
  std::vector<TargetMeta> targets;
  std::vector<DistanceMeta> distances;
  std::map<int, int> target_of_code;  // ArUco id -> index into targets
  std::vector<std::string> warnings;  // legal but suspicious values, unknown fields ("camera.a: ...")

  // Block index and image index of an image id; false if unknown.
  bool Find(const std::string& image_id, int* block, int* image) const;
};

// Reads and validates "cib-session/1" (docs/measure.md): every value is checked before any frame is
// looked at; a refusal is a MeasureError naming the field and the value. Image ids must be unique
// (across blocks), frame files inside the folder, coded targets one of the usable codes.
SessionMeta SessionMetaFromJson(const nlohmann::json& doc);
SessionMeta ReadSessionMeta(const std::string& dir);

// Nominal pose of an image (station's initial values, alpha as reported).
adjust::Pose<double> NominalPose(const BlockMeta& block, double alpha_deg);

}  // namespace cib::measure

#endif
