// The tilt-roll datum (docs/adjust.md, "Datum"): besides the spec's datum (alpha of the first image of
// the first block, theta and nu of the first image of every block) the engine holds theta and nu of
// the image of the first block nearest alpha = 90 deg. Is that extra hold pure gauge?
//
// Test on a small simulated scene (two blocks of 12 images, 25 points), with the dense Jacobian of
// every coordinate (our own ceres::Problem over the engine's cost functions, no manifolds), columns
// scaled to unit norm. What it shows (docs/adjust.md, "Datum"):
//  (a) at theta = nu = 0 the spec's datum leaves exactly d = 2 null directions (singular values at
//      round-off, clear gap); the extra hold removes exactly those: its d columns span a complement of
//      the null space and without them the Jacobian has full column rank;
//  (b) at the noisy solution the two singular values are small but far above round-off: the model has
//      no exact gauge freedom there (the centre formula is not the rigid-bar position r M^T e_x, so the
//      scene turns about the centre only to first order at theta = nu = 0);
//  (c) so the hold is a real constraint: released, LM reaches a lower cost at another geometry, and
//      held at other values the minimum moves.
//  (d) the proposed fix, a rigid-bar centre r M^T e_x, has 6 exact gauge freedoms at the same noisy
//      point (the spec's model only 1), so a datum for it can be proved pure gauge.
// Plus: the model tilt has no defect with the spec's datum alone.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "simulate_heikkinen.h"

