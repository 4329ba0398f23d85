// Statistics of a network of set-ups (docs/adjust.md "Set-ups"): each set-up's pose with its sigma,
// and the tie between every pair of set-ups that see common targets: how many, and how well the
// adjustment fixes their relative pose. The relative pose of set-up b in set-up a's frame is
//   R_ab = R_a R_b^T,   t_ab = R_a (X0_b - X0_a)
// (a point of b's frame P_b is R_ab P_b + t_ab in a's frame); its covariance is J C J^T with C the
// a-posteriori covariance of the two poses (from Q11) and J the Jacobian of (t_ab, the small-angle
// rotation vector of R_ab(x + dx) R_ab(x)^T) by central differences. The ties that hold the network
// together are a maximum spanning tree by common targets; one of them is weak when it has fewer than
// weak_tie_min_targets targets or its relative position's sigma exceeds weak_tie_ratio times the
// median sigma of its targets (AdjustOptions). Other pairs are listed, never weak (redundant links).
#include <algorithm>
#include <cmath>
#include <set>

#include "adjustment.h"
#include "setup_frame_cost.h"

namespace cib::adjust {
namespace {

Eigen::Matrix3d Rotation(const double* pose) {
  const Mat3<double> r = RotationOpk(pose[0], pose[1], pose[2]);
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r.m[i][j];
  return m;
}

// (t_ab, rotation vector of R_ab R_ref^T): the relative pose, its rotation measured from r_ref.
Eigen::Matrix<double, 6, 1> RelativePose(const double* pa, const double* pb, const Eigen::Matrix3d& r_ref) {
  const Eigen::Matrix3d ra = Rotation(pa), rb = Rotation(pb);
  Eigen::Matrix<double, 6, 1> out;
  out.head<3>() = ra * Eigen::Vector3d(pb[3] - pa[3], pb[4] - pa[4], pb[5] - pa[5]);
  const Eigen::AngleAxisd d(ra * rb.transpose() * r_ref.transpose());
  out.tail<3>() = d.angle() * d.axis();
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// For each point, the set-ups whose circular blocks observe it (active observations only).
std::vector<std::set<int>> SetupsOfPoints(const Project& p, const std::vector<Term>& terms,
                                                 const std::unordered_map<std::string, ImageRef>& images,
                                                 const std::unordered_map<std::string, int>& points) {
  std::vector<std::set<int>> out(p.points.size());
  for (const Term& t : terms) {
    if (t.kind != TermKind::kImage || !t.active) continue;
    const ObservationSpec& o = p.observations[t.index];
    const BlockSpec& b = p.blocks[images.at(o.image).block];
    if (b.circular) out[points.at(o.point)].insert(b.setup);
  }
  return out;
}

}  // namespace

// The ties that hold the network together: a maximum spanning tree of the set-ups by common targets
// (Kruskal). A pair outside it is a redundant connection; only a tree tie can be weak.
std::vector<bool> SpanningTies(int setups, const std::vector<SetupTie>& ties) {
  std::vector<int> order(ties.size()), parent(setups);
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  for (int s = 0; s < setups; ++s) parent[s] = s;
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return ties[x].targets > ties[y].targets; });
  auto root = [&](int s) {
    while (parent[s] != s) s = parent[s] = parent[parent[s]];
    return s;
  };
  std::vector<bool> tree(ties.size(), false);
  for (int i : order) {
    const int ra = root(ties[i].a), rb = root(ties[i].b);
    if (ra == rb) continue;
    parent[ra] = rb;
    tree[i] = true;
  }
  return tree;
}

