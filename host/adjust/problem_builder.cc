// Project -> Ceres problem: the initial values (points without coordinates intersected), parameter
// blocks with their datum (which coordinates are free), residual blocks (image observations,
// distances of eq. 32, priors of thesis 7.2), and the Schur column layout (points eliminated).
#include <algorithm>
#include <set>
#include <sstream>

#include "adjustment.h"
#include "free_image_rotation.h"
#include "observation_costs.h"
#include "iface_pair_costs.h"
#include "inner_constraints.h"
#include "refracted_intersection.h"
#include "refracted_ray.h"
#include "residuals.h"
#include "statistics.h"

namespace cib::adjust {

void AdjustOptions::Check() const {
  if (max_iterations < 1) throw std::invalid_argument("max_iterations: must be >= 1");
  if (num_threads < 1) throw std::invalid_argument("num_threads: must be >= 1");
  if (!(snoop_alpha > 0.0 && snoop_alpha < 0.5)) throw std::invalid_argument("snoop_alpha: must be in (0, 0.5)");
  if (!(delta0 > 0.0)) throw std::invalid_argument("delta0: must be > 0");
  if (!(hard_distance_sigma_m > 0.0)) throw std::invalid_argument("hard_distance_sigma_m: must be > 0");
  if (!(inner_constraint_sigma_m > 0.0)) throw std::invalid_argument("inner_constraint_sigma_m: must be > 0");
}

namespace {

// Least-squares intersection of rays (origin C, unit direction d): sum (I - d d^T)(P - C) = 0.
bool IntersectRays(const std::vector<Eigen::Vector3d>& origins, const std::vector<Eigen::Vector3d>& dirs,
                   Eigen::Vector3d* point) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < origins.size(); ++k) {
    const Eigen::Matrix3d m = Eigen::Matrix3d::Identity() - dirs[k] * dirs[k].transpose();
    a += m;
    b += m * origins[k];
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a);  // ascending eigenvalues
  if (!(eig.eigenvalues()(0) > 1e-9 * eig.eigenvalues()(2))) return false;
  *point = a.ldlt().solve(b);
  return point->allFinite();
}

// Water points without coordinates: every ray continues from its refraction point in the refracted
// direction (refraction/refracted_intersection.h), so the intersection is the true depth, not the
// apparent one. A ray that cannot enter the water refuses the project naming the point and image.
void RefractRaysIntoWater(const Project& p, const std::vector<int>& obs, size_t k, std::vector<Eigen::Vector3d>* origins,
                          std::vector<Eigen::Vector3d>* dirs) {
  for (size_t r = 0; r < obs.size(); ++r) {
    const std::string& image = p.observations[obs[r]].image;
    const refraction::WaterRayStatus st = refraction::RefractIntoWater(p.interface, image, &(*origins)[r], &(*dirs)[r]);
    if (st != refraction::WaterRayStatus::kOk)
      throw InputError("points[" + std::to_string(k) + "]", "point \"" + p.points[k].id +
                                                                "\" has no coordinates and its ray from image \"" +
                                                                image + "\" " + refraction::WaterRayStatusPhrase(st));
  }
}

// The refracted rays of a water point must meet below the surface every image sees.
void CheckIntersectionInWater(const Project& p, const std::vector<int>& obs, size_t k, const Eigen::Vector3d& x) {
  for (int o : obs)
    if (!(refraction::HeightAboveSurface(p.interface, p.observations[o].image, x) < 0.0))
      throw InputError("points[" + std::to_string(k) + "]", "point \"" + p.points[k].id +
                                                                "\" has no coordinates and its refracted rays meet " +
                                                                "above the water surface (give it medium \"air\"?)");
}

}  // namespace

Adjustment::Adjustment(Project project, AdjustOptions options)
    : project_(std::move(project)), options_(options) {
  options_.Check();
  for (std::string& w : CameraWarnings(project_.camera)) project_.warnings.push_back(std::move(w));
  TakeInitialValues();
  CheckDatumStructure();
  IntersectPointsWithoutCoordinates();
  SetUpInterfaceBlocks();
  CheckRefraction();
  Build();
  // Values whose residuals cannot be formed (a point behind a camera, an overflow) are Solve()'s
  // failure, named there; the rank of such a Jacobian means nothing.
  if (options_.numeric_rank_check && EvaluationFailure().empty()) CheckDatumNumeric();
}

