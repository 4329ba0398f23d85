#include "measure/session_measurer.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include "common/json_fields.h"
#include "measure/triangulate.h"

namespace cib::measure {

using nlohmann::json;

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  return v[m];
}

}  // namespace

bool FrameQuality::usable() const {
  for (const auto& f : flags)
    if (f != "no_targets") return false;
  return true;
}

void MeasureOptions::Check() const {
  using json_fields::Bounds;
  auto check = [](const char* name, double v, const Bounds& b) {
    if (!b.Contains(v)) throw MeasureError(name, b.Text() + " (got " + json_fields::Describe(v) + ")");
  };
  check("black_grey", black_grey, json_fields::Within(0, 255));
  check("saturated_fraction", saturated_fraction, json_fields::Within(0, 1));
  check("clipped_grey", clipped_grey, json_fields::Within(0, 255));
  check("max_blur_sigma_px", max_blur_sigma_px, json_fields::Positive());
  check("stop_check_fraction", stop_check_fraction, json_fields::Positive());
  check("min_sigma_px", min_sigma_px, json_fields::Positive());
  check("min_intersection_deg", min_intersection_deg, json_fields::Within(0, 90));
  check("max_first_residual_px", max_first_residual_px, json_fields::Positive());
}

SessionMeasurer::SessionMeasurer(SessionMeta meta, MeasureOptions options) : meta_(std::move(meta)), opt_(options) {
  opt_.Check();
  for (const auto& t : meta_.targets)
    if (t.kind != "coded") has_uncoded_ = true;
}

FrameQuality SessionMeasurer::AddFrame(const std::string& image_id, const cv::Mat& grey) {
  FrameState st;
  if (!meta_.Find(image_id, &st.block, &st.image)) throw MeasureError(image_id, "image id not in the session metadata");
  FrameQuality& q = st.quality;
  q.image = image_id;
  if (grey.empty() || grey.type() != CV_8UC1) throw MeasureError(image_id, "frame must be 8-bit grey");
  if (grey.cols != meta_.camera.width || grey.rows != meta_.camera.height) {
    q.flags.push_back("wrong_size");
  } else {
    // Exposure: histogram tails.
    const int hist_size = 256;
    float range[] = {0, 256};
    const float* ranges = range;
    cv::Mat hist;
    const int channels = 0;
    cv::calcHist(&grey, 1, &channels, cv::Mat(), hist, 1, &hist_size, &ranges);
    const double n = static_cast<double>(grey.total());
    double dark = 0;
    for (int i = 0; i < static_cast<int>(opt_.black_grey); ++i) dark += hist.at<float>(i);
    q.saturated_fraction = (hist.at<float>(254) + hist.at<float>(255)) / n;
    q.mean_grey = cv::mean(grey)[0];
    if (dark / n > 0.95) q.flags.push_back("black");
    if (q.saturated_fraction > opt_.saturated_fraction) q.flags.push_back("saturated");

    const CodedResult coded = DetectCoded(grey, opt_.coded);
    q.codes_read = static_cast<int>(coded.found.size() + coded.failed.size());
    std::vector<double> blur, sigma;
    std::set<int> seen;
    for (const auto& d : coded.found) {
      const auto it = meta_.target_of_code.find(d.code);
      if (it == meta_.target_of_code.end()) {
        ++q.targets_rejected;
        q.notes.push_back("code " + std::to_string(d.code) + ": not a target of this session");
        continue;
      }
      const std::string& point = meta_.targets[it->second].point;
      if (!seen.insert(d.code).second) {
        ++q.targets_rejected;
        q.notes.push_back(point + ": code read twice");
        continue;
      }
      // A clipped white surround is clipped all round the circle: the mid level moves, the
      // centre does not. Noted, kept (a saturated frame is flagged as a whole).
      if (d.circle.outer_grey >= opt_.clipped_grey) q.notes.push_back(point + ": white clipped (kept)");
      Observation o;
      o.image = image_id;
      o.point = point;
      o.u = d.circle.u, o.v = d.circle.v;
      o.sigma_px = std::max(opt_.min_sigma_px, std::sqrt(0.5 * (d.circle.sigma_u * d.circle.sigma_u +
                                                                 d.circle.sigma_v * d.circle.sigma_v)));
      o.diameter_px = d.circle.semi_major_px + d.circle.semi_minor_px;
      st.obs.push_back(o);
      blur.push_back(d.circle.blur_sigma_px);
      sigma.push_back(o.sigma_px);
    }
    for (const auto& d : coded.failed) {
      ++q.targets_rejected;
      const auto it = meta_.target_of_code.find(d.code);
      q.notes.push_back((it == meta_.target_of_code.end() ? "code " + std::to_string(d.code) : meta_.targets[it->second].point) +
                        ": " + d.circle.why);
      if (d.circle.blur_sigma_px > 0) blur.push_back(d.circle.blur_sigma_px);
    }
    if (has_uncoded_) {
      std::vector<std::array<cv::Point2d, 4>> markers;
      for (const auto& d : coded.found) markers.push_back(d.corners);
      for (const auto& d : coded.failed) markers.push_back(d.corners);
      GuidedFrame gf;
      gf.image = image_id, gf.block = st.block, gf.index = st.image;
      gf.grey = grey.clone();
      gf.blobs = DetectBlobs(grey, markers);
      guided_frames_[image_id] = std::move(gf);
    }
    q.targets_found = static_cast<int>(st.obs.size());
    q.blur_sigma_px = Median(blur);
    double s = 0;
    for (double x : sigma) s += x;
    q.mean_sigma_px = sigma.empty() ? 0 : s / sigma.size();
    if (!blur.empty() && q.blur_sigma_px > opt_.max_blur_sigma_px) q.flags.push_back("blurred");
    if (st.obs.empty() && q.flags.empty()) q.flags.push_back("no_targets");
  }
  return Store(std::move(st));
}