std::vector<SetupTie> Adjustment::Ties() const {
  const int n = num_setups();
  std::vector<SetupTie> ties;
  if (n < 2) return ties;
  const std::vector<std::set<int>> seen = SetupsOfPoints(project_, terms_, image_index_, point_index_);
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      SetupTie tie;
      tie.a = a, tie.b = b;
      std::vector<double> target_sigma;
      for (size_t k = 0; k < seen.size(); ++k) {
        if (!seen[k].count(a) || !seen[k].count(b)) continue;
        ++tie.targets;
        if (stats_.valid) target_sigma.push_back(std::sqrt(std::max(PointCovariance(static_cast<int>(k)).trace(), 0.0)));
      }
      if (tie.targets == 0) continue;
      tie.median_target_sigma_m = Median(target_sigma);
      if (stats_.valid) {
        // The free coordinates of both poses, their covariance, and the relative pose's Jacobian.
        std::vector<std::pair<const double*, int>> coords;
        for (int s : {a, b})
          if (SetupHasFrame(s))
            for (int k = 0; k < kSetupBlockSize; ++k) coords.push_back({setups_[s].data(), k});
        const Eigen::MatrixXd cov = ReducedCovariance(coords);
        std::array<double, 6> pa = setups_[a], pb = setups_[b];
        const Eigen::Matrix3d r_ref = Rotation(pa.data()) * Rotation(pb.data()).transpose();
        Eigen::MatrixXd jac(6, coords.size());
        for (size_t c = 0; c < coords.size(); ++c) {
          double* v = (coords[c].first == setups_[a].data() ? pa.data() : pb.data()) + coords[c].second;
          const double h = 1e-6, v0 = *v;
          *v = v0 + h;
          const Eigen::Matrix<double, 6, 1> plus = RelativePose(pa.data(), pb.data(), r_ref);
          *v = v0 - h;
          const Eigen::Matrix<double, 6, 1> minus = RelativePose(pa.data(), pb.data(), r_ref);
          *v = v0;
          jac.col(c) = (plus - minus) / (2.0 * h);
        }
        const Eigen::MatrixXd rel = jac * cov * jac.transpose();
        tie.sigma_position_m = std::sqrt(std::max(rel.topLeftCorner<3, 3>().trace(), 0.0));
        tie.sigma_rotation_deg = RadToDeg(std::sqrt(std::max(rel.bottomRightCorner<3, 3>().trace(), 0.0)));
      }
      ties.push_back(tie);
    }
  }
  const std::vector<bool> tree = SpanningTies(n, ties);
  for (size_t i = 0; i < ties.size(); ++i) {
    SetupTie& tie = ties[i];
    if (!tree[i]) continue;
    {
      if (tie.targets < options_.weak_tie_min_targets) {
        tie.weak = true;
        tie.reason = std::to_string(tie.targets) + " common target(s), fewer than " +
                     std::to_string(options_.weak_tie_min_targets);
      } else if (stats_.valid && tie.sigma_position_m > options_.weak_tie_ratio * tie.median_target_sigma_m) {
        tie.weak = true;
        char buf[160];
        std::snprintf(buf, sizeof buf, "relative position sigma %.4g m is %.1f x the median sigma of its targets (%.4g m)",
                      tie.sigma_position_m, tie.sigma_position_m / std::max(tie.median_target_sigma_m, 1e-300),
                      tie.median_target_sigma_m);
        tie.reason = buf;
      }
    }
  }
  return ties;
}

std::string SetupsText(const Adjustment& adj) {
  const Project& p = adj.project();
  if (p.setups.empty()) return "";
  std::string o;
  char line[400];
  for (int s = 0; s < adj.num_setups(); ++s) {
    const double* v = adj.setup_params(s);
    auto sg = [&](int k) { return adj.SetupHasFrame(s) ? adj.Sigma(v, k) : 0.0; };
    std::snprintf(line, sizeof line,
                  "set-up %s%s: X0 %.4f +- %.4f, Y0 %.4f +- %.4f, Z0 %.4f +- %.4f m; omega %.4f +- %.4f, phi %.4f +- %.4f, "
                  "kappa %.4f +- %.4f deg\n",
                  p.setups[s].id.c_str(), s == 0 ? " (datum)" : p.setups[s].levelled ? " (levelled)" : "", v[3], sg(3), v[4],
                  sg(4), v[5], sg(5), RadToDeg(v[0]), RadToDeg(sg(0)), RadToDeg(v[1]), RadToDeg(sg(1)), RadToDeg(v[2]),
                  RadToDeg(sg(2)));
    o += line;
  }
  for (const SetupTie& t : adj.Ties()) {
    std::snprintf(line, sizeof line,
                  "tie %s-%s: %d common targets, relative position sigma %.4f m, rotation sigma %.4f deg "
                  "(median target sigma %.4f m)%s%s\n",
                  p.setups[t.a].id.c_str(), p.setups[t.b].id.c_str(), t.targets, t.sigma_position_m, t.sigma_rotation_deg,
                  t.median_target_sigma_m, t.weak ? ": WEAK: " : "", t.reason.c_str());
    o += line;
  }
  return o;
}

// The set-ups and ties of cib-result/1 (only for a project with "setups"); a weak tie is also a
// line of "warnings".
void Adjustment::AddNetworkResult(project::Result* res) const {
  const Project& p = project_;
  if (p.setups.empty()) return;
  for (int s = 0; s < num_setups(); ++s) {
    project::SetupResult r;
    r.id = p.setups[s].id;
    r.levelled = p.setups[s].levelled;
    r.datum = s == 0;
    const std::array<double, 6>& v = setups_[s];
    std::array<double, SetupPrior::kSize> sig{};
    for (int k = 0; k < SetupPrior::kSize; ++k) {
      r.pose[k] = k < 3 ? RadToDeg(v[k]) : v[k];
      const double sg = SetupHasFrame(s) ? Sigma(v.data(), k) : 0.0;
      sig[k] = k < 3 ? RadToDeg(sg) : sg;
    }
    if (stats_.valid) r.sigma = sig;
    res->setups.push_back(r);
  }
  for (const SetupTie& t : Ties()) {
    project::TieResult r;
    r.a = p.setups[t.a].id;
    r.b = p.setups[t.b].id;
    r.targets = t.targets;
    if (stats_.valid) {
      r.sigma_position_m = t.sigma_position_m;
      r.sigma_rotation_deg = t.sigma_rotation_deg;
      r.median_target_sigma_m = t.median_target_sigma_m;
    }
    r.weak = t.weak;
    r.reason = t.reason;
    if (t.weak) res->warnings.push_back("tie " + r.a + "-" + r.b + ": weak: " + t.reason);
    res->ties.push_back(r);
  }
}

}  // namespace cib::adjust