// The project's values as the engine holds them (degrees -> radians), and the indices by id.
void Adjustment::TakeInitialValues() {
  const Project& p = project_;
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    const BlockSpec& bs = p.blocks[b];
    blocks_.push_back({DegToRad(bs.omega_deg), DegToRad(bs.phi_deg), DegToRad(bs.kappa_deg), bs.radius_m});
    heights_.push_back({bs.height_m});
    image_offset_.push_back(static_cast<int>(images_.size()));
    for (size_t i = 0; i < bs.images.size(); ++i) {
      const ImageSpec& im = bs.images[i];
      if (bs.circular)
        images_.push_back({DegToRad(im.alpha_deg), DegToRad(im.theta_deg), DegToRad(im.nu_deg), 0.0, 0.0, 0.0});
      else
        images_.push_back({DegToRad(im.omega_deg), DegToRad(im.phi_deg), DegToRad(im.kappa_deg), im.x0_m, im.y0_m,
                           im.z0_m});
      image_index_[im.id] = ImageRef{static_cast<int>(b), static_cast<int>(i)};
    }
  }
  CameraToArray(p.camera, intrinsics_.data());
  for (size_t k = 0; k < p.points.size(); ++k) {
    point_index_[p.points[k].id] = static_cast<int>(k);
    points_.push_back({p.points[k].xyz_m[0], p.points[k].xyz_m[1], p.points[k].xyz_m[2]});
  }
}

// Points without coordinates: the rays of their observations from the initial poses intersected
// (refracted into the water for a water point).
void Adjustment::IntersectPointsWithoutCoordinates() {
  const Project& p = project_;
  std::vector<std::vector<int>> obs_of_point(p.points.size());
  for (size_t o = 0; o < p.observations.size(); ++o) obs_of_point[point_index_.at(p.observations[o].point)].push_back(o);
  for (size_t k = 0; k < p.points.size(); ++k) {
    if (p.points[k].has_xyz) continue;
    std::vector<Eigen::Vector3d> origins, dirs;
    for (int o : obs_of_point[k]) {
      const ObservationSpec& ob = p.observations[o];
      const ImageRef ref = image_index_.at(ob.image);
      const Pose<double> pose = ImagePose(ref.block, ref.image);
      double xc, yc;
      CorrectedImageCoordinates(p.camera, ob.u_px, ob.v_px, &xc, &yc);
      Eigen::Matrix3d r;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r(i, j) = pose.cam_from_object.m[i][j];
      const Eigen::Vector3d d_cam(xc, yc, -p.camera.c);
      origins.emplace_back(pose.center[0], pose.center[1], pose.center[2]);
      dirs.push_back((r.transpose() * d_cam).normalized());
    }
    const bool in_water = p.points[k].medium == "water" && p.interface.type != refraction::InterfaceType::kNone;
    if (in_water) RefractRaysIntoWater(p, obs_of_point[k], k, &origins, &dirs);
    Eigen::Vector3d x;
    if (!IntersectRays(origins, dirs, &x))
      throw InputError("points[" + std::to_string(k) + "]",
                       "point \"" + p.points[k].id + "\" has no coordinates and its " +
                           (in_water ? "refracted " : "") + "rays do not intersect");
    if (in_water) CheckIntersectionInWater(p, obs_of_point[k], k, x);
    for (int i = 0; i < 3; ++i) points_[k][i] = x(i);
  }
}

// The estimated interface's parameter blocks: the common [H, n] (or the whole InterfaceBlock) and,
// with per_image waves, one wave block per image.
void Adjustment::SetUpInterfaceBlocks() {
  const refraction::InterfaceModel& m = project_.interface;
  if (m.type != refraction::InterfaceType::kNone && m.per_image)
    interface_ = {m.wave.offset_m, m.wave.n};  // common [H, n]; the waves per image
  else if (m.type != refraction::InterfaceType::kNone &&
           (m.estimate_offset || m.estimate_n || m.estimate_a || m.estimate_b || m.estimate_normal))
    interface_ = refraction::InterfaceBlock(m);
  interface_images_.assign(images_.size(), {});
  for (size_t k = 0; k < m.images.size(); ++k)
    if (!image_index_.count(m.images[k].id))
      throw InputError("interface.images[" + std::to_string(k) + "].id", "unknown image \"" + m.images[k].id + "\"");
  if (m.per_image)
    for (const auto& [id, ref] : image_index_)
      interface_images_[image_offset_[ref.block] + ref.image] = refraction::InterfaceWaveBlock(m, id);
  if (m.per_image) amplitude_sigma_ = m.amplitude_sigma_m > 0.0 ? m.amplitude_sigma_m : refraction::kHardAmplitudeSigma;
}

