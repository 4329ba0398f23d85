// Adjustment -> cib-result/1 (spec "cib-result/1"), and the warm start that reads one back.
#include <cmath>

#include <nlohmann/json.hpp>

#include "adjustment.h"
#include "refracted_ray.h"

namespace cib::adjust {

using nlohmann::json;

namespace {
double Deg(double rad) { return RadToDeg(rad); }
json Correlation(const Eigen::MatrixXd& cov, const std::vector<std::string>& names) {
  json m = json::array();
  for (int i = 0; i < cov.rows(); ++i) {
    json row = json::array();
    for (int j = 0; j < cov.cols(); ++j) {
      const double d = std::sqrt(cov(i, i) * cov(j, j));
      row.push_back(d > 0.0 ? cov(i, j) / d : (i == j ? 1.0 : 0.0));
    }
    m.push_back(row);
  }
  return {{"names", names}, {"matrix", m}};
}
}  // namespace

std::string Adjustment::ResultJson(const SolveReport& report) const {
  const Project& p = project_;
  const Statistics& st = stats_;
  json doc;
  doc["format"] = "cib-result/1";
  doc["converged"] = report.converged;
  doc["iterations"] = report.iterations;
  doc["sigma0"] = st.valid ? st.sigma0 : 0.0;
  doc["redundancy"] = st.valid ? st.redundancy : 0;
  doc["staged"] = report.staged;
  doc["model"] = ModelName(p.model);
  doc["blocks"] = json::array();
  std::vector<std::string> warnings = p.warnings;  // plus gimbal locks and high camera correlations
  static const char* kBlockNames[4] = {"omega", "phi", "kappa", "radius"};
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    const BlockSpec& bs = p.blocks[b];
    json jb;
    jb["id"] = bs.id;
    jb["type"] = bs.circular ? "circular" : "free";
    jb["images"] = json::array();
    if (bs.circular) {
      const std::array<double, 4>& v = blocks_[b];
      jb["omega"] = Deg(v[0]);
      jb["phi"] = Deg(v[1]);
      jb["kappa"] = Deg(v[2]);
      jb["radius"] = v[3];
      jb["height"] = heights_[b][0];
      json sig;
      std::vector<std::pair<const double*, int>> coords;
      std::vector<std::string> names;
      for (int k = 0; k < 4; ++k) {
        const double s = Sigma(v.data(), k);
        sig[kBlockNames[k]] = k < 3 ? Deg(s) : s;
        coords.push_back({v.data(), k});
        names.push_back(kBlockNames[k]);
      }
      if (bs.estimate_height) {
        sig["height"] = Sigma(heights_[b].data(), 0);
        coords.push_back({heights_[b].data(), 0});
        names.push_back("height");
      }
      jb["sigma"] = sig;
      jb["correlation"] = Correlation(ReducedCovariance(coords), names);
      const Eigen::Matrix<double, 4, 6> mc = MeanCorrelations(static_cast<int>(b));
      json mcm = json::array();
      for (int i = 0; i < 4; ++i) mcm.push_back({mc(i, 0), mc(i, 1), mc(i, 2), mc(i, 3), mc(i, 4), mc(i, 5)});
      jb["mean_correlation"] = {{"rows", {"omega", "phi", "kappa", "radius"}},
                                {"cols", {"alpha", "theta", "nu", "X", "Y", "Z"}},
                                {"matrix", mcm}};
      for (size_t i = 0; i < bs.images.size(); ++i) {
        const double* im = images_[image_offset_[b] + i].data();
        json ji = {{"id", bs.images[i].id}, {"alpha", Deg(im[0])}, {"sigma_alpha", Deg(Sigma(im, 0))},
                   {"theta", Deg(im[1])}, {"nu", Deg(im[2])}};
        if (p.model != BlockModel::kBasic) ji["sigma_theta"] = Deg(Sigma(im, 1));
        if (p.model == BlockModel::kTiltRoll) ji["sigma_nu"] = Deg(Sigma(im, 2));
        jb["images"].push_back(ji);
      }
    } else {
      for (size_t i = 0; i < bs.images.size(); ++i) {
        const double* im = images_[image_offset_[b] + i].data();
        // sigma of omega, phi, kappa propagated from the solved rotation increment; at the gimbal lock
        // omega and kappa have none (null) and the image says so.
        Eigen::Matrix3d opk;
        const bool separable = FreeImageOpkCovariance(static_cast<int>(b), static_cast<int>(i), &opk);
        auto angle_sigma = [&](int k) { return separable || k == 1 ? json(Deg(std::sqrt(opk(k, k)))) : json(nullptr); };
        json ji = {{"id", bs.images[i].id}, {"omega", Deg(im[0])}, {"phi", Deg(im[1])},
                   {"kappa", Deg(im[2])}, {"X0", im[3]}, {"Y0", im[4]}, {"Z0", im[5]},
                   {"sigma", {{"omega", angle_sigma(0)}, {"phi", angle_sigma(1)}, {"kappa", angle_sigma(2)},
                              {"X0", Sigma(im, 3)}, {"Y0", Sigma(im, 4)}, {"Z0", Sigma(im, 5)}}},
                   {"sigma_rotation", {Deg(Sigma(im, 0)), Deg(Sigma(im, 1)), Deg(Sigma(im, 2))}}};
        if (!separable) {
          ji["gimbal_lock"] = true;
          warnings.push_back("image " + bs.images[i].id + ": phi = " + std::to_string(Deg(im[1])) +
                             " deg (gimbal lock of omega, phi, kappa): the sigma of omega and kappa is not separable, "
                             "only omega " + (im[1] > 0 ? "+" : "-") +
                             " kappa is defined; sigma_rotation gives the rotation's sigma about the camera axes");
        }
        jb["images"].push_back(ji);
      }
    }
    doc["blocks"].push_back(jb);
  }
  // Self-calibration (optional field): all ten camera values, the estimated names, their sigma and
  // correlation matrix; pairs with |rho| > 0.9 also go to "warnings".
  if (!p.camera_estimate.empty()) {
    const CameraEstimate est = CameraSolution();
    json cam;
    for (int k = 0; k < kCameraParameterCount; ++k) cam[CameraParameterNames()[k]] = intrinsics_[k];
    cam["estimated"] = est.names;
    json sig = json::object();
    const bool with_stats = est.sigma.size() == static_cast<int>(est.names.size());
    for (size_t i = 0; i < est.names.size(); ++i) sig[est.names[i]] = with_stats ? json(est.sigma(i)) : json(nullptr);
    cam["sigma"] = sig;
    if (with_stats) {
      json m = json::array();
      for (int i = 0; i < est.correlation.rows(); ++i) {
        json row = json::array();
        for (int j = 0; j < est.correlation.cols(); ++j) row.push_back(est.correlation(i, j));
        m.push_back(row);
      }
      cam["correlation"] = {{"names", est.names}, {"matrix", m}};
    }
    doc["camera"] = cam;
    warnings.insert(warnings.end(), est.warnings.begin(), est.warnings.end());
  }
  doc["points"] = json::array();
  for (size_t k = 0; k < p.points.size(); ++k) {
    const Eigen::Matrix3d c = PointCovariance(static_cast<int>(k));
    doc["points"].push_back({{"id", p.points[k].id}, {"X", points_[k][0]}, {"Y", points_[k][1]}, {"Z", points_[k][2]},
                             {"sigma", {std::sqrt(c(0, 0)), std::sqrt(c(1, 1)), std::sqrt(c(2, 2))}}});
  }
  doc["observations"] = json::array();
  for (size_t t = 0; t < terms_.size(); ++t) {
    const Term& term = terms_[t];
    if (term.kind != TermKind::kImage) continue;
    const ObservationSpec& ob = p.observations[term.index];
    json jo = {{"image", ob.image}, {"point", ob.point}};
    const refraction::RefractionStatus ray = refraction_status(term.index);
    if (ray != refraction::RefractionStatus::kOk) {  // rejected before the solve: the ray has no residual
      jo["vx"] = nullptr;
      jo["vy"] = nullptr;
      jo["r"] = nullptr;
      jo["w"] = nullptr;
      jo["rejected"] = true;
      jo["reason"] = refraction::RefractionStatusName(ray);
      doc["observations"].push_back(jo);
      continue;
    }
    double e[3] = {0, 0, 0};
    if (term.active && st.valid) {
      e[0] = st.e[t][0];
      e[1] = st.e[t][1];
    } else {
      std::vector<const double*> pars(term.blocks.begin(), term.blocks.end());
      term.cost->Evaluate(pars.data(), e, nullptr);
    }
    jo["vx"] = e[0] * ob.sigma_px;
    jo["vy"] = e[1] * ob.sigma_px;
    if (term.active && st.valid) {
      const Reliability rx = RowReliability(static_cast<int>(t), 0), ry = RowReliability(static_cast<int>(t), 1);
      jo["r"] = {st.r[t][0], st.r[t][1]};
      jo["w"] = {st.w[t][0], st.w[t][1]};
      jo["controllability"] = {rx.controllability, ry.controllability};
      jo["sensitivity"] = {rx.sensitivity, ry.sensitivity};
    } else {
      jo["r"] = nullptr;
      jo["w"] = nullptr;
    }
    jo["rejected"] = !term.active;
    doc["observations"].push_back(jo);
  }
  doc["interface"] = json::parse(p.interface_json);
  if (!interface_.empty() && doc["interface"].is_object()) {
    // Estimated interface: the adjusted values replace the initial ones, with their sigmas.
    json& ji = doc["interface"];
    const double* d = interface_.data();
    const bool with_sigma = st.valid && ParamIndex(d) >= 0;
    auto sigma = [&](int k) { return with_sigma ? json(Sigma(d, k)) : json(nullptr); };
    ji["offset"] = interface_[0];
    ji["n"] = interface_[1];
    json sig = {{"offset", sigma(0)}, {"n", sigma(1)}};
    if (p.interface.type == refraction::InterfaceType::kWave && !p.interface.per_image && ji.contains("waves") &&
        ji["waves"].is_array()) {
      const int m = p.interface.wave.count;
      json sa = json::array(), sb = json::array();
      for (int j = 0; j < m && j < static_cast<int>(ji["waves"].size()); ++j) {
        ji["waves"][j]["a"] = interface_[2 + j];
        ji["waves"][j]["b"] = interface_[2 + m + j];
        sa.push_back(sigma(2 + j));
        sb.push_back(sigma(2 + m + j));
      }
      sig["a"] = sa;
      sig["b"] = sb;
    }
    if (p.interface.estimate_normal) {
      // The tilted plane: its adjusted normal, and the two tilt coordinates (tangents) with sigmas.
      const Eigen::Vector3d nrm = refraction::TiltedNormal(p.interface.plane.normal, interface_tilt_.data());
      ji["normal"] = {nrm.x(), nrm.y(), nrm.z()};
      ji["tilt"] = {interface_tilt_[0], interface_tilt_[1]};
      const bool ts = st.valid && ParamIndex(interface_tilt_.data()) >= 0;
      sig["tilt"] = {ts ? json(Sigma(interface_tilt_.data(), 0)) : json(nullptr),
                     ts ? json(Sigma(interface_tilt_.data(), 1)) : json(nullptr)};
    }
    ji["sigma"] = sig;
    if (p.interface.per_image) {
      // Per-image waves (the form the interface's "images" reads back), with sigmas and amplitudes.
      ji["images"] = json::array();
      for (size_t b = 0; b < p.blocks.size(); ++b) {
        for (size_t i = 0; i < p.blocks[b].images.size(); ++i) {
          const std::vector<double>& ab = interface_images_[image_offset_[b] + i];
          if (ab.empty()) continue;
          const int m = static_cast<int>(ab.size()) / 2;
          const bool ws = st.valid && ParamIndex(ab.data()) >= 0;
          json waves = json::array(), sa = json::array(), sb = json::array(), amp = json::array();
          for (int j = 0; j < m; ++j) {
            waves.push_back({{"a", ab[j]}, {"b", ab[m + j]}});
            sa.push_back(ws ? json(Sigma(ab.data(), j)) : json(nullptr));
            sb.push_back(ws ? json(Sigma(ab.data(), m + j)) : json(nullptr));
            amp.push_back(std::hypot(ab[j], ab[m + j]));
          }
          ji["images"].push_back({{"id", p.blocks[b].images[i].id},
                                  {"waves", waves},
                                  {"amplitude", amp},
                                  {"sigma", {{"a", sa}, {"b", sb}}}});
        }
      }
    }
  }
  if (p.housing.present) doc["housing"] = HousingResultJson(st.valid);
  doc["warnings"] = warnings;
  doc["seconds"] = report.seconds;
  return doc.dump(1);
}

