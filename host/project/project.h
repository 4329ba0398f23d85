// The input of the adjustment: a `cib-project/1` document held in memory (contract:
// ../shared/spec/project-format.md). Units are those of the file: angles in degrees, lengths in
// metres, image measures in pixels. No Ceres, no OpenCV: every module can link it cheaply; JSON
// appears only in the I/O functions at the end (files, the bus).
//
// Set-ups (issue 13, docs/adjust.md "Set-ups"): a project holds one or more tripod positions
// (Project::setups, SetupSpec). A circular block belongs to one set-up (BlockSpec::setup) and is
// described in that set-up's frame; the set-up's pose places that frame in the project's. The first
// set-up is the datum (its pose is held); a project without set-ups has one implicit set-up at the
// identity, so every existing document stays valid unchanged. Restrict() keeps the set-ups of the
// blocks it keeps.
#ifndef CIB_PROJECT_PROJECT_H
#define CIB_PROJECT_PROJECT_H

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "adjust/refraction/interface_io.h"  // refraction::InterfaceModel: the parsed `interface`
#include "adjust/refraction/surfaces.h"      // refraction::FlatPort
#include "project/camera.h"

namespace cib::project {

namespace refraction = adjust::refraction;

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
  int setup = 0;         // circular: index into Project::setups (0 without set-ups); free blocks: 0, unused
  double omega_deg = 0.0, phi_deg = 0.0, kappa_deg = 0.0;  // omega0, phi0, kappa0 (deg)
  double radius_m = 0.0;
  double height_m = 0.0;
  bool estimate_height = false;
  BlockPrior prior;
  std::vector<ImageSpec> images;
};

// A-priori sigmas of a set-up's pose (a level: omega, kappa; a compass: phi; a GNSS or tape: X0..Z0).
// Entries in pose order: omega, phi, kappa (deg), X0, Y0, Z0 (m); kNames are their JSON names (the
// one list the parser, the writer, the checks and the engine use).
struct SetupPrior {
  static constexpr int kSize = 6;
  static constexpr const char* kNames[kSize] = {"omega", "phi", "kappa", "X0", "Y0", "Z0"};
  std::array<std::optional<double>, kSize> sigma;
};

// One tripod position (a station set-up). Its frame is the object frame of the spec for the blocks
// it holds (origin at its rotation centre, Y along its axis). Pose in the project frame, like a free
// image's: a point P of the project is P_s = R(omega, phi, kappa) (P - X0) in the set-up's frame, so
// X0, Y0, Z0 is the set-up's rotation centre and R turns project axes into set-up axes. A levelled
// set-up has 4 parameters: X0, Y0, Z0 and its heading phi (omega = kappa = 0, its axis is the
// project's Y).
struct SetupSpec {
  std::string id;
  double omega_deg = 0.0, phi_deg = 0.0, kappa_deg = 0.0;
  double x0_m = 0.0, y0_m = 0.0, z0_m = 0.0;
  bool levelled = false;
  SetupPrior prior;
};

struct PointSpec {
  std::string id;
  bool has_xyz = false;  // coordinates given (initial values or control)
  double xyz_m[3] = {0.0, 0.0, 0.0};
  bool control = false;  // has "sigma": control point
  double sigma_m[3] = {0.0, 0.0, 0.0};  // 0 = fixed coordinate
  std::string medium = "air";  // "air" or "water" (ray model seam, see adjust/residuals.h)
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

// Extension `housing` (docs/refraction.md, "Flat-port housing in the engine"): the camera sits in a
// housing with a flat port, fixed in the camera frame, and every point is seen through the port.
struct HousingSpec {
  bool present = false;       // `housing` given (not null)
  refraction::FlatPort port;  // normal (camera frame), distance, thickness, n_glass, n_water
  // `estimate`: "distance" and/or "n_water" (thickness and n_glass are given: for a thin window they
  // are not separable from these two).
  bool estimate_distance = false, estimate_n_water = false;
  bool estimated() const { return estimate_distance || estimate_n_water; }
};

struct Project {
  CameraIntrinsics camera;
  // Self-calibration: the camera parameters to estimate, any subset of {"c", "cx", "cy", "a", "b", "k1",
  // "k2", "k3", "p1", "p2"} (camera "estimate" list); the others are held at their given values.
  std::vector<std::string> camera_estimate;
  BlockModel model = BlockModel::kBasic;
  RotationOrder rotation_order = RotationOrder::kBlockThenImage;  // optional extension "rotation_order"
  double sigma_px = 1.0;
  // Set-ups (optional field "setups"); empty: one implicit set-up, the datum, at the identity.
  std::vector<SetupSpec> setups;
  std::vector<BlockSpec> blocks;
  std::vector<PointSpec> points;
  std::vector<ObservationSpec> observations;
  std::vector<DistanceSpec> distances;
  std::string interface_json = "null";  // kept verbatim (written back unchanged)
  refraction::InterfaceModel interface;  // parsed from interface_json (kNone when null or absent)
  std::string housing_json = "null";  // kept verbatim (written back unchanged)
  HousingSpec housing;
  std::vector<std::string> warnings;    // unknown fields and other non-fatal remarks
};

const char* ModelName(BlockModel model);

// Number of set-ups: setups.size(), or 1 for a project without the field (the implicit datum set-up).
int SetupCount(const Project& project);
// Id of set-up s ("" for the implicit one).
std::string SetupId(const Project& project, int s);

// Checks what a project built in code must satisfy as much as a parsed one (ids unique and not
// empty, observations and distances naming known images and points). Throws InputError naming the
// field. ParseProject calls it; builders of projects (measurement, simulation) should too.
void ValidateProject(const Project& project);

// The project restricted to the blocks `block_ids` (in the project's order; unknown ids are
// ignored): their images, the observations of those images, the points those observations see and
// every control point, and the distances between kept points. Camera, model, interface, housing and
// warnings are kept; so are the set-ups of the kept circular blocks (the first of them becomes the
// datum and loses its prior).
Project Restrict(const Project& project, const std::vector<std::string>& block_ids);

// --- JSON boundary (files, the bus) ---

// Parses a cib-project/1 document. Throws InputError naming the field. A point that is only observed
// is created without coordinates (the engine intersects it).
Project ParseProject(const std::string& json_text);
Project LoadProject(const std::string& path);
// Writes a project back (round trip): as a JSON value (for writers that add fields of their own, such
// as the measurement's record), or as text (indented by 1).
nlohmann::json ProjectDocument(const Project& project);
std::string ProjectToJson(const Project& project);
void SaveProject(const Project& project, const std::string& path);

}  // namespace cib::project

#endif  // CIB_PROJECT_PROJECT_H
