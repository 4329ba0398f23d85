#include "render/frame_renderer.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "render/coded_marker.h"
#include "render/imaging_effects.h"

namespace cib::render {
namespace {

using adjust::CameraIntrinsics;
using adjust::Pose;

double Dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Ray from the projection centre through a pixel, intersected with one patch plane: the
// plane-to-image homography (plus the lens correction) applied in reverse.
class PlaneMapping {
 public:
  PlaneMapping(const CameraIntrinsics& cam, const Pose<double>& pose, const FrameRenderer::Patch& p) : cam_(cam) {
    adjust::DistortionArray(cam, dist_);
    const double* rows[3] = {p.e1, p.e2, p.normal};
    double c_minus_o[3];
    for (int i = 0; i < 3; ++i) c_minus_o[i] = pose.center[i] - p.origin[i];
    for (int a = 0; a < 3; ++a) {
      // q = A R^T d_cam: row a of A times column j of R^T = row j of R.
      for (int j = 0; j < 3; ++j) {
        q_[a][j] = rows[a][0] * pose.cam_from_object.m[j][0] + rows[a][1] * pose.cam_from_object.m[j][1] +
                   rows[a][2] * pose.cam_from_object.m[j][2];
      }
      w_[a] = Dot(rows[a], c_minus_o);
    }
  }
  // Plane coordinates (m) of the point seen at pixel (u, v); false if the ray misses forward.
  bool Map(double u, double v, double* s, double* t) const {
    double xc, yc;
    adjust::CorrectObservation(dist_, u - cam_.cx, cam_.cy - v, &xc, &yc);
    const double d[3] = {xc, yc, -cam_.c};
    const double qn = q_[2][0] * d[0] + q_[2][1] * d[1] + q_[2][2] * d[2];
    if (std::abs(qn) < 1e-15) return false;
    const double lambda = -w_[2] / qn;
    if (!(lambda > 0)) return false;
    *s = w_[0] + lambda * (q_[0][0] * d[0] + q_[0][1] * d[1] + q_[0][2] * d[2]);
    *t = w_[1] + lambda * (q_[1][0] * d[0] + q_[1][1] * d[1] + q_[1][2] * d[2]);
    return true;
  }

