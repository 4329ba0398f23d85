// Project -> Ceres problem: parameter blocks with their datum (which coordinates are free),
// residual blocks (image observations, distances of eq. 32, priors of thesis 7.2), the Schur
// ordering (points first), and the initial values of points without coordinates.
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
  const Project& p = project_;
  // Values: degrees -> radians.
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
  CheckDatumStructure();

  // Points without coordinates: intersect the rays of their observations from the initial poses.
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
  {
    const refraction::InterfaceModel& m = p.interface;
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
  }
  if (p.interface.per_image)
    amplitude_sigma_ =
        p.interface.amplitude_sigma_m > 0.0 ? p.interface.amplitude_sigma_m : refraction::kHardAmplitudeSigma;
  CheckRefraction();
  Build();
  if (options_.numeric_rank_check) CheckDatumNumeric();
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

// Builds the Ceres problem from the current values. release_block (4 flags: omega, phi, kappa, r)
// holds block parameters fixed during the staged solve; nullptr frees all of them.
void Adjustment::Build(const bool* release_block) {
  const Project& p = project_;
  ceres::Problem::Options popts;
  popts.enable_fast_removal = options_.snooping;  // removal still works without it, only slower
  // The cost functions outlive their residual blocks: data snooping removes a rejected observation's
  // block, and the result still evaluates its residual (v of a rejected observation).
  popts.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_ = std::make_unique<ceres::Problem>(popts);
  engine_.reset();
  costs_.clear();
  params_.clear();
  param_of_data_.clear();
  terms_.clear();

  const bool selfcal = !p.camera_estimate.empty();
  auto add_param = [&](std::string name, double* data, int size, std::vector<int> free_local,
                       std::vector<std::string> coord_names, int point) {
    ParamBlock pb;
    pb.name = std::move(name);
    pb.data = data;
    pb.size = size;
    pb.free_local = std::move(free_local);
    pb.coord_names = std::move(coord_names);
    pb.point = point;
    problem_->AddParameterBlock(data, size);
    if (pb.free_local.empty()) {
      problem_->SetParameterBlockConstant(data);
    } else if (static_cast<int>(pb.free_local.size()) < size) {
      std::vector<int> fixed;
      for (int k = 0; k < size; ++k)
        if (std::find(pb.free_local.begin(), pb.free_local.end(), k) == pb.free_local.end()) fixed.push_back(k);
      problem_->SetManifold(data, new ceres::SubsetManifold(size, fixed));
    }
    param_of_data_[data] = static_cast<int>(params_.size());
    params_.push_back(std::move(pb));
  };

  // Blocks and images, with the datum of the spec.
  bool first_circular = true;
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    const BlockSpec& bs = p.blocks[b];
    // Tilt-roll: with theta_i and nu_i free every image's rotation is free and the projection
    // centres lie on a sphere of radius r, so the scene may turn about the X axis (through the first
    // image's centre) without changing any residual. The spec's datum (theta = nu = 0 on the first
    // image of every block) leaves that turn, and the numeric rank check finds a second defect in
    // the omega0 / nu_i / kappa0 group (docs/adjust.md, "Datum"). Holding theta and nu also on the
    // image of the first block nearest alpha = 90 deg removes both: the plane of rotation is then
    // the plane of the centre, the first image and that quarter-turn image.
    int quarter_image = -1;
    if (bs.circular && first_circular && p.model == BlockModel::kTiltRoll) {
      double best = 1e9;
      for (size_t i = 1; i < bs.images.size(); ++i) {
        const double d = std::abs(std::remainder(bs.images[i].alpha_deg - 90.0, 360.0));
        if (d < best && d < 45.0) {
          best = d;
          quarter_image = static_cast<int>(i);
        }
      }
    }
    if (bs.circular) {
      std::vector<int> free_block;
      for (int k = 0; k < 4; ++k)
        if (!release_block || release_block[k]) free_block.push_back(k);
      add_param(bs.id + ".block", blocks_[b].data(), 4, free_block, {"omega", "phi", "kappa", "radius"}, -1);
      add_param(bs.id + ".height", heights_[b].data(), 1, bs.estimate_height ? std::vector<int>{0} : std::vector<int>{},
                {"height"}, -1);
    }
    for (size_t i = 0; i < bs.images.size(); ++i) {
      double* data = images_[image_offset_[b] + i].data();
      if (bs.circular) {
        std::vector<int> free_local;
        if (!(first_circular && i == 0)) free_local.push_back(0);                           // alpha
        if (p.model != BlockModel::kBasic && i > 0 && !(first_circular && static_cast<int>(i) == quarter_image))
          free_local.push_back(1);  // theta
        if (p.model == BlockModel::kTiltRoll && i > 0 && !(first_circular && static_cast<int>(i) == quarter_image))
          free_local.push_back(2);  // nu
        add_param(bs.images[i].id + ".image", data, 3, free_local, {"alpha", "theta", "nu"}, -1);
      } else {
        add_param(bs.images[i].id + ".image", data, 6, {0, 1, 2, 3, 4, 5}, {"omega", "phi", "kappa", "X0", "Y0", "Z0"},
                  -1);
        // Solved for a rotation increment about the camera axes: no gimbal lock (free_image_rotation.h).
        problem_->SetManifold(data, new FreeImageManifold);
        params_.back().local_rotation = true;
      }
    }
    if (bs.circular) first_circular = false;
  }
  if (selfcal) {
    // The whole camera model of the spec in one block; the coordinates not listed are held.
    std::vector<int> free_local;
    for (const std::string& name : p.camera_estimate) free_local.push_back(CameraParameterIndex(name.c_str()));
    std::sort(free_local.begin(), free_local.end());
    add_param("camera", intrinsics_.data(), kCameraParameterCount, free_local,
              std::vector<std::string>(CameraParameterNames(), CameraParameterNames() + kCameraParameterCount), -1);
  }
  if (!interface_.empty()) {
    std::vector<int> fixed = refraction::InterfaceBlockConstantIndices(p.interface);
    if (p.interface.per_image) fixed.erase(std::remove_if(fixed.begin(), fixed.end(), [](int k) { return k > 1; }), fixed.end());
    std::vector<int> free_local;
    std::vector<std::string> names = {"offset", "n"};
    for (int j = 2; j < static_cast<int>(interface_.size()); ++j) {
      const int m = (static_cast<int>(interface_.size()) - 2) / 2;
      names.push_back((j - 2 < m ? "a" : "b") + std::to_string((j - 2) % m + 1));
    }
    for (int k = 0; k < static_cast<int>(interface_.size()); ++k)
      if (std::find(fixed.begin(), fixed.end(), k) == fixed.end()) free_local.push_back(k);
    add_param("interface", interface_.data(), static_cast<int>(interface_.size()), free_local, names, -1);
  }
  if (p.interface.estimate_normal)
    add_param("interface.tilt", interface_tilt_.data(), 2, {0, 1}, {"tilt1", "tilt2"}, -1);
  if (p.housing.estimated())
    add_param("housing", housing_.data(), kHousingBlockSize, HousingFreeIndices(p.housing), HousingBlockNames(), -1);
  // Per-image waves (non-simultaneous photography): [a_1..a_m, b_1..b_m] of every image seeing the water.
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    for (size_t i = 0; i < p.blocks[b].images.size(); ++i) {
      std::vector<double>& ab = interface_images_[image_offset_[b] + i];
      if (ab.empty()) continue;
      const int m = static_cast<int>(ab.size()) / 2;
      std::vector<int> free_local;
      std::vector<std::string> names;
      for (int k = 0; k < 2 * m; ++k) {
        names.push_back((k < m ? "a" : "b") + std::to_string(k % m + 1));
        if (k < m ? p.interface.estimate_a : p.interface.estimate_b) free_local.push_back(k);
      }
      add_param(p.blocks[b].images[i].id + ".waves", ab.data(), 2 * m, free_local, names, -1);
    }
  }
  // Points: which are tied to another point by a distance (not eliminated: the eliminated blocks
  // of the Schur complement must not be coupled to each other).
  std::set<int> coupled;
  for (const DistanceSpec& d : p.distances) {
    coupled.insert(point_index_.at(d.from));
    coupled.insert(point_index_.at(d.to));
  }
  const bool inner = options_.datum == AdjustOptions::Datum::kInnerConstraints;
  if (inner)
    for (int k : InnerConstraintPoints(p)) coupled.insert(k);  // every point is in the conditions
  for (size_t k = 0; k < p.points.size(); ++k) {
    const PointSpec& ps = p.points[k];
    std::vector<int> free_local;
    for (int c = 0; c < 3; ++c)
      if (!(ps.control && ps.sigma_m[c] == 0.0)) free_local.push_back(c);
    add_param(ps.id, points_[k].data(), 3, free_local, {"X", "Y", "Z"}, static_cast<int>(k));
  }

  // Column layout: reduced parameters first (blocks, images, camera, coupled points), then the
  // eliminated points, three columns each.
  n_reduced_ = 0;
  n_eliminated_ = 0;
  for (ParamBlock& pb : params_) {
    pb.col.assign(pb.size, -1);
    pb.eliminated = pb.point >= 0 && !coupled.count(pb.point) && static_cast<int>(pb.free_local.size()) == 3;
    if (pb.eliminated) {
      pb.elim_index = n_eliminated_++;
      for (int c = 0; c < 3; ++c) pb.col[c] = c;
    } else {
      for (int k : pb.free_local) pb.col[k] = n_reduced_++;
    }
  }

  // Residual blocks.
  auto add_term = [&](TermKind kind, int index, std::string label, ceres::CostFunction* cost,
                      std::vector<double*> blocks, bool in_problem = true) {
    Term t;
    t.kind = kind;
    t.index = index;
    t.label = std::move(label);
    t.cost = cost;
    t.blocks = std::move(blocks);
    t.rows = cost->num_residuals();
    costs_.emplace_back(cost);
    t.active = in_problem;  // false: rejected before the solve (a ray the interface cannot refract)
    if (in_problem) t.id = problem_->AddResidualBlock(cost, nullptr, t.blocks);
    terms_.push_back(std::move(t));
  };
  for (size_t o = 0; o < p.observations.size(); ++o) {
    const ObservationSpec& ob = p.observations[o];
    const ImageRef ref = image_index_.at(ob.image);
    const BlockSpec& bs = p.blocks[ref.block];
    const int pt = point_index_.at(ob.point);
    ImageObservationContext ctx;
    ctx.circular = bs.circular;
    ctx.self_calibrating = selfcal;
    ctx.u_px = ob.u_px;
    ctx.v_px = ob.v_px;
    ctx.sigma_px = ob.sigma_px;
    ctx.camera = &p.camera;
    ctx.order = p.rotation_order;
    ctx.medium = p.points[pt].medium;
    ctx.interface = &p.interface;
    ctx.interface_block = !interface_.empty();
    const int gi = image_offset_[ref.block] + ref.image;
    const bool accepted = refraction_status(static_cast<int>(o)) == refraction::RefractionStatus::kOk;
    ctx.per_image = p.interface.per_image && IsRefracted(ctx) && accepted;
    if (ctx.per_image) ctx.image_ab = interface_images_[gi].data();
    std::vector<double*> blocks;
    if (bs.circular) blocks = {blocks_[ref.block].data(), heights_[ref.block].data()};
    blocks.push_back(images_[gi].data());
    blocks.push_back(points_[pt].data());
    if (ctx.interface_block && IsRefracted(ctx) && accepted) blocks.push_back(interface_.data());
    if (ctx.per_image) blocks.push_back(interface_images_[gi].data());
    ctx.tilt = p.interface.estimate_normal && IsRefracted(ctx) && accepted;
    if (ctx.tilt) blocks.push_back(interface_tilt_.data());
    ctx.housing = p.housing.present ? &p.housing.port : nullptr;
    ctx.housing_block = p.housing.estimated();
    if (ctx.housing_block) blocks.push_back(housing_.data());
    if (!accepted) ctx.interface_block = false;  // never evaluated: the fixed-surface cost keeps the blocks simple
    if (selfcal) blocks.push_back(intrinsics_.data());
    add_term(TermKind::kImage, static_cast<int>(o), ob.image + "/" + ob.point, MakeImageObservationCost(ctx), blocks,
             accepted);
  }
  for (size_t d = 0; d < p.distances.size(); ++d) {
    const DistanceSpec& ds = p.distances[d];
    const double sigma = ds.sigma_m > 0.0 ? ds.sigma_m : options_.hard_distance_sigma_m;
    add_term(TermKind::kDistance, static_cast<int>(d), ds.from + "-" + ds.to, DistanceCost::Create(ds.d_m, sigma),
             {points_[point_index_.at(ds.from)].data(), points_[point_index_.at(ds.to)].data()});
  }
  // Priors: initial values of the project as weighted observations (only on free coordinates).
  int prior_index = 0;
  auto is_free = [&](const double* data, int local) {
    const ParamBlock& pb = params_[param_of_data_.at(data)];
    return pb.col[local] >= 0;
  };
  for (size_t b = 0; b < p.blocks.size(); ++b) {
    const BlockSpec& bs = p.blocks[b];
    if (!bs.circular) continue;
    const double init[4] = {DegToRad(bs.omega_deg), DegToRad(bs.phi_deg), DegToRad(bs.kappa_deg), bs.radius_m};
    const std::optional<double> sig[4] = {bs.prior.omega_deg, bs.prior.phi_deg, bs.prior.kappa_deg, bs.prior.radius_m};
    static const char* kNames[4] = {"omega", "phi", "kappa", "radius"};
    for (int k = 0; k < 4; ++k) {
      if (!sig[k] || !is_free(blocks_[b].data(), k)) continue;
      const double s = k < 3 ? DegToRad(*sig[k]) : *sig[k];
      add_term(TermKind::kPrior, prior_index++, bs.id + ".prior." + kNames[k],
               new ParameterPriorCost<4>(k, init[k], s), {blocks_[b].data()});
    }
    if (bs.prior.height_m && bs.estimate_height)
      add_term(TermKind::kPrior, prior_index++, bs.id + ".prior.height",
               new ParameterPriorCost<1>(0, bs.height_m, *bs.prior.height_m), {heights_[b].data()});
    if (bs.prior.alpha_deg) {
      for (size_t i = 0; i < bs.images.size(); ++i) {
        double* data = images_[image_offset_[b] + i].data();
        if (!is_free(data, 0)) continue;
        add_term(TermKind::kPrior, prior_index++, bs.images[i].id + ".prior.alpha",
                 new ParameterPriorCost<3>(0, DegToRad(bs.images[i].alpha_deg), DegToRad(*bs.prior.alpha_deg)),
                 {data});
      }
    }
  }
  // Okamoto's amplitude constraint between the per-image waves: A_ij = A_1j, image 1 being the first
  // image seeing the water (a weighted observation; amplitude_sigma 0 stands for a hard constraint).
  if (p.interface.per_image && (p.interface.estimate_a || p.interface.estimate_b)) {
    double* first = nullptr;
    for (size_t b = 0; b < p.blocks.size(); ++b) {
      for (size_t i = 0; i < p.blocks[b].images.size(); ++i) {
        std::vector<double>& ab = interface_images_[image_offset_[b] + i];
        if (ab.empty()) continue;
        if (!first) {
          first = ab.data();
          continue;
        }
        const int m = static_cast<int>(ab.size()) / 2;
        for (int j = 0; j < m; ++j)
          add_term(TermKind::kPrior, prior_index++, p.blocks[b].images[i].id + ".amplitude" + std::to_string(j + 1),
                   new AmplitudeConstraintCost(j, m, &amplitude_sigma_), {first, ab.data()});
      }
    }
  }
  for (size_t k = 0; k < p.points.size(); ++k) {
    const PointSpec& ps = p.points[k];
    if (!ps.control) continue;
    for (int c = 0; c < 3; ++c) {
      if (ps.sigma_m[c] <= 0.0) continue;
      add_term(TermKind::kPrior, prior_index++, ps.id + ".control." + "XYZ"[c],
               new ParameterPriorCost<3>(c, ps.xyz_m[c], ps.sigma_m[c]), {points_[k].data()});
    }
  }
  // Free network: the inner constraints over the approximate point coordinates (inner_constraints.h).
  if (inner) {
    const std::vector<int> pts = InnerConstraintPoints(p);
    std::vector<double*> blocks;
    for (int k : pts) blocks.push_back(points_[k].data());
    int index = 0;
    for (InnerConstraint& c : MakeInnerConstraints(p, pts, options_.inner_constraint_sigma_m))
      add_term(TermKind::kDatum, index++, c.label, c.cost.release(), blocks);
  }
}

}  // namespace cib::adjust
