// The project's `housing` (extension of cib-project/1, docs/refraction.md "Flat-port housing in the
// engine") in the adjustment: the camera sits in a housing with a flat port, fixed in the camera
// frame, and every point is seen through the port (a camera in a housing under water). The parsed
// field is project::HousingSpec; here its parameter block, used by the problem builder
// (housing_engine.cc) and the housing cost (housing_costs.h).
#ifndef CIB_ADJUST_HOUSING_H
#define CIB_ADJUST_HOUSING_H

#include <array>
#include <string>
#include <vector>

#include "project/project.h"  // HousingSpec
#include "surfaces.h"          // refraction::FlatPort

namespace cib::adjust {

using project::HousingSpec;  // the parsed `housing` (project/project.h)

// The housing parameter block of an adjustment: [distance, thickness, n_glass, n_water].
constexpr int kHousingBlockSize = 4;
inline std::array<double, kHousingBlockSize> HousingBlock(const refraction::FlatPort& port) {
  return {port.distance_m, port.glass_thickness_m, port.n_glass, port.n_water};
}
inline refraction::FlatPort PortWithBlock(refraction::FlatPort port, const double* block) {
  port.distance_m = block[0];
  port.glass_thickness_m = block[1];
  port.n_glass = block[2];
  port.n_water = block[3];
  return port;
}
// Names of the block's entries (as in the `housing` object) and the estimated ones.
inline std::vector<std::string> HousingBlockNames() { return {"distance", "thickness", "n_glass", "n_water"}; }
inline std::vector<int> HousingFreeIndices(const HousingSpec& h) {
  std::vector<int> free;
  if (h.estimate_distance) free.push_back(0);
  if (h.estimate_n_water) free.push_back(3);
  return free;
}

}  // namespace cib::adjust

#endif  // CIB_ADJUST_HOUSING_H
