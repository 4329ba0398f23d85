// The tilt-roll datum (docs/adjust.md, "Datum"; spec "Circular block model", changed 2026-12-18).
// With the camera at the end of a rigid bar, C_i = h e_y + r M_i^T e_x, the model has exact gauge
// freedoms: a turn of the whole scene about the rotation centre, which the images' M_i follow, and a
// roll of each block's camera mount against its bar (R0 -> R0 Rx(b), M_i -> Rx(b)^T M_i). The engine
// holds the spec's datum (alpha of the first image of the first block; theta and nu of every block's
// first image) and, for tilt-roll, nu of the first block's quarter-turn image. What this file shows,
// on a small simulated scene (two blocks of 12 images, 25 points), with the dense Jacobian of every
// coordinate (our own ceres::Problem over the engine's cost functions, no manifolds), columns scaled
// to unit norm:
//  (a) at a generic point (the noisy solution) the model has exactly 6 null directions with no image
//      coordinate held, the spec's datum leaves exactly 1, the engine's none;
//  (b) every hold is datum only: held at another value, the adjustment reaches the same cost and the
//      same point-to-point distances (every estimable quantity of the points), and the quarter-turn
//      hold released leaves the cost where it is;
//  (c) the former extra hold (theta and nu of the quarter-turn image) was a constraint: theta held
//      as well moves the minimum;
//  (d) at theta = nu = 0 exactly (where adjustments start) one more direction is singular, which
//      theta nu terms determine (weakly) everywhere else; the rank check tests a generic point.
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

struct Scene2 {
  HeikkinenScenario s = Scene(BlockModel::kTiltRoll, 2);
  HeikkinenTruth truth = MakeHeikkinenScene(s);
  std::unique_ptr<Adjustment> adj;
  std::unique_ptr<Columns> cols;
  std::vector<int> engine, spec, all;  // free columns: the engine's datum, the spec's alone, no image coordinate held
  Scene2() {
    std::mt19937_64 rng(3);
    adj = std::make_unique<Adjustment>(MakeHeikkinenProject(s, truth, rng, nullptr));
    cols = std::make_unique<Columns>(*adj);
    engine = EngineFree(*adj, *cols);
    spec = SpecFree(*adj, *cols);
    all = spec;
    for (size_t b = 0; b < adj->project().blocks.size(); ++b) {
      const int pi = adj->ParamIndex(adj->image_params(static_cast<int>(b), 0));
      for (int l = 0; l < 3; ++l) all.push_back(cols->offset[pi] + l);
    }
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
  }
  // The column of coordinate `local` of image i of block b.
  int Column(int b, int i, int local) const { return cols->offset[adj->ParamIndex(adj->image_params(b, i))] + local; }
};

int ExactNulls(const Eigen::VectorXd& s) {
  int d = 0;
  while (d < s.size() && s(s.size() - 1 - d) < kNullTol * s(0)) ++d;
  return d;
}

// (a) and (d).
TEST(TiltRollDatum, RigidBarGaugeAndTheHoldsThatRemoveIt) {
  Scene2 sc;
  Adjustment& adj = *sc.adj;
  // The engine's holds: the spec's five and nu of I-03 (12 images: I-03 at alpha = 90 deg).
  std::vector<std::string> held;
  for (const project::DatumHold& h : adj.datum_holds()) held.push_back(h.parameter);
  EXPECT_EQ(held, (std::vector<std::string>{"I-00.alpha", "I-00.theta", "I-00.nu", "I-03.nu", "II-00.theta", "II-00.nu"}));
  ASSERT_EQ(sc.spec.size(), sc.engine.size() + 1);

  Eigen::MatrixXd jac;
  Evaluate(adj, &jac, nullptr, nullptr);  // at the truth, theta = nu = 0
  const Eigen::VectorXd st = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac, sc.engine)).singularValues();
  PrintSmallest("engine datum at theta = nu = 0 (the truth)", st);
  EXPECT_EQ(Defect(st), 1) << "at theta = nu = 0 one direction is determined only at second order";

  {
    const SolveReport rep = adj.Solve();
    EXPECT_TRUE(rep.converged) << rep.message << " | " << rep.failure << " sigma0 " << rep.sigma0 << " it " << rep.iterations;
  }
  Evaluate(adj, &jac, nullptr, nullptr);  // a generic point
  const Eigen::VectorXd s_all = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac, sc.all)).singularValues();
  PrintSmallest("no image coordinate held, at the solution", s_all);
  EXPECT_EQ(Defect(s_all), 6);
  const Eigen::VectorXd s_spec = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac, sc.spec)).singularValues();
  PrintSmallest("spec datum, at the solution", s_spec);
  EXPECT_EQ(ExactNulls(s_spec), 1);
  const Eigen::VectorXd s_engine = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac, sc.engine)).singularValues();
  PrintSmallest("engine datum, at the solution", s_engine);
  EXPECT_EQ(ExactNulls(s_engine), 0);
}

