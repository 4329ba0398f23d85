#include "calibrate/calibration_report.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace cib::calibrate {

namespace {

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

void PlotResiduals(const CalibrationRun& run, const std::string& path) {
  const auto& cam = run.solution.camera;
  const double scale = 900.0 / std::max(cam.width, cam.height);
  const int w = static_cast<int>(cam.width * scale), h = static_cast<int>(cam.height * scale);
  cv::Mat img(h + 60, w + 20, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Point o(10, 40);
  cv::rectangle(img, o, o + cv::Point(w, h), cv::Scalar(120, 120, 120), 1);
  double rmax = 1e-9;
  for (const auto& res : run.residuals)
    for (const auto& r : res) rmax = std::max(rmax, std::hypot(r.x, r.y));
  const double gain = 30.0 / rmax;  // the largest residual is drawn 30 px long
  for (size_t v = 0; v < run.views.size(); ++v)
    for (size_t i = 0; i < run.views[v].uv.size(); ++i) {
      const cv::Point2d& uv = run.views[v].uv[i];
      const cv::Point a = o + cv::Point(static_cast<int>(uv.x * scale), static_cast<int>(uv.y * scale));
      const cv::Point2d& r = run.residuals[v][i];
      cv::circle(img, a, 1, cv::Scalar(0, 0, 0), -1);
      cv::line(img, a, a + cv::Point(static_cast<int>(r.x * gain), static_cast<int>(r.y * gain)), cv::Scalar(200, 60, 0), 1,
               cv::LINE_AA);
    }
  char buf[160];
  std::snprintf(buf, sizeof buf, "reprojection residuals (%s, %d points, RMS %.4f px; longest %.3f px drawn 30 px)",
                run.kind.c_str(), run.observations, run.rms_px, rmax);
  Text(img, buf, {10, 25});
  cv::imwrite(path, img);
}

void PlotDistortion(const CalibrationRun& run, const std::string& path) {
  const auto& c = run.solution.camera;
  const double rmax = std::hypot(std::max(c.cx, c.width - 1 - c.cx), std::max(c.cy, c.height - 1 - c.cy));
  const int n = 200;
  std::vector<double> r(n + 1), dr(n + 1), dp(n + 1);
  double ymin = 0, ymax = 0;
  for (int k = 0; k <= n; ++k) {
    r[k] = rmax * k / n;
    const double r2 = r[k] * r[k];
    dr[k] = r[k] * (c.k1 * r2 + c.k2 * r2 * r2 + c.k3 * r2 * r2 * r2);
    dp[k] = std::hypot(c.p1, c.p2) * r2;
    ymin = std::min({ymin, dr[k], dp[k]});
    ymax = std::max({ymax, dr[k], dp[k]});
  }
  if (ymax - ymin < 1e-6) ymax = ymin + 1;
  const int w = 800, h = 500, left = 70, right = 20, top = 40, bottom = 50;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double x, double y) {
    return cv::Point(left + static_cast<int>((w - left - right) * x / rmax),
                     h - bottom - static_cast<int>((h - top - bottom) * (y - ymin) / (ymax - ymin)));
  };
  cv::rectangle(img, {left, top}, {w - right, h - bottom}, cv::Scalar(0, 0, 0), 1);
  cv::line(img, px(0, 0), px(rmax, 0), cv::Scalar(160, 160, 160), 1);
  for (int k = 1; k <= n; ++k) {
    cv::line(img, px(r[k - 1], dr[k - 1]), px(r[k], dr[k]), cv::Scalar(0, 0, 220), 2, cv::LINE_AA);
    cv::line(img, px(r[k - 1], dp[k - 1]), px(r[k], dp[k]), cv::Scalar(200, 100, 0), 2, cv::LINE_AA);
  }
  char buf[128];
  for (int k = 0; k <= 4; ++k) {
    std::snprintf(buf, sizeof buf, "%.0f", rmax * k / 4);
    Text(img, buf, px(rmax * k / 4, ymin) + cv::Point(-10, 18), 0.4);
    const double y = ymin + (ymax - ymin) * k / 4;
    std::snprintf(buf, sizeof buf, "%.2f", y);
    Text(img, buf, px(0, y) + cv::Point(-60, 4), 0.4);
  }
  Text(img, "correction of the observation (px) against the radius r (px); red: radial r(k1 r^2+k2 r^4+k3 r^6), "
            "blue: decentring |p| r^2",
       {10, 25}, 0.4);
  Text(img, "r (px)", {w / 2, h - 12});
  cv::imwrite(path, img);
}

}  // namespace

