#include "network_merge.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Geometry>

#include "adjustment.h"

namespace cib::adjust {
namespace {

bool SameCamera(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width == b.width && a.height == b.height && a.c == b.c && a.cx == b.cx && a.cy == b.cy && a.a == b.a &&
         a.b == b.b && a.k1 == b.k1 && a.k2 == b.k2 && a.k3 == b.k3 && a.p1 == b.p1 && a.p2 == b.p2;
}

// What each session must be to join: one set-up, the first session's camera and model, no water
// surface, control points only in the datum session, a name of its own, not a copy of another.
void CheckSessions(const std::vector<SessionInput>& sessions) {
  if (sessions.size() < 2) throw NetworkError(sessions.empty() ? "(none)" : sessions[0].where, "a network needs at least 2 sessions");
  std::map<std::string, std::string> names, texts;
  const Project& first = sessions[0].project;
  for (const SessionInput& s : sessions) {
    const Project& p = s.project;
    if (!p.setups.empty()) throw NetworkError(s.where, "already holds set-ups (\"setups\"): give one session per set-up");
    if (!names.emplace(s.name, s.where).second)
      throw NetworkError(s.where, "duplicate set-up \"" + s.name + "\" (also " + names[s.name] + ")");
    const std::string text = ProjectToJson(p);
    if (!texts.emplace(text, s.where).second) throw NetworkError(s.where, "duplicate set-up: the same session as " + texts[text]);
    if (!SameCamera(p.camera, first.camera)) throw NetworkError(s.where, "its camera differs from " + sessions[0].where + "'s");
    if (p.model != first.model) throw NetworkError(s.where, std::string("its model \"") + ModelName(p.model) + "\" differs from " + sessions[0].where + "'s");
    if (p.interface.type != refraction::InterfaceType::kNone) throw NetworkError(s.where, "a water-surface \"interface\" cannot join a network");
    if (&s != &sessions[0])
      for (const PointSpec& pt : p.points)
        if (pt.control) throw NetworkError(s.where, "control point \"" + pt.id + "\": control points only in the first session (the datum)");
    if (s.code_of_point.empty()) throw NetworkError(s.where, "no coded targets (session.json \"targets\"): it cannot be tied to the others");
  }
}

Eigen::Vector3d Vec(const std::array<double, 3>& a) { return Eigen::Vector3d(a[0], a[1], a[2]); }

struct Placed {
  bool done = false;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();  // session frame -> project frame rotation
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;
};

// The codes a session has adjusted coordinates for, with them.
std::map<int, Eigen::Vector3d> CodedCoordinates(const SessionInput& s) {
  std::map<int, Eigen::Vector3d> out;
  for (const auto& [id, code] : s.code_of_point) {
    const auto it = s.adjusted.find(id);
    if (it != s.adjusted.end()) out[code] = Vec(it->second);
  }
  return out;
}

// Places every session, most connected first (see the header).
std::vector<Placed> PlaceSessions(const std::vector<SessionInput>& sessions, const MergeOptions& options,
                                  std::vector<Placement>* placements) {
  const size_t n = sessions.size();
  std::vector<std::map<int, Eigen::Vector3d>> coded(n);
  for (size_t k = 0; k < n; ++k) coded[k] = CodedCoordinates(sessions[k]);
  std::vector<Placed> placed(n);
  placed[0].done = true;
  std::map<int, std::vector<Eigen::Vector3d>> in_project;  // code -> its placed coordinates
  for (const auto& [code, x] : coded[0]) in_project[code].push_back(x);
  for (size_t round = 1; round < n; ++round) {
    size_t best = n;
    std::vector<int> best_common;
    for (size_t k = 0; k < n; ++k) {
      if (placed[k].done) continue;
      std::vector<int> common;
      for (const auto& [code, x] : coded[k])
        if (in_project.count(code)) common.push_back(code);
      if (best == n || common.size() > best_common.size()) best = k, best_common = common;
    }
    const SessionInput& s = sessions[best];
    if (best_common.empty()) throw NetworkError(s.where, "no coded targets in common with the other sessions: it cannot be tied");
    if (static_cast<int>(best_common.size()) < options.min_common_targets) {
      std::string list;
      for (int c : best_common) list += (list.empty() ? "" : ", ") + std::to_string(c);
      throw NetworkError(s.where, "only " + std::to_string(best_common.size()) + " coded target(s) in common with the others (codes " +
                                      list + "): at least " + std::to_string(options.min_common_targets) + " are needed to place it");
    }
    Eigen::Matrix3Xd src(3, best_common.size()), dst(3, best_common.size());
    for (size_t i = 0; i < best_common.size(); ++i) {
      src.col(i) = coded[best][best_common[i]];
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const Eigen::Vector3d& x : in_project[best_common[i]]) mean += x;
      dst.col(i) = mean / static_cast<double>(in_project[best_common[i]].size());
    }
    // Three or more points on (nearly) a line leave the rotation about that line free.
    Eigen::Matrix3Xd centred = src.colwise() - src.rowwise().mean();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(centred);
    if (!(svd.singularValues()(1) > 1e-3 * svd.singularValues()(0)))
      throw NetworkError(s.where, "its coded targets in common with the others lie on a line: it cannot be placed");
    const Eigen::Matrix4d m = Eigen::umeyama(src, dst, true);
    Placed& pl = placed[best];
    pl.done = true;
    pl.scale = m.block<3, 1>(0, 0).norm();
    pl.r = m.block<3, 3>(0, 0) / pl.scale;
    pl.t = m.block<3, 1>(0, 3);
    double ss = 0.0;
    for (Eigen::Index i = 0; i < src.cols(); ++i) ss += (pl.scale * pl.r * src.col(i) + pl.t - dst.col(i)).squaredNorm();
    if (placements)
      placements->push_back({s.name, static_cast<int>(best_common.size()), pl.scale, std::sqrt(ss / src.cols())});
    for (const auto& [code, x] : coded[best]) in_project[code].push_back(pl.scale * pl.r * x + pl.t);
  }
  return placed;
}

SetupSpec SetupOf(const SessionInput& s, const Placed& pl, bool levelled) {
  SetupSpec su;
  su.id = s.name;
  // P_project = R P_session + t, and P_session = R_s (P - X0): R_s = R^T, X0 = t.
  Mat3<double> rs;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rs.m[i][j] = pl.r(j, i);
  double omega, phi, kappa;
  OpkFromRotation(rs, &omega, &phi, &kappa);
  su.levelled = levelled;
  su.omega_deg = levelled ? 0.0 : RadToDeg(omega);
  su.phi_deg = RadToDeg(phi);
  su.kappa_deg = levelled ? 0.0 : RadToDeg(kappa);
  su.x0_m = pl.t.x(), su.y0_m = pl.t.y(), su.z0_m = pl.t.z();
  return su;
}

}  // namespace

