// Coded targets of a test field in one photograph: host/measure's coded-target detector (ArUco
// identity, sub-pixel circle centre), the code mapped to the field's point id.
#ifndef CIB_CALIBRATE_FIELD_DETECTION_H
#define CIB_CALIBRATE_FIELD_DETECTION_H

#include <map>

#include "calibrate/calibration_folder.h"

namespace cib::calibrate {

// code_to_point: ArUco id -> point id. Codes not in the map are ignored.
ImagePoints DetectFieldTargets(const cv::Mat& grey, const std::map<int, std::string>& code_to_point,
                               const std::string& image_id);

}  // namespace cib::calibrate

#endif