namespace cib::adjust {
namespace {

constexpr double kNullTol = 1e-9;  // singular value / largest, scaled columns: "exactly singular"
constexpr double kGapTol = 1e-5;   // the smallest kept singular value / largest must exceed this

HeikkinenScenario Scene(BlockModel model, int blocks) {
  HeikkinenScenario s;
  s.points = 25;
  s.images_per_block = 12;
  s.blocks = blocks;
  s.noise_px = 0.3;
  s.model = model;
  s.seed = 7;
  return s;
}

// Every coordinate of every parameter block of the adjustment as one column: column of (param, local).
struct Columns {
  std::vector<int> offset;  // per parameter block
  int count = 0;
  explicit Columns(const Adjustment& adj) {
    for (const ParamBlock& pb : adj.params()) {
      offset.push_back(count);
      count += pb.size;
    }
  }
};

// The engine's terms in a problem of our own: no manifolds, no constant blocks, every coordinate free.
std::unique_ptr<ceres::Problem> UnconstrainedProblem(const Adjustment& adj) {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  auto prob = std::make_unique<ceres::Problem>(o);
  for (const ParamBlock& pb : adj.params()) prob->AddParameterBlock(pb.data, pb.size);
  for (const Term& t : adj.terms())
    if (t.active) prob->AddResidualBlock(t.cost, nullptr, t.blocks);
  return prob;
}

// Dense Jacobian (all columns, Columns order) and residuals at the current values.
void Evaluate(const Adjustment& adj, Eigen::MatrixXd* jac, Eigen::VectorXd* res, double* cost) {
  std::unique_ptr<ceres::Problem> prob = UnconstrainedProblem(adj);
  ceres::Problem::EvaluateOptions eo;
  for (const ParamBlock& pb : adj.params()) eo.parameter_blocks.push_back(pb.data);
  std::vector<double> r;
  ceres::CRSMatrix crs;
  double c = 0.0;
  ASSERT_TRUE(prob->Evaluate(eo, &c, &r, nullptr, jac ? &crs : nullptr));
  if (cost) *cost = c;
  if (res) *res = Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  if (!jac) return;
  jac->setZero(crs.num_rows, crs.num_cols);
  for (int i = 0; i < crs.num_rows; ++i)
    for (int k = crs.rows[i]; k < crs.rows[i + 1]; ++k) (*jac)(i, crs.cols[k]) = crs.values[k];
}

// The engine's free columns, and the columns the spec's datum alone leaves free: the engine's plus
// theta (refined models) and nu (tilt-roll) of every image but the first of its block.
std::vector<int> EngineFree(const Adjustment& adj, const Columns& cols) {
  std::vector<int> out;
  for (size_t pi = 0; pi < adj.params().size(); ++pi)
    for (int l : adj.params()[pi].free_local) out.push_back(cols.offset[pi] + l);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> SpecFree(Adjustment& adj, const Columns& cols) {
  std::set<int> free;
  for (int c : EngineFree(adj, cols)) free.insert(c);
  const Project& p = adj.project();
  for (size_t b = 0; b < p.blocks.size(); ++b)
    for (size_t i = 1; i < p.blocks[b].images.size(); ++i) {
      const int pi = adj.ParamIndex(adj.image_params(static_cast<int>(b), static_cast<int>(i)));
      if (p.model != BlockModel::kBasic) free.insert(cols.offset[pi] + 1);     // theta
      if (p.model == BlockModel::kTiltRoll) free.insert(cols.offset[pi] + 2);  // nu
    }
  return {free.begin(), free.end()};
}

std::string ColumnName(const Adjustment& adj, const Columns& cols, int c) {
  for (size_t pi = adj.params().size(); pi-- > 0;)
    if (cols.offset[pi] <= c) return adj.params()[pi].name + "." + adj.params()[pi].coord_names[c - cols.offset[pi]];
  return "?";
}

// Columns `keep` of J, each scaled to unit norm.
Eigen::MatrixXd Scaled(const Eigen::MatrixXd& jac, const std::vector<int>& keep) {
  Eigen::MatrixXd a(jac.rows(), static_cast<Eigen::Index>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) a.col(k) = jac.col(keep[k]).normalized();
  return a;
}

void PrintSmallest(const char* what, const Eigen::VectorXd& s) {
  std::printf("%s: %d columns, singular values / largest, smallest first:", what, static_cast<int>(s.size()));
  for (int k = 0; k < std::min<int>(7, s.size()); ++k) std::printf(" %.3g", s(s.size() - 1 - k) / s(0));
  std::printf("\n");
}

// Defect of the scaled Jacobian: singular values below kNullTol relative, with the next one above kGapTol.
int Defect(const Eigen::VectorXd& s) {
  int d = 0;
  while (d < s.size() && s(s.size() - 1 - d) < kNullTol * s(0)) ++d;
  EXPECT_LT(d, s.size());
  if (d < s.size()) {
    EXPECT_GT(s(s.size() - 1 - d), kGapTol * s(0)) << "no clear gap after " << d << " null directions";
  }
  return d;
}

// Solves the terms with only the columns `free` free (Ceres LM, dense QR, tight tolerances; damping
// makes a rank-deficient problem solvable). Returns the final cost.
double SolveWithFree(Adjustment& adj, const Columns& cols, const std::vector<int>& free) {
  std::unique_ptr<ceres::Problem> prob = UnconstrainedProblem(adj);
  const std::set<int> f(free.begin(), free.end());
  for (size_t pi = 0; pi < adj.params().size(); ++pi) {
    const ParamBlock& pb = adj.params()[pi];
    std::vector<int> held;
    for (int l = 0; l < pb.size; ++l)
      if (!f.count(cols.offset[pi] + l)) held.push_back(l);
    if (static_cast<int>(held.size()) == pb.size)
      prob->SetParameterBlockConstant(pb.data);
    else if (!held.empty())
      prob->SetManifold(pb.data, new ceres::SubsetManifold(pb.size, held));
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 200;
  so.function_tolerance = 1e-16;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(so, prob.get(), &summary);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  return summary.final_cost;
}

struct Snapshot {
  double cost = 0.0;
  Eigen::VectorXd residuals;
  std::vector<double> distances;  // every pair of points
  std::vector<double> values;     // every coordinate (Columns order)
};

Snapshot Take(Adjustment& adj) {
  Snapshot s;
  Evaluate(adj, nullptr, &s.residuals, &s.cost);
  const int n = static_cast<int>(adj.project().points.size());
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const double* pa = adj.point_params(a);
      const double* pb = adj.point_params(b);
      s.distances.push_back(std::sqrt((pa[0] - pb[0]) * (pa[0] - pb[0]) + (pa[1] - pb[1]) * (pa[1] - pb[1]) +
                                      (pa[2] - pb[2]) * (pa[2] - pb[2])));
    }
  for (const ParamBlock& pb : adj.params()) s.values.insert(s.values.end(), pb.data, pb.data + pb.size);
  return s;
}

void Restore(Adjustment& adj, const Snapshot& s) {
  size_t k = 0;
  for (const ParamBlock& pb : adj.params())
    for (int l = 0; l < pb.size; ++l) pb.data[l] = s.values[k++];
}

double MaxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a[k] - b[k]));
  return m;
}

