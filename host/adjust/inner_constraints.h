// The free-network datum by inner constraints (AdjustOptions::Datum::kInnerConstraints): no control
// points; the 7 defects of a free block (3 translations, 3 rotations, 1 scale) are removed by the
// minimum-norm conditions over the approximate coordinates x0 of the points,
//
//   G^T (x - x0) = 0,   G = [ I  (e_k x d_i)  d_i ]_i,   d_i = x0_i - centroid(x0),
//
// i.e. the adjusted points are neither shifted, turned nor scaled against the approximate ones in the
// least-squares sense (Pope 1971, Granshaw 1980). With a distance in the project (a scale bar) the
// scale comes from it and the scale condition is dropped (6 conditions).
//
// The conditions enter the problem as 6 or 7 pseudo-observations with the sigma
// AdjustOptions::inner_constraint_sigma_m (default 1e-7 m; cib calibrate uses 1e-5 m). They are a minimal datum: they act only
// along the null space of the normal matrix, so every estimable quantity (the camera's interior
// orientation, distances, angles, the shape of the field) and its covariance are those of any
// other minimal datum whatever the weight, and the cofactor matrix is the inner-constraint one
// plus sigma^2 E (C E)^-1 (C E)^-T E^T (E the null space, C the conditions): for the points an
// error of order sigma^2 / n (1e-12 m^2 against point variances of 1e-9 m^2 and more), the
// minimum-trace (pseudo-inverse) covariance in the limit. Much smaller sigmas only spoil the
// normal matrix: after scaling to a unit diagonal a coordinate weaker than about sigma / 3e-5 (at
// 1e-7 m: 3 mm) looks singular to the numeric rank check. The residuals
// of the conditions stay zero and their rows add to the redundancy exactly the defect they remove
// (r = n - u + d). Every point of the condition is coupled to all others, so none is eliminated in
// the Schur complement (fine for calibration fields of some hundred targets).
#ifndef CIB_ADJUST_INNER_CONSTRAINTS_H
#define CIB_ADJUST_INNER_CONSTRAINTS_H

#include <memory>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include "project.h"

namespace cib::adjust {

// Indices of the points the conditions run over: every point of the project (the datum refuses
// control points, CheckInnerConstraintDatum).
std::vector<int> InnerConstraintPoints(const Project& project);
// 7, or 6 when a distance gives the scale.
int InnerConstraintCount(const Project& project);
// Throws InputError for a project the inner-constraint datum cannot serve: circular blocks (they
// carry their own datum), control points (use the control datum), points without approximate
// coordinates (the conditions are defined on them), fewer than 3 points or all on a line.
void CheckInnerConstraintDatum(const Project& project);

// One condition: its label ("datum.tx", "datum.rx", "datum.scale", ...) and its whitened residual
// g^T (x - x0) / sigma over the point blocks of `points` in that order (one 3-vector each).
struct InnerConstraint {
  std::string label;
  std::unique_ptr<ceres::CostFunction> cost;
};
std::vector<InnerConstraint> MakeInnerConstraints(const Project& project, const std::vector<int>& points,
                                                  double sigma_m);

}  // namespace cib::adjust

#endif  // CIB_ADJUST_INNER_CONSTRAINTS_H