Adjustment::~Adjustment() = default;

Pose<double> Adjustment::ImagePose(int b, int i) const {
  const BlockSpec& bs = project_.blocks[b];
  const std::array<double, 6>& im = images_[image_offset_[b] + i];
  if (bs.circular) {
    const std::array<double, 4>& bl = blocks_[b];
    return CircularPose(bl[0], bl[1], bl[2], bl[3], heights_[b][0], im[0], im[1], im[2], project_.rotation_order);
  }
  return FreePose(im[0], im[1], im[2], im[3], im[4], im[5]);
}

int Adjustment::ParamIndex(const double* data) const {
  auto it = param_of_data_.find(data);
  return it == param_of_data_.end() ? -1 : it->second;
}

// The interface at the current values: the estimated block's entries replace the initial ones.
refraction::InterfaceModel Adjustment::CurrentInterface() const {
  refraction::InterfaceModel m = project_.interface;
  if (interface_.empty()) return m;
  if (m.type == refraction::InterfaceType::kPlane) {
    m.plane.offset_m = interface_[0];
    m.plane.n = interface_[1];
    if (m.estimate_normal) m.plane.normal = refraction::TiltedNormal(m.plane.normal, interface_tilt_.data());
  } else if (m.type == refraction::InterfaceType::kWave) {
    m.wave.offset_m = interface_[0];
    m.wave.n = interface_[1];
    if (!m.per_image)
      for (int j = 0; j < m.wave.count; ++j)
        m.wave.waves[j].a_m = interface_[2 + j], m.wave.waves[j].b_m = interface_[2 + m.wave.count + j];
  }
  return m;
}

// Status of every refracted observation's ray at the current values (the ray model's own test:
// several refraction points are rejected, not resolved); kOk for the others.
std::vector<refraction::RefractionStatus> Adjustment::RayStatuses() const {
  const Project& p = project_;
  if (p.housing.present) return HousingStatuses();
  const refraction::InterfaceModel m = CurrentInterface();
  std::vector<refraction::RefractionStatus> st(p.observations.size(), refraction::RefractionStatus::kOk);
  for (size_t o = 0; o < p.observations.size(); ++o) {
    const ObservationSpec& ob = p.observations[o];
    const int pt = point_index_.at(ob.point);
    if (p.points[pt].medium != "water") continue;
    const ImageRef ref = image_index_.at(ob.image);
    const std::vector<double>& ab = interface_images_[image_offset_[ref.block] + ref.image];
    ImageObservationContext ctx;
    ctx.medium = p.points[pt].medium;
    ctx.interface = &m;
    if (m.per_image && !ab.empty()) ctx.image_ab = ab.data();
    st[o] = CheckImageObservation(ctx, ImagePose(ref.block, ref.image).center, points_[pt].data());
  }
  return st;
}

// Marks the observations of `status` that are not kOk as rejected (refraction_status_), drops the
// per-image waves of images left without refracted observations, and re-checks the datum without
// the rejected observations (InputError naming what has too few). Returns the newly rejected count.
int Adjustment::RejectRays(const std::vector<refraction::RefractionStatus>& status) {
  const Project& p = project_;
  if (refraction_status_.empty()) refraction_status_.assign(p.observations.size(), refraction::RefractionStatus::kOk);
  int rejected = 0, total = 0;
  std::vector<int> accepted_of_image(images_.size(), 0);
  for (size_t o = 0; o < p.observations.size(); ++o) {
    if (refraction_status_[o] == refraction::RefractionStatus::kOk && status[o] != refraction::RefractionStatus::kOk) {
      refraction_status_[o] = status[o];
      ++rejected;
    }
    if (refraction_status_[o] != refraction::RefractionStatus::kOk) {
      ++total;
      continue;
    }
    const ObservationSpec& ob = p.observations[o];
    if (p.points[point_index_.at(ob.point)].medium != "water") continue;
    const ImageRef ref = image_index_.at(ob.image);
    ++accepted_of_image[image_offset_[ref.block] + ref.image];
  }
  for (size_t gi = 0; gi < images_.size(); ++gi)
    if (accepted_of_image[gi] == 0) interface_images_[gi].clear();  // an image that sees no water has no waves
  if (total == 0) return 0;
  try {
    CheckDatumStructure();  // now without the rejected observations
  } catch (const InputError& e) {
    const std::string what = e.what();
    throw InputError(e.field(), what.substr(std::min(what.size(), e.field().size() + 2)) + " (after rejecting " +
                                    std::to_string(total) + " observation(s) whose ray through the interface " +
                                    "cannot be formed, see cib-result/1 \"reason\")");
  }
  return rejected;
}

