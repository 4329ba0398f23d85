#include "calibrate/calibrate.h"

#include <opencv2/calib3d.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>

#include "calibrate/board_detection.h"
#include "calibrate/field_detection.h"
#include "render/calibration_board.h"

namespace cib::calibrate {

using adjust::CameraIntrinsics;
using adjust::Pose;
using nlohmann::json;

namespace {

std::unique_ptr<render::CalibrationBoard> FolderBoard(const CalibrationFolder& f) {
  return render::CalibrationBoardFromJson(f.doc.value("board", json::object()));
}

// Known coordinates of the points: the board's corners (fixed) or the field's targets and control.
std::map<std::string, KnownPoint> KnownPoints(const CalibrationFolder& f, const CalibrateOptions& o) {
  std::map<std::string, KnownPoint> out;
  if (f.kind == "board") {
    for (const render::BoardPoint& p : FolderBoard(f)->Points()) {
      KnownPoint k;
      k.id = p.id;
      p.Object(k.xyz);
      k.sigma_m = 0.0;
      out[k.id] = k;
    }
    return out;
  }
  if (f.doc.contains("targets")) {
    try {
      for (const KnownPoint& k : ReadKnownPoints(f.doc["targets"], "calibration.json: targets")) out[k.id] = k;
    } catch (const CalibrationError& e) {
      throw CalibrationError(std::string(e.what()) +
                             " (the approximate coordinates of every target, a few cm is enough: they are the "
                             "initial values and, without control points, the datum of the free network)");
    }
  }
  if (f.doc.contains("control")) {
    for (const KnownPoint& k : ReadKnownPoints(f.doc["control"], "calibration.json: control")) out[k.id] = k;
  }
  if (!o.control_path.empty()) {
    for (const KnownPoint& k : ReadControlFile(o.control_path)) out[k.id] = k;
  }
  return out;
}

Pose<double> PnpPose(const ImagePoints& v, const std::map<std::string, KnownPoint>& known, const CameraIntrinsics& cam) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (size_t i = 0; i < v.points.size(); ++i) {
    const auto it = known.find(v.points[i]);
    if (it == known.end()) continue;
    obj.emplace_back(it->second.xyz[0], it->second.xyz[1], it->second.xyz[2]);
    img.push_back(v.uv[i]);
  }
  if (obj.size() < 6) throw CalibrationError(v.image + ": fewer than 6 of its targets have approximate coordinates");
  const cv::Matx33d k(cam.c, 0, cam.cx, 0, cam.c, cam.cy, 0, 0, 1);
  cv::Mat rvec, tvec;
  cv::solvePnP(obj, img, k, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_SQPNP);
  return PoseFromOpenCv(rvec, tvec);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// A view whose points are much less precise than the others' (motion blur, defocus) is named: its
// points are weighted by their sigma, not averaged in as if they were as good.
void WarnBlurredViews(const std::vector<ImagePoints>& views, const CalibrateOptions& o, std::vector<std::string>* warnings) {
  std::vector<double> medians;
  for (const ImagePoints& v : views) medians.push_back(Median(v.sigma));
  const double typical = Median(medians);
  for (size_t k = 0; k < views.size(); ++k) {
    if (!(medians[k] > o.blurred_view_factor * typical)) continue;
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "%s: its points are %.1f x less precise than the median view's (median sigma %.3f px against %.3f px): "
                  "blurred (motion, focus)? They are weighted by their sigma; re-take it if you can",
                  views[k].image.c_str(), medians[k] / typical, medians[k], typical);
    warnings->push_back(buf);
  }
}

std::unique_ptr<adjust::Adjustment> Solved(const adjust::Project& p, const adjust::AdjustOptions& ao, adjust::SolveReport* report) {
  auto adj = std::make_unique<adjust::Adjustment>(p, ao);
  *report = adj->Solve();
  if (!report->converged) throw NotConvergedError("the adjustment did not converge: " + report->message);
  return adj;
}

// The extra sigma s (px) that, added in quadrature to every point's own, makes the weighted
// residuals match the redundancy: sum v^2 / (b^2 + s^2) = sum r (the residuals v and redundancy
// numbers r of the last solution, b the detector's sigmas). Bisection; 0 if none is needed.
double ExtraSigma(const adjust::Adjustment& adj, const std::vector<double>& base, double current) {
  const adjust::Statistics& st = adj.statistics();
  std::vector<double> v2, b2;
  double redundancy = 0;
  for (size_t t = 0; t < adj.terms().size(); ++t) {
    const adjust::Term& term = adj.terms()[t];
    if (term.kind != adjust::TermKind::kImage || !term.active) continue;
    const double b = base[static_cast<size_t>(term.index)], sigma = std::hypot(b, current);
    for (int r = 0; r < term.rows; ++r) {
      v2.push_back(st.e[t][r] * st.e[t][r] * sigma * sigma);
      b2.push_back(b * b);
      redundancy += st.r[t][r];
    }
  }
  auto excess = [&](double s) {
    double sum = 0;
    for (size_t i = 0; i < v2.size(); ++i) sum += v2[i] / (b2[i] + s * s);
    return sum - redundancy;
  };
  if (excess(0) <= 0) return 0;
  double lo = 0, hi = 1;
  while (excess(hi) > 0 && hi < 1e3) hi *= 2;
  for (int it = 0; it < 60; ++it) (excess(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

// Data snooping (adjust::Adjustment::Snoop): the image observations it rejected, by (image, point).
std::set<std::pair<std::string, std::string>> SnoopedObservations(adjust::Adjustment& adj) {
  adj.Snoop();
  std::set<std::pair<std::string, std::string>> out;
  for (const adjust::Term& t : adj.terms())
    if (t.kind == adjust::TermKind::kImage && !t.active) {
      const adjust::ObservationSpec& ob = adj.project().observations[static_cast<size_t>(t.index)];
      out.insert({ob.image, ob.point});
    }
  return out;
}

// Solves. With the detector's own sigmas, sigma0 says how the actual image error compares with
// what the pixels promise; above 1 the rest (a board that is not flat, a lens beyond the model, a
// camera's JPEG and sharpening) is estimated as one extra sigma added in quadrature to every
// point's (a variance component), and the adjustment solved again with it: its covariance, the
// data snooping and the report then rest on the error the points really have. With `snoop`, the
// points data snooping rejects are taken out and the extra sigma estimated again without them (a
// gross error must not pass for image noise), until no more are rejected. *rejected: those points.
std::unique_ptr<adjust::Adjustment> SolveWeighted(adjust::Project* p, const adjust::AdjustOptions& ao,
                                                  const CalibrateOptions& o, bool snoop, CalibrationRun* run,
                                                  std::set<std::pair<std::string, std::string>>* rejected) {
  std::unique_ptr<adjust::Adjustment> adj = Solved(*p, ao, &run->solve);
  run->sigma0_detector = adj->statistics().sigma0;
  std::vector<double> base;
  for (const adjust::ObservationSpec& ob : p->observations) base.push_back(ob.sigma_px);
  const bool extra = run->detector_sigma && o.extra_sigma;
  for (int round = 0; round < 8; ++round) {
    if (extra && adj->statistics().sigma0 > 1.05) {
      for (int step = 0; step < 4; ++step) {
        const double next = ExtraSigma(*adj, base, run->extra_sigma_px);
        const bool settled = std::abs(next - run->extra_sigma_px) < 0.02 * next;
        run->extra_sigma_px = next;
        for (size_t i = 0; i < base.size(); ++i) p->observations[i].sigma_px = std::hypot(base[i], next);
        adj = Solved(*p, ao, &run->solve);
        if (settled) break;
      }
    }
    if (!snoop) break;
    const std::set<std::pair<std::string, std::string>> now = SnoopedObservations(*adj);
    if (now.empty()) break;
    // Take them out of the project for good and start the weights again from the detector's.
    for (size_t i = base.size(); i-- > 0;)
      if (now.count({p->observations[i].image, p->observations[i].point})) {
        p->observations.erase(p->observations.begin() + static_cast<long>(i));
        base.erase(base.begin() + static_cast<long>(i));
      }
    rejected->insert(now.begin(), now.end());
    for (size_t i = 0; i < base.size(); ++i) p->observations[i].sigma_px = base[i];
    run->extra_sigma_px = 0;
    adj = Solved(*p, ao, &run->solve);
    run->sigma0_detector = adj->statistics().sigma0;
  }
  return adj;
}

// One warning per rejected point, and per view with many of them: the view is wrong.
void WarnRejections(const CalibrationRun& run, const CalibrateOptions& o, std::vector<std::string>* warnings) {
  std::map<std::string, int> per_view;
  for (const RejectedPoint& r : run.rejected) {
    ++per_view[r.image];
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s %s: rejected by data snooping (residual %.3f px = %.1f sigma)", r.image.c_str(),
                  r.point.c_str(), r.residual_px, r.residual_px / r.sigma_px);
    warnings->push_back(buf);
  }
  for (size_t v = 0; v < run.views.size(); ++v) {
    const int n = static_cast<int>(run.views[v].points.size()), bad = per_view[run.views[v].image];
    if (bad >= 3 && bad > o.wrong_view_fraction * n)
      warnings->push_back(run.views[v].image + ": " + std::to_string(bad) + " of its " + std::to_string(n) +
                          " points rejected by data snooping: the view is wrong (mis-ordered points, a moving or bent "
                          "board?); check it, or leave it out");
  }
}

}  // namespace

std::vector<ImagePoints> DetectViews(const CalibrationFolder& f) {
  std::vector<ImagePoints> views;
  if (f.kind == "board") {
    const std::unique_ptr<render::CalibrationBoard> board = FolderBoard(f);
    const std::unique_ptr<BoardDetector> detector = MakeBoardDetector(*board);
    for (size_t i = 0; i < f.images.size(); ++i) views.push_back(detector->Detect(ReadFrame(f, i), f.images[i]));
  } else {
    std::map<int, std::string> codes;
    if (!f.doc.contains("targets") || !f.doc["targets"].is_array())
      throw CalibrationError("calibration.json: targets: the field's coded targets (point, code) are required");
    for (const json& t : f.doc["targets"]) {
      if (!t.contains("point") || !t.contains("code")) throw CalibrationError("calibration.json: targets: every target needs point and code");
      codes[t["code"].get<int>()] = t["point"].get<std::string>();
    }
    for (size_t i = 0; i < f.images.size(); ++i) views.push_back(DetectFieldTargets(ReadFrame(f, i), codes, f.images[i]));
  }
  return views;
}

FieldDatum ParseFieldDatum(const std::string& name) {
  if (name == "auto" || name.empty()) return FieldDatum::kAuto;
  if (name == "control") return FieldDatum::kControl;
  if (name == "inner") return FieldDatum::kInner;
  throw CalibrationError("--datum: \"" + name + "\" is not one of auto, control, inner");
}

CalibrationRun Calibrate(const CalibrationFolder& f, const CalibrateOptions& o) { return CalibrateViews(f, DetectViews(f), o); }

CalibrationRun CalibrateViews(const CalibrationFolder& f, const std::vector<ImagePoints>& detected,
                              const CalibrateOptions& o) {
  CalibrationRun run;
  run.kind = f.kind;
  run.sigma_px = o.sigma_px;
  for (const std::string& n : o.fix)
    if (std::find(CameraParameterNames().begin(), CameraParameterNames().end(), n) == CameraParameterNames().end())
      throw CalibrationError("--fix: unknown camera parameter \"" + n + "\" (one of c, cx, cy, a, b, k1, k2, k3, p1, p2)");
  std::map<std::string, KnownPoint> known = KnownPoints(f, o);
  std::vector<ImagePoints> views = UsableViews(f.kind, detected, static_cast<int>(f.images.size()), o.limits, &run.warnings);
  // The field's datum: control points, or inner constraints when fewer than 3 are observed.
  run.datum = f.kind == "board" ? "board" : "control";
  if (f.kind == "field") {
    std::map<std::string, bool> observed;
    for (const ImagePoints& v : views)
      for (const std::string& id : v.points) observed[id] = true;
    int control = 0;
    for (const auto& [id, k] : known) control += k.sigma_m >= 0 && observed.count(id) ? 1 : 0;
    const bool inner = o.datum == FieldDatum::kInner || (o.datum == FieldDatum::kAuto && control < 3);
    if (inner) {
      run.datum = f.doc.contains("distances") ? "inner+distances" : "inner";
      for (auto& [id, k] : known) k.sigma_m = -1;  // control coordinates are approximations only
      if (control > 0 && o.datum == FieldDatum::kAuto)
        run.warnings.push_back("only " + std::to_string(control) +
                               " control point(s) observed (3 are needed for a control datum): the field is "
                               "adjusted as a free network with inner constraints, the control points as approximations");
    }
  }

  // Initial values: cv::calibrateCamera on the board (our model fitted to its result), solvePnP
  // with the nominal camera on the field's approximate coordinates.
  std::vector<Pose<double>> poses;
  CameraIntrinsics initial = f.nominal;
  if (o.initial_camera) {
    if (f.kind != "field") throw CalibrationError("an initial camera is only taken by the field method");
    if (o.initial_camera->width != f.nominal.width || o.initial_camera->height != f.nominal.height)
      throw CalibrationError("initial camera: " + std::to_string(o.initial_camera->width) + " x " +
                             std::to_string(o.initial_camera->height) + " px, but calibration.json says " +
                             std::to_string(f.nominal.width) + " x " + std::to_string(f.nominal.height));
    initial = *o.initial_camera;
  }
  if (f.kind == "board") {
    std::map<std::string, cv::Point3d> obj;
    for (const auto& [id, k] : known) obj[id] = cv::Point3d(k.xyz[0], k.xyz[1], k.xyz[2]);
    run.opencv = CalibrateWithOpenCv(views, obj, f.nominal.width, f.nominal.height);
    initial = FitOurModelToOpenCv(run.opencv->camera_matrix, run.opencv->dist_coeffs, f.nominal.width, f.nominal.height);
    poses = run.opencv->poses;
  } else {
    for (const ImagePoints& v : views) poses.push_back(PnpPose(v, known, initial));
  }
  CheckViewGeometry(f.kind, poses, o.limits);
  run.initial = initial;

  // The project: one free block of all images, self-calibrating.
  adjust::Project p;
  p.camera = initial;
  for (const std::string& n : CameraParameterNames())
    if (std::find(o.fix.begin(), o.fix.end(), n) == o.fix.end()) p.camera_estimate.push_back(n);
  p.sigma_px = o.sigma_px;
  adjust::BlockSpec block;
  block.id = "F";
  block.circular = false;
  for (size_t v = 0; v < views.size(); ++v) {
    adjust::ImageSpec im;
    im.id = views[v].image;
    adjust::OpkFromRotation(poses[v].cam_from_object, &im.omega_deg, &im.phi_deg, &im.kappa_deg);
    im.omega_deg = adjust::RadToDeg(im.omega_deg), im.phi_deg = adjust::RadToDeg(im.phi_deg),
    im.kappa_deg = adjust::RadToDeg(im.kappa_deg);
    im.x0_m = poses[v].center[0], im.y0_m = poses[v].center[1], im.z0_m = poses[v].center[2];
    block.images.push_back(im);
  }
  p.blocks.push_back(block);
  // Points: every observed point with coordinates; a free point must be seen twice.
  std::map<std::string, int> seen;
  for (const ImagePoints& v : views)
    for (const std::string& id : v.points) ++seen[id];
  std::map<std::string, int> point_index;
  for (const auto& [id, n] : seen) {
    const auto it = known.find(id);
    if (it == known.end()) continue;
    const KnownPoint& k = it->second;
    if (k.sigma_m < 0 && n < 2) continue;
    adjust::PointSpec ps;
    ps.id = id;
    ps.has_xyz = true;
    for (int c = 0; c < 3; ++c) ps.xyz_m[c] = k.xyz[c], ps.sigma_m[c] = std::max(0.0, k.sigma_m);
    ps.control = k.sigma_m >= 0;
    point_index[id] = static_cast<int>(p.points.size());
    p.points.push_back(ps);
  }
  std::vector<double> sigmas;
  for (ImagePoints& v : views) {
    ImagePoints kept;
    kept.image = v.image;
    const bool own = o.detector_sigma && v.sigma.size() == v.points.size();
    run.detector_sigma = run.detector_sigma || own;
    for (size_t i = 0; i < v.points.size(); ++i) {
      if (!point_index.count(v.points[i])) continue;
      const double sigma = own ? std::max(v.sigma[i], o.min_sigma_px) : o.sigma_px;
      kept.points.push_back(v.points[i]);
      kept.uv.push_back(v.uv[i]);
      kept.sigma.push_back(sigma);
      sigmas.push_back(sigma);
      p.observations.push_back({v.image, v.points[i], v.uv[i].x, v.uv[i].y, sigma});
    }
    v = kept;
  }
  run.median_point_sigma_px = Median(sigmas);
  if (run.detector_sigma) WarnBlurredViews(views, o, &run.warnings);

  // Scale bars of the field ("distances": from, to, d (m), sigma (m, 0 = exact)).
  if (f.kind == "field" && f.doc.contains("distances")) {
    const json& list = f.doc["distances"];
    if (!list.is_array()) throw CalibrationError("calibration.json: distances: a list is required");
    for (size_t i = 0; i < list.size(); ++i) {
      const json& d = list[i];
      const std::string where = "calibration.json: distances[" + std::to_string(i) + "]";
      if (!d.contains("from") || !d.contains("to") || !d.contains("d") || !d["d"].is_number())
        throw CalibrationError(where + ": from, to and d (m) are required");
      adjust::DistanceSpec ds;
      ds.from = d["from"].get<std::string>();
      ds.to = d["to"].get<std::string>();
      ds.d_m = d["d"].get<double>();
      ds.sigma_m = d.value("sigma", 0.0);
      if (!point_index.count(ds.from) || !point_index.count(ds.to))
        throw CalibrationError(where + ": " + (point_index.count(ds.from) ? ds.to : ds.from) +
                               " is not an observed target with coordinates");
      p.distances.push_back(ds);
    }
  }

  adjust::AdjustOptions ao;
  ao.max_iterations = 200;
  ao.snoop_alpha = o.snoop_alpha;
  if (run.datum.rfind("inner", 0) == 0) {
    ao.datum = adjust::AdjustOptions::Datum::kInnerConstraints;
    ao.inner_constraint_sigma_m = o.inner_constraint_sigma_m;
  }
  std::set<std::pair<std::string, std::string>> rejected;
  std::unique_ptr<adjust::Adjustment> solved = SolveWeighted(&p, ao, o, f.kind == "board" && o.snooping, &run, &rejected);
  adjust::Adjustment& adj = *solved;
  run.solution = ExtractCameraSolution(adj, o.max_abs_rho);
  for (ImagePoints& v : views)  // the weights' sigmas, extra error included
    for (double& sigma : v.sigma) sigma = std::hypot(sigma, run.extra_sigma_px);

  // Reprojection residuals in pixels with the adjusted camera, poses and points.
  double ss = 0;
  int kept = 0;
  for (size_t v = 0; v < views.size(); ++v) {
    const Pose<double> pose = adj.ImagePose(0, static_cast<int>(v));
    run.poses.push_back(pose);
    run.image_ids.push_back(views[v].image);
    std::vector<cv::Point2d> res;
    std::vector<bool> mask;
    for (size_t i = 0; i < views[v].points.size(); ++i) {
      double u = 0, w = 0;
      adjust::ProjectToPixel(run.solution.camera, pose, adj.point_params(point_index.at(views[v].points[i])), &u, &w);
      res.emplace_back(views[v].uv[i].x - u, views[v].uv[i].y - w);
      mask.push_back(rejected.count({views[v].image, views[v].points[i]}) > 0);
      if (mask.back()) {
        run.rejected.push_back({views[v].image, views[v].points[i], std::hypot(res.back().x, res.back().y), views[v].sigma[i]});
      } else {
        ss += res.back().dot(res.back());
        ++kept;
      }
      ++run.observations;
    }
    run.residuals.push_back(res);
    run.rejected_mask.push_back(mask);
  }
  run.rms_px = kept ? std::sqrt(ss / kept) : 0.0;
  run.views = views;
  WarnRejections(run, o, &run.warnings);
  return run;
}

json CalibrationRun::ToJson() const {
  json j = solution.ToJson();
  j["method"] = method.empty() ? kind : method;
  j["datum"] = datum;
  if (!alternation.empty()) j["alternation"] = alternation;
  if (!plumb.is_null()) j["plumb"] = plumb;
  if (!field_only_sigma.is_null()) j["sigma_field_only"] = field_only_sigma;
  j["images"] = static_cast<int>(views.size());
  j["observations"] = observations;
  j["rms_px"] = rms_px;
  j["sigma_px"] = sigma_px;
  j["weights"] = detector_sigma ? "detector" : "a-priori";
  j["median_point_sigma_px"] = median_point_sigma_px;
  if (detector_sigma) {
    j["sigma0_detector"] = sigma0_detector;
    j["extra_sigma_px"] = extra_sigma_px;
  }
  j["rejected"] = json::array();
  for (const RejectedPoint& r : rejected)
    j["rejected"].push_back({{"image", r.image}, {"point", r.point}, {"residual_px", r.residual_px}, {"sigma_px", r.sigma_px}});
  j["iterations"] = solve.iterations;
  for (const std::string& w : warnings) j["warnings"].push_back(w);
  if (opencv) {
    json d = json::array();
    for (int k = 0; k < opencv->dist_coeffs.cols * opencv->dist_coeffs.rows; ++k) d.push_back(opencv->dist_coeffs.at<double>(k));
    j["opencv"] = {{"fx", opencv->camera_matrix.at<double>(0, 0)}, {"fy", opencv->camera_matrix.at<double>(1, 1)},
                   {"cx", opencv->camera_matrix.at<double>(0, 2)}, {"cy", opencv->camera_matrix.at<double>(1, 2)},
                   {"dist", d},                                      {"rms_px", opencv->rms_px}};
    // OpenCV's calibration converted into our model (least-squares fit over the frame).
    const adjust::CameraIntrinsics c = FitOurModelToOpenCv(opencv->camera_matrix, opencv->dist_coeffs,
                                                           solution.camera.width, solution.camera.height);
    json jc = {{"width", c.width}, {"height", c.height}};
    for (const std::string& n : CameraParameterNames()) jc[n] = CameraParameter(c, n);
    j["opencv_in_our_model"] = jc;
  }
  return j;
}

}  // namespace cib::calibrate
