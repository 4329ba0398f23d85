// The scene of a synthetic station session: camera, the target field (coded, uncoded, retro
// targets on poles, walls and columns, and the distances between them), occluding poles, the block
// plan of the station and the imaging conditions.
// Plain data; scene_io.h reads and writes it as JSON (format "cib-scene/1", docs/measure.md).
// Units: metres, degrees (block plan), pixels and grey levels (imaging). Object frame as in the
// spec: Y up, origin at the rotation centre.
#ifndef CIB_RENDER_SCENE_H
#define CIB_RENDER_SCENE_H

#include <stdexcept>
#include <string>
#include <vector>

#include "adjust/camera_model.h"
#include "render/imaging_effects.h"
#include "project/target_field.h"

namespace cib::render {

// Invalid scene input: names the offending field ("targets[3].normal") and the problem.
class SceneError : public std::runtime_error {
 public:
  SceneError(const std::string& field, const std::string& problem) : std::runtime_error(field + ": " + problem) {}
};

// The targets and distances are the neutral target field of host/project (project/target_field.h),
// which the station's session description and the measurement read too.
using project::Target;
using project::TargetField;
using project::TargetKind;
using project::TargetKindName;
constexpr double kDefaultDistanceSigmaM = 0.0001;  // sigma of a scene's distance when not given (m)

// A vertical cylinder (pole, column) that hides what is behind it; rendered dark grey.
struct Pole {
  double x = 0, z = 0;             // axis position in the object frame (m)
  double radius_m = 0.03;          // (m)
  double y_bottom = -1.5, y_top = 2.0;  // extent along Y (m)
};

using project::NominalBlock;  // initial values of a block as the station knows them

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
  ImagingEffects effects;          // what real cameras do: exposure, vignetting, photon noise, bar motion, JPEG
};

struct Scene {
  std::string name;
  adjust::CameraIntrinsics camera;
  Imaging imaging;
  std::vector<BlockPlan> blocks;
  TargetField field;               // the targets and the calibrated distances between them
  std::vector<Pole> poles;
};

constexpr int kMaxStops = 1000;  // stops per block

// What the station knows of a session shot of this scene: its camera, the blocks' nominal values
// and the target field (what station/session_plan.h describes the session with).
project::SessionSubject SessionSubjectOf(const Scene& scene);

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