// Refraction: what the engine supports of the interface, and every refracted observation's ray
// model at the initial values. An observation whose ray cannot be formed (no refraction point,
// several, occluded...) is rejected with that reason (refraction_status_) and left out of the
// problem; the project is refused only when too few observations remain for the datum. Solve()
// repeats the test at the solution (RejectRays after RayStatuses) and re-adjusts without new ones.
void Adjustment::CheckRefraction() {
  const Project& p = project_;
  const refraction::InterfaceModel& m = p.interface;
  if (p.housing.present) return CheckHousing();  // never with an interface (project_io.cc)
  if (m.type == refraction::InterfaceType::kNone) return;
  // An estimated interface with self-calibration needs nothing here: the self-calibrated residual
  // wraps the refracted one with its interface blocks (observation_costs.cc).
  RejectRays(RayStatuses());
}

// Builds the Ceres problem from the current values, in the steps of COLMAP's bundle adjuster: the
// parameter blocks, each alone (a block, an image, a point, the camera, the interface); their
// parameterization (the datum: which coordinates are free, and how a step is applied); the column
// layout of the Schur structure; then the terms, each cost with its parameter blocks (observations,
// distances, priors, inner constraints). release_block (4 flags: omega, phi, kappa, r) holds block
// parameters fixed during the staged solve; nullptr frees all of them.
struct ProblemBuilder {
  Adjustment& a;
  const Project& p;
  const bool* release_block;
  int first_circular = -1;  // index of the first circular block (the datum's alpha)
  int quarter_image = -1;   // tilt-roll: its image nearest alpha = 90 deg (docs/adjust.md, "Datum")
  std::set<int> coupled;    // points tied to another point (not eliminated)
  int prior_index = 0;

  ProblemBuilder(Adjustment& adj, const bool* release) : a(adj), p(adj.project_), release_block(release) {}

  void Reset() {
    ceres::Problem::Options popts;
    popts.enable_fast_removal = a.options_.snooping;  // removal still works without it, only slower
    // The cost functions outlive their residual blocks: data snooping removes a rejected observation's
    // block, and the result still evaluates its residual (v of a rejected observation).
    popts.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    a.problem_ = std::make_unique<ceres::Problem>(popts);
    a.engine_.reset();
    a.costs_.clear();
    a.params_.clear();
    a.param_of_data_.clear();
    a.terms_.clear();
    a.datum_holds_.clear();
    for (size_t b = 0; b < p.blocks.size() && first_circular < 0; ++b)
      if (p.blocks[b].circular) first_circular = static_cast<int>(b);
    if (first_circular >= 0 && p.model == BlockModel::kTiltRoll) quarter_image = QuarterTurnImage(p.blocks[first_circular]);
  }

  // Tilt-roll: with theta_i and nu_i free every image's rotation is free and the projection centres
  // lie on a sphere of radius r, so the scene may turn about the X axis (through the first image's
  // centre) without changing any residual. The spec's datum (theta = nu = 0 on the first image of
  // every block) leaves that turn, and the numeric rank check finds a second defect in the
  // omega0 / nu_i / kappa0 group (docs/adjust.md, "Datum"). Holding theta and nu also on the image of
  // the first block nearest alpha = 90 deg removes both: the plane of rotation is then the plane of
  // the centre, the first image and that quarter-turn image.
  static int QuarterTurnImage(const BlockSpec& bs) {
    int quarter = -1;
    double best = 1e9;
    for (size_t i = 1; i < bs.images.size(); ++i) {
      const double d = std::abs(std::remainder(bs.images[i].alpha_deg - 90.0, 360.0));
      if (d < best && d < 45.0) {
        best = d;
        quarter = static_cast<int>(i);
      }
    }
    return quarter;
  }

  // --- parameter blocks ---