double RelativeDistanceError(const Snapshot& s, const HeikkinenTruth& truth) {
  double sum = 0.0;
  size_t k = 0;
  const size_t n = truth.points.size();
  for (size_t a = 0; a < n; ++a)
    for (size_t b = a + 1; b < n; ++b, ++k) {
      double d2 = 0.0;
      for (int c = 0; c < 3; ++c) d2 += (truth.points[a][c] - truth.points[b][c]) * (truth.points[a][c] - truth.points[b][c]);
      sum += (s.distances[k] - std::sqrt(d2)) * (s.distances[k] - std::sqrt(d2));
    }
  return std::sqrt(sum / static_cast<double>(k));
}

struct Scene2 {
  HeikkinenScenario s = Scene(BlockModel::kTiltRoll, 2);
  HeikkinenTruth truth = MakeHeikkinenScene(s);
  std::unique_ptr<Adjustment> adj;
  std::unique_ptr<Columns> cols;
  std::vector<int> engine, spec, extra;  // free columns: engine datum, spec datum; extra = held by the engine only
  Scene2() {
    std::mt19937_64 rng(3);
    adj = std::make_unique<Adjustment>(MakeHeikkinenProject(s, truth, rng, nullptr));
    cols = std::make_unique<Columns>(*adj);
    engine = EngineFree(*adj, *cols);
    spec = SpecFree(*adj, *cols);
    std::set_difference(spec.begin(), spec.end(), engine.begin(), engine.end(), std::back_inserter(extra));
  }
};

// (a), (b): at theta = nu = 0 (the truth, which is also where every adjustment starts) the spec's datum
// leaves exactly two null directions and the quarter-turn image's theta, nu remove them; at the
// noisy solution the same two singular values are small but not zero: no exact gauge freedom.
TEST(TiltRollDatum, SpecDefectIsExactOnlyAtZeroTiltAndRoll) {
  Scene2 sc;
  Adjustment& adj = *sc.adj;
  ASSERT_EQ(sc.extra.size(), 2u);
  EXPECT_EQ(ColumnName(adj, *sc.cols, sc.extra[0]), "I-03.image.theta");  // 12 images: I-03 at alpha = 90 deg
  EXPECT_EQ(ColumnName(adj, *sc.cols, sc.extra[1]), "I-03.image.nu");

  Eigen::MatrixXd jac;
  Evaluate(adj, &jac, nullptr, nullptr);  // at the truth (no perturbation of the initial values)
  const Eigen::MatrixXd a_spec = Scaled(jac, sc.spec);
  const Eigen::BDCSVD<Eigen::MatrixXd> svd(a_spec, Eigen::ComputeThinV);
  PrintSmallest("tilt-roll, 2 blocks, spec datum at the truth", svd.singularValues());
  EXPECT_EQ(Defect(svd.singularValues()), 2);
  // The null-space basis on the held coordinates (orthonormal basis of scaled coordinates: its
  // smallest singular value is the sine of the angle between the null space and the kept columns).
  const Eigen::Index n = a_spec.cols();
  Eigen::Matrix2d restricted;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Index row = std::find(sc.spec.begin(), sc.spec.end(), sc.extra[k]) - sc.spec.begin();
    restricted.row(k) = svd.matrixV().block(row, n - 2, 1, 2);
  }
  const Eigen::Vector2d rs = Eigen::JacobiSVD<Eigen::Matrix2d>(restricted).singularValues();
  std::printf("null basis on the held theta, nu: singular values %.3g %.3g\n", rs(0), rs(1));
  EXPECT_GT(rs(1), 0.01) << "the held columns do not span a complement of the null space";
  const Eigen::VectorXd se = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac, sc.engine)).singularValues();
  PrintSmallest("tilt-roll, 2 blocks, engine datum at the truth", se);
  EXPECT_EQ(Defect(se), 0);

  ASSERT_TRUE(adj.Solve().converged);
  Evaluate(adj, &jac, nullptr, nullptr);
  const Eigen::VectorXd ss = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac, sc.spec)).singularValues();
  PrintSmallest("tilt-roll, 2 blocks, spec datum at the solution", ss);
  // Both far above round-off (1e-9): the directions are only weakly determined, not free.
  EXPECT_GT(ss(n - 1), 1e3 * kNullTol * ss(0));
  EXPECT_LT(ss(n - 2), 1e-2 * ss(n - 3)) << "the two weak directions should stand out";
  const Eigen::VectorXd es = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac, sc.engine)).singularValues();
  PrintSmallest("tilt-roll, 2 blocks, engine datum at the solution", es);
  EXPECT_EQ(Defect(es), 0);
}