 private:
  const CameraIntrinsics& cam_;
  double dist_[7];
  double q_[3][3];
  double w_[3];
};

void PlanePoint(const FrameRenderer::Patch& p, double s, double t, double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = p.origin[i] + s * p.e1[i] + t * p.e2[i];
}

}  // namespace

FrameRenderer::FrameRenderer(const Scene& scene) : scene_(scene) {
  CheckScene(scene_);
  patterns_.reserve(scene_.targets.size());
  for (const auto& t : scene_.targets) patterns_.emplace_back(t);
}

std::vector<FrameRenderer::Patch> FrameRenderer::Patches(const Pose<double>& pose) const {
  std::vector<Patch> patches;
  for (size_t i = 0; i < scene_.targets.size(); ++i) {
    const Target& t = scene_.targets[i];
    Patch p;
    for (int k = 0; k < 3; ++k) p.origin[k] = t.center[k], p.normal[k] = t.normal[k];
    TargetAxes(t, p.e1, p.e2);
    p.half_w = p.half_h = patterns_[i].half_extent_m();
    p.target = static_cast<int>(i);
    patches.push_back(p);
  }
  for (const Pole& pole : scene_.poles) {
    // A cylinder seen from the projection centre: the axial plane facing the camera.
    Patch p;
    p.origin[0] = pole.x, p.origin[1] = 0.5 * (pole.y_bottom + pole.y_top), p.origin[2] = pole.z;
    double nx = pose.center[0] - pole.x, nz = pose.center[2] - pole.z;
    const double len = std::hypot(nx, nz);
    if (len < 1e-9) continue;
    nx /= len, nz /= len;
    p.normal[0] = nx, p.normal[1] = 0, p.normal[2] = nz;
    p.e2[0] = 0, p.e2[1] = 1, p.e2[2] = 0;
    p.e1[0] = nz, p.e1[1] = 0, p.e1[2] = -nx;  // e2 x n
    p.half_w = pole.radius_m;
    p.half_h = 0.5 * (pole.y_top - pole.y_bottom);
    p.uniform = kPoleGrey;
    patches.push_back(p);
  }
  // Far to near by horizontal distance from the projection centre (targets sit in front of their poles).
  auto key = [&](const Patch& p) { return std::hypot(p.origin[0] - pose.center[0], p.origin[2] - pose.center[2]); };
  std::stable_sort(patches.begin(), patches.end(), [&](const Patch& a, const Patch& b) { return key(a) > key(b); });
  return patches;
}

void PaintPlanarPatch(const CameraIntrinsics& cam, const Pose<double>& pose, const FrameRenderer::Patch& patch,
                      const std::function<float(double, double)>& value, cv::Mat& refl) {
  const int w = cam.width, h = cam.height;
  // Bounding box from points along the patch outline (edges curve slightly under distortion).
  double umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30;
  int failed = 0, projected = 0;
  const int kEdge = 6;
  for (int side = 0; side < 4; ++side) {
    for (int k = 0; k < kEdge; ++k) {
      const double f = -1.0 + 2.0 * k / kEdge;
      double s = 0, t = 0;
      switch (side) {
        case 0: s = f, t = -1; break;
        case 1: s = 1, t = f; break;
        case 2: s = -f, t = 1; break;
        case 3: s = -1, t = -f; break;
      }
      double pt[3], u, v;
      PlanePoint(patch, s * patch.half_w, t * patch.half_h, pt);
      if (!adjust::ProjectToPixel(cam, pose, pt, &u, &v)) {
        ++failed;
        continue;
      }
      ++projected;
      umin = std::min(umin, u), umax = std::max(umax, u), vmin = std::min(vmin, v), vmax = std::max(vmax, v);
    }
  }
  if (projected == 0) return;
  int u0, u1, v0, v1;
  if (failed > 0) {  // straddles the camera plane: scan the whole frame, the ray test clips
    u0 = 0, u1 = w - 1, v0 = 0, v1 = h - 1;
  } else {
    u0 = std::max(0, static_cast<int>(std::floor(umin - 2))), u1 = std::min(w - 1, static_cast<int>(std::ceil(umax + 2)));
    v0 = std::max(0, static_cast<int>(std::floor(vmin - 2))), v1 = std::min(h - 1, static_cast<int>(std::ceil(vmax + 2)));
  }
  if (u0 > u1 || v0 > v1) return;

  const PlaneMapping map(cam, pose, patch);
  const double hw = patch.half_w, hh = patch.half_h;

  constexpr int kCoarse = 4, kFine = 16;
  for (int v = v0; v <= v1; ++v) {
    float* row = refl.ptr<float>(v);
    for (int u = u0; u <= u1; ++u) {
      double s0, t0, sr, tr, sl, tl, sd, td, su, tu;
      if (!map.Map(u, v, &s0, &t0) || !map.Map(u + 0.5, v, &sr, &tr) || !map.Map(u - 0.5, v, &sl, &tl) ||
          !map.Map(u, v + 0.5, &sd, &td) || !map.Map(u, v - 0.5, &su, &tu))
        continue;
      // Plane coordinates across the pixel: (s, t) = (s0, t0) + J (du, dv), du, dv in [-0.5, 0.5].
      const double jsu = sr - sl, jtu = tr - tl, jsv = sd - su, jtv = td - tu;
      // Quick reject: pixel footprint entirely outside the patch.
      const double rs = 0.5 * (std::abs(jsu) + std::abs(jsv)), rt = 0.5 * (std::abs(jtu) + std::abs(jtv));
      if (std::abs(s0) - rs > hw || std::abs(t0) - rt > hh) continue;
      float first = 0;
      bool uniform_pixel = true;
      double sum = 0;
      int hits = 0;
      // The coarse grid includes the pixel's boundary and corners, so an edge that cuts a corner
      // of the pixel is always noticed (a grid of interior points would miss small corner cuts
      // and bias centres by ~0.01 px).
      for (int i = 0; i <= kCoarse && uniform_pixel; ++i) {
        const double dv = static_cast<double>(i) / kCoarse - 0.5;
        for (int j = 0; j <= kCoarse; ++j) {
          const double du = static_cast<double>(j) / kCoarse - 0.5;
          const float r = value(s0 + jsu * du + jsv * dv, t0 + jtu * du + jtv * dv);
          if (i == 0 && j == 0) first = r;
          if (r != first) {
            uniform_pixel = false;
            break;
          }
        }
      }
      double coverage;
      if (uniform_pixel) {
        if (first < 0) continue;
        coverage = 1.0, sum = first;
      } else {
        for (int i = 0; i < kFine; ++i) {
          const double dv = (i + 0.5) / kFine - 0.5;
          for (int j = 0; j < kFine; ++j) {
            const double du = (j + 0.5) / kFine - 0.5;
            const float r = value(s0 + jsu * du + jsv * dv, t0 + jtu * du + jtv * dv);
            if (r >= 0) sum += r, ++hits;
          }
        }
        coverage = static_cast<double>(hits) / (kFine * kFine);
        sum /= kFine * kFine;
      }
      row[u] = static_cast<float>(row[u] * (1.0 - coverage) + sum);
    }
  }
}

void FrameRenderer::Paint(const Patch& patch, const Pose<double>& pose, cv::Mat& refl) const {
  const TargetPattern* pattern = patch.target >= 0 ? &patterns_[patch.target] : nullptr;
  double c_minus_o[3];
  for (int i = 0; i < 3; ++i) c_minus_o[i] = pose.center[i] - patch.origin[i];
  const bool front = Dot(patch.normal, c_minus_o) > 0;
  const float uniform = pattern ? kBoardBack : patch.uniform;
  const double hw = patch.half_w, hh = patch.half_h;
  PaintPlanarPatch(
      scene_.camera, pose, patch,
      [&](double s, double t) -> float {
        if (std::abs(s) > hw || std::abs(t) > hh) return -1.0f;
        if (pattern && front) return pattern->Reflectance(s, t);
        return uniform;
      },
      refl);
}

cv::Mat FrameRenderer::RenderReflectance(const Pose<double>& pose) const {
  cv::Mat refl(scene_.camera.height, scene_.camera.width, CV_32F, cv::Scalar(scene_.imaging.background));
  for (const Patch& p : Patches(pose)) Paint(p, pose, refl);
  return refl;
}

bool FrameRenderer::Occluded(const std::vector<Patch>& patches, int self, const double from[3],
                             const double to[3]) const {
  const double d[3] = {to[0] - from[0], to[1] - from[1], to[2] - from[2]};
  for (const Patch& p : patches) {
    if (p.target == self && self >= 0) continue;
    const double dn = Dot(p.normal, d);
    if (std::abs(dn) < 1e-12) continue;
    const double o_minus_f[3] = {p.origin[0] - from[0], p.origin[1] - from[1], p.origin[2] - from[2]};
    const double lambda = Dot(p.normal, o_minus_f) / dn;
    if (!(lambda > 1e-9 && lambda < 1.0 - 1e-9)) continue;
    const double q[3] = {from[0] + lambda * d[0] - p.origin[0], from[1] + lambda * d[1] - p.origin[1],
                         from[2] + lambda * d[2] - p.origin[2]};
    if (std::abs(Dot(q, p.e1)) <= p.half_w && std::abs(Dot(q, p.e2)) <= p.half_h) return true;
  }
  return false;
}

std::vector<TargetTruth> FrameRenderer::Truth(const Pose<double>& pose) const {
  const CameraIntrinsics& cam = scene_.camera;
  const std::vector<Patch> patches = Patches(pose);
  std::vector<TargetTruth> out;
  for (size_t i = 0; i < scene_.targets.size(); ++i) {
    const Target& target = scene_.targets[i];
    TargetTruth tt;
    tt.target = static_cast<int>(i);
    if (!adjust::ProjectToPixel(cam, pose, target.center, &tt.u, &tt.v)) continue;
    if (tt.u < -0.5 || tt.v < -0.5 || tt.u > cam.width - 0.5 || tt.v > cam.height - 0.5) continue;
    double e1[3], e2[3];
    TargetAxes(target, e1, e2);
    auto on_plane = [&](double s, double t, double pt[3]) {
      for (int k = 0; k < 3; ++k) pt[k] = target.center[k] + s * e1[k] + t * e2[k];
    };
    const double radius = 0.5 * target.diameter_m;
    // Largest image extent of the circle.
    constexpr int kOutline = 16;
    double pu[kOutline], pv[kOutline];
    bool all_projected = true;
    for (int k = 0; k < kOutline; ++k) {
      const double a = 2 * adjust::kPi * k / kOutline;
      double pt[3];
      on_plane(radius * std::cos(a), radius * std::sin(a), pt);
      if (!adjust::ProjectToPixel(cam, pose, pt, &pu[k], &pv[k])) all_projected = false;
    }
    if (all_projected)
      for (int k = 0; k < kOutline / 2; ++k)
        tt.diameter_px = std::max(tt.diameter_px, std::hypot(pu[k] - pu[k + kOutline / 2], pv[k] - pv[k + kOutline / 2]));
    double to_cam[3] = {pose.center[0] - target.center[0], pose.center[1] - target.center[1],
                        pose.center[2] - target.center[2]};
    const double dist = std::sqrt(Dot(to_cam, to_cam));
    // The part that must be seen whole: the marker of a coded target (its code), the circle with a
    // margin of a quarter diameter otherwise.
    std::vector<std::array<double, 2>> samples;
    const double extent = target.kind == TargetKind::kCoded
                              ? patterns_[i].half_extent_m() * kMarkerCells / kBoardCells
                              : 1.25 * radius;
    for (int a = -2; a <= 2; ++a)
      for (int b = -2; b <= 2; ++b) samples.push_back({extent * a / 2.0, extent * b / 2.0});
    for (int k = 0; k < kOutline; ++k) {
      const double a = 2 * adjust::kPi * k / kOutline;
      samples.push_back({1.25 * radius * std::cos(a), 1.25 * radius * std::sin(a)});
    }
    bool inside = true, occluded = false;
    for (const auto& st : samples) {
      double pt[3], u, v;
      on_plane(st[0], st[1], pt);
      if (!adjust::ProjectToPixel(cam, pose, pt, &u, &v) || u < 1 || v < 1 || u > cam.width - 2 || v > cam.height - 2)
        inside = false;
      if (Occluded(patches, static_cast<int>(i), pose.center, pt)) occluded = true;
    }
    if (Dot(target.normal, to_cam) < std::cos(adjust::DegToRad(70.0)) * dist) {
      tt.why_not = "oblique";
    } else if (!all_projected || !inside) {
      tt.why_not = "outside";
    } else if (occluded) {
      tt.why_not = "occluded";
    } else if (tt.diameter_px < 4.0) {
      tt.why_not = "small";
    } else {
      tt.visible = true;
    }
    out.push_back(tt);
  }
  return out;
}

cv::Mat FinishFrame(cv::Mat img, double white_grey, const FrameConditions& cond) {
  ApplyVignetting(cond.effects.vignetting, img);
  img *= white_grey * cond.gain * cond.effects.exposure;
  if (cond.blur_px > 0.05) cv::GaussianBlur(img, img, cv::Size(0, 0), cond.blur_px, cond.blur_px, cv::BORDER_REPLICATE);
  ApplyMotionBlur(cond.motion_blur_px, cond.motion_blur_angle_deg, img);
  AddSensorNoise(cond.noise_grey, cond.effects.shot_noise, cond.seed, img);
  cv::Mat out;
  img.convertTo(out, CV_8U);  // rounds and saturates to 0..255 (over-exposed whites clip here)
  return JpegRoundTrip(out, cond.effects.jpeg_quality);
}

FrameConditions BlockFrameConditions(const Scene& scene, const BlockPlan& block, double alpha_deg) {
  FrameConditions c;
  c.noise_grey = scene.imaging.noise_grey;
  c.blur_px = scene.imaging.blur_px;
  c.motion_blur_px = scene.imaging.motion_blur_px;
  c.effects = scene.imaging.effects;
  const double sweep = scene.imaging.effects.motion_blur_deg;
  if (sweep <= 0) return c;
  const Pose<double> from = BlockPose(block, alpha_deg - 0.5 * sweep), to = BlockPose(block, alpha_deg + 0.5 * sweep);
  const CameraIntrinsics& cam = scene.camera;
  std::vector<double> du, dv;
  for (const Target& t : scene.targets) {
    double u0, v0, u1, v1;
    if (!adjust::ProjectToPixel(cam, from, t.center, &u0, &v0) || !adjust::ProjectToPixel(cam, to, t.center, &u1, &v1)) continue;
    if (u0 < 0 || v0 < 0 || u0 > cam.width - 1 || v0 > cam.height - 1) continue;
    du.push_back(u1 - u0), dv.push_back(v1 - v0);
  }
  if (du.empty()) return c;
  auto median = [](std::vector<double> x) {
    std::nth_element(x.begin(), x.begin() + static_cast<long>(x.size() / 2), x.end());
    return x[x.size() / 2];
  };
  const double mu = median(du), mv = median(dv);
  c.motion_blur_px = std::hypot(mu, mv);
  c.motion_blur_angle_deg = adjust::RadToDeg(std::atan2(mv, mu));
  return c;
}

RenderedFrame FrameRenderer::Render(const Pose<double>& pose, const FrameConditions& cond) const {
  RenderedFrame out;
  out.image = FinishFrame(RenderReflectance(pose), scene_.imaging.white_grey, cond);
  out.truth = Truth(pose);
  return out;
}

}  // namespace cib::render
