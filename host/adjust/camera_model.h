// Geometry of the circular imaging block and of the camera: the one place where the formulas of
// the thesis (seed 003) and of ../shared/spec/project-format.md are written. Templated on the
// scalar so that Ceres' Jets, plain doubles and the renderer all use the same code.
//
// Frames (spec, "Frames and conventions"):
//  * object frame: origin at the rotation centre, Y up (normal of the rotation plane), X towards the
//    projection centre of the first image of the first circular block, Z = X x Y;
//  * image coordinates (pixels): x = u - cx (right), y = cy - v (up); the camera looks along -z;
//  * pixel coordinates: u column, v row, origin at the centre of the top-left pixel (OpenCV).
#ifndef CIB_ADJUST_CAMERA_MODEL_H
#define CIB_ADJUST_CAMERA_MODEL_H

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "project/camera.h"  // CameraIntrinsics, RotationOrder, camera parameter names

namespace cib::adjust {

using project::CameraIntrinsics;
using project::CameraParameterIndex;
using project::CameraParameterNames;
using project::kCameraParameterCount;
using project::RotationOrder;

// 3x3 matrix, row-major: m[row][col]. Plain arrays keep it usable with any scalar type.
template <typename T>
struct Mat3 {
  T m[3][3];
};

template <typename T>
Mat3<T> Multiply(const Mat3<T>& a, const Mat3<T>& b) {
  Mat3<T> c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
  return c;
}

// Object-to-camera rotation R(omega, phi, kappa) of thesis eq. (16); angles in radians.
template <typename T>
Mat3<T> RotationOpk(const T& omega, const T& phi, const T& kappa) {
  using std::cos;
  using std::sin;
  const T so = sin(omega), co = cos(omega), sp = sin(phi), cp = cos(phi), sk = sin(kappa), ck = cos(kappa);
  Mat3<T> r;
  r.m[0][0] = cp * ck;
  r.m[0][1] = co * sk + so * sp * ck;
  r.m[0][2] = so * sk - co * sp * ck;
  r.m[1][0] = -cp * sk;
  r.m[1][1] = co * ck - so * sp * sk;
  r.m[1][2] = so * ck + co * sp * sk;
  r.m[2][0] = sp;
  r.m[2][1] = -so * cp;
  r.m[2][2] = co * cp;
  return r;
}

// Ry(alpha) of eq. (29): the turn of the bar about the Y axis.
template <typename T>
Mat3<T> RotationAlpha(const T& alpha) {
  using std::cos;
  using std::sin;
  const T c = cos(alpha), s = sin(alpha), z(0.0), one(1.0);
  return Mat3<T>{{{c, z, -s}, {z, one, z}, {s, z, c}}};
}

// Rx(nu) of the refined model (spec): roll of the camera about the bar.
template <typename T>
Mat3<T> RotationNu(const T& nu) {
  using std::cos;
  using std::sin;
  const T c = cos(nu), s = sin(nu), z(0.0), one(1.0);
  return Mat3<T>{{{one, z, z}, {z, c, s}, {z, -s, c}}};
}

// Rz(theta) of the refined model (spec): transversal tilt of the bar.
template <typename T>
Mat3<T> RotationTheta(const T& theta) {
  using std::cos;
  using std::sin;
  const T c = cos(theta), s = sin(theta), z(0.0), one(1.0);
  return Mat3<T>{{{c, s, z}, {-s, c, z}, {z, z, one}}};
}

// Pose of image i of a circular block: object-to-camera rotation and projection centre.
template <typename T>
struct Pose {
  Mat3<T> cam_from_object;  // rows r1, r2, r3 of eq. (15)
  T center[3];              // projection centre in the object frame (m)
};

// Circular block pose (spec "Circular block model"): M_i = Rz(theta) Rx(nu) Ry(alpha),
// R_i = R(omega0, phi0, kappa0) M_i, C_i = (r cos(alpha) cos(theta), h + r sin(theta), -r sin(alpha) cos(theta)).
// The sign of Z follows eq. (31) and the appendices (eq. 27 prints +r sin(alpha): see seeds/README).
// Angles in radians, radius and height in metres.
template <typename T>
Pose<T> CircularPose(const T& omega0, const T& phi0, const T& kappa0, const T& radius, const T& height,
                     const T& alpha, const T& theta, const T& nu,
                     RotationOrder order = RotationOrder::kBlockThenImage) {
  using std::cos;
  using std::sin;
  const Mat3<T> r0 = RotationOpk(omega0, phi0, kappa0);
  const Mat3<T> m = Multiply(RotationTheta(theta), Multiply(RotationNu(nu), RotationAlpha(alpha)));
  Pose<T> pose;
  pose.cam_from_object = order == RotationOrder::kBlockThenImage ? Multiply(r0, m) : Multiply(m, r0);
  pose.center[0] = radius * cos(alpha) * cos(theta);
  pose.center[1] = height + radius * sin(theta);
  pose.center[2] = -radius * sin(alpha) * cos(theta);
  return pose;
}

// Pose of an image of a "free" block: six parameters (omega, phi, kappa in radians; X0, Y0, Z0 in m).
template <typename T>
Pose<T> FreePose(const T& omega, const T& phi, const T& kappa, const T& x0, const T& y0, const T& z0) {
  Pose<T> pose;
  pose.cam_from_object = RotationOpk(omega, phi, kappa);
  pose.center[0] = x0;
  pose.center[1] = y0;
  pose.center[2] = z0;
  return pose;
}

// Angles (omega, phi, kappa) of eq. (16) of an object-to-camera rotation (radians): R[2][0] = sin phi,
// R[2][1] = -sin omega cos phi, R[2][2] = cos omega cos phi, R[0][0] = cos phi cos kappa,
// R[1][0] = -cos phi sin kappa. At phi = +-90 deg (cos phi = 0) only omega + kappa (phi = 90) or
// omega - kappa (phi = -90) is defined; kappa is then returned as 0.
inline void OpkFromRotation(const Mat3<double>& r, double* omega, double* phi, double* kappa) {
  const double s = r.m[2][0] > 1.0 ? 1.0 : (r.m[2][0] < -1.0 ? -1.0 : r.m[2][0]);
  const double cp = std::hypot(r.m[2][1], r.m[2][2]);
  *phi = std::atan2(s, cp);
  if (cp > 1e-12) {
    *omega = std::atan2(-r.m[2][1], r.m[2][2]);
    *kappa = std::atan2(-r.m[1][0], r.m[0][0]);
  } else {
    // Gimbal lock: with kappa = 0, row 1 is (0, cos omega, sin omega).
    *kappa = 0.0;
    *omega = std::atan2(r.m[1][2], r.m[1][1]);
  }
}

// Point in camera coordinates: R (P - C).
template <typename T>
void PointInCamera(const Pose<T>& pose, const T point_in_object[3], T point_in_camera[3]) {
  const T d[3] = {point_in_object[0] - pose.center[0], point_in_object[1] - pose.center[1],
                  point_in_object[2] - pose.center[2]};
  for (int i = 0; i < 3; ++i)
    point_in_camera[i] = pose.cam_from_object.m[i][0] * d[0] + pose.cam_from_object.m[i][1] * d[1] +
                         pose.cam_from_object.m[i][2] * d[2];
}

// Collinearity, eq. (15): ideal image coordinates (pixels, y up) of a point given in camera
// coordinates. Returns false for a point behind the camera (z >= 0: the camera looks along -z).
template <typename T>
bool ProjectCollinear(const T& c, const T point_in_camera[3], T* x, T* y) {
  if (!(point_in_camera[2] < T(0.0))) return false;
  *x = -c * point_in_camera[0] / point_in_camera[2];
  *y = -c * point_in_camera[1] / point_in_camera[2];
  return true;
}

// Correction of an observation (thesis eq. 17 then eq. 20): observed image coordinates (x, y)
// (pixels, principal-point centred, y up) -> corrected (x_corr, y_corr), comparable with the
// collinearity projection. T may be a Jet when intrinsics are self-calibrated; dist holds
// {a, b, k1, k2, k3, p1, p2}.
template <typename T>
void CorrectObservation(const T dist[7], const T& x, const T& y, T* x_corr, T* y_corr) {
  const T& a = dist[0];
  const T& b = dist[1];
  const T& k1 = dist[2];
  const T& k2 = dist[3];
  const T& k3 = dist[4];
  const T& p1 = dist[5];
  const T& p2 = dist[6];
  // eq. (17) with the principal point already removed: x_l = x + b y, y_l = a y.
  const T xl = x + b * y;
  const T yl = a * y;
  // eq. (20): x_l r^-1 (k1 r^3 + k2 r^5 + k3 r^7) = x_l (k1 r^2 + k2 r^4 + k3 r^6).
  const T r2 = xl * xl + yl * yl;
  const T radial = k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
  *x_corr = xl + xl * radial + p1 * (r2 + T(2.0) * xl * xl) + T(2.0) * p2 * xl * yl;
  *y_corr = yl + yl * radial + p2 * (r2 + T(2.0) * yl * yl) + T(2.0) * p1 * xl * yl;
}

// The seven correction parameters of an intrinsics value, in the order CorrectObservation takes.
inline void DistortionArray(const CameraIntrinsics& cam, double dist[7]) {
  dist[0] = cam.a;
  dist[1] = cam.b;
  dist[2] = cam.k1;
  dist[3] = cam.k2;
  dist[4] = cam.k3;
  dist[5] = cam.p1;
  dist[6] = cam.p2;
}

// Self-calibration: the ten interior parameters in one parameter block, in the order of
// project/camera.h's CameraParameterNames (c, cx, cy in px; a, b dimensionless; k1, k2, k3 in px^-2,
// px^-4, px^-6; p1, p2 in px^-1). Entries 3..9 are the dist[7] of CorrectObservation.
inline void CameraToArray(const CameraIntrinsics& cam, double intr[kCameraParameterCount]) {
  intr[0] = cam.c;
  intr[1] = cam.cx;
  intr[2] = cam.cy;
  DistortionArray(cam, intr + 3);
}
inline void CameraFromArray(const double intr[kCameraParameterCount], CameraIntrinsics* cam) {
  cam->c = intr[0];
  cam->cx = intr[1];
  cam->cy = intr[2];
  cam->a = intr[3];
  cam->b = intr[4];
  cam->k1 = intr[5];
  cam->k2 = intr[6];
  cam->k3 = intr[7];
  cam->p1 = intr[8];
  cam->p2 = intr[9];
}

// The observation correction of a raw pixel (u, v) as a function of the interior parameters
// intr[10] (order above), with its analytic Jacobian d(x_corr, y_corr) / d(intr): row-major 2 x 10
// (column 0, c, is zero: c enters the projection, not the correction). Derivation: x = u - cx,
// y = cy - v, x_l = x + b y, y_l = a y (eq. 17), then eq. (20) with r^2 = x_l^2 + y_l^2.
inline void CorrectPixelWithJacobian(const double intr[kCameraParameterCount], double u_px, double v_px,
                                     double* x_corr, double* y_corr, double jac[2 * kCameraParameterCount]) {
  const double a = intr[3], b = intr[4], k1 = intr[5], k2 = intr[6], k3 = intr[7], p1 = intr[8], p2 = intr[9];
  const double x = u_px - intr[1], y = intr[2] - v_px;
  const double xl = x + b * y, yl = a * y;
  const double r2 = xl * xl + yl * yl;
  const double radial = (k1 + (k2 + k3 * r2) * r2) * r2;
  const double d_radial = k1 + (2.0 * k2 + 3.0 * k3 * r2) * r2;  // d(radial)/d(r^2)
  *x_corr = xl * (1.0 + radial) + p1 * (r2 + 2.0 * xl * xl) + 2.0 * p2 * xl * yl;
  *y_corr = yl * (1.0 + radial) + p2 * (r2 + 2.0 * yl * yl) + 2.0 * p1 * xl * yl;
  if (!jac) return;
  // Partials with respect to the affine coordinates (x_l, y_l).
  const double fx_xl = 1.0 + radial + 2.0 * xl * xl * d_radial + 6.0 * p1 * xl + 2.0 * p2 * yl;
  const double fx_yl = 2.0 * xl * yl * d_radial + 2.0 * p1 * yl + 2.0 * p2 * xl;
  const double fy_xl = 2.0 * xl * yl * d_radial + 2.0 * p2 * xl + 2.0 * p1 * yl;
  const double fy_yl = 1.0 + radial + 2.0 * yl * yl * d_radial + 6.0 * p2 * yl + 2.0 * p1 * xl;
  double* jx = jac;
  double* jy = jac + kCameraParameterCount;
  jx[0] = jy[0] = 0.0;
  // cx: x_l -= 1.  cy: x_l += b, y_l += a.
  jx[1] = -fx_xl;
  jy[1] = -fy_xl;
  jx[2] = fx_xl * b + fx_yl * a;
  jy[2] = fy_xl * b + fy_yl * a;
  // a: y_l += y.  b: x_l += y.
  jx[3] = fx_yl * y;
  jy[3] = fy_yl * y;
  jx[4] = fx_xl * y;
  jy[4] = fy_xl * y;
  // k1, k2, k3: x_l r^2n, y_l r^2n.  p1, p2: the decentring terms.
  const double r4 = r2 * r2;
  jx[5] = xl * r2;
  jy[5] = yl * r2;
  jx[6] = xl * r4;
  jy[6] = yl * r4;
  jx[7] = xl * r4 * r2;
  jy[7] = yl * r4 * r2;
  jx[8] = r2 + 2.0 * xl * xl;
  jy[8] = 2.0 * xl * yl;
  jx[9] = 2.0 * xl * yl;
  jy[9] = r2 + 2.0 * yl * yl;
}

// Inverse of CorrectObservation, for rendering: the observed (x, y) whose correction is
// (x_corr, y_corr). Newton's method on the 2x2 system; converges in a few steps for any
// distortion a real lens has. Returns false if it did not converge to 1e-10 px.
inline bool UncorrectObservation(const CameraIntrinsics& cam, double x_corr, double y_corr, double* x,
                                 double* y) {
  double dist[7];
  DistortionArray(cam, dist);
  // Start from the inverse of the linear part (eq. 17).
  double yo = y_corr / cam.a;
  double xo = x_corr - cam.b * yo;
  for (int it = 0; it < 50; ++it) {
    double fx, fy;
    CorrectObservation(dist, xo, yo, &fx, &fy);
    const double ex = fx - x_corr, ey = fy - y_corr;
    if (std::abs(ex) < 1e-10 && std::abs(ey) < 1e-10) {
      *x = xo;
      *y = yo;
      return true;
    }
    // Numerical Jacobian (central differences, 1e-4 px): the function is a low-order polynomial.
    const double h = 1e-4;
    double fxp, fyp, fxm, fym, gxp, gyp, gxm, gym;
    CorrectObservation(dist, xo + h, yo, &fxp, &fyp);
    CorrectObservation(dist, xo - h, yo, &fxm, &fym);
    CorrectObservation(dist, xo, yo + h, &gxp, &gyp);
    CorrectObservation(dist, xo, yo - h, &gxm, &gym);
    const double j11 = (fxp - fxm) / (2 * h), j21 = (fyp - fym) / (2 * h);
    const double j12 = (gxp - gxm) / (2 * h), j22 = (gyp - gym) / (2 * h);
    const double det = j11 * j22 - j12 * j21;
    if (!(std::abs(det) > 1e-12)) return false;
    xo -= (j22 * ex - j12 * ey) / det;
    yo -= (-j21 * ex + j11 * ey) / det;
  }
  return false;
}

// Pixel <-> image coordinates (spec): x = u - cx, y = cy - v.
inline void PixelToImage(const CameraIntrinsics& cam, double u, double v, double* x, double* y) {
  *x = u - cam.cx;
  *y = cam.cy - v;
}
inline void ImageToPixel(const CameraIntrinsics& cam, double x, double y, double* u, double* v) {
  *u = cam.cx + x;
  *v = cam.cy - y;
}

// Where a point appears in the image (pixel coordinates, with distortion): collinearity, then the
// inverse of the observation correction. Returns false behind the camera or if the inversion fails.
inline bool ProjectToPixel(const CameraIntrinsics& cam, const Pose<double>& pose, const double point_in_object[3],
                           double* u, double* v) {
  double pc[3], xc = 0.0, yc = 0.0, x = 0.0, y = 0.0;  // initialised: keeps -Wuninitialized quiet when inlined
  PointInCamera(pose, point_in_object, pc);
  if (!ProjectCollinear(cam.c, pc, &xc, &yc)) return false;
  if (!UncorrectObservation(cam, xc, yc, &x, &y)) return false;
  ImageToPixel(cam, x, y, u, v);
  return true;
}

// What is legal in a camera but suspicious, one line naming each value (docs/adjust.md, "Refused
// input and warnings"): a distortion (eq. 20) that moves an image corner by more than the frame's
// diagonal, an affinity a more than 5 % from 1 or a skew b beyond 0.05 (a lens's are within 0.1 %).
inline std::vector<std::string> CameraWarnings(const CameraIntrinsics& cam, const std::string& field = "camera") {
  std::vector<std::string> out;
  char line[320];
  const double diagonal = std::hypot(cam.width, cam.height);
  double dist[7];
  DistortionArray(cam, dist);
  double worst = 0.0, worst_u = 0.0, worst_v = 0.0;
  for (const double u : {-0.5, cam.width - 0.5})
    for (const double v : {-0.5, cam.height - 0.5}) {
      double x, y, xc, yc;
      PixelToImage(cam, u, v, &x, &y);
      CorrectObservation(dist, x, y, &xc, &yc);
      const double xl = x + cam.b * y, yl = cam.a * y;  // eq. 17 alone: the distortion is the rest
      const double moved = std::hypot(xc - xl, yc - yl);
      if (!(moved <= worst)) worst = moved, worst_u = u, worst_v = v;
    }
  if (!(worst <= diagonal)) {
    std::snprintf(line, sizeof line,
                  "%s: the distortion (k1 = %g, k2 = %g, k3 = %g, p1 = %g, p2 = %g) moves the image corner (%g, %g) by "
                  "%.3g px, more than the frame's diagonal (%.0f px)",
                  field.c_str(), cam.k1, cam.k2, cam.k3, cam.p1, cam.p2, worst_u, worst_v, worst, diagonal);
    out.push_back(line);
  }
  if (!(std::abs(cam.a - 1.0) <= 0.05)) {
    std::snprintf(line, sizeof line, "%s.a = %g is far from 1 (a lens's affinity is within 0.1 %%)", field.c_str(), cam.a);
    out.push_back(line);
  }
  if (!(std::abs(cam.b) <= 0.05)) {
    std::snprintf(line, sizeof line, "%s.b = %g is far from 0 (a lens's skew is within 0.001)", field.c_str(), cam.b);
    out.push_back(line);
  }
  return out;
}

constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

}  // namespace cib::adjust

#endif  // CIB_ADJUST_CAMERA_MODEL_H
