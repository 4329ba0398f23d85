// Adjustment -> the typed cib-result/1 (project/result.h): values, sigmas, correlations, residuals
// and reliability of a solved adjustment. The JSON form is project/result_io.cc's.
#include <cmath>

#include <nlohmann/json.hpp>

#include "adjustment.h"
#include "refracted_ray.h"

namespace cib::adjust {

using nlohmann::json;

namespace {
double Deg(double rad) { return RadToDeg(rad); }

project::Correlation CorrelationOf(const Eigen::MatrixXd& cov, const std::vector<std::string>& names) {
  project::Correlation c;
  c.names = names;
  for (int i = 0; i < cov.rows(); ++i) {
    std::vector<double> row;
    for (int j = 0; j < cov.cols(); ++j) {
      const double d = std::sqrt(cov(i, i) * cov(j, j));
      row.push_back(d > 0.0 ? cov(i, j) / d : (i == j ? 1.0 : 0.0));
    }
    c.matrix.push_back(row);
  }
  return c;
}
}  // namespace

project::Result Adjustment::MakeResult(const SolveReport& report) const {
  const Project& p = project_;
  const Statistics& st = stats_;
  project::Result res;
  res.converged = report.converged;
  res.iterations = report.iterations;
  res.sigma0 = st.valid ? st.sigma0 : report.sigma0;
  res.failure = report.failure;
  res.datum = datum_holds_;
  res.redundancy = st.valid ? st.redundancy : 0;
  res.staged = report.staged;
  res.model = p.model;
  res.warnings = p.warnings;  // plus gimbal locks and high camera correlations
  static const char* kBlockNames[4] = {"omega", "phi", "kappa", "radius"};
  AddNetworkResult(&res);
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    const BlockSpec& bs = p.blocks[b];
    project::BlockResult rb;
    rb.id = bs.id;
    rb.circular = bs.circular;
    if (bs.circular) {
      const std::array<double, 4>& v = blocks_[b];
      rb.omega_deg = Deg(v[0]);
      rb.phi_deg = Deg(v[1]);
      rb.kappa_deg = Deg(v[2]);
      rb.radius_m = v[3];
      rb.height_m = heights_[b][0];
      rb.sigma_omega_deg = Deg(Sigma(v.data(), 0));
      rb.sigma_phi_deg = Deg(Sigma(v.data(), 1));
      rb.sigma_kappa_deg = Deg(Sigma(v.data(), 2));
      rb.sigma_radius_m = Sigma(v.data(), 3);
      std::vector<std::pair<const double*, int>> coords;
      std::vector<std::string> names;
      for (int k = 0; k < 4; ++k) {
        coords.push_back({v.data(), k});
        names.push_back(kBlockNames[k]);
      }
      if (bs.estimate_height) {
        rb.sigma_height_m = Sigma(heights_[b].data(), 0);
        coords.push_back({heights_[b].data(), 0});
        names.push_back("height");
      }
      rb.correlation = CorrelationOf(ReducedCovariance(coords), names);
      const Eigen::Matrix<double, 4, 6> mc = MeanCorrelations(static_cast<int>(b));
      for (int i = 0; i < 4; ++i)
        for (int k = 0; k < 6; ++k) rb.mean_correlation[i][k] = mc(i, k);
      for (size_t i = 0; i < bs.images.size(); ++i) {
        const double* im = images_[image_offset_[b] + i].data();
        project::ImageResult ri;
        ri.id = bs.images[i].id;
        ri.alpha_deg = Deg(im[0]);
        ri.sigma_alpha_deg = Deg(Sigma(im, 0));
        ri.theta_deg = Deg(im[1]);
        ri.nu_deg = Deg(im[2]);
        if (p.model != BlockModel::kBasic) ri.sigma_theta_deg = Deg(Sigma(im, 1));
        if (p.model == BlockModel::kTiltRoll) ri.sigma_nu_deg = Deg(Sigma(im, 2));
        rb.images.push_back(ri);
      }
    } else {
      for (size_t i = 0; i < bs.images.size(); ++i) {
        const double* im = images_[image_offset_[b] + i].data();
        // sigma of omega, phi, kappa propagated from the solved rotation increment; at the gimbal lock
        // omega and kappa have none (null) and the image says so.
        Eigen::Matrix3d opk;
        const bool separable = FreeImageOpkCovariance(static_cast<int>(b), static_cast<int>(i), &opk);
        project::ImageResult ri;
        ri.id = bs.images[i].id;
        ri.omega_deg = Deg(im[0]);
        ri.phi_deg = Deg(im[1]);
        ri.kappa_deg = Deg(im[2]);
        ri.x0_m = im[3], ri.y0_m = im[4], ri.z0_m = im[5];
        if (separable) ri.sigma_omega_deg = Deg(std::sqrt(opk(0, 0)));
        ri.sigma_phi_deg = Deg(std::sqrt(opk(1, 1)));
        if (separable) ri.sigma_kappa_deg = Deg(std::sqrt(opk(2, 2)));
        ri.sigma_x0_m = Sigma(im, 3), ri.sigma_y0_m = Sigma(im, 4), ri.sigma_z0_m = Sigma(im, 5);
        ri.sigma_rotation_deg = {Deg(Sigma(im, 0)), Deg(Sigma(im, 1)), Deg(Sigma(im, 2))};
        if (!separable) {
          ri.gimbal_lock = true;
          res.warnings.push_back("image " + bs.images[i].id + ": phi = " + std::to_string(Deg(im[1])) +
                                 " deg (gimbal lock of omega, phi, kappa): the sigma of omega and kappa is not "
                                 "separable, only omega " + (im[1] > 0 ? "+" : "-") +
                                 " kappa is defined; sigma_rotation gives the rotation's sigma about the camera axes");
        }
        rb.images.push_back(ri);
      }
    }
    res.blocks.push_back(std::move(rb));
  }
  // Self-calibration (optional field): all ten camera values, the estimated names, their sigma and
  // correlation matrix; pairs with |rho| > 0.9 also go to "warnings".
  if (!p.camera_estimate.empty()) {
    const CameraEstimate est = CameraSolution();
    project::CameraResult cam;
    cam.camera = camera();
    cam.camera.width = cam.camera.height = 0;
    cam.estimated = est.names;
    const bool with_stats = est.sigma.size() == static_cast<int>(est.names.size());
    for (size_t i = 0; i < est.names.size(); ++i)
      cam.sigma.push_back(with_stats ? std::optional<double>(est.sigma(static_cast<int>(i))) : std::nullopt);
    if (with_stats) {
      project::Correlation c;
      c.names = est.names;
      for (int i = 0; i < est.correlation.rows(); ++i) {
        std::vector<double> row;
        for (int j = 0; j < est.correlation.cols(); ++j) row.push_back(est.correlation(i, j));
        c.matrix.push_back(row);
      }
      cam.correlation = c;
    }
    res.camera = cam;
    res.warnings.insert(res.warnings.end(), est.warnings.begin(), est.warnings.end());
  }
  res.points.reserve(p.points.size());
  for (size_t k = 0; k < p.points.size(); ++k) {
    const Eigen::Matrix3d c = PointCovariance(static_cast<int>(k));
    project::PointResult rp;
    rp.id = p.points[k].id;
    for (int i = 0; i < 3; ++i) {
      rp.xyz_m[i] = points_[k][i];
      rp.sigma_m[i] = std::sqrt(c(i, i));
    }
    res.points.push_back(rp);
  }
  res.observations.reserve(p.observations.size());
  for (size_t t = 0; t < terms_.size(); ++t) {
    const Term& term = terms_[t];
    if (term.kind != TermKind::kImage) continue;
    const ObservationSpec& ob = p.observations[term.index];
    project::ObservationResult ro;
    ro.image = ob.image;
    ro.point = ob.point;
    const refraction::RefractionStatus ray = refraction_status(term.index);
    if (ray != refraction::RefractionStatus::kOk) {  // rejected before the solve: the ray has no residual
      ro.rejected = true;
      ro.reason = refraction::RefractionStatusName(ray);
      res.observations.push_back(ro);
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
    ro.v_px = std::array<double, 2>{e[0] * ob.sigma_px, e[1] * ob.sigma_px};
    if (term.active && st.valid) {
      const Reliability rx = RowReliability(static_cast<int>(t), 0), ry = RowReliability(static_cast<int>(t), 1);
      ro.r = std::array<double, 2>{st.r[t][0], st.r[t][1]};
      ro.w = std::array<double, 2>{st.w[t][0], st.w[t][1]};
      ro.controllability = std::array<double, 2>{rx.controllability, ry.controllability};
      ro.sensitivity = std::array<double, 2>{rx.sensitivity, ry.sensitivity};
    }
    ro.rejected = !term.active;
    res.observations.push_back(std::move(ro));
  }
  res.interface = json::parse(p.interface_json);
  if (!interface_.empty() && res.interface.is_object()) {
    // Estimated interface: the adjusted values replace the initial ones, with their sigmas.
    json& ji = res.interface;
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
  if (p.housing.present) res.housing = HousingResultJson(st.valid);
  res.seconds = report.seconds;
  return res;
}

}  // namespace cib::adjust
