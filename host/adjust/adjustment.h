// The adjustment engine: a cib-project/1 Project turned into a Ceres problem (problem_builder.cc),
// checked for its datum (datum_check.cc), solved (solver.cc), with precision and reliability computed
// through the Schur structure (statistics.cc) and data snooping (solver.cc). The typed result is
// filled in result_io.cc. The layers only meet in this header.
#ifndef CIB_ADJUST_ADJUSTMENT_H
#define CIB_ADJUST_ADJUSTMENT_H

#include <array>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Dense>
#include <ceres/ceres.h>

#include "camera_model.h"
#include "housing.h"
#include "project.h"
#include "refraction_status.h"  // cib_refraction

namespace cib::adjust {

// Options of one adjustment, with defaults that reproduce the thesis's estimation.
struct AdjustOptions {
  int max_iterations = 100;
  int num_threads = 1;
  double function_tolerance = 1e-10;    // relative change of the cost (Ceres)
  double parameter_tolerance = 1e-10;   // relative step size (Ceres)
  bool staged_fallback = true;          // thesis 6.1: release parameter groups one by one if the direct solve fails
  bool numeric_rank_check = true;       // factor the reduced normal matrix at the initial values before solving
  bool statistics = true;               // covariances, redundancy numbers, standardized residuals
  bool snooping = false;                // data snooping with iterative rejection (thesis 6.4.2)
  double snoop_alpha = 0.001;           // significance level of the two-sided test on w
  double delta0 = 4.13;                 // non-centrality (alpha = 0.001, beta = 0.2)
  int max_snoop_rounds = 100;
  double hard_distance_sigma_m = 1e-7;  // sigma that stands for a hard distance constraint (sigma 0 in the input)
  // Datum of free blocks: kControl, the spec's (control points, distances; >= 3 control points for
  // free blocks alone), or kInnerConstraints, a free network: the minimum-norm conditions over the
  // approximate point coordinates, 7 or 6 with a distance for the scale (inner_constraints.h).
  enum class Datum { kControl, kInnerConstraints } datum = Datum::kControl;
  double inner_constraint_sigma_m = 1e-7;  // sigma of the inner-constraint pseudo-observations (m)
  bool verbose = false;
  // Minimizer: Ceres' Levenberg-Marquardt, or our own on the Schur structure of statistics.cc (faster
  // when every tie point is seen in many images: Ceres' block Schur elimination then dominates).
  // kAuto uses our own above schur_lm_min_observations image observations.
  enum class Minimizer { kAuto, kCeres, kSchurLm } minimizer = Minimizer::kAuto;
  int schur_lm_min_observations = 20000;
  // Ties between set-ups (network_statistics.cc): a tie is weak when the set-ups share fewer than
  // weak_tie_min_targets targets, or when the sigma of their relative position exceeds
  // weak_tie_ratio times the median sigma (position, trace) of the targets they share.
  int weak_tie_min_targets = 5;
  double weak_tie_ratio = 2.0;
  // Throws std::invalid_argument naming the bad option.
  void Check() const;
};

// One parameter block of the problem (Ceres owns nothing of it: the values live in Adjustment).
struct ParamBlock {
  std::string name;                      // e.g. "I.block", "I-03.image", "P17"
  double* data = nullptr;
  int size = 0;
  std::vector<int> free_local;           // free coordinates (local indices)
  std::vector<std::string> coord_names;  // one name per coordinate
  int point = -1;                        // point index if this is a point block
  bool eliminated = false;               // eliminated in the Schur complement (an ordinary tie point)
  int elim_index = -1;                   // index among eliminated points
  std::vector<int> col;                  // per local coordinate: reduced column or local point column (0..2); -1 fixed
  // Free image: coordinates 0..2 (omega, phi, kappa) are solved as a rotation increment about the
  // camera axes (free_image_rotation.h): Jacobian columns, cofactors and steps are those of the
  // increment (rad), and a step is applied by FreeImagePlus.
  bool local_rotation = false;
};

enum class TermKind { kImage, kDistance, kPrior, kDatum /* an inner constraint */ };

// One residual block: an image observation (2 rows), a distance (1), a prior (1) or an inner
// constraint (1).
struct Term {
  TermKind kind = TermKind::kImage;
  int index = -1;  // observation index, distance index, or prior index
  std::string label;
  ceres::CostFunction* cost = nullptr;  // owned by the ceres::Problem
  std::vector<double*> blocks;
  ceres::ResidualBlockId id = nullptr;
  int rows = 0;
  bool active = true;  // false once rejected by data snooping
};

// Statistics of a solution (thesis 2.1, 6.3, 6.4). Cofactors are unscaled (N^-1); covariance =
// sigma0^2 * cofactor (eq. 6, 45).
struct Statistics {
  bool valid = false;
  double sigma0 = 0.0;  // eq. 45
  int rows = 0, unknowns = 0, redundancy = 0;
  Eigen::MatrixXd q_reduced;               // Q11: cofactor of the reduced parameters (n1 x n1)
  std::vector<Eigen::Matrix3d> q_points;   // Q22 block of every eliminated point
  // Q21 of every eliminated point restricted to the reduced columns its observations touch
  // (point_cols[j], sorted): 3 x k_j. Enough for the point / block correlations of Tables 9-12.
  std::vector<std::vector<int>> point_cols;
  std::vector<Eigen::MatrixXd> q_point_reduced;
  // Per term and row: redundancy number r (eq. 51), whitened residual e = v / sigma, standardized w (eq. 52).
  std::vector<std::array<double, 3>> r, e, w;
};

// Per-observation reliability (eq. 57, 58, 63) of an image observation row.
struct Reliability {
  double controllability = 0.0;  // delta'_0 = delta0 / sqrt(r)
  double internal_px = 0.0;      // nabla_0 l = sigma_l delta0 / sqrt(r)
  double sensitivity = 0.0;      // lambda = sqrt((1 - r) / r) delta0
};

// Self-calibration result: the estimated camera parameters (Project::camera_estimate, in the order of
// CameraParameterNames: c, cx, cy, a, b, k1, k2, k3, p1, p2), their values, a-posteriori sigma
// (sigma0 * sqrt(Q_jj), same units as the values) and correlation matrix. Empty names when nothing is
// estimated; sigma and correlation are zero-sized until statistics are computed.
struct CameraEstimate {
  std::vector<std::string> names;
  Eigen::VectorXd values, sigma;
  Eigen::MatrixXd correlation;  // names.size() square
  CameraIntrinsics camera;      // the whole adjusted camera (estimated and fixed parameters)
  // Pairs of estimated parameters with |rho| > kHighCorrelation, one line each ("p1 and cx: rho = 0.97").
  std::vector<std::string> warnings;
  static constexpr double kHighCorrelation = 0.9;
};

// How a solve ended. converged is true only when the output is what it claims: a failure (values
// that cannot be evaluated, a step that overflowed, a fit that exploded or never left the initial
// values) sets converged false and says why in `failure` (docs/adjust.md, "Failures").
struct SolveReport {
  bool converged = false;
  int iterations = 0;
  bool staged = false;  // the staged fallback was used
  double initial_cost = 0.0, final_cost = 0.0;
  double sigma0 = 0.0;  // sqrt(2 final_cost / redundancy): eq. 45 from the final cost (statistics or not)
  std::string message;
  std::string failure;  // why the output is not a solution (empty: it is, or it did not converge)
  double seconds = 0.0;
};

// sigma0 beyond which a solution is a failure (diverged): the fit would be a thousand times worse
// than the observations' sigma claim. Between kPoorFitSigma0 and this a fit is only poor, unless
// its parameters never moved from the initial values.
constexpr double kDivergedSigma0 = 1e3;
constexpr double kPoorFitSigma0 = 10.0;

struct ImageRef {
  int block = -1, image = -1;  // indices into project.blocks and its images
};

// The tie between two set-ups (docs/adjust.md "Set-ups"): the targets both see, and how well the
// adjustment fixes their relative pose (set-up b's pose in set-up a's frame: position of b's centre,
// rotation), from the covariance of the two poses.
struct SetupTie {
  int a = -1, b = -1;                 // set-up indices, a < b
  int targets = 0;                    // points observed from both
  double sigma_position_m = 0.0;      // sqrt(trace) of the relative position's covariance
  double sigma_rotation_deg = 0.0;    // sqrt(trace) of the relative rotation's covariance (small angles)
  double median_target_sigma_m = 0.0; // median sqrt(trace) of the shared targets' covariance
  bool weak = false;
  std::string reason;                 // why it is weak ("" when not)
};

class StatisticsEngine;

class Adjustment {
 public:
  // Validates the datum (structural checks) and builds the Ceres problem. Throws InputError.
  Adjustment(Project project, AdjustOptions options = {});
  ~Adjustment();
  Adjustment(const Adjustment&) = delete;
  Adjustment& operator=(const Adjustment&) = delete;