  void AddParam(std::string name, double* data, int size, std::vector<int> free_local,
                std::vector<std::string> coord_names, int point = -1) {
    ParamBlock pb;
    pb.name = std::move(name);
    pb.data = data;
    pb.size = size;
    pb.free_local = std::move(free_local);
    pb.coord_names = std::move(coord_names);
    pb.point = point;
    a.problem_->AddParameterBlock(data, size);
    a.param_of_data_[data] = static_cast<int>(a.params_.size());
    a.params_.push_back(std::move(pb));
  }

  void AddBlock(size_t b) {
    const BlockSpec& bs = p.blocks[b];
    std::vector<int> free_block;
    for (int k = 0; k < 4; ++k)
      if (!release_block || release_block[k]) free_block.push_back(k);
    AddParam(bs.id + ".block", a.blocks_[b].data(), 4, free_block, {"omega", "phi", "kappa", "radius"});
    AddParam(bs.id + ".height", a.heights_[b].data(), 1, bs.estimate_height ? std::vector<int>{0} : std::vector<int>{},
             {"height"});
  }

  // The datum of a circular image (spec "Circular block model"): alpha of the first image of the
  // first circular block held; theta (refined models) and nu (tilt-roll) held on every block's first
  // image, and in tilt-roll on the quarter-turn image of the first block. Every hold is recorded for
  // the result's "datum", with its rule.
  std::vector<int> FreeCircularImageCoordinates(size_t b, size_t i) {
    const bool first = static_cast<int>(b) == first_circular;
    const bool quarter = first && static_cast<int>(i) == quarter_image;
    const ImageSpec& im = p.blocks[b].images[i];
    static const char* kQuarter =
        "tilt-roll: the quarter-turn image of the first block (a constraint, not only datum: docs/adjust.md, \"Datum\")";
    std::vector<int> free_local;
    if (first && i == 0)
      Hold(im.id + ".alpha", im.alpha_deg, "spec: alpha of the first image of the first circular block");
    else
      free_local.push_back(0);
    if (p.model != BlockModel::kBasic && i == 0)
      Hold(im.id + ".theta", im.theta_deg, "spec: theta of the first image of every block");
    else if (p.model == BlockModel::kTiltRoll && quarter)
      Hold(im.id + ".theta", im.theta_deg, kQuarter);
    else if (p.model != BlockModel::kBasic)
      free_local.push_back(1);
    if (p.model == BlockModel::kTiltRoll && i == 0)
      Hold(im.id + ".nu", im.nu_deg, "spec: nu of the first image of every block");
    else if (p.model == BlockModel::kTiltRoll && quarter)
      Hold(im.id + ".nu", im.nu_deg, kQuarter);
    else if (p.model == BlockModel::kTiltRoll)
      free_local.push_back(2);
    return free_local;
  }
  void Hold(std::string parameter, double value, const char* reason) {
    a.datum_holds_.push_back({std::move(parameter), value, reason});
  }

  void AddImage(size_t b, size_t i) {
    const BlockSpec& bs = p.blocks[b];
    double* data = a.images_[a.image_offset_[b] + i].data();
    if (bs.circular) {
      AddParam(bs.images[i].id + ".image", data, 3, FreeCircularImageCoordinates(b, i), {"alpha", "theta", "nu"});
      return;
    }
    AddParam(bs.images[i].id + ".image", data, 6, {0, 1, 2, 3, 4, 5}, {"omega", "phi", "kappa", "X0", "Y0", "Z0"});
    // Solved for a rotation increment about the camera axes: no gimbal lock (free_image_rotation.h).
    a.params_.back().local_rotation = true;
  }

  // Per-image waves (non-simultaneous photography): [a_1..a_m, b_1..b_m] of an image seeing the water.
  void AddImageWaves(size_t b, size_t i) {
    std::vector<double>& ab = a.interface_images_[a.image_offset_[b] + i];
    if (ab.empty()) return;
    const int m = static_cast<int>(ab.size()) / 2;
    std::vector<int> free_local;
    std::vector<std::string> names;
    for (int k = 0; k < 2 * m; ++k) {
      names.push_back((k < m ? "a" : "b") + std::to_string(k % m + 1));
      if (k < m ? p.interface.estimate_a : p.interface.estimate_b) free_local.push_back(k);
    }
    AddParam(p.blocks[b].images[i].id + ".waves", ab.data(), 2 * m, free_local, names);
  }

