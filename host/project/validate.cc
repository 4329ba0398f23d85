// What a cib-project/1 must satisfy beyond its shape, for parsed projects and projects built in
// code alike: every value finite, and what is physically and logically possible (docs/adjust.md,
// "Refused input"). Every refusal names the field by its JSON path and says the value.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "project/json_reader.h"  // Indexed
#include "project/project.h"

namespace cib::project {
namespace {

std::string Value(double v) {
  std::ostringstream s;
  s << std::setprecision(9) << v;
  return s.str();
}
void RequireFinite(double v, const std::string& field) {
  if (!std::isfinite(v)) throw InputError(field, "must be finite, got " + Value(v));
}
void RequirePositive(double v, const std::string& field) {
  RequireFinite(v, field);
  if (!(v > 0.0)) throw InputError(field, "must be > 0, got " + Value(v));
}
void RequireNonNegative(double v, const std::string& field) {
  RequireFinite(v, field);
  if (!(v >= 0.0)) throw InputError(field, "must be >= 0, got " + Value(v));
}

void ValidateCamera(const Project& p) {
  const CameraIntrinsics& c = p.camera;
  RequirePositive(c.width, "camera.width");
  RequirePositive(c.height, "camera.height");
  RequirePositive(c.c, "camera.c");
  const std::pair<const char*, double> values[] = {{"cx", c.cx}, {"cy", c.cy}, {"b", c.b},   {"k1", c.k1},
                                                   {"k2", c.k2}, {"k3", c.k3}, {"p1", c.p1}, {"p2", c.p2}};
  for (const auto& [key, value] : values) RequireFinite(value, std::string("camera.") + key);
  // The affinity scales y (eq. 17): a < 0 mirrors the image (a solution with every Y and omega
  // flipped fits as well as the true one), a = 0 flattens it.
  if (!(c.a > 0.0)) {
    RequireFinite(c.a, "camera.a");
    throw InputError("camera.a", "must be > 0, got " + Value(c.a) + " (a negative affinity mirrors the image)");
  }
  for (size_t i = 0; i < p.camera_estimate.size(); ++i) {
    const std::string& name = p.camera_estimate[i];
    if (CameraParameterIndex(name.c_str()) < 0)
      throw InputError(Indexed("camera.estimate", i), "must be one of c, cx, cy, a, b, k1, k2, k3, p1, p2");
    if (std::find(p.camera_estimate.begin(), p.camera_estimate.begin() + i, name) != p.camera_estimate.begin() + i)
      throw InputError(Indexed("camera.estimate", i), "\"" + name + "\" listed twice");
  }
}

void ValidateBlockPrior(const BlockPrior& prior, const std::string& path) {
  const std::pair<const char*, const std::optional<double>*> entries[] = {
      {"omega", &prior.omega_deg}, {"phi", &prior.phi_deg},     {"kappa", &prior.kappa_deg},
      {"radius", &prior.radius_m}, {"alpha", &prior.alpha_deg}, {"height", &prior.height_m}};
  for (const auto& [key, value] : entries)
    if (*value) RequirePositive(**value, path + "." + key);
}

void ValidateBlocks(const Project& p, std::unordered_set<std::string>* image_ids) {
  if (p.blocks.empty()) throw InputError("blocks", "must not be empty");
  std::unordered_set<std::string> block_ids;
  for (size_t i = 0; i < p.blocks.size(); ++i) {
    const BlockSpec& b = p.blocks[i];
    const std::string path = Indexed("blocks", i);
    if (b.circular) {
      RequireFinite(b.omega_deg, path + ".omega");
      RequireFinite(b.phi_deg, path + ".phi");
      RequireFinite(b.kappa_deg, path + ".kappa");
      RequirePositive(b.radius_m, path + ".radius");
      RequireFinite(b.height_m, path + ".height");
      ValidateBlockPrior(b.prior, path + ".prior");
    }
    if (b.images.empty()) throw InputError(path + ".images", "must not be empty");
    for (size_t k = 0; k < b.images.size(); ++k) {
      const ImageSpec& im = b.images[k];
      const std::string ip = Indexed(path + ".images", k);
      if (im.id.empty()) throw InputError(ip + ".id", "must not be empty");
      const std::pair<const char*, double> values[] = {
          {"alpha", im.alpha_deg}, {"theta", im.theta_deg}, {"nu", im.nu_deg}, {"omega", im.omega_deg},
          {"phi", im.phi_deg},     {"kappa", im.kappa_deg}, {"X0", im.x0_m},   {"Y0", im.y0_m}, {"Z0", im.z0_m}};
      for (const auto& [key, value] : values) RequireFinite(value, ip + "." + key);
    }
    if (!block_ids.insert(b.id).second) throw InputError(path + ".id", "duplicate block id \"" + b.id + "\"");
    for (size_t k = 0; k < b.images.size(); ++k)
      if (!image_ids->insert(b.images[k].id).second)
        throw InputError(Indexed(path + ".images", k) + ".id", "duplicate image id \"" + b.images[k].id + "\"");
  }
}

// Set-ups: ids unique, priors positive, a levelled set-up without tilt, the first (the datum, held)
// without a prior, every set-up with a circular block, each circular block in a set-up.
void ValidateSetups(const Project& p) {
  std::unordered_set<std::string> ids;
  for (size_t i = 0; i < p.setups.size(); ++i) {
    const SetupSpec& s = p.setups[i];
    const std::string path = Indexed("setups", i);
    if (s.id.empty()) throw InputError(path + ".id", "must not be empty");
    if (!ids.insert(s.id).second) throw InputError(path + ".id", "duplicate set-up id \"" + s.id + "\"");
    for (int k = 0; k < SetupPrior::kSize; ++k) {
      if (!s.prior.sigma[k]) continue;
      const std::string field = path + ".prior." + SetupPrior::kNames[k];
      if (i == 0) throw InputError(field, "the first set-up is the datum (held at its pose): it takes no prior");
      if (s.levelled && (k == 0 || k == 2))
        throw InputError(field, "a levelled set-up holds omega and kappa at 0: no prior on them");
      RequirePositive(*s.prior.sigma[k], field);
    }
    if (s.levelled && s.omega_deg != 0.0) throw InputError(path + ".omega", "a levelled set-up has omega = 0 (its axis is the project's Y)");
    if (s.levelled && s.kappa_deg != 0.0) throw InputError(path + ".kappa", "a levelled set-up has kappa = 0 (its axis is the project's Y)");
  }
  std::vector<int> circular_of_setup(SetupCount(p), 0);
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    const BlockSpec& bs = p.blocks[b];
    const int limit = bs.circular ? SetupCount(p) : 1;
    if (bs.setup < 0 || bs.setup >= limit)
      throw InputError(Indexed("blocks", b) + ".setup", bs.circular ? "no such set-up (index " + std::to_string(bs.setup) + ")"
                                                                     : "a free block is in the project frame: it belongs to no set-up");
    if (bs.circular) ++circular_of_setup[bs.setup];
  }
  for (size_t i = 0; i < p.setups.size(); ++i)
    if (circular_of_setup[i] == 0)
      throw InputError(Indexed("setups", i), "no circular block belongs to set-up \"" + p.setups[i].id + "\"");
  if (p.setups.size() > 1 && p.interface.type != refraction::InterfaceType::kNone)
    throw InputError("setups", "a water-surface \"interface\" with several set-ups is not supported (the surface is "
                               "described in one station's frame)");
}

void ValidatePoints(const Project& p, std::unordered_set<std::string>* point_ids) {
  for (size_t i = 0; i < p.points.size(); ++i) {
    const PointSpec& pt = p.points[i];
    const std::string path = Indexed("points", i);
    static const char* kAxes[3] = {"X", "Y", "Z"};
    for (int k = 0; k < 3; ++k) RequireFinite(pt.xyz_m[k], path + "." + kAxes[k]);
    if (pt.control) {
      if (!pt.has_xyz) throw InputError(path + ".sigma", "a control point needs X, Y, Z");
      for (double v : pt.sigma_m) RequireNonNegative(v, path + ".sigma");
    }
    if (pt.medium != "air" && pt.medium != "water") throw InputError(path + ".medium", "must be \"air\" or \"water\"");
    if (!point_ids->insert(pt.id).second) throw InputError(path + ".id", "duplicate point id \"" + pt.id + "\"");
  }
}

// Observations name known images and points, lie on the sensor (pixel centres from 0 to width - 1:
// half a pixel of margin), and a point is measured once in an image (twice would count it twice).
void ValidateObservations(const Project& p, const std::unordered_set<std::string>& image_ids,
                          const std::unordered_set<std::string>& point_ids) {
  std::unordered_map<std::string, size_t> first;  // "image\npoint" -> first observation
  first.reserve(p.observations.size());
  const double u_max = p.camera.width - 0.5, v_max = p.camera.height - 0.5;
  for (size_t i = 0; i < p.observations.size(); ++i) {
    const ObservationSpec& o = p.observations[i];
    const std::string path = Indexed("observations", i);
    if (!image_ids.count(o.image)) throw InputError(path + ".image", "unknown image \"" + o.image + "\"");
    if (!point_ids.count(o.point)) throw InputError(path + ".point", "unknown point \"" + o.point + "\"");
    RequireFinite(o.u_px, path + ".u");
    RequireFinite(o.v_px, path + ".v");
    if (!(o.u_px >= -0.5 && o.u_px <= u_max))
      throw InputError(path + ".u", "must be on the sensor (-0.5 .. " + Value(u_max) + " px), got " + Value(o.u_px));
    if (!(o.v_px >= -0.5 && o.v_px <= v_max))
      throw InputError(path + ".v", "must be on the sensor (-0.5 .. " + Value(v_max) + " px), got " + Value(o.v_px));
    RequirePositive(o.sigma_px, path + ".sigma");
    const auto [it, fresh] = first.emplace(o.image + '\n' + o.point, i);
    if (!fresh)
      throw InputError(path, "point \"" + o.point + "\" is observed in image \"" + o.image + "\" again (first in " +
                                 Indexed("observations", it->second) + "): one measurement of a point per image");
  }
}

void ValidateDistances(const Project& p, const std::unordered_set<std::string>& point_ids) {
  for (size_t i = 0; i < p.distances.size(); ++i) {
    const DistanceSpec& d = p.distances[i];
    const std::string path = Indexed("distances", i);
    if (!point_ids.count(d.from)) throw InputError(path + ".from", "unknown point \"" + d.from + "\"");
    if (!point_ids.count(d.to)) throw InputError(path + ".to", "unknown point \"" + d.to + "\"");
    if (d.to == d.from) throw InputError(path + ".to", "must differ from \"from\"");
    RequirePositive(d.d_m, path + ".d");
    RequireNonNegative(d.sigma_m, path + ".sigma");
  }
}

}  // namespace

void ValidateProject(const Project& p) {
  ValidateCamera(p);
  RequirePositive(p.sigma_px, "sigma_px");
  std::unordered_set<std::string> image_ids, point_ids;
  ValidateBlocks(p, &image_ids);
  ValidateSetups(p);
  ValidatePoints(p, &point_ids);
  ValidateObservations(p, image_ids, point_ids);
  ValidateDistances(p, point_ids);
  if (p.housing.present && p.interface.type != refraction::InterfaceType::kNone)
    throw InputError("housing", "a housing together with a water-surface \"interface\" is not supported (a camera "
                                "in a housing sees every point through its port; give one or the other)");
}

}  // namespace cib::project
