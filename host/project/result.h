// The output of the adjustment: a `cib-result/1` document held in memory (contract:
// ../shared/spec/project-format.md, "cib-result/1"; the optional fields are listed in
// docs/adjust.md, "Interfaces"). Units as in the file: degrees, metres, pixels. A sigma that the
// document writes as null (not computed, or not separable) is an empty std::optional here.
#ifndef CIB_PROJECT_RESULT_H
#define CIB_PROJECT_RESULT_H

#include <array>
#include <ostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "project/project.h"

namespace cib::project {

// A correlation matrix with the names of its rows and columns.
struct Correlation {
  std::vector<std::string> names;
  std::vector<std::vector<double>> matrix;  // names.size() square
};

struct ImageResult {
  std::string id;
  // Circular block image (degrees): alpha, theta, nu with their sigmas (theta's in the refined
  // models, nu's in tilt-roll only).
  double alpha_deg = 0.0, sigma_alpha_deg = 0.0, theta_deg = 0.0, nu_deg = 0.0;
  std::optional<double> sigma_theta_deg, sigma_nu_deg;
  // Free block image: omega, phi, kappa (degrees), X0, Y0, Z0 (m); sigma of omega and kappa empty at
  // the gimbal lock; sigma_rotation: the sigma of the rotation increment about the camera axes (deg).
  double omega_deg = 0.0, phi_deg = 0.0, kappa_deg = 0.0, x0_m = 0.0, y0_m = 0.0, z0_m = 0.0;
  std::optional<double> sigma_omega_deg, sigma_kappa_deg;
  double sigma_phi_deg = 0.0, sigma_x0_m = 0.0, sigma_y0_m = 0.0, sigma_z0_m = 0.0;
  std::array<double, 3> sigma_rotation_deg{};
  bool gimbal_lock = false;
};

struct BlockResult {
  std::string id;
  bool circular = true;
  // Circular block: omega0, phi0, kappa0 (deg), r and h (m), their sigmas (height's when estimated),
  // the correlation of (omega, phi, kappa, radius[, height]) and the mean |correlation| of each of
  // omega, phi, kappa, radius (rows) with the alpha, theta, nu of its images and the X, Y, Z of the
  // points it sees (columns): thesis Tables 5-12.
  double omega_deg = 0.0, phi_deg = 0.0, kappa_deg = 0.0, radius_m = 0.0, height_m = 0.0;
  double sigma_omega_deg = 0.0, sigma_phi_deg = 0.0, sigma_kappa_deg = 0.0, sigma_radius_m = 0.0;
  std::optional<double> sigma_height_m;
  Correlation correlation;
  std::array<std::array<double, 6>, 4> mean_correlation{};
  std::vector<ImageResult> images;
};

// Self-calibration: all ten camera values, the estimated names with their sigmas (empty without
// statistics) and correlations.
struct CameraResult {
  CameraIntrinsics camera;  // width and height are not part of the result (0 when read back)
  std::vector<std::string> estimated;
  std::vector<std::optional<double>> sigma;  // per estimated name
  std::optional<Correlation> correlation;
};

// A set-up's adjusted pose (docs/adjust.md "Set-ups"): values in the order and units of
// SetupPrior::kNames (omega, phi, kappa in deg, X0, Y0, Z0 in m), their sigmas (0 where held: the
// datum, omega and kappa of a levelled set-up; empty without statistics).
struct SetupResult {
  std::string id;
  std::array<double, SetupPrior::kSize> pose{};
  std::optional<std::array<double, SetupPrior::kSize>> sigma;
  bool levelled = false, datum = false;
};

// The tie between two set-ups: how many targets both see and how well the network fixes their
// relative pose; a weak tie says why.
struct TieResult {
  std::string a, b;  // set-up ids
  int targets = 0;
  std::optional<double> sigma_position_m, sigma_rotation_deg, median_target_sigma_m;  // empty without statistics
  bool weak = false;
  std::string reason;
};

struct PointResult {
  std::string id;
  double xyz_m[3] = {0.0, 0.0, 0.0};
  double sigma_m[3] = {0.0, 0.0, 0.0};
};

struct ObservationResult {
  std::string image, point;
  // Residuals (px, image coordinates); empty for an observation whose ray could not be formed.
  std::optional<std::array<double, 2>> v_px;
  // Redundancy numbers, standardized residuals; empty without statistics and for rejected ones.
  std::optional<std::array<double, 2>> r, w;
  std::optional<std::array<double, 2>> controllability, sensitivity;
  bool rejected = false;
  std::string reason;  // why it was rejected before the solve (refraction status), empty otherwise
};

// A parameter the engine held for the datum (spec "Circular block model"; docs/adjust.md, "Datum").
struct DatumHold {
  std::string parameter;  // "I-00.alpha": the image (or block) and the coordinate
  double value = 0.0;     // the value it is held at (degrees for angles)
  std::string reason;     // the rule that holds it
};

struct Result {
  bool converged = false;
  std::string failure;  // why the output is not a solution (empty when it is, or just did not converge)
  int iterations = 0;
  double sigma0 = 0.0;
  int redundancy = 0;
  bool staged = false;
  BlockModel model = BlockModel::kBasic;
  std::vector<SetupResult> setups;  // only for a project with "setups"
  std::vector<TieResult> ties;      // between every pair of set-ups that share a target
  std::vector<DatumHold> datum;  // every parameter held for the datum
  std::vector<BlockResult> blocks;
  std::optional<CameraResult> camera;
  std::vector<PointResult> points;
  std::vector<ObservationResult> observations;
  // The project's `interface` and `housing` objects with their estimated values and sigmas
  // (formats of docs/refraction.md, owned by the refraction module): kept as JSON values. The
  // housing is null when the project has none (the document then has no "housing").
  nlohmann::json interface = nullptr, housing = nullptr;
  std::vector<std::string> warnings;
  double seconds = 0.0;
};

// Warm start: the result's values become the initial values of the project's set-ups, blocks, images
// and (non-control) points with the same ids.
void ApplyWarmStart(const Result& result, Project* project);

// --- JSON boundary ---
nlohmann::json ResultDocument(const Result& result);
std::string ResultToJson(const Result& result);  // compact: one line (a result of 500k observations is 25 % smaller)
void SaveResult(const Result& result, const std::string& path);
// Throws InputError naming the field (prefixed with `what`, e.g. "--warm-start").
Result ParseResult(const std::string& json_text, const std::string& what = "result");
Result LoadResult(const std::string& path, const std::string& what = "result");

// --- the per-observation statistics as CSV (observation_table.cc; `cib adjust --table`) ---
extern const char* const kObservationTableHeader;  // the column names, in order
// One row per observation of `result`, its measured u, v, sigma from `project`; empty cells for null.
void WriteObservationTable(const Project& project, const Result& result, std::ostream& out);
void SaveObservationTable(const Project& project, const Result& result, const std::string& path);  // InputError

}  // namespace cib::project

#endif  // CIB_PROJECT_RESULT_H
