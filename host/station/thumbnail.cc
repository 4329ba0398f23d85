#include "station/thumbnail.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

namespace cib::station {

std::string WriteThumbnail(const std::string& session_dir, const FrameRecord& frame, const measure::FrameQuality& q) {
  const cv::Mat grey = cv::imread(session_dir + "/" + frame.file, cv::IMREAD_GRAYSCALE);
  if (grey.empty()) return "";
  constexpr int kWidth = 480;
  const double s = static_cast<double>(kWidth) / grey.cols;
  cv::Mat small, img;
  cv::resize(grey, small, cv::Size(kWidth, std::max(1, static_cast<int>(grey.rows * s))), 0, 0, cv::INTER_AREA);
  cv::cvtColor(small, img, cv::COLOR_GRAY2BGR);
  const cv::Scalar green(40, 200, 40), yellow(0, 230, 255);
  for (const measure::Observation& t : q.targets) {
    const cv::Point c(static_cast<int>(t.u * s), static_cast<int>(t.v * s));
    cv::circle(img, c, std::max(4, static_cast<int>(0.5 * t.diameter_px * s) + 3), green, 2, cv::LINE_AA);
    cv::putText(img, t.point, c + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45, yellow, 1, cv::LINE_AA);
  }
  const std::string label = frame.image_id + ": " + std::to_string(q.targets_found) + " targets" +
                            (q.usable() ? "" : " (unusable)") + (frame.attempt > 0 ? ", re-shot" : "");
  cv::rectangle(img, {0, 0}, {kWidth, 22}, cv::Scalar(0, 0, 0), cv::FILLED);
  cv::putText(img, label, {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  const std::string rel = "thumbs/" + frame.image_id + ".jpg";
  std::error_code ec;
  std::filesystem::create_directories(session_dir + "/thumbs", ec);
  const std::string tmp = session_dir + "/" + rel + ".tmp.jpg";
  if (!cv::imwrite(tmp, img, {cv::IMWRITE_JPEG_QUALITY, 80})) return "";
  std::filesystem::rename(tmp, session_dir + "/" + rel, ec);
  return ec ? "" : rel;
}

}  // namespace cib::station
