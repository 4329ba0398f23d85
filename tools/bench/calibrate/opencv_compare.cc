// Real photographs: `cib calibrate board` side by side with OpenCV's own calibration of the same
// chessboard photographs (docs/benchmarks.md, issue 12). For each folder (calibration.json with a
// "chessboard" board, e.g. written by opencv_samples.sh for Debian's opencv-doc photographs):
//   * ours: our detection (findChessboardCornersSB + the least-squares corner fit with its sigma),
//     the self-calibrating adjustment in our model, sigma0, the extra image error;
//   * OpenCV: its sample's pipeline (findChessboardCorners, cornerSubPix 11 x 11, calibrateCamera),
//     its reprojection RMS, and calibrateCamera on our points;
//   * every parameter of our model: ours with its sigma, OpenCV's converted into our model (the fit
//     of opencv_model.h over the frame), the difference in units of our sigma.
//   opencv_compare DIR [DIR...]
#include <cmath>
#include <cstdio>
#include <iostream>

#include "calibrate/calibrate.h"
#include "calibrate/camera_solution.h"
#include "calibrate/opencv_model.h"

using namespace cib;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: opencv_compare DIR [DIR...]\n";
    return 2;
  }
  for (int a = 1; a < argc; ++a) {
    const std::string dir = argv[a];
    try {
      const calibrate::CalibrationFolder folder = calibrate::ReadCalibrationFolder(dir);
      const nlohmann::json board = folder.doc.value("board", nlohmann::json::object());
      if (board.value("pattern", "") != "chessboard") throw calibrate::CalibrationError(dir + ": not a chessboard folder");
      const int nx = board["inner_corners"][0], ny = board["inner_corners"][1];
      const calibrate::CalibrationRun ours = calibrate::Calibrate(folder, calibrate::CalibrateOptions{});
      const calibrate::OpenCvChessboardRun cv =
          calibrate::CalibrateChessboardWithOpenCv(folder, nx, ny, board["square"].get<double>());
      double fit_rms = 0;
      const adjust::CameraIntrinsics converted = calibrate::FitOurModelToOpenCv(
          cv.calibration.camera_matrix, cv.calibration.dist_coeffs, folder.nominal.width, folder.nominal.height, &fit_rms);
      std::printf("### %s\n\n", dir.c_str());
      std::printf("| | photographs used | points | reprojection RMS (px) | sigma0 | extra image error (px) |\n|---|---:|---:|---:|---:|---:|\n");
      std::printf("| ours | %zu of %zu | %d | %.4f | %.3f (detector's sigmas alone %.2f) | %.4f |\n", ours.views.size(),
                  folder.images.size(), ours.observations - static_cast<int>(ours.rejected.size()), ours.rms_px,
                  ours.solution.sigma0, ours.sigma0_detector, ours.extra_sigma_px);
      std::printf("| OpenCV (its pipeline) | %zu of %zu | %d | %.4f | | |\n", cv.images.size(), folder.images.size(), cv.points,
                  cv.calibration.rms_px);
      std::printf("| OpenCV on our points | %zu | %d | %.4f | | |\n\n", ours.views.size(), ours.observations,
                  ours.opencv ? ours.opencv->rms_px : 0.0);
      // OpenCV's calibrateCamera on our points, converted too: what differs then is the model alone.
      const adjust::CameraIntrinsics same_points = calibrate::FitOurModelToOpenCv(
          ours.opencv->camera_matrix, ours.opencv->dist_coeffs, folder.nominal.width, folder.nominal.height);
      std::printf("| parameter | ours | sigma (ours) | OpenCV in our model | difference / sigma | OpenCV on our points, in our model | difference / sigma |\n"
                  "|---|---:|---:|---:|---:|---:|---:|\n");
      const calibrate::CameraSolution& s = ours.solution;
      int within = 0, within_same = 0;
      for (size_t i = 0; i < s.estimated.size(); ++i) {
        const std::string& n = s.estimated[i];
        const double mine = calibrate::CameraParameter(s.camera, n);
        const double d = (calibrate::CameraParameter(converted, n) - mine) / s.sigma[i];
        const double d_same = (calibrate::CameraParameter(same_points, n) - mine) / s.sigma[i];
        within += std::abs(d) <= 3.0;
        within_same += std::abs(d_same) <= 3.0;
        std::printf("| %s | %.6g | %.3g | %.6g | %+.2f | %.6g | %+.2f |\n", n.c_str(), mine, s.sigma[i],
                    calibrate::CameraParameter(converted, n), d, calibrate::CameraParameter(same_points, n), d_same);
      }
      std::printf("\nWithin 3 sigma (ours): %d of %zu against OpenCV's pipeline, %d of %zu against OpenCV on our points.\n",
                  within, s.estimated.size(), within_same, s.estimated.size());
      // The distortion as a function (the coefficients of two different models are not comparable
      // one by one): the radial + decentring correction of ours and of OpenCV's (converted) at radii
      // towards the corner, along the diagonal.
      std::printf("\n| radius (px) | our correction (px) | OpenCV's (its pipeline) | OpenCV's (our points) |\n|---:|---:|---:|---:|\n");
      const double corner = std::hypot(0.5 * folder.nominal.width, 0.5 * folder.nominal.height);
      for (const double f : {0.25, 0.5, 0.75, 1.0}) {
        auto correction = [&](const adjust::CameraIntrinsics& c) {
          double d[7], xc, yc;
          adjust::DistortionArray(c, d);
          const double x = f * corner / std::sqrt(2.0), y = x;
          adjust::CorrectObservation(d, x, y, &xc, &yc);
          return std::hypot(xc - x, yc - y);
        };
        std::printf("| %.0f | %.3f | %.3f | %.3f |\n", f * corner, correction(s.camera), correction(converted), correction(same_points));
      }
      const cv::Mat& k = cv.calibration.camera_matrix;
      const cv::Mat& dist = cv.calibration.dist_coeffs;
      const cv::Mat& sd = cv.sigma_intrinsics;
      std::printf("\nOpenCV's own: fx %.3f +- %.3f, fy %.3f +- %.3f, cx %.3f +- %.3f, "
                  "cy %.3f +- %.3f, k1 %.5f +- %.5f, k2 %.5f +- %.5f, p1 %.6f +- %.6f, p2 %.6f +- %.6f, k3 %.5f +- %.5f; "
                  "its model converted into ours with a fit RMS of %.4f px over the frame.\n\n",
                  k.at<double>(0, 0), sd.at<double>(0), k.at<double>(1, 1), sd.at<double>(1),
                  k.at<double>(0, 2), sd.at<double>(2), k.at<double>(1, 2), sd.at<double>(3), dist.at<double>(0), sd.at<double>(4),
                  dist.at<double>(1), sd.at<double>(5), dist.at<double>(2), sd.at<double>(6), dist.at<double>(3), sd.at<double>(7),
                  dist.at<double>(4), sd.at<double>(8), fit_rms);
      for (const std::string& w : ours.warnings) std::printf("* %s\n", w.c_str());
      std::printf("\n");
    } catch (const std::exception& e) {
      std::cerr << dir << ": " << e.what() << "\n";
      return 2;
    }
  }
  return 0;
}
