// Calibration sessions of the synthetic camera (issue 8): a planar calibration board
// (render/calibration_board.h) photographed from N poses, and a 3D test field of coded targets
// photographed from a few stations with 90° rolls (thesis 5.4). Every frame is rendered with the
// full camera model of the spec (c, cx, cy, a, b, k1, k2, k3, p1, p2: the observation correction of
// eq. 17/20, inverted per pixel by the renderer), and the exact truth is written beside the frames.
//
// Folder layout (read by `cib calibrate`, docs/calibration.md):
//   DIR/calibration.json  "cib-calibration/1": kind ("board" or "field"), the nominal camera
//                         (size and a nominal c only: what a user knows before calibrating), the
//                         image list, and the board's design or the field's targets (code, nominal
//                         coordinates to 2 cm) and control points (true coordinates, sigma)
//   DIR/<image>.png       8-bit grey frames, <image> = "V00", "V01", ...
//   DIR/truth.json        "cib-project/1": the true camera, one free block with the true poses,
//                         the true points and, as observations, the exact noise-free image points
//
// Board coordinates: render/calibration_board.h.
#ifndef CIB_RENDER_CALIBRATION_SCENES_H
#define CIB_RENDER_CALIBRATION_SCENES_H

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "adjust/camera_model.h"
#include "render/scene.h"

namespace cib::render {

// What a calibration session looks like.
struct CalibrationPlan {
  enum class Kind { kBoard, kField } kind = Kind::kBoard;
  adjust::CameraIntrinsics camera;  // the true camera
  int images = 12;                  // number of photographs
  double max_tilt_deg = 40.0;       // largest tilt of the view to the board / field normal (0: all parallel)
  bool rolls = true;                // turn the camera by 0, 90, 180, 270 deg about its axis between views
  double noise_grey = 1.0;          // sensor noise sigma (grey levels)
  double blur_px = 0.5;             // Gaussian defocus (px)
  ImagingEffects effects;           // exposure, vignetting, photon noise, JPEG (no bar: no motion_blur_deg)
  uint64_t seed = 1;
  // The board's design as in calibration.json (render/calibration_board.h); empty: the default ChArUco.
  nlohmann::json board = nlohmann::json::object();
};

// The default camera of calibration sessions: 800 x 600 px with every parameter of the model present
// (barrel distortion when barrel, else pincushion; decentring, affinity and skew).
adjust::CameraIntrinsics DefaultCalibrationCamera(bool barrel = true);

// Pose of a camera at `center` looking at `target` with `roll_deg` about its axis (0: object Y up
// in the image).
adjust::Pose<double> LookAtPose(const double center[3], const double target[3], double roll_deg);

// The 3D test field: coded targets on a wall and on posts in front of it (m, facing +Z).
Scene CalibrationFieldScene(const adjust::CameraIntrinsics& camera);

// Renders the session into dir (created). Returns the number of frames written. Throws SceneError
// for an invalid plan.
int WriteCalibrationSession(const CalibrationPlan& plan, const std::string& dir);

}  // namespace cib::render

#endif