FrameQuality SessionMeasurer::AddUnreadable(const std::string& image_id, const std::string& reason) {
  FrameState st;
  if (!meta_.Find(image_id, &st.block, &st.image)) throw MeasureError(image_id, "image id not in the session metadata");
  st.quality.image = image_id;
  st.quality.flags.push_back("unreadable");
  st.quality.notes.push_back(reason);
  return Store(std::move(st));
}

FrameQuality SessionMeasurer::Store(FrameState st) {
  const std::string image_id = st.quality.image;
  if (frames_.count(image_id) == 0) order_.push_back(image_id);
  const int block = st.block;
  frames_[image_id] = std::move(st);
  if (BlockComplete(meta_.blocks[block].id)) {
    CheckStops(block);
    bool all = true;
    for (const auto& b : meta_.blocks) all = all && BlockComplete(b.id);
    if (all && has_uncoded_) RunGuided();
  }
  return frames_[image_id].quality;
}

void SessionMeasurer::RunGuided() {
  std::vector<GuidedFrame> frames;
  for (const auto& b : meta_.blocks)
    for (const auto& im : b.images) {
      const auto it = guided_frames_.find(im.id);
      if (it != guided_frames_.end() && frames_.at(im.id).quality.usable()) frames.push_back(it->second);
    }
  guided_obs_.clear();
  for (const GuidedObservation& g : GuidedMeasure(meta_, frames, opt_.guided, &guided_report_)) {
    Observation o;
    o.image = g.image, o.point = g.point, o.u = g.u, o.v = g.v;
    o.sigma_px = std::max(opt_.min_sigma_px, g.sigma_px);
    guided_obs_.push_back(o);
  }
}

bool SessionMeasurer::BlockComplete(const std::string& block_id) const {
  for (const auto& b : meta_.blocks) {
    if (b.id != block_id) continue;
    for (const auto& im : b.images)
      if (!frames_.count(im.id)) return false;
    return true;
  }
  return false;
}

double SessionMeasurer::StopResidual(const FrameState& f, int block, double alpha_deg,
                                     const std::vector<const FrameState*>& others) const {
  const BlockMeta& bm = meta_.blocks[block];
  const adjust::Pose<double> pose = NominalPose(bm, alpha_deg);
  std::vector<double> res;
  for (const Observation& o : f.obs) {
    // The point from every pair of other frames that see it; the pair that fits best speaks for
    // the point, so one wrong frame among the others does not condemn an honest one.
    std::vector<Ray> rays;
    for (const FrameState* g : others)
      for (const Observation& p : g->obs)
        if (p.point == o.point)
          rays.push_back(PixelRay(meta_.camera, NominalPose(bm, bm.images[g->image].alpha_deg), p.u, p.v));
    double best = -1;
    for (size_t i = 0; i < rays.size(); ++i)
      for (size_t j = i + 1; j < rays.size(); ++j) {
        double x[3], u, v;
        if (!Triangulate({rays[i], rays[j]}, x, 0.02)) continue;
        const double r = adjust::ProjectToPixel(meta_.camera, pose, x, &u, &v) ? std::hypot(u - o.u, v - o.v) : 1e4;
        if (best < 0 || r < best) best = r;
      }
    if (best >= 0) res.push_back(best);
  }
  return res.empty() ? -1.0 : Median(res);
}