  // Solves (direct, then staged if it fails), then the statistics with plain L2 if asked.
  SolveReport Solve();
  // Statistics at the current parameter values (no solve).
  const Statistics& ComputeStatistics();
  // Data snooping with iterative rejection: solve, test w, reject, repeat. Returns rejected count.
  int Snoop();

  const Project& project() const { return project_; }
  const AdjustOptions& options() const { return options_; }
  const Statistics& statistics() const { return stats_; }
  const std::vector<Term>& terms() const { return terms_; }
  const std::vector<ParamBlock>& params() const { return params_; }
  // Every coordinate held for the datum, with its value and rule (the result's "datum").
  const std::vector<project::DatumHold>& datum_holds() const { return datum_holds_; }
  int reduced_size() const { return n_reduced_; }
  int num_eliminated_points() const { return n_eliminated_; }
  ceres::Problem& problem() { return *problem_; }

  // Current values (radians and metres inside, degrees in the accessors of result_io.cc).
  double* block_params(int b) { return blocks_[b].data(); }   // omega0, phi0, kappa0, r
  double* block_height(int b) { return heights_[b].data(); }
  double* image_params(int b, int i) { return images_[image_offset_[b] + i].data(); }  // (alpha, theta, nu) or 6
  double* point_params(int p) { return points_[p].data(); }
  // Set-up s's pose (omega, phi, kappa in rad, X0, Y0, Z0 in m; docs/adjust.md "Set-ups"); one
  // identity set-up for a project without set-ups.
  double* setup_params(int s) { return setups_[s].data(); }
  const double* setup_params(int s) const { return setups_[s].data(); }
  int num_setups() const { return static_cast<int>(setups_.size()); }
  // Whether set-up s's circular blocks are transformed by its pose: every set-up but a datum at the identity.
  bool SetupHasFrame(int s) const;
  // The ties between every pair of set-ups that share a target (network_statistics.cc). Needs statistics.
  std::vector<SetupTie> Ties() const;
  // The camera block (self-calibration): c, cx, cy, a, b, k1, k2, k3, p1, p2 (px, px, px, 1, 1, px^-2,
  // px^-4, px^-6, px^-1, px^-1; camera_model.h CameraParameterNames). Holds the project's camera when
  // nothing is estimated; the entries not in Project::camera_estimate are held fixed.
  double* intrinsics() { return intrinsics_.data(); }
  const double* intrinsics() const { return intrinsics_.data(); }
  // The adjusted camera (the project's camera with the current values of the camera block).
  CameraIntrinsics camera() const;
  // The estimated camera parameters with their a-posteriori sigma and correlations (self_calibration.cc).
  CameraEstimate CameraSolution() const;
  // Estimated interface block ([H, n] or [H, n, a..., b...]), nullptr when the interface is fixed.
  // With per_image waves it is [H, n] and every image seeing the water has its own [a..., b...]
  // block (nullptr for an image without refracted observations).
  double* interface_params() { return interface_.empty() ? nullptr : interface_.data(); }
  // estimate "normal": the plane's two tilt coordinates (TiltedPlaneRay), the tilted normal.
  double* interface_tilt() { return interface_tilt_.data(); }
  double* interface_image_params(int b, int i) {
    std::vector<double>& v = interface_images_[image_offset_[b] + i];
    return v.empty() ? nullptr : v.data();
  }
  // Flat-port housing (housing.h): the block [distance, thickness, n_glass, n_water] at the current
  // values (estimated entries adjusted); nullptr without a housing.
  double* housing_params() { return project_.housing.present ? housing_.data() : nullptr; }
  // Ray model of observation o at the initial values: kOk, or why it was rejected before the solve.
  refraction::RefractionStatus refraction_status(int o) const {
    return o < static_cast<int>(refraction_status_.size()) ? refraction_status_[o] : refraction::RefractionStatus::kOk;
  }
  const double* point_params(int p) const { return points_[p].data(); }

