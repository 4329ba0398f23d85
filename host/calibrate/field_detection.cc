#include "calibrate/field_detection.h"

#include "measure/coded_detector.h"

namespace cib::calibrate {

ImagePoints DetectFieldTargets(const cv::Mat& grey, const std::map<int, std::string>& code_to_point,
                               const std::string& image_id) {
  ImagePoints out;
  out.image = image_id;
  for (const measure::CodedDetection& d : measure::DetectCoded(grey).found) {
    const auto it = code_to_point.find(d.code);
    if (it == code_to_point.end()) continue;
    out.points.push_back(it->second);
    out.uv.emplace_back(d.circle.u, d.circle.v);
  }
  return out;
}

}  // namespace cib::calibrate