  // Self-calibration: the whole camera model of the spec in one block; the coordinates not listed
  // in the camera's "estimate" are held.
  void AddCamera() {
    std::vector<int> free_local;
    for (const std::string& name : p.camera_estimate) free_local.push_back(CameraParameterIndex(name.c_str()));
    std::sort(free_local.begin(), free_local.end());
    AddParam("camera", a.intrinsics_.data(), kCameraParameterCount, free_local,
             std::vector<std::string>(CameraParameterNames(), CameraParameterNames() + kCameraParameterCount));
  }

  void AddInterface() {
    std::vector<double>& block = a.interface_;
    if (!block.empty()) {
      std::vector<int> fixed = refraction::InterfaceBlockConstantIndices(p.interface);
      if (p.interface.per_image)
        fixed.erase(std::remove_if(fixed.begin(), fixed.end(), [](int k) { return k > 1; }), fixed.end());
      std::vector<int> free_local;
      std::vector<std::string> names = {"offset", "n"};
      const int m = (static_cast<int>(block.size()) - 2) / 2;
      for (int j = 2; j < static_cast<int>(block.size()); ++j) names.push_back((j - 2 < m ? "a" : "b") + std::to_string((j - 2) % m + 1));
      for (int k = 0; k < static_cast<int>(block.size()); ++k)
        if (std::find(fixed.begin(), fixed.end(), k) == fixed.end()) free_local.push_back(k);
      AddParam("interface", block.data(), static_cast<int>(block.size()), free_local, names);
    }
    if (p.interface.estimate_normal) AddParam("interface.tilt", a.interface_tilt_.data(), 2, {0, 1}, {"tilt1", "tilt2"});
    if (p.housing.estimated())
      AddParam("housing", a.housing_.data(), kHousingBlockSize, HousingFreeIndices(p.housing), HousingBlockNames());
  }

  void AddPoint(size_t k) {
    const PointSpec& ps = p.points[k];
    std::vector<int> free_local;
    for (int c = 0; c < 3; ++c)
      if (!(ps.control && ps.sigma_m[c] == 0.0)) free_local.push_back(c);  // a control coordinate with sigma 0 is fixed
    AddParam(ps.id, a.points_[k].data(), 3, free_local, {"X", "Y", "Z"}, static_cast<int>(k));
  }

  // Points tied to another point by a distance or by the inner constraints: not eliminated (the
  // eliminated blocks of the Schur complement must not be coupled to each other).
  void FindCoupledPoints() {
    for (const DistanceSpec& d : p.distances) {
      coupled.insert(a.point_index_.at(d.from));
      coupled.insert(a.point_index_.at(d.to));
    }
    if (a.options_.datum == AdjustOptions::Datum::kInnerConstraints)
      for (int k : InnerConstraintPoints(p)) coupled.insert(k);  // every point is in the conditions
  }

  // --- parameterization ---

  // Held coordinates constant (the whole block, or a SubsetManifold); free images step by a rotation
  // increment (FreeImageManifold).
  void Parameterize(const ParamBlock& pb) {
    if (pb.local_rotation) {
      a.problem_->SetManifold(pb.data, new FreeImageManifold);
    } else if (pb.free_local.empty()) {
      a.problem_->SetParameterBlockConstant(pb.data);
    } else if (static_cast<int>(pb.free_local.size()) < pb.size) {
      std::vector<int> fixed;
      for (int k = 0; k < pb.size; ++k)
        if (std::find(pb.free_local.begin(), pb.free_local.end(), k) == pb.free_local.end()) fixed.push_back(k);
      a.problem_->SetManifold(pb.data, new ceres::SubsetManifold(pb.size, fixed));
    }
  }

  // Column layout: reduced parameters first (blocks, images, camera, coupled points), then the
  // eliminated points, three columns each.
  void LayOutColumns() {
    a.n_reduced_ = 0;
    a.n_eliminated_ = 0;
    for (ParamBlock& pb : a.params_) {
      pb.col.assign(pb.size, -1);
      pb.eliminated = pb.point >= 0 && !coupled.count(pb.point) && static_cast<int>(pb.free_local.size()) == 3;
      if (pb.eliminated) {
        pb.elim_index = a.n_eliminated_++;
        for (int c = 0; c < 3; ++c) pb.col[c] = c;
      } else {
        for (int k : pb.free_local) pb.col[k] = a.n_reduced_++;
      }
    }
  }

  // --- terms ---

