// Project restricted to some of its blocks (e.g. block I alone while block II is still being shot).
#include <unordered_set>

#include "project/project.h"

namespace cib::project {

Project Restrict(const Project& project, const std::vector<std::string>& block_ids) {
  Project out;
  out.camera = project.camera;
  out.camera_estimate = project.camera_estimate;
  out.model = project.model;
  out.rotation_order = project.rotation_order;
  out.sigma_px = project.sigma_px;
  out.interface_json = project.interface_json;
  out.interface = project.interface;
  out.housing_json = project.housing_json;
  out.housing = project.housing;
  out.warnings = project.warnings;
  const std::unordered_set<std::string> keep(block_ids.begin(), block_ids.end());
  std::unordered_set<std::string> images, points;
  // The set-ups of the kept circular blocks, in the project's order (the first kept one is the datum).
  std::vector<int> new_index(project.setups.size(), -1);
  for (const BlockSpec& b : project.blocks)
    if (keep.count(b.id) && !b.images.empty() && b.circular && !project.setups.empty()) new_index[b.setup] = 0;
  for (size_t s = 0; s < project.setups.size(); ++s)
    if (new_index[s] == 0) {
      new_index[s] = static_cast<int>(out.setups.size());
      out.setups.push_back(project.setups[s]);
    }
  if (!out.setups.empty()) out.setups.front().prior = SetupPrior{};  // the datum is held
  for (const BlockSpec& b : project.blocks) {
    if (!keep.count(b.id) || b.images.empty()) continue;
    for (const ImageSpec& im : b.images) images.insert(im.id);
    out.blocks.push_back(b);
    if (b.circular && !project.setups.empty()) out.blocks.back().setup = new_index[b.setup];
  }
  for (const ObservationSpec& o : project.observations)
    if (images.count(o.image)) {
      out.observations.push_back(o);
      points.insert(o.point);
    }
  for (const PointSpec& p : project.points)
    if (points.count(p.id) || p.control) out.points.push_back(p);
  for (const DistanceSpec& d : project.distances)
    if (points.count(d.from) && points.count(d.to)) out.distances.push_back(d);
  return out;
}

}  // namespace cib::project