  // Index of the parameter block holding `data`, or -1.
  int ParamIndex(const double* data) const;
  // A-posteriori sigma of coordinate `local` of the block at `data` (0 if fixed). Needs statistics.
  // For a free image's coordinates 0..2 this is the sigma of the rotation increment about the camera
  // axes (rad); FreeImageOpkCovariance gives omega, phi, kappa.
  double Sigma(const double* data, int local) const;
  // sqrt of the cofactor (N^-1)_jj of a coordinate: its sigma for sigma0 = 1 (0 if fixed).
  double CofactorSigma(const double* data, int local) const;
  // Cofactor block of a point (3x3): covariance for sigma0 = 1.
  Eigen::Matrix3d PointCofactor(int point) const;
  // Free image i of block b: covariance (rad^2) of (omega, phi, kappa), propagated from the rotation
  // increment about the camera axes that the engine solves for (free_image_rotation.h; Sigma() of the
  // image's coordinates 0..2 is the sigma of that increment). Returns false at the gimbal lock, i.e.
  // when phi is within 3 sigma_phi (or kGimbalLockCos) of +-90 deg: omega and kappa are then not
  // separable (only omega + kappa at phi = 90, omega - kappa at -90) and only the phi entry is filled
  // (phi's axis is defined at any attitude).
  bool FreeImageOpkCovariance(int b, int i, Eigen::Matrix3d* cov) const;
  static constexpr double kGimbalLockCos = 1e-4;  // |phi| within 0.006 deg of 90 deg
  // A-posteriori covariance of a point (3x3, m^2).
  Eigen::Matrix3d PointCovariance(int point) const;
  // Covariance between free coordinates of reduced blocks, in the given (block, local) order.
  Eigen::MatrixXd ReducedCovariance(const std::vector<std::pair<const double*, int>>& coords) const;
  // Mean absolute correlations of a circular block's (omega, phi, kappa, r) with the image
  // parameters (alpha, theta, nu) of its images and the coordinates (X, Y, Z) of the points its
  // images observe: thesis Tables 9-12. Rows omega, phi, kappa, r; columns alpha, theta, nu, X, Y, Z.
  Eigen::Matrix<double, 4, 6> MeanCorrelations(int block) const;
  // Reliability of row `row` of term `t` (eq. 57, 58, 63).
  Reliability RowReliability(int t, int row) const;
  // The result (cib-result/1 in memory; result_io.cc).
  project::Result MakeResult(const SolveReport& report) const;
  // Pose of an image (for plots, simulation and reports).
  Pose<double> ImagePose(int b, int i) const;
  // Dense reference computation for tests: full normal matrix, its inverse and redundancy numbers.
  // Only for small problems (throws std::length_error above 3000 unknowns).
  void DenseReference(Eigen::MatrixXd* q_full, std::vector<std::array<double, 3>>* r) const;
  // Column layout of the full (dense) parameter vector: reduced columns first, then eliminated points.
  int FullColumn(int param, int local) const;

