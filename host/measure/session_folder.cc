#include "measure/session_folder.h"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>

namespace cib::measure {

SessionMeasurer MeasureFolder(const std::string& dir, const MeasureOptions& options) {
  SessionMeasurer m(ReadSessionMeta(dir), options);
  const SessionMeta meta = m.meta();
  for (const auto& b : meta.blocks)
    for (const auto& im : b.images) {
      const std::string path = (std::filesystem::path(dir) / im.file).string();
      cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
      // An unreadable frame is measured as an empty (black) one so that it is reported, not skipped.
      if (grey.empty()) grey = cv::Mat(meta.camera.height, meta.camera.width, CV_8UC1, cv::Scalar(0));
      m.AddFrame(im.id, grey);
    }
  return m;
}

}  // namespace cib::measure