Project MergeSessions(const std::vector<SessionInput>& sessions, const MergeOptions& options,
                      std::vector<Placement>* placements) {
  CheckSessions(sessions);
  const std::vector<Placed> placed = PlaceSessions(sessions, options, placements);
  Project out;
  const Project& first = sessions[0].project;
  out.camera = first.camera;
  out.camera_estimate = first.camera_estimate;
  out.model = first.model;
  out.rotation_order = first.rotation_order;
  out.sigma_px = first.sigma_px;
  out.housing_json = first.housing_json;
  out.housing = first.housing;
  std::map<int, std::string> id_of_code;  // the merged id of a code: its id in the first session naming it
  std::map<std::string, int> code_of_id;
  std::set<std::string> point_ids, distance_pairs;
  for (size_t k = 0; k < sessions.size(); ++k) {
    const SessionInput& s = sessions[k];
    const Placed& pl = placed[k];
    out.setups.push_back(SetupOf(s, pl, options.levelled && k > 0));
    std::map<std::string, std::string> rename;  // session point id -> merged id
    for (const PointSpec& pt : s.project.points) {
      const auto coded = s.code_of_point.find(pt.id);
      std::string id = s.name + "/" + pt.id;
      if (coded != s.code_of_point.end()) {
        id = id_of_code.emplace(coded->second, pt.id).first->second;
        if (!code_of_id.emplace(id, coded->second).second && code_of_id[id] != coded->second)
          throw NetworkError(s.where, "point \"" + pt.id + "\" has code " + std::to_string(coded->second) +
                                          ", but that id has code " + std::to_string(code_of_id[id]) + " in an earlier session");
      } else if (k == 0 && pt.control) {
        id = pt.id;  // the datum's control points keep their ids
      }
      rename[pt.id] = id;
      if (!point_ids.insert(id).second) continue;  // a coded target seen before
      PointSpec q = pt;
      q.id = id;
      const auto adj = s.adjusted.find(pt.id);
      if (adj != s.adjusted.end() && !pt.control) {
        const Eigen::Vector3d x = pl.scale * pl.r * Vec(adj->second) + pl.t;
        q.has_xyz = true;
        q.xyz_m[0] = x.x(), q.xyz_m[1] = x.y(), q.xyz_m[2] = x.z();
      }
      out.points.push_back(q);
    }
    for (BlockSpec b : s.project.blocks) {
      b.id = s.name + "/" + b.id;
      b.setup = static_cast<int>(k);
      if (!b.circular) throw NetworkError(s.where, "free block \"" + b.id + "\": a session of a network holds circular blocks only");
      b.radius_m *= pl.scale;
      b.height_m *= pl.scale;
      for (ImageSpec& im : b.images) im.id = s.name + "/" + im.id;
      out.blocks.push_back(b);
    }
    for (ObservationSpec o : s.project.observations) {
      o.image = s.name + "/" + o.image;
      o.point = rename.at(o.point);
      out.observations.push_back(o);
    }
    for (DistanceSpec d : s.project.distances) {
      d.from = rename.at(d.from);
      d.to = rename.at(d.to);
      const std::string key = std::min(d.from, d.to) + "\n" + std::max(d.from, d.to);
      if (distance_pairs.insert(key).second) out.distances.push_back(d);  // one scale bar seen twice counts once
    }
  }
  project::ValidateProject(out);
  return out;
}

std::map<std::string, std::array<double, 3>> AdjustedCoordinates(const Project& project) {
  AdjustOptions options;
  options.statistics = false;
  Adjustment adj(project, options);
  adj.Solve();
  std::map<std::string, std::array<double, 3>> out;
  for (size_t k = 0; k < project.points.size(); ++k) {
    const double* x = adj.point_params(static_cast<int>(k));
    out[project.points[k].id] = {x[0], x[1], x[2]};
  }
  return out;
}

}  // namespace cib::adjust