 private:
  friend struct ProblemBuilder;
  // Construction (problem_builder.cc): the values, the points without coordinates, the interface's
  // blocks; Build() makes the Ceres problem from the current values (again after each change of
  // the terms or of what is held).
  void TakeInitialValues();
  void IntersectPointsWithoutCoordinates();
  void SetUpInterfaceBlocks();
  void Build(const bool* release_block = nullptr);
  void CheckDatumStructure() const;
  void CheckRefraction();  // interface features; rejects rays the model cannot form at the initial values
  refraction::InterfaceModel CurrentInterface() const;
  std::vector<refraction::RefractionStatus> RayStatuses() const;  // per observation, at the current values
  // Flat-port housing (housing_engine.cc): what is supported, the rays through the port, the result.
  void CheckHousing();
  std::vector<refraction::RefractionStatus> HousingStatuses() const;
  nlohmann::json HousingResultJson(bool with_sigma) const;
  int RejectRays(const std::vector<refraction::RefractionStatus>& status);  // returns the newly rejected
  void CheckDatumNumeric();
  void AddNetworkResult(project::Result* res) const;  // network_statistics.cc
  // Divergence and evaluation checks (solver.cc): why the terms cannot be evaluated at the current
  // values (empty if they can), and why a finished solve is not a solution (empty if it is).
  std::string EvaluationFailure() const;
  std::string SolutionFailure(const SolveReport& rep, const std::vector<double>& start) const;
  std::vector<double> Values() const;  // every parameter block's values, in params_ order
  SolveReport RunCeres(int max_iterations);
  SolveReport RunSchurLm(int max_iterations);
  SolveReport RunMinimizer(int max_iterations);
  SolveReport SolveStaged();

