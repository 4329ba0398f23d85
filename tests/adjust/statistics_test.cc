// Statistics through the Schur structure against a dense computation (full N, full inverse) on a
// small problem: cofactors and redundancy numbers to 1e-9 relative.
#include <set>

#include <gtest/gtest.h>

#include "simulate_heikkinen.h"
#include "statistics.h"

namespace cib::adjust {
namespace {

HeikkinenScenario Small(BlockModel model) {
  HeikkinenScenario s;
  s.points = 25;
  s.images_per_block = 12;
  s.noise_px = 0.3;
  s.model = model;
  s.seed = 7;
  return s;
}

void CheckAgainstDense(BlockModel model, bool with_priors) {
  HeikkinenScenario s = Small(model);
  if (with_priors) s.alpha_prior_deg = 0.01;
  const HeikkinenTruth truth = MakeHeikkinenScene(s);
  std::mt19937_64 rng(3);
  Project p = MakeHeikkinenProject(s, truth, rng, nullptr);
  p.points[3].control = true;  // one control point: a prior term on a tie point
  for (double& v : p.points[3].sigma_m) v = 0.01;
  if (with_priors) p.blocks[1].estimate_height = true;
  Adjustment adj(std::move(p));
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged) << rep.message;
  const Statistics& st = adj.statistics();
  ASSERT_TRUE(st.valid);
  Eigen::MatrixXd q;
  std::vector<std::array<double, 3>> r_dense;
  adj.DenseReference(&q, &r_dense);
  // Cofactors of every free coordinate (diagonal) and the reduced block (full).
  double max_rel = 0.0;
  for (size_t pi = 0; pi < adj.params().size(); ++pi) {
    const ParamBlock& pb = adj.params()[pi];
    for (int l = 0; l < pb.size; ++l) {
      const int col = adj.FullColumn(static_cast<int>(pi), l);
      if (col < 0) continue;
      const double schur = adj.CofactorSigma(pb.data, l);
      const double dense = std::sqrt(q(col, col));
      max_rel = std::max(max_rel, std::abs(schur - dense) / dense);
    }
  }
  EXPECT_LT(max_rel, 1e-9);
  const int n1 = adj.reduced_size();
  EXPECT_LT((st.q_reduced - q.topLeftCorner(n1, n1)).norm() / q.topLeftCorner(n1, n1).norm(), 1e-9);
  // Off-diagonal 3x3 point blocks too.
  for (size_t pi = 0; pi < adj.params().size(); ++pi) {
    const ParamBlock& pb = adj.params()[pi];
    if (!pb.eliminated) continue;
    const int c0 = adj.FullColumn(static_cast<int>(pi), 0);
    const Eigen::Matrix3d dense = q.block<3, 3>(c0, c0);
    EXPECT_LT((st.q_points[pb.elim_index] - dense).norm() / dense.norm(), 1e-9);
  }
  // Redundancy numbers of every row; their sum is the redundancy n - u.
  double sum_r = 0.0, max_abs = 0.0;
  for (size_t t = 0; t < adj.terms().size(); ++t)
    for (int row = 0; row < adj.terms()[t].rows; ++row) {
      max_abs = std::max(max_abs, std::abs(st.r[t][row] - r_dense[t][row]));
      sum_r += st.r[t][row];
      EXPECT_GE(st.r[t][row], -1e-12);
      EXPECT_LE(st.r[t][row], 1.0 + 1e-12);
    }
  EXPECT_LT(max_abs, 1e-9);
  EXPECT_NEAR(sum_r, st.redundancy, 1e-6);
}

TEST(StatisticsSchur, MatchesDenseBasic) { CheckAgainstDense(BlockModel::kBasic, false); }
TEST(StatisticsSchur, MatchesDenseTiltRollWithPriors) { CheckAgainstDense(BlockModel::kTiltRoll, true); }

TEST(StatisticsSchur, StandardizedResidualDefinition) {
  HeikkinenScenario s = Small(BlockModel::kBasic);
  const HeikkinenTruth truth = MakeHeikkinenScene(s);
  std::mt19937_64 rng(5);
  Adjustment adj(MakeHeikkinenProject(s, truth, rng, nullptr));
  ASSERT_TRUE(adj.Solve().converged);
  const Statistics& st = adj.statistics();
  for (size_t t = 0; t < adj.terms().size(); ++t)
    for (int row = 0; row < adj.terms()[t].rows; ++row)
      if (adj.terms()[t].kind == TermKind::kImage) {
        EXPECT_NEAR(st.w[t][row], -st.e[t][row] / std::sqrt(st.r[t][row]), 1e-12);  // eq. 52
      }
  const Reliability rel = adj.RowReliability(0, 0);
  EXPECT_NEAR(rel.controllability, 4.13 / std::sqrt(st.r[0][0]), 1e-12);                       // eq. 58
  EXPECT_NEAR(rel.sensitivity, std::sqrt((1 - st.r[0][0]) / st.r[0][0]) * 4.13, 1e-12);        // eq. 63
  EXPECT_NEAR(rel.internal_px, 0.3 * rel.controllability, 1e-12);                              // eq. 57
}

}  // namespace
}  // namespace cib::adjust

namespace cib::adjust {
namespace {

// Mean correlations (Tables 9-12) against the dense cofactor matrix.
TEST(StatisticsSchur, MeanCorrelationsMatchDense) {
  HeikkinenScenario s = Small(BlockModel::kTilt);
  const HeikkinenTruth truth = MakeHeikkinenScene(s);
  std::mt19937_64 rng(3);
  Adjustment adj(MakeHeikkinenProject(s, truth, rng, nullptr));
  ASSERT_TRUE(adj.Solve().converged);
  Eigen::MatrixXd q;
  std::vector<std::array<double, 3>> r;
  adj.DenseReference(&q, &r);
  const int b = 1;
  const int pb = adj.ParamIndex(adj.block_params(b));
  // X column of the point correlations and theta column of the images, by brute force.
  double sum_x = 0, sum_t = 0;
  int nx = 0, nt = 0;
  const int c_phi = adj.FullColumn(pb, 1);
  std::set<std::string> seen;
  for (const ObservationSpec& o : adj.project().observations)
    if (o.image.rfind("II-", 0) == 0) seen.insert(o.point);
  for (size_t k = 0; k < adj.project().points.size(); ++k) {
    if (!seen.count(adj.project().points[k].id)) continue;
    const int pi = adj.ParamIndex(adj.point_params(static_cast<int>(k)));
    if (!adj.params()[pi].eliminated) continue;
    const int cx = adj.FullColumn(pi, 0);
    sum_x += std::abs(q(c_phi, cx)) / std::sqrt(q(c_phi, c_phi) * q(cx, cx));
    ++nx;
  }
  for (size_t i = 1; i < adj.project().blocks[b].images.size(); ++i) {
    const int ci = adj.FullColumn(adj.ParamIndex(adj.image_params(b, static_cast<int>(i))), 1);
    sum_t += std::abs(q(c_phi, ci)) / std::sqrt(q(c_phi, c_phi) * q(ci, ci));
    ++nt;
  }
  const Eigen::Matrix<double, 4, 6> mc = adj.MeanCorrelations(b);
  EXPECT_NEAR(mc(1, 3), sum_x / nx, 1e-9);
  EXPECT_NEAR(mc(1, 1), sum_t / nt, 1e-9);
}

}  // namespace
}  // namespace cib::adjust
