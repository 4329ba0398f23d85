// Files of the plumb-line calibration: the camera input, the rendered session's truth
// (cib-plumb-truth/1) and the calibration output (cib-calibration/1 with "method": "plumb": the
// spec's camera object plus sigma, correlations, sigma0 and the warnings).
#ifndef CIB_CALIBRATE_PLUMB_PLUMB_IO_H
#define CIB_CALIBRATE_PLUMB_PLUMB_IO_H

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "adjust/camera_model.h"
#include "calibrate/plumb/plumb_adjust.h"
#include "calibrate/plumb/plumb_render.h"

namespace cib::calibrate::plumb {

// The spec's "camera" object (cib-project/1).
nlohmann::json CameraToJson(const adjust::CameraIntrinsics& camera);
// Reads the camera of a file: a cib-project/1 document, or any JSON document with a "camera"
// object (a truth file, a calibration result). The camera is validated by the project parser of
// the adjustment (adjust::InputError naming the field).
adjust::CameraIntrinsics ReadCameraFile(const std::string& path);
// The truth of a rendered session (plumb_render.h).
void WritePlumbTruth(const adjust::CameraIntrinsics& camera, const PlumbRenderOptions& options,
                     const std::vector<PlumbImageTruth>& images, const std::string& path);
// The calibration result document.
nlohmann::json PlumbSolutionToJson(const PlumbSolution& solution);

}  // namespace cib::calibrate::plumb

#endif
