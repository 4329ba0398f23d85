#include "session_plan.h"

#include <cmath>
#include <cstdio>

namespace cib::station {
using nlohmann::json;

SessionPlan NominalPlanFromConfig(const StationConfig& config) {
  SessionPlan plan;
  for (int b = 0; b < config.blocks; ++b) {
    std::vector<int32_t> stops;
    if (!config.positions_deg.empty()) {
      for (double deg : config.positions_deg) stops.push_back(static_cast<int32_t>(config.drive.Microsteps(deg)));
    } else {
      const int64_t rev = config.drive.MicrostepsPerBarRev();
      for (int k = 0; k < config.stops_per_block; ++k)
        stops.push_back(static_cast<int32_t>(config.block_direction * (rev * k) / config.stops_per_block));
    }
    plan.stops.push_back(stops);
  }
  return plan;
}

SessionPlan PlanFromConfig(const StationConfig& config) {
  SessionPlan plan = NominalPlanFromConfig(config);
  const AppliedDrive& a = config.applied_drive;
  if (!a.model || !a.correct_stops) return plan;
  // Each stop's nominal angle from the datum, reached through the model.
  for (auto& block : plan.stops)
    for (int32_t& p : block) p = a.Target(config.drive, config.drive.Degrees(p) - config.drive.Degrees(a.datum));
  return plan;
}

double PhysicalLimitSeconds(const StationConfig& c, const std::vector<int32_t>& stops) {
  // Each move is a trapezoid (or a triangle when too short to reach cruise): t = d/v + v/a, or
  // 2 sqrt(d/a); then the settle time and the shutter pulse. The first stop is where homing left it.
  const double v = c.max_speed_deg_s, a = c.acceleration_deg_s2;
  double t = 0;
  for (size_t k = 0; k < stops.size(); ++k) {
    const double d = k == 0 ? 0.0 : std::abs(c.drive.Degrees(stops[k]) - c.drive.Degrees(stops[k - 1]));
    if (d > 0) t += d >= v * v / a ? d / v + v / a : 2.0 * std::sqrt(d / a);
    t += (c.settle_ms + c.trigger_pulse_ms) / 1000.0;
  }
  return t;
}

std::string StationImageId(int block, int stop) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s-%02d", block == 0 ? "I" : block == 1 ? "II" : "III", stop);
  return buf;
}

nlohmann::json SessionDescription(const project::SessionSubject& subject, const SessionPlan& plan,
                                  const StationConfig& config) {
  const project::CameraIntrinsics& c = subject.camera;
  json meta = {{"format", "cib-session/1"},
               {"scene", subject.name},
               {"camera",
                {{"width", c.width}, {"height", c.height}, {"c", c.c}, {"cx", c.cx}, {"cy", c.cy}, {"a", c.a},
                 {"b", c.b}, {"k1", c.k1}, {"k2", c.k2}, {"k3", c.k3}, {"p1", c.p1}, {"p2", c.p2}}},
               {"blocks", json::array()},
               {"targets", json::array()},
               {"distances", json::array()}};
  for (size_t b = 0; b < plan.stops.size(); ++b) {
    const project::NominalBlock nominal = b < subject.blocks.size() ? subject.blocks[b] : project::NominalBlock{};
    json jb = {{"id", b == 0 ? "I" : b == 1 ? "II" : "III"},
               {"omega", nominal.omega_deg},
               {"phi", nominal.phi_deg},
               {"kappa", nominal.kappa_deg},
               {"radius", nominal.radius_m},
               {"images", json::array()}};
    for (size_t k = 0; k < plan.stops[b].size(); ++k) {
      const std::string id = StationImageId(static_cast<int>(b), static_cast<int>(k));
      jb["images"].push_back({{"id", id},
                              {"stop", k},
                              {"alpha", config.applied_drive.AlphaDeg(config.drive, plan.stops[b][k])},
                              {"file", "frames/" + id + ".png"}});
    }
    meta["blocks"].push_back(jb);
  }
  for (const project::Target& t : subject.field.targets) {
    json mt = {{"point", t.id}, {"kind", project::TargetKindName(t.kind)}, {"diameter", t.diameter_m}};
    if (t.kind == project::TargetKind::kCoded) mt["code"] = t.code;
    meta["targets"].push_back(mt);
  }
  for (const project::DistanceSpec& d : subject.field.distances)
    meta["distances"].push_back({{"from", d.from}, {"to", d.to}, {"d", d.d_m}, {"sigma", d.sigma_m}});
  return meta;
}

}  // namespace cib::station
