// Okamoto's stereopair through the engine (see okamoto_engine.h).
#include "okamoto_engine.h"

#include <cmath>

#include "adjust/adjustment.h"

namespace cib::adjust::refraction {

std::string OkamotoProjectJson(const OkamotoScenario& sc, OkamotoRayModel model, double amplitude_sigma_m) {
  nlohmann::json doc = sc.project;
  if (model == OkamotoRayModel::kWave) {
    if (doc["interface"].value("per_image", false)) doc["interface"]["amplitude_sigma"] = amplitude_sigma_m;
  } else if (model == OkamotoRayModel::kFlat) {
    const nlohmann::json& w = sc.project["interface"];
    doc["interface"] = {{"type", "plane"}, {"normal", w["normal"]}, {"offset", w["offset"]}, {"n", w["n"]}};
  } else {
    doc["interface"] = nullptr;
  }
  return doc.dump();
}

OkamotoAdjustmentResult AdjustOkamotoEngine(const OkamotoScenario& sc, OkamotoRayModel model,
                                            double amplitude_sigma_m) {
  AdjustOptions options;
  options.staged_fallback = false;  // free block: the staged release is for circular blocks
  Adjustment adj(ParseProject(OkamotoProjectJson(sc, model, amplitude_sigma_m)), options);
  const SolveReport rep = adj.Solve();
  OkamotoAdjustmentResult r;
  r.converged = rep.converged;
  r.iterations = rep.iterations;
  r.sigma0 = adj.statistics().valid ? adj.statistics().sigma0 : 0.0;
  r.seconds = rep.seconds;
  const Project& p = adj.project();
  double sum[3] = {0, 0, 0}, sum1[3] = {0, 0, 0};
  for (size_t k = 0; k < p.points.size(); ++k) {
    const OkamotoPointTruth& t = sc.points[k];  // same order as the document
    if (t.control) continue;
    for (int c = 0; c < 3; ++c) {
      const double e = adj.point_params(static_cast<int>(k))[c] - t.xyz_m[c];
      sum[c] += e * e;
      sum1[c] += e;
    }
    ++r.check_points;
  }
  for (int c = 0; c < 3; ++c) {
    r.check_rms_m[c] = r.check_points ? std::sqrt(sum[c] / r.check_points) : 0.0;
    r.check_mean_m[c] = r.check_points ? sum1[c] / r.check_points : 0.0;
  }
  for (size_t k = 0; k < p.points.size(); ++k)
    for (int c = 0; c < 3; ++c) r.points_m.push_back(adj.point_params(static_cast<int>(k))[c]);
  if (model == OkamotoRayModel::kWave) {
    const int m = p.interface.wave.count;
    for (int i = 0; i < 2 && i < static_cast<int>(p.blocks[0].images.size()); ++i) {
      const double* ab = p.interface.per_image ? adj.interface_image_params(0, i) : nullptr;
      if (!ab && adj.interface_params() && !p.interface.per_image) ab = adj.interface_params() + 2;
      for (int k = 0; ab && k < 2 * m; ++k) r.ab_estimate[i][k] = ab[k];
    }
  }
  return r;
}

}  // namespace cib::adjust::refraction
