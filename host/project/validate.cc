// What a cib-project/1 must satisfy beyond its shape, for parsed projects and projects built in
// code alike. Every refusal names the field by its JSON path.
#include <algorithm>
#include <unordered_set>

#include "project/json_reader.h"  // Indexed
#include "project/project.h"

namespace cib::project {
namespace {

void RequirePositive(double v, const std::string& field) {
  if (!(v > 0.0)) throw InputError(field, "must be > 0");
}
void RequireNonNegative(double v, const std::string& field) {
  if (!(v >= 0.0)) throw InputError(field, "must be >= 0");
}

void ValidateCamera(const Project& p) {
  const CameraIntrinsics& c = p.camera;
  RequirePositive(c.width, "camera.width");
  RequirePositive(c.height, "camera.height");
  RequirePositive(c.c, "camera.c");
  if (!(c.a != 0.0)) throw InputError("camera.a", "must not be 0");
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
      RequirePositive(b.radius_m, path + ".radius");
      ValidateBlockPrior(b.prior, path + ".prior");
    }
    if (b.images.empty()) throw InputError(path + ".images", "must not be empty");
    for (size_t k = 0; k < b.images.size(); ++k)
      if (b.images[k].id.empty()) throw InputError(Indexed(path + ".images", k) + ".id", "must not be empty");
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
    if (pt.control) {
      if (!pt.has_xyz) throw InputError(path + ".sigma", "a control point needs X, Y, Z");
      for (double v : pt.sigma_m) RequireNonNegative(v, path + ".sigma");
    }
    if (pt.medium != "air" && pt.medium != "water") throw InputError(path + ".medium", "must be \"air\" or \"water\"");
    if (!point_ids->insert(pt.id).second) throw InputError(path + ".id", "duplicate point id \"" + pt.id + "\"");
  }
}

void ValidateObservations(const Project& p, const std::unordered_set<std::string>& image_ids,
                          const std::unordered_set<std::string>& point_ids) {
  for (size_t i = 0; i < p.observations.size(); ++i) {
    const ObservationSpec& o = p.observations[i];
    const std::string path = Indexed("observations", i);
    if (!image_ids.count(o.image)) throw InputError(path + ".image", "unknown image \"" + o.image + "\"");
    if (!point_ids.count(o.point)) throw InputError(path + ".point", "unknown point \"" + o.point + "\"");
    RequirePositive(o.sigma_px, path + ".sigma");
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
