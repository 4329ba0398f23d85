// Files of the plumb-line calibration: the camera input, the rendered session's truth
// (cib-plumb-truth/1) and the calibration output camera.json (cib-camera/1 as the board and field
// methods write it, docs/calibration.md, with "method": "plumb" and the lines). The camera object
// is written by render::CameraToJson (render/scene_io.h).
#ifndef CIB_CALIBRATE_PLUMB_PLUMB_IO_H
#define CIB_CALIBRATE_PLUMB_PLUMB_IO_H

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "adjust/camera_model.h"
#include "calibrate/plumb/plumb_adjust.h"
#include "calibrate/plumb/plumb_render.h"

namespace cib::calibrate::plumb {

// Reads the camera of a file: a cib-project/1 document, or any JSON document with a "camera"
// object (a truth file, a calibration result). The camera is validated by the project parser of
// the adjustment (adjust::InputError naming the field).
adjust::CameraIntrinsics ReadCameraFile(const std::string& path);
// The truth of a rendered session (plumb_render.h).
void WritePlumbTruth(const adjust::CameraIntrinsics& camera, const PlumbRenderOptions& options,
                     const std::vector<PlumbImageTruth>& images, const std::string& path);
// camera.json (cib-camera/1): camera, estimated, fixed, sigma, covariance, correlation, sigma0,
// redundancy, warnings, plus observations, rms_px, images, coverage and the lines.
nlohmann::json PlumbSolutionToJson(const PlumbSolution& solution);

}  // namespace cib::calibrate::plumb

#endif
