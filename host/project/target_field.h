// The target field of a station set-up: the targets placed around it (identity, kind, size and,
// where known, where they are) and the calibrated distances between them. What a session is
// pointed at, whether it is shot by the synthetic camera (the renderer draws these targets) or by a
// real one (the measurement knows their codes and sizes). Object frame as in the spec: Y up, metres.
#ifndef CIB_PROJECT_TARGET_FIELD_H
#define CIB_PROJECT_TARGET_FIELD_H

#include <string>
#include <vector>

#include "project/project.h"  // DistanceSpec

namespace cib::project {

enum class TargetKind {
  kCoded,    // ArUco marker (DICT_4X4_1000) with a black central circle: identity from the code
  kUncoded,  // black circle with a white centre dot on a white board (thesis Fig. 10a)
  kRetro,    // bright disc on a black board (retro-target, thesis Fig. 10b)
};

// "coded", "uncoded", "retro".
const char* TargetKindName(TargetKind kind);
// The kind of a name; false if it is none of them.
bool TargetKindFromName(const std::string& name, TargetKind* kind);

struct Target {
  std::string id;                  // point id in cib-project/1 ("P01", "SB1")
  TargetKind kind = TargetKind::kCoded;
  int code = -1;                   // ArUco id (coded targets only)
  double center[3] = {0, 0, 0};    // centre of the circle, object frame (m)
  double normal[3] = {1, 0, 0};    // unit normal of the target plane, pointing to the viewer side
  double diameter_m = 0.05;        // diameter of the measured circle (m)
};

struct TargetField {
  std::vector<Target> targets;
  std::vector<DistanceSpec> distances;  // calibrated distances between targets (scale bars)
};

// Initial values of a circular block as the station knows them (tape measure, graduated scale:
// thesis 5.3.1).
struct NominalBlock {
  double omega_deg = 0, phi_deg = 0, kappa_deg = 0;
  double radius_m = 0.5;
};

// What a session is shot of and with, known before its first frame: the camera, the nominal values
// of every block and the target field.
struct SessionSubject {
  std::string name;  // scene or site
  CameraIntrinsics camera;
  std::vector<NominalBlock> blocks;
  TargetField field;
};

}  // namespace cib::project

#endif  // CIB_PROJECT_TARGET_FIELD_H