  // in_problem false: rejected before the solve (a ray the interface cannot refract).
  void AddTerm(TermKind kind, int index, std::string label, CostTerm cost, bool in_problem = true) {
    Term t;
    t.kind = kind;
    t.index = index;
    t.label = std::move(label);
    t.cost = cost.cost.get();
    t.blocks = std::move(cost.blocks);
    t.rows = t.cost->num_residuals();
    a.costs_.push_back(std::move(cost.cost));
    t.active = in_problem;
    if (in_problem) t.id = a.problem_->AddResidualBlock(t.cost, nullptr, t.blocks);
    a.terms_.push_back(std::move(t));
  }
  void AddTerm(TermKind kind, int index, std::string label, ceres::CostFunction* cost, std::vector<double*> blocks) {
    AddTerm(kind, index, std::move(label), CostTerm{std::unique_ptr<ceres::CostFunction>(cost), std::move(blocks)});
  }

  void AddObservation(size_t o) {
    const ObservationSpec& ob = p.observations[o];
    const ImageRef ref = a.image_index_.at(ob.image);
    const BlockSpec& bs = p.blocks[ref.block];
    const int pt = a.point_index_.at(ob.point);
    const int gi = a.image_offset_[ref.block] + ref.image;
    const bool accepted = a.refraction_status(static_cast<int>(o)) == refraction::RefractionStatus::kOk;
    ImageObservationContext ctx;
    ctx.circular = bs.circular;
    ctx.self_calibrating = !p.camera_estimate.empty();
    ctx.u_px = ob.u_px;
    ctx.v_px = ob.v_px;
    ctx.sigma_px = ob.sigma_px;
    ctx.camera = &p.camera;
    ctx.order = p.rotation_order;
    ctx.medium = p.points[pt].medium;
    ctx.interface = &p.interface;
    // A ray rejected before the solve is never evaluated: the fixed-surface cost keeps its blocks simple.
    ctx.interface_block = !a.interface_.empty() && accepted;
    ctx.per_image = p.interface.per_image && IsRefracted(ctx) && accepted;
    if (ctx.per_image) ctx.image_ab = a.interface_images_[gi].data();
    ctx.tilt = p.interface.estimate_normal && IsRefracted(ctx) && accepted;
    ctx.housing = p.housing.present ? &p.housing.port : nullptr;
    ctx.housing_block = p.housing.estimated();
    ObservationBlocks blocks;
    blocks.block = a.blocks_[ref.block].data();
    blocks.height = a.heights_[ref.block].data();
    blocks.image = a.images_[gi].data();
    blocks.point = a.points_[pt].data();
    blocks.interface = a.interface_.data();
    blocks.image_waves = a.interface_images_[gi].data();
    blocks.tilt = a.interface_tilt_.data();
    blocks.housing = a.housing_.data();
    blocks.camera = a.intrinsics_.data();
    AddTerm(TermKind::kImage, static_cast<int>(o), ob.image + "/" + ob.point, MakeImageObservationTerm(ctx, blocks),
            accepted);
  }

  void AddDistance(size_t d) {
    const DistanceSpec& ds = p.distances[d];
    const double sigma = ds.sigma_m > 0.0 ? ds.sigma_m : a.options_.hard_distance_sigma_m;
    AddTerm(TermKind::kDistance, static_cast<int>(d), ds.from + "-" + ds.to, DistanceCost::Create(ds.d_m, sigma),
            {a.points_[a.point_index_.at(ds.from)].data(), a.points_[a.point_index_.at(ds.to)].data()});
  }

  bool IsFree(const double* data, int local) const { return a.params_[a.param_of_data_.at(data)].col[local] >= 0; }

  // Priors of a circular block: its initial values as weighted observations (thesis 7.2), only on
  // free coordinates.
  void AddBlockPriors(size_t b) {
    const BlockSpec& bs = p.blocks[b];
    const double init[4] = {DegToRad(bs.omega_deg), DegToRad(bs.phi_deg), DegToRad(bs.kappa_deg), bs.radius_m};
    const std::optional<double> sig[4] = {bs.prior.omega_deg, bs.prior.phi_deg, bs.prior.kappa_deg, bs.prior.radius_m};
    static const char* kNames[4] = {"omega", "phi", "kappa", "radius"};
    for (int k = 0; k < 4; ++k) {
      if (!sig[k] || !IsFree(a.blocks_[b].data(), k)) continue;
      const double s = k < 3 ? DegToRad(*sig[k]) : *sig[k];
      AddTerm(TermKind::kPrior, prior_index++, bs.id + ".prior." + kNames[k], new ParameterPriorCost<4>(k, init[k], s),
              {a.blocks_[b].data()});
    }
    if (bs.prior.height_m && bs.estimate_height)
      AddTerm(TermKind::kPrior, prior_index++, bs.id + ".prior.height",
              new ParameterPriorCost<1>(0, bs.height_m, *bs.prior.height_m), {a.heights_[b].data()});
    if (!bs.prior.alpha_deg) return;
    for (size_t i = 0; i < bs.images.size(); ++i) {
      double* data = a.images_[a.image_offset_[b] + i].data();
      if (!IsFree(data, 0)) continue;
      AddTerm(TermKind::kPrior, prior_index++, bs.images[i].id + ".prior.alpha",
              new ParameterPriorCost<3>(0, DegToRad(bs.images[i].alpha_deg), DegToRad(*bs.prior.alpha_deg)), {data});
    }
  }

