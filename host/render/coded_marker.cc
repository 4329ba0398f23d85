#include "render/coded_marker.h"

#include <algorithm>

namespace cib::render {

cv::Ptr<cv::aruco::Dictionary> CodedDictionary() {
  static const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_1000);
  return dict;
}

cv::Mat MarkerBits(int id) {
  auto dict = CodedDictionary();
  return cv::aruco::Dictionary::getBitsFromByteList(dict->bytesList.rowRange(id, id + 1), dict->markerSize);
}

const std::vector<int>& UsableCodes() {
  static const std::vector<int> codes = [] {
    std::vector<int> out;
    auto dict = CodedDictionary();
    for (int id = 0; id < dict->bytesList.rows; ++id) {
      const cv::Mat b = MarkerBits(id);
      if (b.at<uchar>(1, 1) && b.at<uchar>(1, 2) && b.at<uchar>(2, 1) && b.at<uchar>(2, 2)) out.push_back(id);
    }
    return out;
  }();
  return codes;
}

bool IsUsableCode(int id) {
  const auto& c = UsableCodes();
  return std::binary_search(c.begin(), c.end(), id);
}

}  // namespace cib::render
