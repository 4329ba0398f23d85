// The scene of a synthetic station session: camera, targets (coded, uncoded, retro) on poles,
// walls and columns, occluding poles, the block plan of the station and the imaging conditions.
// Plain data; scene_io.h reads and writes it as JSON (format "cib-scene/1", docs/measure.md).
// Units: metres, degrees (block plan), pixels and grey levels (imaging). Object frame as in the
// spec: Y up, origin at the rotation centre.
#ifndef CIB_RENDER_SCENE_H
#define CIB_RENDER_SCENE_H

#include <stdexcept>
#include <string>
#include <vector>

#include "adjust/camera_model.h"

namespace cib::render {

// Invalid scene input: names the offending field ("targets[3].normal") and the problem.
class SceneError : public std::runtime_error {
 public:
  SceneError(const std::string& field, const std::string& problem) : std::runtime_error(field + ": " + problem) {}
};

enum class TargetKind {
  kCoded,    // ArUco marker (DICT_4X4_1000) with a black central circle: identity from the code
  kUncoded,  // black circle with a white centre dot on a white board (thesis Fig. 10a)
  kRetro,    // bright disc on a black board (retro-target, thesis Fig. 10b)
};

const char* TargetKindName(TargetKind kind);

struct Target {
  std::string id;                  // point id in cib-project/1 ("P01", "SB1")
  TargetKind kind = TargetKind::kCoded;
  int code = -1;                   // ArUco id (coded targets only; see coded_marker.h)
  double center[3] = {0, 0, 0};    // centre of the circle, object frame (m)
  double normal[3] = {1, 0, 0};    // unit normal of the target plane, pointing to the viewer side
  double diameter_m = 0.05;        // diameter of the measured circle (m)
};

// A vertical cylinder (pole, column) that hides what is behind it; rendered dark grey.
struct Pole {
  double x = 0, z = 0;             // axis position in the object frame (m)
  double radius_m = 0.03;          // (m)
  double y_bottom = -1.5, y_top = 2.0;  // extent along Y (m)
};

// Initial values of a block as the station knows them (tape measure, graduated scale: thesis 5.3.1).
struct NominalBlock {
  double omega_deg = 0, phi_deg = 0, kappa_deg = 0;
  double radius_m = 0.5;
};

// One circular block of the session: its true geometry and its stops.
struct BlockPlan {
  std::string id;                  // "I", "II"
  double omega_deg = 0, phi_deg = 0, kappa_deg = 0;  // true R0 (eq. 16)
  double radius_m = 0.5;           // true radius (m)
  double height_m = 0.0;           // true height h of the rotation plane (m)
  int stops = 30;                  // images in the block
  double start_deg = 0.0;          // alpha of the first stop (deg)
  double step_deg = 12.0;          // nominal alpha increment (deg)
  double alpha_jitter_deg = 0.0;   // sigma of the true alpha about the nominal stop (deg)
  NominalBlock nominal;            // what the station reports as initial values
};

// Imaging conditions applied to every frame (the CLI may override noise, blur and seed).
struct Imaging {
  double noise_grey = 2.0;         // sigma of additive Gaussian sensor noise (grey levels, 8 bit)
  double blur_px = 0.5;            // sigma of the Gaussian defocus blur (px); 0 = none
  double motion_blur_px = 0.0;     // length of horizontal motion blur (px); 0 = none
  double exposure_sigma = 0.05;    // relative sigma of the exposure (gain) between frames
  double background = 0.42;        // reflectance of the background (0..1)
  double white_grey = 235.0;       // grey level of reflectance 1 at gain 1
};

struct Distance {
  std::string from, to;            // point ids
  double d_m = 0;                  // calibrated distance (m)
  double sigma_m = 0.0001;         // its sigma (m)
};

struct Scene {
  std::string name;
  adjust::CameraIntrinsics camera;
  Imaging imaging;
  std::vector<BlockPlan> blocks;
  std::vector<Target> targets;
  std::vector<Pole> poles;
  std::vector<Distance> distances;
};

constexpr int kMaxStops = 1000;  // stops per block

// Every value of a scene against what it can physically be; throws SceneError naming the first
// invalid field and its value ("blocks[0].radius: must be > 0 and <= 100 (got 0)").
void CheckScene(const Scene& scene);
// Legal but suspicious values (camera_json.h's camera warnings; a distance far from the distance
// of its targets), one line each naming the field.
std::vector<std::string> SceneWarnings(const Scene& scene);

// Nominal alpha of stop k of a block (deg).
double NominalAlphaDeg(const BlockPlan& block, int stop);

// Pose of a block image at the given alpha (deg), with the block's true R0, r and h.
adjust::Pose<double> BlockPose(const BlockPlan& block, double alpha_deg);

// Image id used everywhere (truth, metadata, measurement): "<block>-<stop, 2 digits>".
std::string ImageId(const BlockPlan& block, int stop);

}  // namespace cib::render

#endif  // CIB_RENDER_SCENE_H
