#include "simulate_housing.h"

#include <algorithm>
#include <map>
#include <set>

#include "refraction_jet.h"

namespace cib::adjust {

void ObserveThroughFlatPort(const refraction::FlatPort& port, const std::vector<Pose<double>>& poses,
                            const std::vector<std::array<double, 3>>& truth, double noise_px, std::mt19937_64& rng,
                            Project* project) {
  Project& p = *project;
  std::normal_distribution<double> gauss(0.0, 1.0);
  p.observations.clear();
  size_t gi = 0;
  for (const BlockSpec& b : p.blocks) {
    for (const ImageSpec& im : b.images) {
      const Pose<double>& pose = poses.at(gi++);
      for (size_t k = 0; k < p.points.size(); ++k) {
        double x, y, u, v;
        refraction::RefractionStatus st;
        if (!refraction::ProjectThroughFlatPort(pose, truth[k].data(), port.distance_m, port.glass_thickness_m,
                                                port.n_glass, port.n_water, port.normal_cam, p.camera.c, &x, &y, &st))
          continue;
        ImageToPixel(p.camera, x, y, &u, &v);
        if (u < 0 || v < 0 || u > p.camera.width - 1 || v > p.camera.height - 1) continue;
        ObservationSpec ob;
        ob.image = im.id;
        ob.point = p.points[k].id;
        ob.u_px = u + noise_px * gauss(rng);
        ob.v_px = v + noise_px * gauss(rng);
        ob.sigma_px = p.sigma_px;
        p.observations.push_back(ob);
      }
    }
  }
}

std::vector<Pose<double>> HeikkinenPoses(const HeikkinenScenario& s, const HeikkinenTruth& truth) {
  std::vector<Pose<double>> poses;
  for (size_t b = 0; b < truth.blocks.size(); ++b)
    for (double alpha : truth.alpha_rad[b])
      poses.push_back(CircularPose(truth.blocks[b][0], truth.blocks[b][1], truth.blocks[b][2], truth.blocks[b][3], 0.0,
                                   alpha, 0.0, 0.0, s.order));
  return poses;
}

Project MakeHeikkinenHousingProject(const HeikkinenScenario& s, const HeikkinenTruth& truth,
                                    const refraction::FlatPort& port, std::mt19937_64& rng) {
  HeikkinenScenario clean = s;
  clean.perturb_angles_deg = clean.perturb_radius_m = clean.perturb_points_m = 0.0;
  clean.gross_fraction = 0.0;
  Project p = MakeHeikkinenProject(clean, truth, rng, nullptr);
  ObserveThroughFlatPort(port, HeikkinenPoses(s, truth), truth.points, s.noise_px, rng, &p);
  // The port narrows the field of view (about 1 / n_water): drop the tie points seen fewer than twice.
  std::map<std::string, int> seen;
  for (const ObservationSpec& o : p.observations) ++seen[o.point];
  std::set<std::string> dropped;
  for (const PointSpec& pt : p.points)
    if (seen[pt.id] < 2 && pt.id != "S1" && pt.id != "S2") dropped.insert(pt.id);
  p.points.erase(std::remove_if(p.points.begin(), p.points.end(),
                                [&](const PointSpec& pt) { return dropped.count(pt.id) > 0; }),
                 p.points.end());
  p.observations.erase(std::remove_if(p.observations.begin(), p.observations.end(),
                                      [&](const ObservationSpec& o) { return dropped.count(o.point) > 0; }),
                       p.observations.end());
  return p;
}

}  // namespace cib::adjust