std::string CalibrationReportText(const CalibrationRun& run) {
  const CameraSolution& s = run.solution;
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof line, "camera calibration (%s): %zu images, %d image points, %d iterations\n",
                run.method.empty() ? run.kind.c_str() : run.method.c_str(), run.views.size(), run.observations,
                run.solve.iterations);
  o << line;
  if (run.datum == "inner" || run.datum == "inner+distances")
    o << "datum: free network, inner constraints over the targets' approximate coordinates ("
      << (run.datum == "inner" ? "7: the scale is theirs" : "6: the scale from the distances")
      << "); the camera does not depend on the datum\n";
  else if (run.datum == "control")
    o << "datum: control points\n";
  for (const std::string& a : run.alternation) o << "plumb-line alternation: " << a << "\n";
  if (run.detector_sigma) {
    std::snprintf(line, sizeof line,
                  "sigma0 %.4f (every point weighted by its own sigma from the detector, median %.4f px), redundancy %d, "
                  "reprojection RMS %.4f px\n",
                  s.sigma0, run.median_point_sigma_px, s.redundancy, run.rms_px);
    o << line;
    if (run.extra_sigma_px > 0) {
      std::snprintf(line, sizeof line,
                    "  with the detector's sigmas alone sigma0 was %.2f: the image error they do not show (a board not "
                    "flat, the lens beyond the model, JPEG) is %.4f px, added to every point's sigma\n",
                    run.sigma0_detector, run.extra_sigma_px);
      o << line;
    }
  } else {
    std::snprintf(line, sizeof line, "sigma0 %.4f (a-priori image sigma %.4f px), redundancy %d, reprojection RMS %.4f px\n",
                  s.sigma0, run.sigma_px, s.redundancy, run.rms_px);
    o << line;
  }
  if (!run.rejected.empty()) {
    std::snprintf(line, sizeof line, "data snooping: %zu of %d image points rejected (listed under warnings)\n",
                  run.rejected.size(), run.observations);
    o << line;
  }
  if (run.opencv) {
    std::snprintf(line, sizeof line, "OpenCV calibrateCamera (5 parameters) on the same points: RMS %.4f px\n", run.opencv->rms_px);
    o << line;
  }
  o << "\nparameter        value            sigma\n";
  for (const std::string& n : CameraParameterNames()) {
    const auto it = std::find(s.estimated.begin(), s.estimated.end(), n);
    if (it == s.estimated.end() && run.plumb.contains("sigma") && run.plumb["sigma"].contains(n)) {
      std::snprintf(line, sizeof line, "%-6s %18.10g   %.3g (plumb lines)\n", n.c_str(), CameraParameter(s.camera, n),
                    run.plumb["sigma"][n].get<double>());
    } else if (it == s.estimated.end()) {
      std::snprintf(line, sizeof line, "%-6s %18.10g   (held)\n", n.c_str(), CameraParameter(s.camera, n));
    } else {
      std::snprintf(line, sizeof line, "%-6s %18.10g   %.3g\n", n.c_str(), CameraParameter(s.camera, n), s.sigma[it - s.estimated.begin()]);
    }
    o << line;
  }
  o << "\ncorrelations of the estimated camera parameters\n      ";
  for (const std::string& n : s.estimated) {
    std::snprintf(line, sizeof line, "%7s", n.c_str());
    o << line;
  }
  o << "\n";
  for (size_t i = 0; i < s.estimated.size(); ++i) {
    std::snprintf(line, sizeof line, "%-6s", s.estimated[i].c_str());
    o << line;
    for (size_t j = 0; j < s.estimated.size(); ++j) {
      std::snprintf(line, sizeof line, "%7.3f", s.correlation(i, j));
      o << line;
    }
    o << "\n";
  }
  if (!s.warnings.empty() || !run.warnings.empty()) o << "\nwarnings\n";
  for (const std::string& w : run.warnings) o << "  " << w << "\n";
  for (const std::string& w : s.warnings) o << "  " << w << "\n";
  return o.str();
}

std::vector<std::string> WriteCalibrationReport(const CalibrationRun& run, const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::vector<std::string> files;
  const std::string cam = (fs::path(dir) / "camera.json").string();
  std::ofstream(cam) << run.ToJson().dump(1) << "\n";
  files.push_back(cam);
  const std::string txt = (fs::path(dir) / "report.txt").string();
  std::ofstream(txt) << CalibrationReportText(run);
  files.push_back(txt);
  const std::string res = (fs::path(dir) / "residuals.png").string();
  PlotResiduals(run, res);
  files.push_back(res);
  const std::string dis = (fs::path(dir) / "distortion.png").string();
  PlotDistortion(run, dis);
  files.push_back(dis);
  return files;
}

}  // namespace cib::calibrate