// (c): the hold is a real constraint, not gauge. Released, LM finds a lower cost at a different
// geometry (point-to-point distances change); held at other values, the minimum changes too.
TEST(TiltRollDatum, ExtraHoldIsARealConstraint) {
  Scene2 sc;
  Adjustment& adj = *sc.adj;
  const Columns& cols = *sc.cols;
  ASSERT_TRUE(adj.Solve().converged);
  SolveWithFree(adj, cols, sc.engine);  // the held minimum, to tight tolerances
  const Snapshot held = Take(adj);
  // Released: LM on the spec's datum alone, from the held solution nudged along theta, nu.
  adj.image_params(0, 3)[1] += 1e-3;
  adj.image_params(0, 3)[2] -= 1e-3;
  SolveWithFree(adj, cols, sc.spec);
  const Snapshot released = Take(adj);
  const double theta_deg = adj.image_params(0, 3)[1] * 180.0 / M_PI, nu_deg = adj.image_params(0, 3)[2] * 180.0 / M_PI;
  // Held at other values: theta, nu of I-03 at +0.5 deg, -0.5 deg.
  Restore(adj, held);
  adj.image_params(0, 3)[1] += 0.5 * M_PI / 180.0;
  adj.image_params(0, 3)[2] -= 0.5 * M_PI / 180.0;
  SolveWithFree(adj, cols, sc.engine);
  const Snapshot moved = Take(adj);
  std::printf("cost: held %.10g, released %.10g (I-03 theta %.3f deg, nu %.3f deg), held at +-0.5 deg %.10g\n",
              held.cost, released.cost, theta_deg, nu_deg, moved.cost);
  std::printf("max |change of a point-to-point distance|: released %.3g m, held at +-0.5 deg %.3g m\n",
              MaxAbsDiff(held.distances, released.distances), MaxAbsDiff(held.distances, moved.distances));
  const double err_held = RelativeDistanceError(held, sc.truth), err_released = RelativeDistanceError(released, sc.truth);
  std::printf("rms error of point-to-point distances against the truth: held %.3g m, released %.3g m\n", err_held,
              err_released);
  // A gauge hold would give the same cost to 1e-9 and the same distances: both differ by far more.
  EXPECT_LT(released.cost, held.cost * (1.0 - 1e-3));
  EXPECT_GT(MaxAbsDiff(held.distances, released.distances), 1e-3);
  EXPECT_GT(moved.cost, held.cost * (1.0 + 1e-6));
  EXPECT_GT(MaxAbsDiff(held.distances, moved.distances), 1e-5);
  // The simulated truth has theta = nu = 0 everywhere, so here the hold is right and the released
  // (noise-fitted) geometry is worse.
  EXPECT_LT(err_held, err_released);
}

// The proposal of docs/adjust.md: the rigid-bar centre C = h e_y + r M^T e_x (M = Rz(theta) Rx(nu)
// Ry(alpha)). Same rows as the engine's (image terms re-modelled, the distance term as is), rank only.
struct RigidBarProjection {
  double c, sigma;
  template <typename T>
  bool operator()(const T* block, const T* height, const T* image, const T* point, T* res) const {
    Pose<T> pose = CircularPose(block[0], block[1], block[2], block[3], height[0], image[0], image[1], image[2]);
    const Mat3<T> m = Multiply(RotationTheta(image[1]), Multiply(RotationNu(image[2]), RotationAlpha(image[0])));
    for (int k = 0; k < 3; ++k) pose.center[k] = block[3] * m.m[0][k];
    pose.center[1] += height[0];
    T pc[3];
    PointInCamera(pose, point, pc);
    res[0] = -T(c / sigma) * pc[0] / pc[2];
    res[1] = -T(c / sigma) * pc[1] / pc[2];
    return true;
  }
};

