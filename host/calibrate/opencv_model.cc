#include "calibrate/opencv_model.h"

#include <opencv2/calib3d.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace cib::calibrate {

using adjust::CameraIntrinsics;

namespace {

// Parameters of the fit, scaled so that each is of order one over the frame (R: half diagonal).
struct Scaled {
  double r;
  CameraIntrinsics Unpack(const Eigen::Matrix<double, 10, 1>& q, const CameraIntrinsics& base) const {
    CameraIntrinsics c = base;
    c.c = q[0], c.cx = q[1], c.cy = q[2], c.a = 1.0 + 1e-3 * q[3], c.b = 1e-3 * q[4];
    c.k1 = q[5] * 1e-2 / (r * r), c.k2 = q[6] * 1e-3 / std::pow(r, 4), c.k3 = q[7] * 1e-4 / std::pow(r, 6);
    c.p1 = q[8] * 1e-3 / r, c.p2 = q[9] * 1e-3 / r;
    return c;
  }
};

}  // namespace

CameraIntrinsics FitOurModelToOpenCv(const cv::Mat& k, const cv::Mat& dist, int width, int height, double* rms_px) {
  std::vector<cv::Point2d> grid, ideal;
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 40; ++j) grid.emplace_back((width - 1) * j / 40.0, (height - 1) * i / 30.0);
  cv::undistortPoints(grid, ideal, k, dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
  CameraIntrinsics base;
  base.width = width, base.height = height;
  const Scaled sc{0.5 * std::hypot(width, height)};
  Eigen::Matrix<double, 10, 1> q = Eigen::Matrix<double, 10, 1>::Zero();
  q[0] = k.at<double>(0, 0), q[1] = k.at<double>(0, 2), q[2] = k.at<double>(1, 2);
  q[3] = 1e3 * (k.at<double>(0, 0) / k.at<double>(1, 1) - 1.0);
  const int n = static_cast<int>(grid.size());
  auto residuals = [&](const Eigen::Matrix<double, 10, 1>& qq) {
    const CameraIntrinsics c = sc.Unpack(qq, base);
    double d[7];
    adjust::DistortionArray(c, d);
    Eigen::VectorXd r(2 * n);
    for (int i = 0; i < n; ++i) {
      double x, y, xc, yc;
      adjust::PixelToImage(c, grid[i].x, grid[i].y, &x, &y);
      adjust::CorrectObservation(d, x, y, &xc, &yc);
      r[2 * i] = xc - c.c * ideal[i].x;
      r[2 * i + 1] = yc + c.c * ideal[i].y;  // OpenCV's y points down
    }
    return r;
  };
  Eigen::VectorXd r = residuals(q);
  for (int it = 0; it < 30; ++it) {
    Eigen::MatrixXd jac(2 * n, 10);
    for (int p = 0; p < 10; ++p) {
      Eigen::Matrix<double, 10, 1> qp = q, qm = q;
      const double h = 1e-5 * std::max(1.0, std::abs(q[p]));
      qp[p] += h, qm[p] -= h;
      jac.col(p) = (residuals(qp) - residuals(qm)) / (2 * h);
    }
    const Eigen::Matrix<double, 10, 1> step = jac.colPivHouseholderQr().solve(-r);
    q += step;
    r = residuals(q);
    if (step.norm() < 1e-12 * (1.0 + q.norm())) break;
  }
  if (rms_px) *rms_px = std::sqrt(r.squaredNorm() / n);
  return sc.Unpack(q, base);
}

void OpenCvProject(const OpenCvCamera& c, double x, double y, double* u, double* v) {
  const double r2 = x * x + y * y;
  const double radial = (1.0 + r2 * (c.k1 + r2 * (c.k2 + r2 * c.k3))) / (1.0 + r2 * (c.k4 + r2 * (c.k5 + r2 * c.k6)));
  const double xd = x * radial + 2.0 * c.p1 * x * y + c.p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + c.p1 * (r2 + 2.0 * y * y) + 2.0 * c.p2 * x * y;
  *u = c.fx * xd + c.cx;
  *v = c.fy * yd + c.cy;
}

namespace {

// The normalised projection (OpenCV's camera: x right, y down) of the ray through observed pixel
// (u, v) in our model: its correction divided by c, y turned down.
void OurNormalisedRay(const CameraIntrinsics& cam, const double dist[7], double u, double v, double* x, double* y) {
  double xi, yi, xc, yc;
  adjust::PixelToImage(cam, u, v, &xi, &yi);
  adjust::CorrectObservation(dist, xi, yi, &xc, &yc);
  *x = xc / cam.c;
  *y = -yc / cam.c;
}

// Worst and RMS distance (px) between the grid pixels and where OpenCV's model puts their rays.
void FitError(const CameraIntrinsics& cam, const OpenCvCamera& o, int nx, int ny, double* rms, double* worst) {
  double dist[7];
  adjust::DistortionArray(cam, dist);
  double sum = 0;
  *worst = 0;
  for (int i = 0; i <= ny; ++i)
    for (int j = 0; j <= nx; ++j) {
      const double u = (cam.width - 1) * j / static_cast<double>(nx), v = (cam.height - 1) * i / static_cast<double>(ny);
      double x, y, uo, vo;
      OurNormalisedRay(cam, dist, u, v, &x, &y);
      OpenCvProject(o, x, y, &uo, &vo);
      const double e2 = (uo - u) * (uo - u) + (vo - v) * (vo - v);
      sum += e2;
      *worst = std::max(*worst, std::sqrt(e2));
    }
  *rms = std::sqrt(sum / ((nx + 1) * (ny + 1)));
}

}  // namespace