  Project project_;
  AdjustOptions options_;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs_;  // owned here, not by problem_ (see Build)
  std::unique_ptr<ceres::Problem> problem_;
  // The Schur engine of the current problem (rank check, Schur LM, statistics share its structure);
  // reset whenever Build() or data snooping changes the terms or the columns.
  std::unique_ptr<StatisticsEngine> engine_;
  StatisticsEngine& Engine();
  std::vector<std::array<double, 6>> setups_;
  std::vector<std::array<double, 4>> blocks_;
  std::vector<std::array<double, 1>> heights_;
  std::vector<std::array<double, 6>> images_;
  std::vector<int> image_offset_;
  std::vector<std::array<double, 3>> points_;
  std::array<double, kCameraParameterCount> intrinsics_{};
  std::vector<double> interface_;  // interface parameter block (interface_io.h), empty unless estimated
  std::vector<std::vector<double>> interface_images_;        // per_image wave blocks, per image (or empty)
  std::vector<refraction::RefractionStatus> refraction_status_;  // per observation (empty: all kOk)
  std::array<double, 2> interface_tilt_{0.0, 0.0};  // estimate "normal": tilt of the plane (TiltedPlaneRay)
  std::array<double, kHousingBlockSize> housing_{};  // housing block (housing.h); a parameter block if estimated
  double amplitude_sigma_ = 1.0;  // sigma of the per-image amplitude constraint (m), read by its costs
  std::unordered_map<std::string, ImageRef> image_index_;
  std::unordered_map<std::string, int> point_index_;
  std::vector<ParamBlock> params_;
  std::unordered_map<const double*, int> param_of_data_;
  std::vector<Term> terms_;
  std::vector<project::DatumHold> datum_holds_;  // every coordinate held for the datum (Build)
  int n_reduced_ = 0, n_eliminated_ = 0;
  Statistics stats_;
  friend class StatisticsEngine;
};

// One line per set-up (pose and sigma) and per tie (targets, relative sigmas, WEAK and why); empty for
// a project without set-ups (network_statistics.cc). Part of `cib report`'s summary and `cib network`'s.
std::string SetupsText(const Adjustment& adj);

}  // namespace cib::adjust

#endif  // CIB_ADJUST_ADJUSTMENT_H
