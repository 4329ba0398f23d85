// The input of the adjustment: a `cib-project/1` document held in memory (see
// ../shared/spec/project-format.md). Units are those of the file: angles in degrees, lengths in
// metres, image measures in pixels. Nothing here knows Ceres; the problem builder converts.
#ifndef CIB_ADJUST_PROJECT_H
#define CIB_ADJUST_PROJECT_H

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "camera_model.h"
#include "housing.h"
#include "interface_io.h"  // cib_refraction: the parsed `interface`

namespace cib::adjust {

// Invalid input: carries the JSON path of the offending field ("blocks[1].images[3].alpha").
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& field, const std::string& problem)
      : std::runtime_error(field + ": " + problem), field_(field) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// Model level of the circular blocks (spec "Circular block model").
enum class BlockModel { kBasic /* eq. 31 */, kTilt /* theta_i, eq. 46-47 */, kTiltRoll /* theta_i, nu_i, eq. 48-49 */ };

struct ImageSpec {
  std::string id;
  // Circular block image (degrees).
  double alpha_deg = 0.0, theta_deg = 0.0, nu_deg = 0.0;
  // Free block image: omega, phi, kappa (degrees), projection centre X0, Y0, Z0 (m).
  double omega_deg = 0.0, phi_deg = 0.0, kappa_deg = 0.0;
  double x0_m = 0.0, y0_m = 0.0, z0_m = 0.0;
};

// A-priori sigmas of a block's initial values (weighted observations, thesis 7.2). Empty: no prior.
struct BlockPrior {
  std::optional<double> omega_deg, phi_deg, kappa_deg, radius_m, alpha_deg, height_m;
};

struct BlockSpec {
  std::string id;
  bool circular = true;  // "circular" or "free"
  double omega_deg = 0.0, phi_deg = 0.0, kappa_deg = 0.0;  // omega0, phi0, kappa0 (deg)
  double radius_m = 0.0;
  double height_m = 0.0;
  bool estimate_height = false;
  BlockPrior prior;
  std::vector<ImageSpec> images;
};

struct PointSpec {
  std::string id;
  bool has_xyz = false;  // coordinates given (initial values or control)
  double xyz_m[3] = {0.0, 0.0, 0.0};
  bool control = false;  // has "sigma": control point
  double sigma_m[3] = {0.0, 0.0, 0.0};  // 0 = fixed coordinate
  std::string medium = "air";  // "air" or "water" (ray model seam, see residuals.h)
};

struct ObservationSpec {
  std::string image, point;
  double u_px = 0.0, v_px = 0.0;  // pixel coordinates (OpenCV convention)
  double sigma_px = 1.0;
};

struct DistanceSpec {
  std::string from, to;
  double d_m = 0.0;
  double sigma_m = 0.0;  // 0 = hard constraint
};

struct Project {
  CameraIntrinsics camera;
  // Self-calibration: the camera parameters to estimate, any subset of {"c", "cx", "cy", "a", "b", "k1",
  // "k2", "k3", "p1", "p2"} (camera "estimate" list); the others are held at their given values.
  std::vector<std::string> camera_estimate;
  BlockModel model = BlockModel::kBasic;
  RotationOrder rotation_order = RotationOrder::kBlockThenImage;  // optional extension "rotation_order"
  double sigma_px = 1.0;
  std::vector<BlockSpec> blocks;
  std::vector<PointSpec> points;
  std::vector<ObservationSpec> observations;
  std::vector<DistanceSpec> distances;
  std::string interface_json = "null";  // kept verbatim (written back unchanged)
  refraction::InterfaceModel interface;  // parsed from interface_json (kNone when null or absent)
  // Extension `housing` (docs/refraction.md): a flat-port housing, every point seen through its port.
  std::string housing_json = "null";  // kept verbatim (written back unchanged)
  HousingSpec housing;
  std::vector<std::string> warnings;    // unknown fields and other non-fatal remarks
};

// Parses a cib-project/1 document. Throws InputError naming the field.
Project ParseProject(const std::string& json_text);
Project LoadProject(const std::string& path);
// Writes a project back (round trip; used by the simulator).
std::string ProjectToJson(const Project& project);
void SaveProject(const Project& project, const std::string& path);

const char* ModelName(BlockModel model);

}  // namespace cib::adjust

#endif  // CIB_ADJUST_PROJECT_H