// (b): every hold is datum only.
TEST(TiltRollDatum, EveryHoldIsDatumOnly) {
  Scene2 sc;
  Adjustment& adj = *sc.adj;
  {
    const SolveReport rep = adj.Solve();
    EXPECT_TRUE(rep.converged) << rep.message << " | " << rep.failure << " sigma0 " << rep.sigma0 << " it " << rep.iterations;
  }
  SolveWithFree(adj, *sc.cols, sc.engine);  // the held minimum, to tight tolerances
  const Snapshot held = Take(adj);
  const std::vector<std::pair<std::string, int>> holds = {
      {"I-00.alpha", sc.Column(0, 0, 0)}, {"I-00.theta", sc.Column(0, 0, 1)}, {"I-00.nu", sc.Column(0, 0, 2)},
      {"I-03.nu", sc.Column(0, 3, 2)},    {"II-00.theta", sc.Column(1, 0, 1)}, {"II-00.nu", sc.Column(1, 0, 2)}};
  for (const auto& [name, col] : holds) {
    Restore(adj, held);
    // The held coordinate 0.5 deg away (its block and local index from the column).
    int pi = 0;
    while (pi + 1 < static_cast<int>(sc.cols->offset.size()) && sc.cols->offset[pi + 1] <= col) ++pi;
    adj.params()[pi].data[col - sc.cols->offset[pi]] += 0.5 * M_PI / 180.0;
    SolveWithFree(adj, *sc.cols, sc.engine);
    const Snapshot moved = Take(adj);
    const double dcost = std::abs(moved.cost - held.cost) / held.cost;
    const double ddist = MaxAbsDiff(held.distances, moved.distances);
    std::printf("%s held 0.5 deg away: cost %.12g (relative change %.2g), max change of a distance %.2g m\n", name.c_str(),
                moved.cost, dcost, ddist);
    EXPECT_LT(dcost, 1e-9) << name;
    EXPECT_LT(ddist, 1e-7) << name;
  }
  // Released (the spec's datum alone), from the held solution nudged along nu of I-03: same minimum.
  Restore(adj, held);
  adj.image_params(0, 3)[2] += 1e-3;
  SolveWithFree(adj, *sc.cols, sc.spec);
  const Snapshot released = Take(adj);
  std::printf("I-03.nu released: cost %.12g (held %.12g)\n", released.cost, held.cost);
  EXPECT_LT(std::abs(released.cost - held.cost) / held.cost, 1e-9);
  EXPECT_LT(MaxAbsDiff(held.distances, released.distances), 1e-7);
}

// (c): the former hold of theta and nu of the quarter-turn image was a constraint.
TEST(TiltRollDatum, HoldingThetaOfTheQuarterTurnImageTooIsAConstraint) {
  Scene2 sc;
  Adjustment& adj = *sc.adj;
  {
    const SolveReport rep = adj.Solve();
    EXPECT_TRUE(rep.converged) << rep.message << " | " << rep.failure << " sigma0 " << rep.sigma0 << " it " << rep.iterations;
  }
  SolveWithFree(adj, *sc.cols, sc.engine);
  const Snapshot held = Take(adj);
  std::vector<int> fewer;
  for (int c : sc.engine)
    if (c != sc.Column(0, 3, 1)) fewer.push_back(c);
  adj.image_params(0, 3)[1] = 0.0;  // theta of I-03 held at 0, as the engine did before
  SolveWithFree(adj, *sc.cols, fewer);
  const Snapshot constrained = Take(adj);
  std::printf("theta of I-03 held at 0 too: cost %.10g against %.10g, max change of a distance %.3g m\n",
              constrained.cost, held.cost, MaxAbsDiff(held.distances, constrained.distances));
  EXPECT_GT(constrained.cost, held.cost * (1.0 + 1e-6));
  EXPECT_GT(MaxAbsDiff(held.distances, constrained.distances), 1e-6);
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
  {
    const SolveReport rep = adj.Solve();
    EXPECT_TRUE(rep.converged) << rep.message << " | " << rep.failure << " sigma0 " << rep.sigma0 << " it " << rep.iterations;
  }
  Eigen::MatrixXd jac;
  Evaluate(adj, &jac, nullptr, nullptr);
  const Eigen::VectorXd sv = Eigen::BDCSVD<Eigen::MatrixXd>(Scaled(jac, spec)).singularValues();
  PrintSmallest("tilt, 2 blocks, spec datum at the solution", sv);
  EXPECT_EQ(Defect(sv), 0);
}

}  // namespace
}  // namespace cib::adjust
