// Datum and rank check before solving (structural part; the numeric part factors the reduced normal
// matrix, statistics.cc). The circular model fixes origin (rotation centre), Y axis (normal of the
// rotation plane) and X axis (alpha of the first image of the first circular block = 0); what it
// cannot give is the scale, since r is estimated: that needs a distance (eq. 32), two control points
// or a prior on a radius. Free blocks alone need a datum from control points, or the inner
// constraints of a free network (AdjustOptions::Datum::kInnerConstraints, inner_constraints.h).
#include <sstream>

#include "adjustment.h"
#include "inner_constraints.h"

namespace cib::adjust {

void Adjustment::CheckDatumStructure() const {
  const Project& p = project_;
  bool any_circular = false, any_radius_prior = false;
  for (const BlockSpec& b : p.blocks) {
    any_circular |= b.circular;
    any_radius_prior |= b.circular && b.prior.radius_m.has_value();
  }
  int control = 0;
  for (const PointSpec& pt : p.points)
    if (pt.control) ++control;
  if (options_.datum == AdjustOptions::Datum::kInnerConstraints) {
    CheckInnerConstraintDatum(p);  // the free network's datum: inner constraints (inner_constraints.h)
  } else if (p.distances.empty() && control < 2 && !any_radius_prior)
    throw InputError("distances", any_circular ? "no scale: add a distance or a control point"
                                                : "no scale: add a distance or control points");
  if (options_.datum == AdjustOptions::Datum::kControl && !any_circular && control < 3)
    throw InputError("points", "no datum: free blocks alone need at least 3 control points (have " +
                                   std::to_string(control) + ")");

  // Every image must see something; every tie point must be seen twice (rays rejected by the
  // refraction check do not count).
  std::unordered_map<std::string, int> per_image, per_point;
  for (size_t k = 0; k < p.observations.size(); ++k) {
    if (refraction_status(static_cast<int>(k)) != refraction::RefractionStatus::kOk) continue;
    const ObservationSpec& o = p.observations[k];
    ++per_image[o.image];
    ++per_point[o.point];
  }
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    const BlockSpec& bs = p.blocks[b];
    for (size_t i = 0; i < bs.images.size(); ++i) {
      const int n = per_image.count(bs.images[i].id) ? per_image.at(bs.images[i].id) : 0;
      const std::string field = "blocks[" + std::to_string(b) + "].images[" + std::to_string(i) + "]";
      if (!bs.circular && n < 3)
        throw InputError(field, "free image \"" + bs.images[i].id + "\" has " + std::to_string(n) +
                                    " observations; its 6 parameters need at least 3");
      if (bs.circular && n == 0 && !bs.prior.alpha_deg)
        throw InputError(field, "image \"" + bs.images[i].id +
                                    "\" has no observations: its alpha is undetermined (add a prior alpha or remove it)");
    }
  }
  for (size_t k = 0; k < p.points.size(); ++k) {
    const PointSpec& pt = p.points[k];
    if (pt.control) continue;
    const int n = per_point.count(pt.id) ? per_point.at(pt.id) : 0;
    if (n < 2)
      throw InputError("points[" + std::to_string(k) + "]",
                       "point \"" + pt.id + "\" is observed in " + std::to_string(n) +
                           " image(s); a tie point needs 2 (or give it a control sigma)");
  }
}

}  // namespace cib::adjust
