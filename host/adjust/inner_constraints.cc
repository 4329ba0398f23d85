// Inner constraints over the approximate point coordinates: see inner_constraints.h.
#include "inner_constraints.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Dense>

namespace cib::adjust {

namespace {

// g^T (x - x0) / sigma, linear in the point coordinates: the Jacobian is g / sigma.
class LinearConditionCost : public ceres::CostFunction {
 public:
  LinearConditionCost(std::vector<Eigen::Vector3d> g, std::vector<Eigen::Vector3d> x0, double sigma)
      : g_(std::move(g)), x0_(std::move(x0)), inv_sigma_(1.0 / sigma) {
    set_num_residuals(1);
    for (size_t i = 0; i < g_.size(); ++i) mutable_parameter_block_sizes()->push_back(3);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    double r = 0.0;
    for (size_t i = 0; i < g_.size(); ++i)
      for (int c = 0; c < 3; ++c) r += g_[i](c) * (parameters[i][c] - x0_[i](c));
    residuals[0] = r * inv_sigma_;
    if (jacobians)
      for (size_t i = 0; i < g_.size(); ++i)
        if (jacobians[i])
          for (int c = 0; c < 3; ++c) jacobians[i][c] = g_[i](c) * inv_sigma_;
    return true;
  }

 private:
  std::vector<Eigen::Vector3d> g_, x0_;
  double inv_sigma_;
};

Eigen::Vector3d Approximate(const PointSpec& p) { return Eigen::Vector3d(p.xyz_m[0], p.xyz_m[1], p.xyz_m[2]); }

}  // namespace

std::vector<int> InnerConstraintPoints(const Project& project) {
  std::vector<int> out;
  for (size_t k = 0; k < project.points.size(); ++k) out.push_back(static_cast<int>(k));
  return out;
}

int InnerConstraintCount(const Project& project) { return project.distances.empty() ? 7 : 6; }

void CheckInnerConstraintDatum(const Project& project) {
  for (size_t b = 0; b < project.blocks.size(); ++b)
    if (project.blocks[b].circular)
      throw InputError("blocks[" + std::to_string(b) + "]",
                       "the inner-constraint datum is for free blocks only (a circular block carries its own datum)");
  for (size_t k = 0; k < project.points.size(); ++k) {
    const PointSpec& p = project.points[k];
    const std::string field = "points[" + std::to_string(k) + "]";
    if (p.control)
      throw InputError(field, "point \"" + p.id +
                                  "\" is a control point: the inner-constraint datum takes none (use the control "
                                  "datum, or give the point without sigma as an approximation)");
    if (!p.has_xyz)
      throw InputError(field, "point \"" + p.id +
                                  "\" has no approximate coordinates: the inner-constraint datum is defined by the "
                                  "approximate X, Y, Z of every point (give them, e.g. to a few cm)");
  }
  if (project.points.size() < 3)
    throw InputError("points", "the inner-constraint datum needs at least 3 points with approximate coordinates (have " +
                                   std::to_string(project.points.size()) + ")");
  // Not all on a line: the rotation about that line would be undefined.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const PointSpec& p : project.points) mean += Approximate(p);
  mean /= static_cast<double>(project.points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const PointSpec& p : project.points) scatter += (Approximate(p) - mean) * (Approximate(p) - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);  // ascending
  if (!(eig.eigenvalues()(1) > 1e-12 * eig.eigenvalues()(2)))
    throw InputError("points", "the approximate coordinates of the points lie on a line (or coincide): the "
                               "inner-constraint datum needs points spread in at least two directions");
}

std::vector<InnerConstraint> MakeInnerConstraints(const Project& project, const std::vector<int>& points,
                                                  double sigma_m) {
  const int n = static_cast<int>(points.size());
  std::vector<Eigen::Vector3d> x0(n), d(n);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) mean += x0[i] = Approximate(project.points[points[i]]);
  mean /= static_cast<double>(std::max(n, 1));
  double r2 = 0.0;
  for (int i = 0; i < n; ++i) r2 += (d[i] = x0[i] - mean).squaredNorm();
  // Rotation and scale rows divided by the RMS radius: every condition in metres
  // (a sum of point shifts).
  const double inv_r = n > 0 && r2 > 0.0 ? 1.0 / std::sqrt(r2 / n) : 1.0;
  static const char* kLabels[7] = {"datum.tx", "datum.ty", "datum.tz", "datum.rx", "datum.ry", "datum.rz", "datum.scale"};
  std::vector<InnerConstraint> out;
  for (int k = 0; k < InnerConstraintCount(project); ++k) {
    std::vector<Eigen::Vector3d> g(n);
    for (int i = 0; i < n; ++i) {
      if (k < 3) g[i] = Eigen::Vector3d::Unit(k);
      else if (k < 6) g[i] = Eigen::Vector3d::Unit(k - 3).cross(d[i]) * inv_r;  // d x_i = e_k x d_i
      else g[i] = d[i] * inv_r;
    }
    out.push_back({kLabels[k], std::make_unique<LinearConditionCost>(std::move(g), x0, sigma_m)});
  }
  return out;
}

}  // namespace cib::adjust