void SessionMeasurer::CheckStops(int block) {
  const BlockMeta& bm = meta_.blocks[block];
  // One stop's image shift, from the nominal step.
  std::vector<double> steps;
  for (size_t i = 1; i < bm.images.size(); ++i) steps.push_back(std::abs(bm.images[i].alpha_deg - bm.images[i - 1].alpha_deg));
  const double step_deg = steps.empty() ? 12.0 : std::max(0.5, Median(steps));
  const double limit_px = std::max(10.0, opt_.stop_check_fraction * meta_.camera.c * std::tan(adjust::DegToRad(step_deg)));
  std::set<std::string> excluded;
  for (int round = 0; round < static_cast<int>(bm.images.size()); ++round) {
    std::vector<FrameState*> candidates;
    for (const auto& im : bm.images) {
      FrameState& f = frames_.at(im.id);
      if (!f.quality.usable() || excluded.count(im.id)) continue;
      candidates.push_back(&f);
    }
    double worst = -1;
    FrameState* worst_frame = nullptr;
    for (FrameState* f : candidates) {
      std::vector<const FrameState*> others;
      for (FrameState* g : candidates)
        if (g != f) others.push_back(g);
      const double r = StopResidual(*f, block, bm.images[f->image].alpha_deg, others);
      f->quality.stop_check_px = r;
      if (r > worst) worst = r, worst_frame = f;
    }
    if (!worst_frame || worst <= limit_px) break;
    // Set it aside, and say which alpha it fits best.
    std::vector<const FrameState*> others;
    for (FrameState* g : candidates)
      if (g != worst_frame) others.push_back(g);
    const double nominal = bm.images[worst_frame->image].alpha_deg;
    double best = 1e30, best_off = 0;
    for (double off = -2.5 * step_deg; off <= 2.5 * step_deg; off += 0.25) {
      const double r = StopResidual(*worst_frame, block, nominal + off, others);
      if (r >= 0 && r < best) best = r, best_off = off;
    }
    worst_frame->quality.alpha_offset_deg = best_off;
    worst_frame->quality.flags.push_back("wrong_stop");
    excluded.insert(bm.images[worst_frame->image].id);
  }
  // A frame next to a wrong one may have been condemned only because its points' other views
  // included the wrong frame: check each set-aside frame again against the frames still trusted,
  // and take it back if it now fits.
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<const FrameState*> trusted;
    for (const auto& im : bm.images) {
      const FrameState& f = frames_.at(im.id);
      if (f.quality.usable() && !excluded.count(im.id)) trusted.push_back(&f);
    }
    for (const auto& im : bm.images) {
      if (!excluded.count(im.id)) continue;
      FrameState& f = frames_.at(im.id);
      const double r = StopResidual(f, block, im.alpha_deg, trusted);
      if (r >= 0 && r <= limit_px) {
        f.quality.flags.erase(std::find(f.quality.flags.begin(), f.quality.flags.end(), std::string("wrong_stop")));
        f.quality.alpha_offset_deg = 0;
        f.quality.stop_check_px = r;
        excluded.erase(im.id);
        changed = true;
        break;
      }
    }
  }
}

std::vector<FrameQuality> SessionMeasurer::Qualities() const {
  std::vector<FrameQuality> out;
  for (const auto& id : order_) out.push_back(frames_.at(id).quality);
  return out;
}

std::vector<Observation> SessionMeasurer::Observations() const {
  std::vector<Observation> out;
  for (const auto& id : order_) {
    const FrameState& f = frames_.at(id);
    if (!f.quality.usable()) continue;
    out.insert(out.end(), f.obs.begin(), f.obs.end());
  }
  out.insert(out.end(), guided_obs_.begin(), guided_obs_.end());
  return out;
}