  // Okamoto's amplitude constraint between the per-image waves: A_ij = A_1j, image 1 being the first
  // image seeing the water (a weighted observation; amplitude_sigma 0 stands for a hard constraint).
  void AddAmplitudeConstraints() {
    if (!p.interface.per_image || !(p.interface.estimate_a || p.interface.estimate_b)) return;
    double* first = nullptr;
    for (size_t b = 0; b < p.blocks.size(); ++b) {
      for (size_t i = 0; i < p.blocks[b].images.size(); ++i) {
        std::vector<double>& ab = a.interface_images_[a.image_offset_[b] + i];
        if (ab.empty()) continue;
        if (!first) {
          first = ab.data();
          continue;
        }
        const int m = static_cast<int>(ab.size()) / 2;
        for (int j = 0; j < m; ++j)
          AddTerm(TermKind::kPrior, prior_index++, p.blocks[b].images[i].id + ".amplitude" + std::to_string(j + 1),
                  new AmplitudeConstraintCost(j, m, &a.amplitude_sigma_), {first, ab.data()});
      }
    }
  }

  void AddControlPriors(size_t k) {
    const PointSpec& ps = p.points[k];
    if (!ps.control) return;
    for (int c = 0; c < 3; ++c) {
      if (ps.sigma_m[c] <= 0.0) continue;
      AddTerm(TermKind::kPrior, prior_index++, ps.id + ".control." + "XYZ"[c],
              new ParameterPriorCost<3>(c, ps.xyz_m[c], ps.sigma_m[c]), {a.points_[k].data()});
    }
  }

  // Free network: the inner constraints over the approximate point coordinates (inner_constraints.h).
  void AddInnerConstraints() {
    if (a.options_.datum != AdjustOptions::Datum::kInnerConstraints) return;
    const std::vector<int> pts = InnerConstraintPoints(p);
    std::vector<double*> blocks;
    for (int k : pts) blocks.push_back(a.points_[k].data());
    int index = 0;
    for (InnerConstraint& c : MakeInnerConstraints(p, pts, a.options_.inner_constraint_sigma_m))
      AddTerm(TermKind::kDatum, index++, c.label, c.cost.release(), blocks);
  }
};

void Adjustment::Build(const bool* release_block) {
  const Project& p = project_;
  ProblemBuilder builder(*this, release_block);
  builder.Reset();
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    if (p.blocks[b].circular) builder.AddBlock(b);
    for (size_t i = 0; i < p.blocks[b].images.size(); ++i) builder.AddImage(b, i);
  }
  if (!p.camera_estimate.empty()) builder.AddCamera();
  builder.AddInterface();
  for (size_t b = 0; b < p.blocks.size(); ++b)
    for (size_t i = 0; i < p.blocks[b].images.size(); ++i) builder.AddImageWaves(b, i);
  for (size_t k = 0; k < p.points.size(); ++k) builder.AddPoint(k);
  for (const ParamBlock& pb : params_) builder.Parameterize(pb);
  builder.FindCoupledPoints();
  builder.LayOutColumns();
  for (size_t o = 0; o < p.observations.size(); ++o) builder.AddObservation(o);
  for (size_t d = 0; d < p.distances.size(); ++d) builder.AddDistance(d);
  for (size_t b = 0; b < p.blocks.size(); ++b)
    if (p.blocks[b].circular) builder.AddBlockPriors(b);
  builder.AddAmplitudeConstraints();
  for (size_t k = 0; k < p.points.size(); ++k) builder.AddControlPriors(k);
  builder.AddInnerConstraints();
}

}  // namespace cib::adjust