Eigen::MatrixXd RigidBarJacobian(const Adjustment& adj) {
  ceres::Problem::Options o;
  o.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem prob(o);
  std::vector<std::unique_ptr<ceres::CostFunction>> own;
  for (const ParamBlock& pb : adj.params()) prob.AddParameterBlock(pb.data, pb.size);
  for (const Term& t : adj.terms()) {
    if (!t.active) continue;
    ceres::CostFunction* cost = t.cost;
    if (t.kind == TermKind::kImage) {
      own.emplace_back(new ceres::AutoDiffCostFunction<RigidBarProjection, 2, 4, 1, 3, 3>(
          new RigidBarProjection{adj.project().camera.c, adj.project().sigma_px}));
      cost = own.back().get();
    }
    prob.AddResidualBlock(cost, nullptr, t.blocks);
  }
  ceres::Problem::EvaluateOptions eo;
  for (const ParamBlock& pb : adj.params()) eo.parameter_blocks.push_back(pb.data);
  ceres::CRSMatrix crs;
  double cost = 0.0;
  EXPECT_TRUE(prob.Evaluate(eo, &cost, nullptr, nullptr, &crs));
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int i = 0; i < crs.num_rows; ++i)
    for (int k = crs.rows[i]; k < crs.rows[i + 1]; ++k) jac(i, crs.cols[k]) = crs.values[k];
  return jac;
}

TEST(TiltRollDatum, RigidBarModelHasExactGauge) {
  Scene2 sc;
  Adjustment& adj = *sc.adj;
  ASSERT_TRUE(adj.Solve().converged);  // a generic point: theta, nu != 0
  const Eigen::MatrixXd jac = RigidBarJacobian(adj);
  // Every image coordinate free (the spec's datum released), heights held as in the engine.
  std::vector<int> all = sc.spec;
  for (size_t b = 0; b < adj.project().blocks.size(); ++b) {
    const int pi = adj.ParamIndex(adj.image_params(static_cast<int>(b), 0));
    for (int l = 0; l < 3; ++l) all.push_back(sc.cols->offset[pi] + l);
  }
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  // Exact gauge freedom at a generic point: 6 singular values at round-off, then a clear gap.
  const Eigen::VectorXd s_all = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac, all)).singularValues();
  PrintSmallest("rigid bar, no image coordinate held, at the solution", s_all);
  EXPECT_EQ(Defect(s_all), 6);
  // The spec's datum leaves exactly one of them (and one weak direction, 6.7e-6 here).
  const Eigen::VectorXd s_spec = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac, sc.spec)).singularValues();
  PrintSmallest("rigid bar, spec datum, at the solution", s_spec);
  const Eigen::Index n = s_spec.size();
  EXPECT_LT(s_spec(n - 1), kNullTol * s_spec(0));
  EXPECT_GT(s_spec(n - 2), 1e3 * kNullTol * s_spec(0));
  // The engine's model for comparison: fewer exact freedoms at the same point.
  Eigen::MatrixXd jac_model;
  Evaluate(adj, &jac_model, nullptr, nullptr);
  const Eigen::VectorXd s_model = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac_model, all)).singularValues();
  PrintSmallest("spec model, no image coordinate held, at the solution", s_model);
  int exact = 0;
  while (s_model(s_model.size() - 1 - exact) < kNullTol * s_model(0)) ++exact;
  std::printf("  exact null directions: %d\n", exact);
  EXPECT_LT(exact, 6);
}

// The model tilt (theta free, nu held): the spec's datum alone already gives full column rank.
TEST(TiltRollDatum, TiltModelNeedsNoExtraHold) {
  const HeikkinenScenario s = Scene(BlockModel::kTilt, 2);
  const HeikkinenTruth truth = MakeHeikkinenScene(s);
  std::mt19937_64 rng(3);
  Adjustment adj(MakeHeikkinenProject(s, truth, rng, nullptr));
  const Columns cols(adj);
  const std::vector<int> engine = EngineFree(adj, cols), spec = SpecFree(adj, cols);
  EXPECT_EQ(engine, spec);  // the engine adds nothing to the spec's datum for tilt
  ASSERT_TRUE(adj.Solve().converged);
  Eigen::MatrixXd jac;
  Evaluate(adj, &jac, nullptr, nullptr);
  const Eigen::VectorXd sv = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac, spec)).singularValues();
  PrintSmallest("tilt, 2 blocks, spec datum at the solution", sv);
  EXPECT_EQ(Defect(sv), 0);
}

}  // namespace
}  // namespace cib::adjust
