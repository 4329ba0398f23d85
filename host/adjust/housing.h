// The project's `housing` (extension of cib-project/1, docs/refraction.md "Flat-port housing in the
// engine"): the camera sits in a housing with a flat port, fixed in the camera frame, and every
// point is seen through the port (a camera in a housing under water). Plain values; parsed by
// project_io.cc, used by the problem builder (housing_engine.cc) and the housing cost
// (housing_costs.h).
#ifndef CIB_ADJUST_HOUSING_H
#define CIB_ADJUST_HOUSING_H

#include <array>
#include <string>
#include <vector>

#include "surfaces.h"  // cib_refraction: refraction::FlatPort

namespace cib::adjust {

struct HousingSpec {
  bool present = false;  // `housing` given (not null)
  refraction::FlatPort port;  // normal (camera frame), distance, thickness, n_glass, n_water
  // `estimate`: "distance" and/or "n_water" (thickness and n_glass are given: for a thin window they
  // are not separable from these two).
  bool estimate_distance = false, estimate_n_water = false;
  bool estimated() const { return estimate_distance || estimate_n_water; }
};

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