OpenCvCamera FitOpenCvToOurModel(const CameraIntrinsics& cam) {
  double dist[7];
  adjust::DistortionArray(cam, dist);
  std::vector<std::array<double, 4>> grid;  // u, v, x, y
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 40; ++j) {
      const double u = (cam.width - 1) * j / 40.0, v = (cam.height - 1) * i / 30.0;
      double x, y;
      OurNormalisedRay(cam, dist, u, v, &x, &y);
      grid.push_back({u, v, x, y});
    }
  // Parameters scaled to order one: focal lengths and centre in px, distortion per unit of the
  // normalised half diagonal.
  const double rn = 0.5 * std::hypot(cam.width, cam.height) / cam.c;
  auto unpack = [&](const Eigen::Matrix<double, 12, 1>& q) {
    OpenCvCamera o;
    o.width = cam.width, o.height = cam.height;
    o.fx = q[0], o.fy = q[1], o.cx = q[2], o.cy = q[3];
    o.k1 = q[4] / (rn * rn), o.k2 = q[5] / std::pow(rn, 4), o.p1 = q[6] / rn, o.p2 = q[7] / rn;
    o.k3 = q[8] / std::pow(rn, 6), o.k4 = q[9] / (rn * rn), o.k5 = q[10] / std::pow(rn, 4), o.k6 = q[11] / std::pow(rn, 6);
    return o;
  };
  Eigen::Matrix<double, 12, 1> q = Eigen::Matrix<double, 12, 1>::Zero();
  q[0] = cam.c, q[1] = cam.c / cam.a, q[2] = cam.cx, q[3] = cam.cy;
  const int n = static_cast<int>(grid.size());
  auto residuals = [&](const Eigen::Matrix<double, 12, 1>& qq) {
    const OpenCvCamera o = unpack(qq);
    Eigen::VectorXd r(2 * n);
    for (int i = 0; i < n; ++i) {
      double u, v;
      OpenCvProject(o, grid[i][2], grid[i][3], &u, &v);
      r[2 * i] = u - grid[i][0];
      r[2 * i + 1] = v - grid[i][1];
    }
    return r;
  };
  // k4..k6 stay 0: the polynomial part already inverts a real lens's distortion to a thousandth of
  // a pixel, and the rational terms would trade off against k1..k3 (a near-singular fit).
  constexpr int kFree = 9;
  Eigen::VectorXd r = residuals(q);
  for (int it = 0; it < 50; ++it) {
    Eigen::MatrixXd jac(2 * n, kFree);
    for (int p = 0; p < kFree; ++p) {
      Eigen::Matrix<double, 12, 1> qp = q, qm = q;
      const double h = 1e-6 * std::max(1.0, std::abs(q[p]));
      qp[p] += h, qm[p] -= h;
      jac.col(p) = (residuals(qp) - residuals(qm)) / (2 * h);
    }
    Eigen::Matrix<double, 12, 1> step = Eigen::Matrix<double, 12, 1>::Zero();
    step.head<kFree>() = jac.colPivHouseholderQr().solve(-r);
    q += step;
    r = residuals(q);
    if (step.norm() < 1e-12 * (1.0 + q.norm())) break;
  }
  OpenCvCamera o = unpack(q);
  FitError(cam, o, 80, 60, &o.fit_rms_px, &o.fit_max_px);
  return o;
}

adjust::Pose<double> PoseFromOpenCv(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat rm;
  cv::Rodrigues(rvec, rm);
  adjust::Pose<double> pose;
  const double flip[3] = {1, -1, -1};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) pose.cam_from_object.m[i][j] = flip[i] * rm.at<double>(i, j);
  for (int j = 0; j < 3; ++j) {
    double s = 0;
    for (int i = 0; i < 3; ++i) s += rm.at<double>(i, j) * tvec.at<double>(i);
    pose.center[j] = -s;
  }
  return pose;
}

OpenCvCalibration CalibrateWithOpenCv(const std::vector<ImagePoints>& views, const std::map<std::string, cv::Point3d>& object,
                                      int width, int height) {
  std::vector<std::vector<cv::Point3f>> obj(views.size());
  std::vector<std::vector<cv::Point2f>> img(views.size());
  for (size_t v = 0; v < views.size(); ++v)
    for (size_t i = 0; i < views[v].points.size(); ++i) {
      const cv::Point3d& p = object.at(views[v].points[i]);
      obj[v].emplace_back(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
      img[v].emplace_back(static_cast<float>(views[v].uv[i].x), static_cast<float>(views[v].uv[i].y));
    }
  OpenCvCalibration out;
  std::vector<cv::Mat> rvecs, tvecs;
  out.rms_px = cv::calibrateCamera(obj, img, cv::Size(width, height), out.camera_matrix, out.dist_coeffs, rvecs, tvecs, 0,
                                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
  for (size_t v = 0; v < views.size(); ++v) out.poses.push_back(PoseFromOpenCv(rvecs[v], tvecs[v]));
  out.rvecs = rvecs;
  out.tvecs = tvecs;
  return out;
}

cv::Point2d ProjectOpenCv(const OpenCvCalibration& cal, size_t view, const cv::Point3d& object) {
  std::vector<cv::Point3d> o{object};
  std::vector<cv::Point2d> p;
  cv::projectPoints(o, cal.rvecs.at(view), cal.tvecs.at(view), cal.camera_matrix, cal.dist_coeffs, p);
  return p[0];
}

}  // namespace cib::calibrate
