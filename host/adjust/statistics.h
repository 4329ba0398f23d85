// Precision and reliability through the Schur structure (thesis eq. 36-37):
//   N = [N11 N12; N21 N22] with N22 block-diagonal (3x3 per tie point),
//   S = N11 - N12 N22^-1 N21 (reduced normal matrix, eq. 36),
//   Q11 = S^-1,  Q21_j = -N22_j^-1 N21_j Q11,  Q22_j = N22_j^-1 + N22_j^-1 N21_j Q11 N12_j N22_j^-1
// (the back-substitution of eq. 37 applied to the cofactors). Only the 3x3 point blocks of Q22 and the
// columns of Q21 that an observation touches are formed: the full N is never inverted.
#ifndef CIB_ADJUST_STATISTICS_H
#define CIB_ADJUST_STATISTICS_H

#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "adjustment.h"

namespace cib::adjust {

class StatisticsEngine {
 public:
  explicit StatisticsEngine(const Adjustment& adjustment) : adj_(adjustment) {}

  // Evaluates all active terms at the current values and forms S (eq. 36).
  void Assemble();
  // The reduced normal matrix after Assemble().
  const Eigen::MatrixXd& reduced_normal() {
    EnsureReduced(0.0);
    return s_;
  }
  // Names the parameters whose columns of S are (numerically) dependent; empty if S is regular.
  // Also reports tie points whose 3x3 block is singular.
  std::vector<std::string> RankDefects();
  // Levenberg-Marquardt step of the assembled problem: (N + lambda diag N) dx = -J^T e, solved
  // through the same Schur structure (eq. 36, 37). dx1: reduced columns; dx2: per eliminated point.
  bool SolveStep(double lambda, Eigen::VectorXd* dx1, std::vector<Eigen::Vector3d>* dx2);
  // 0.5 sum e^2 at the values of the last Assemble().
  double cost() const { return cost_; }
  // Q11, point cofactors, redundancy numbers, residuals, standardized residuals and sigma0.
  Statistics Finish();

 private:
  const Adjustment& adj_;
  int n1_ = 0;
  Eigen::MatrixXd s_;
  // Per term: residual rows, reduced columns and their Jacobian, point Jacobian (rows x 3), point.
  struct TermJ {
    int rows = 0, point = -1, k = 0;
    std::uint32_t col_off = 0, jc_off = 0, jp_off = 0, e_off = 0, param_off = 0, dest_off = 0;
    double e[3] = {0, 0, 0};
  };
  std::vector<TermJ> tj_;
  std::vector<int> cols_;    // flat reduced column lists (sorted within a term)
  std::vector<double> jc_;   // flat row-major rows x k
  std::vector<double> jp_;   // flat row-major rows x 3
  std::vector<int> pos_;     // per entry of cols_: its position in the term's point_cols_ (-1: no point)
  std::vector<int> block_param_;  // per term and block: the ParamBlock index
  std::vector<std::uint8_t> block_size_;  // ... and its size
  std::vector<double> e_;    // whitened residuals, stored point by point as jc_, jp_
  std::vector<std::pair<int, int>> slot_rows_k_;  // rows and k of the terms with a point, point by point
  static constexpr int kFixed = -1000000;
  std::vector<int> dest_;    // per term, block and local coordinate: reduced slot, -1 - point column, kFixed
  size_t max_jac_ = 0;       // largest Jacobian of one term (doubles)
  bool structure_built_ = false;
  double reduced_lambda_ = std::numeric_limits<double>::quiet_NaN();  // of the last Reduce(); NaN: none since Assemble()
  void BuildStructure();
  void EnsureReduced(double lambda);
  // Per eliminated point.
  std::vector<std::vector<int>> point_terms_;   // active terms of each eliminated point
  std::vector<int> no_point_terms_;              // active terms without one (distances, priors, ...)
  std::vector<std::vector<int>> point_cols_;     // sorted union of the reduced columns of its terms
  void Reduce(double lambda);
  Eigen::MatrixXd n11_;
  Eigen::VectorXd g1_;
  double cost_ = 0.0;
  std::vector<Eigen::Matrix3d> n22_;
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> n21_;
  std::vector<Eigen::Vector3d> g2_;
  std::vector<Eigen::Matrix3d> n22_inv_;
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> w_;  // N22^-1 N21 (3 x k_j)
  std::vector<bool> point_singular_;
};

}  // namespace cib::adjust

#endif