void Adjustment::ApplyWarmStart(Project* project, const std::string& result_json) {
  json doc;
  try {
    doc = json::parse(result_json);
  } catch (const json::parse_error& e) {
    throw InputError("warm-start", std::string("not valid JSON: ") + e.what());
  }
  if (doc.value("format", "") != "cib-result/1") throw InputError("warm-start.format", "must be \"cib-result/1\"");
  std::unordered_map<std::string, const json*> blocks, images, points;
  // Pointers into doc itself (doc.value() would return copies).
  static const json kEmpty = json::array();
  const json& jblocks = doc.contains("blocks") && doc["blocks"].is_array() ? doc["blocks"] : kEmpty;
  for (const json& b : jblocks) {
    blocks[b.value("id", "")] = &b;
    if (b.contains("images") && b["images"].is_array())
      for (const json& im : b["images"]) images[im.value("id", "")] = &im;
  }
  const json& jpoints = doc.contains("points") && doc["points"].is_array() ? doc["points"] : kEmpty;
  for (const json& pt : jpoints) points[pt.value("id", "")] = &pt;
  auto num = [](const json& j, const char* key, double* out) {
    if (j.contains(key) && j.at(key).is_number()) *out = j.at(key).get<double>();
  };
  for (BlockSpec& b : project->blocks) {
    if (blocks.count(b.id)) {
      const json& jb = *blocks.at(b.id);
      num(jb, "omega", &b.omega_deg);
      num(jb, "phi", &b.phi_deg);
      num(jb, "kappa", &b.kappa_deg);
      num(jb, "radius", &b.radius_m);
      num(jb, "height", &b.height_m);
    }
    for (ImageSpec& im : b.images) {
      if (!images.count(im.id)) continue;
      const json& ji = *images.at(im.id);
      num(ji, "alpha", &im.alpha_deg);
      num(ji, "theta", &im.theta_deg);
      num(ji, "nu", &im.nu_deg);
      num(ji, "omega", &im.omega_deg);
      num(ji, "phi", &im.phi_deg);
      num(ji, "kappa", &im.kappa_deg);
      num(ji, "X0", &im.x0_m);
      num(ji, "Y0", &im.y0_m);
      num(ji, "Z0", &im.z0_m);
    }
  }
  for (PointSpec& pt : project->points) {
    if (!points.count(pt.id) || pt.control) continue;
    const json& jp = *points.at(pt.id);
    if (jp.contains("X") && jp.contains("Y") && jp.contains("Z")) {
      num(jp, "X", &pt.xyz_m[0]);
      num(jp, "Y", &pt.xyz_m[1]);
      num(jp, "Z", &pt.xyz_m[2]);
      pt.has_xyz = true;
    }
  }
}

}  // namespace cib::adjust
