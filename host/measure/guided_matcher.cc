#include "measure/guided_matcher.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "measure/lsq_match.h"
#include "measure/triangulate.h"

namespace cib::measure {

using nlohmann::json;

std::vector<Blob> DetectBlobs(const cv::Mat& grey, const std::vector<std::array<cv::Point2d, 4>>& markers) {
  std::vector<Blob> out;
  for (int bright = 0; bright < 2; ++bright) {
    cv::Mat bin = bright ? grey > 170 : grey < 60;
    // Coded markers and their quiet zone (board = 8/6 of the marker) are not blobs.
    for (const auto& q : markers) {
      cv::Point2d c = 0.25 * (q[0] + q[1] + q[2] + q[3]);
      std::vector<cv::Point> poly;
      for (const auto& p : q) poly.emplace_back(cv::Point(static_cast<int>(c.x + 1.5 * (p.x - c.x)), static_cast<int>(c.y + 1.5 * (p.y - c.y))));
      cv::fillConvexPoly(bin, poly, cv::Scalar(0));
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(bin, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    for (const auto& c : contours) {
      const double area = cv::contourArea(c);
      if (area < 12 || area > 40000) continue;
      const cv::Rect box = cv::boundingRect(c);
      if (box.x < 2 || box.y < 2 || box.br().x > grey.cols - 3 || box.br().y > grey.rows - 3) continue;
      const cv::Moments m = cv::moments(c);
      const cv::Point2d centre(m.m10 / m.m00, m.m01 / m.m00);
      const double r_eq = std::sqrt(area / M_PI);
      // A disc (or a mild ellipse): every contour point near the equivalent radius. A square's
      // corners are 1.25 r_eq out, an elongated pole far more.
      double dmax = 0, dmin = 1e9;
      for (const auto& p : c) {
        const double d = std::hypot(p.x - centre.x, p.y - centre.y);
        dmax = std::max(dmax, d), dmin = std::min(dmin, d);
      }
      if (dmax > 1.15 * r_eq + 0.7 || dmin < 0.85 * r_eq - 0.7) continue;
      const double r = r_eq + 0.5;  // the threshold sits inside the blurred edge
      CircleGuide g;
      g.plane_to_image = cv::Matx33d(r, 0, centre.x, 0, r, centre.y, 0, 0, 1);
      g.radius = 1.0, g.r_inner = 0.6, g.r_outer = 1.55, g.r_outer_level = 1.3;
      g.rays = std::clamp(static_cast<int>(std::lround(2 * M_PI * r)), 24, 160);
      const CircleFit fit = FitCircle(grey, g);
      if (!fit.ok || fit.edge_rms_px > 0.35) continue;
      const double contrast = fit.outer_grey - fit.inner_grey;
      if (bright ? contrast > -40 : contrast < 40) continue;  // a disc on its board, not a patch of background
      if (fit.semi_major_px > 1.4 * r || fit.semi_minor_px < 0.6 * r) continue;
      Blob b;
      b.centre = {fit.u, fit.v};
      b.radius_px = 0.5 * (fit.semi_major_px + fit.semi_minor_px);
      b.bright = bright;
      b.sigma_px = fit.sigma_u;
      out.push_back(b);
    }
  }
  return out;
}

namespace {

// Perspective bias of the ellipse of a target at x facing the Y axis, seen with a circle radius
// of radius_px: the target plane's homography from four projected plane points.
void EllipseBias(const adjust::CameraIntrinsics& cam, const adjust::Pose<double>& pose, const double x[3],
                 double radius_px, double* bu, double* bv) {
  *bu = *bv = 0;
  const double hd = std::hypot(x[0], x[2]);
  if (hd < 1e-6) return;
  const double n[3] = {-x[0] / hd, 0.0, -x[2] / hd};
  const double e1[3] = {n[2], 0.0, -n[0]}, e2[3] = {0.0, 1.0, 0.0};  // e2 x n = e1
  double pc[3];
  adjust::PointInCamera(pose, x, pc);
  if (!(pc[2] < 0)) return;
  const double radius_m = radius_px * -pc[2] / cam.c;
  std::vector<cv::Point2f> plane, img;
  for (int k = 0; k < 4; ++k) {
    const double s = (k == 0 || k == 3) ? -radius_m : radius_m, t = k < 2 ? -radius_m : radius_m;
    const double p[3] = {x[0] + s * e1[0] + t * e2[0], x[1] + s * e1[1] + t * e2[1], x[2] + s * e1[2] + t * e2[2]};
    double u, v;
    if (!adjust::ProjectToPixel(cam, pose, p, &u, &v)) return;
    plane.emplace_back(static_cast<float>(s / radius_m), static_cast<float>(t / radius_m));
    img.emplace_back(static_cast<float>(u), static_cast<float>(v));
  }
  const cv::Matx33d h(cv::getPerspectiveTransform(plane, img));
  if (!PerspectiveBias(h, 1.0, bu, bv) || std::hypot(*bu, *bv) > 1.0) *bu = *bv = 0;
}

struct PointTrack {
  std::string id;
  bool bright = false;
  double radius_px = 0;
  std::map<int, int> blob_of_frame;  // frame index -> blob index
  double xyz[3] = {0, 0, 0};
};

}  // namespace

std::vector<GuidedObservation> GuidedMeasure(const SessionMeta& meta, const std::vector<GuidedFrame>& frames,
                                             const GuidedOptions& opt, json* report) {
  const auto& cam = meta.camera;
  const int nf = static_cast<int>(frames.size());
  std::vector<adjust::Pose<double>> poses;
  for (const auto& f : frames) poses.push_back(NominalPose(meta.blocks[f.block], meta.blocks[f.block].images[f.index].alpha_deg));
  auto look = [&](int i, double out[3]) {
    for (int k = 0; k < 3; ++k) out[k] = -poses[i].cam_from_object.m[2][k];
  };
  std::vector<std::vector<bool>> used(nf);
  for (int i = 0; i < nf; ++i) used[i].assign(frames[i].blobs.size(), false);
  auto ray = [&](int f, int b) { return PixelRay(cam, poses[f], frames[f].blobs[b].centre.x, frames[f].blobs[b].centre.y); };
  auto project = [&](int f, const double x[3], double* u, double* v) {
    return adjust::ProjectToPixel(cam, poses[f], x, u, v) && *u > 0 && *v > 0 && *u < cam.width - 1 && *v < cam.height - 1;
  };

  std::vector<PointTrack> tracks;
  int pairs_tried = 0;
  for (int f = 0; f < nf; ++f) {
    // The partner: the image of another block that looks most nearly the same way.
    int g = -1;
    double best_dot = std::cos(adjust::DegToRad(20.0));
    double lf[3];
    look(f, lf);
    for (int h = 0; h < nf; ++h) {
      if (frames[h].block == frames[f].block) continue;
      double lh[3];
      look(h, lh);
      const double d = lf[0] * lh[0] + lf[1] * lh[1] + lf[2] * lh[2];
      if (d > best_dot) best_dot = d, g = h;
    }
    if (g < 0) continue;
    for (size_t a = 0; a < frames[f].blobs.size(); ++a) {
      if (used[f][a]) continue;
      int best_b = -1;
      size_t best_support = 0;
      std::vector<std::pair<int, int>> best_list;
      double best_x[3];
      for (size_t b = 0; b < frames[g].blobs.size(); ++b) {
        if (used[g][b] || frames[g].blobs[b].bright != frames[f].blobs[a].bright) continue;
        ++pairs_tried;
        double x[3], u, v;
        if (!Triangulate({ray(f, static_cast<int>(a)), ray(g, static_cast<int>(b))}, x, opt.min_intersection_deg)) continue;
        if (!project(f, x, &u, &v) || std::hypot(u - frames[f].blobs[a].centre.x, v - frames[f].blobs[a].centre.y) > opt.tolerance_px) continue;
        if (!project(g, x, &u, &v) || std::hypot(u - frames[g].blobs[b].centre.x, v - frames[g].blobs[b].centre.y) > opt.tolerance_px) continue;
        std::vector<std::pair<int, int>> support;
        for (int h = 0; h < nf; ++h) {
          if (h == f || h == g || !project(h, x, &u, &v)) continue;
          int near = -1;
          double dn = opt.tolerance_px;
          for (size_t k = 0; k < frames[h].blobs.size(); ++k) {
            const Blob& bl = frames[h].blobs[k];
            if (used[h][k] || bl.bright != frames[f].blobs[a].bright) continue;
            const double d = std::hypot(u - bl.centre.x, v - bl.centre.y);
            if (d < dn) dn = d, near = static_cast<int>(k);
          }
          if (near >= 0) support.push_back({h, near});
        }
        if (support.size() > best_support || best_b < 0) {
          best_support = support.size(), best_b = static_cast<int>(b), best_list = support;
          std::copy(x, x + 3, best_x);
        }
      }
      if (best_b < 0 || static_cast<int>(best_support) < opt.min_support) continue;
      PointTrack t;
      char id[16];
      std::snprintf(id, sizeof id, "N%03d", static_cast<int>(tracks.size()) + 1);
      t.id = id;
      t.bright = frames[f].blobs[a].bright;
      t.radius_px = frames[f].blobs[a].radius_px;
      t.blob_of_frame[f] = static_cast<int>(a);
      t.blob_of_frame[g] = best_b;
      for (const auto& [h, k] : best_list) t.blob_of_frame[h] = k;
      for (const auto& [h, k] : t.blob_of_frame) used[h][k] = true;
      std::vector<Ray> rays;
      for (const auto& [h, k] : t.blob_of_frame) rays.push_back(ray(h, k));
      if (!Triangulate(rays, t.xyz, 0.0)) std::copy(best_x, best_x + 3, t.xyz);
      tracks.push_back(t);
    }
  }

  // Observations: the ellipse centres of the blobs, then NCC + LSQ where no blob was found.
  std::vector<GuidedObservation> out;
  int ncc_tried = 0, ncc_visible = 0, lsq_ok = 0;
  json points = json::array();
  for (const PointTrack& t : tracks) {
    std::map<int, cv::Point2d> at;  // frame -> measured centre
    for (const auto& [h, k] : t.blob_of_frame) {
      const Blob& b = frames[h].blobs[k];
      double bu = 0, bv = 0;
      if (opt.targets_face_centre) EllipseBias(cam, poses[h], t.xyz, b.radius_px, &bu, &bv);
      out.push_back({frames[h].image, t.id, b.centre.x - bu, b.centre.y - bv, b.sigma_px, "ellipse"});
      at[h] = {b.centre.x - bu, b.centre.y - bv};
    }
    const int half = std::max(6, static_cast<int>(std::ceil(1.8 * t.radius_px)));
    int added = 0;
    for (int h = 0; h < nf; ++h) {
      if (at.count(h)) continue;
      double u, v;
      if (!project(h, t.xyz, &u, &v)) continue;
      if (u < half + 4 || v < half + 4 || u > cam.width - half - 5 || v > cam.height - half - 5) continue;
      // Template from the previous image of the sequence that has the point (else the next one).
      int src = -1;
      for (int d = 1; d < nf && src < 0; ++d) {
        for (int cand : {h - d, h + d})
          if (cand >= 0 && cand < nf && frames[cand].block == frames[h].block && at.count(cand)) {
            src = cand;
            break;
          }
      }
      if (src < 0) continue;
      ++ncc_tried;
      const cv::Mat templ = CutTemplate(frames[src].grey, at[src], half);
      const NccResult ncc = NccSearch(frames[h].grey, templ, {u, v}, static_cast<int>(opt.tolerance_px), opt.min_rho);
      if (!ncc.found) continue;
      ++ncc_visible;
      const LsqResult lsq = LsqMatch(frames[h].grey, templ, ncc.position);
      if (!lsq.ok || cv::norm(lsq.position - ncc.position) > 2.0) continue;
      ++lsq_ok;
      // The template's own centre error carries over: add the source observation's variance.
      double src_sigma = 0;
      for (const auto& o : out)
        if (o.point == t.id && o.image == frames[src].image) src_sigma = o.sigma_px;
      const double s2 = 0.5 * (lsq.sigma_u * lsq.sigma_u + lsq.sigma_v * lsq.sigma_v) + src_sigma * src_sigma;
      out.push_back({frames[h].image, t.id, lsq.position.x, lsq.position.y, std::sqrt(s2), "lsq"});
      ++added;
    }
    points.push_back({{"point", t.id}, {"kind", t.bright ? "retro" : "uncoded"},
                      {"ellipse", t.blob_of_frame.size()}, {"lsq", added}});
  }
  if (report)
    *report = {{"points", points}, {"pairs_tried", pairs_tried}, {"ncc_tried", ncc_tried},
               {"ncc_visible", ncc_visible}, {"lsq_accepted", lsq_ok}};
  return out;
}

}  // namespace cib::measure
