// A reference adjustment of Okamoto's simulated stereopair (okamoto_scenario.h) with the ray models
// of this library, straight on Ceres: the simultaneous determination of all orientation unknowns
// (Okamoto eq. 30) in bundle form — two free poses, the 221 check points, the wave coefficients
// a_j, b_j (common, or per image with the amplitude constraint of non-simultaneous photography) —
// with the 10 control points fixed and H, n, k_j and the wave direction known.
//
// It exists to validate the ray models in a real adjustment against Tables 2-7 until the engine
// (host/adjust/) integrates refraction; `cib simulate okamoto` should then run on the engine.
#ifndef CIB_ADJUST_REFRACTION_OKAMOTO_REFERENCE_H
#define CIB_ADJUST_REFRACTION_OKAMOTO_REFERENCE_H

#include <vector>

#include "okamoto_scenario.h"

namespace cib::adjust::refraction {

// Ray model the reference adjustment uses (the data always come through the true wave surface).
enum class OkamotoRayModel {
  kWave,      // the superposed wave, a_j, b_j estimated (Okamoto's method)
  kFlat,      // a flat surface at the mean height (the usual approximation the paper corrects)
  kStraight,  // no refraction at all
};

struct OkamotoAdjustmentResult {
  bool converged = false;
  int iterations = 0;
  double sigma0 = 0.0;              // a-posteriori sigma of unit weight (px with sigma_px = 1)
  double check_rms_m[3] = {0, 0, 0};  // RMS over the check points of (estimate - truth), X Y Z (m)
  double check_mean_m[3] = {0, 0, 0}; // mean of (estimate - truth): the bias a wrong model leaves
  int check_points = 0;
  double ab_estimate[2][2 * kMaxWaves] = {};  // per image [a_1..a_m, b_1..b_m] (image 1 = image 0 if common)
  double seconds = 0.0;
  std::vector<double> points_m;  // adjusted X, Y, Z of every point, in the document's order
};

// Adjusts the scenario's project. amplitude_sigma_m: sigma of the observation
// sqrt(a_1j^2 + b_1j^2) - sqrt(a_2j^2 + b_2j^2) = 0 (non-simultaneous only).
OkamotoAdjustmentResult AdjustOkamotoReference(const OkamotoScenario& scenario, double amplitude_sigma_m = 0.001,
                                               OkamotoRayModel model = OkamotoRayModel::kWave);

}  // namespace cib::adjust::refraction

#endif