json SessionMeasurer::Project() const {
  const std::vector<Observation> all = Observations();
  // Points need two observations to be determined; the first triangulation gives their initial values.
  std::map<std::string, std::vector<const Observation*>> by_point;
  for (const auto& o : all) by_point[o.point].push_back(&o);
  std::map<std::string, std::array<double, 3>> xyz;
  json dropped = json::array();
  for (const auto& [point, obs] : by_point) {
    std::vector<Ray> rays;
    std::vector<adjust::Pose<double>> poses;
    for (const Observation* o : obs) {
      int b, i;
      meta_.Find(o->image, &b, &i);
      poses.push_back(NominalPose(meta_.blocks[b], meta_.blocks[b].images[i].alpha_deg));
      rays.push_back(PixelRay(meta_.camera, poses.back(), o->u, o->v));
    }
    // Within one block the base is mostly along the line of sight (the camera moves tangentially
    // and looks tangentially), so the rays of a far point seen in one block only meet at a few
    // tenths of a degree, comparable with the errors of the nominal angles: such an intersection can
    // land anywhere, even behind the cameras. Points need 1 deg of intersection (block I with block
    // II gives 2.5 deg even at 22 m) and must project near their observations.
    std::array<double, 3> x;
    std::string why;
    if (obs.size() < 2) {
      why = "seen once";
    } else if (!Triangulate(rays, x.data(), opt_.min_intersection_deg)) {
      why = "rays meet at less than " + json_fields::Describe(opt_.min_intersection_deg) + " deg";
    } else {
      for (size_t k = 0; k < obs.size() && why.empty(); ++k) {
        double u, v;
        if (!adjust::ProjectToPixel(meta_.camera, poses[k], x.data(), &u, &v))
          why = "behind a camera";
        else if (std::hypot(u - obs[k]->u, v - obs[k]->v) > opt_.max_first_residual_px)
          why = "inconsistent rays (" + obs[k]->image + ")";
      }
    }
    if (why.empty())
      xyz[point] = x;
    else
      dropped.push_back({{"point", point}, {"observations", obs.size()}, {"why", why}});
  }
  json doc;
  doc["format"] = "cib-project/1";
  const auto& c = meta_.camera;
  doc["camera"] = {{"width", c.width}, {"height", c.height}, {"c", c.c},   {"cx", c.cx}, {"cy", c.cy},
                   {"a", c.a},         {"b", c.b},           {"k1", c.k1}, {"k2", c.k2}, {"k3", c.k3},
                   {"p1", c.p1},       {"p2", c.p2}};
  doc["model"] = "basic";
  doc["blocks"] = json::array();
  std::set<std::string> images_used;
  for (const auto& o : all)
    if (xyz.count(o.point)) images_used.insert(o.image);
  for (size_t b = 0; b < meta_.blocks.size(); ++b) {
    const BlockMeta& bm = meta_.blocks[b];
    json jb = {{"id", bm.id},         {"type", "circular"}, {"omega", bm.omega_deg}, {"phi", bm.phi_deg},
               {"kappa", bm.kappa_deg}, {"radius", bm.radius_m}, {"height", bm.height_m}, {"images", json::array()}};
    if (b > 0) jb["estimate"] = json::array({"height"});
    for (const auto& im : bm.images)
      if (images_used.count(im.id)) jb["images"].push_back({{"id", im.id}, {"alpha", im.alpha_deg}});
    if (!jb["images"].empty()) doc["blocks"].push_back(jb);
  }
  doc["points"] = json::array();
  for (const auto& [point, x] : xyz) doc["points"].push_back({{"id", point}, {"X", x[0]}, {"Y", x[1]}, {"Z", x[2]}});
  doc["observations"] = json::array();
  for (const auto& o : all)
    if (xyz.count(o.point))
      doc["observations"].push_back({{"image", o.image}, {"point", o.point}, {"u", o.u}, {"v", o.v}, {"sigma", o.sigma_px}});
  doc["distances"] = json::array();
  for (const auto& d : meta_.distances)
    if (xyz.count(d.from) && xyz.count(d.to))
      doc["distances"].push_back({{"from", d.from}, {"to", d.to}, {"d", d.d_m}, {"sigma", d.sigma_m}});
  // Observations of points left out (too weak to intersect): measured all the same, so kept in the record.
  json left_out_obs = json::array();
  for (const auto& o : all)
    if (!xyz.count(o.point))
      left_out_obs.push_back({{"image", o.image}, {"point", o.point}, {"u", o.u}, {"v", o.v}, {"sigma", o.sigma_px}});
  json frames = json::array();
  for (const FrameQuality& q : Qualities()) {
    frames.push_back({{"image", q.image},
                      {"usable", q.usable()},
                      {"flags", q.flags},
                      {"targets_found", q.targets_found},
                      {"targets_rejected", q.targets_rejected},
                      {"codes_read", q.codes_read},
                      {"mean_sigma_px", q.mean_sigma_px},
                      {"blur_sigma_px", q.blur_sigma_px},
                      {"mean_grey", q.mean_grey},
                      {"saturated_fraction", q.saturated_fraction},
                      {"stop_check_px", q.stop_check_px},
                      {"alpha_offset_deg", q.alpha_offset_deg},
                      {"notes", q.notes}});
  }
  doc["measurement"] = {{"frames", frames}, {"points_left_out", dropped}, {"observations_left_out", left_out_obs}};
  if (has_uncoded_) doc["measurement"]["guided"] = guided_report_;
  return doc;
}

}  // namespace cib::measure
