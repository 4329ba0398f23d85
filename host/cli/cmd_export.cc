// `cib export RESULT.json [--project PROJECT.json] (--colmap DIR | --ply FILE)`: the adjusted block
// as a COLMAP text model (cameras.txt, images.txt, points3D.txt) or the adjusted points as a PLY.
//
// Frames. The thesis camera (spec "Frames and conventions") has x right, y UP and looks along -z;
// its image coordinates are x = u - cx, y = cy - v with pixel centres at integers (OpenCV). COLMAP's
// camera has x right, y DOWN and looks along +z, and its pixel (0, 0) is the top-left CORNER of the
// image, so the centre of the top-left pixel is (0.5, 0.5). Hence:
//   * cam_from_world(COLMAP) = F * R with F = diag(1, -1, -1): the same camera turned 180 degrees
//     about its x axis. With P_c = R (P - C) the thesis projection is x = -c X_c / Z_c,
//     y = -c Y_c / Z_c; with P' = F P_c = (X_c, -Y_c, -Z_c), COLMAP's u' = f X'/Z' + cx' gives
//     u' = c (-X_c / Z_c) + cx' = x + cx + 0.5 = u + 0.5, and v' = f Y'/Z' + cy' = c Y_c / Z_c + cy'
//     = -y + cy + 0.5 = v + 0.5.
//   * t = -(F R) C, quaternion (QW, QX, QY, QZ) of F R (Hamilton, as COLMAP and Eigen).
//   * The camera is COLMAP's FULL_OPENCV (fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6): our model
//     corrects the observation (eq. 17, 20), OpenCV's distorts the projection, so the parameters are
//     a least-squares fit over the frame (calibrate/opencv_model.h, FitOpenCvToOurModel), exact to
//     well below 0.001 px for a real lens; cx' = cx + 0.5, cy' = cy + 0.5. A skew b has no
//     counterpart in COLMAP: its effect (the fit's worst error) is given in a warning when it
//     exceeds 0.01 px. The 2D points written are the observed ones, so COLMAP sees our residuals.
//   * Pose priors (COLMAP >= 3.11 keeps them in its database): tools/scripts/colmap_database.py
//     writes a database of this model's camera and images with every image's adjusted projection
//     centre as its position prior, for pose-prior mapping, dense reconstruction and meshing.
//
// The result (cib-result/1) holds the adjusted orientation and points but not the interior
// orientation unless it was self-calibrated, nor the observed pixels; the project supplies them
// (camera size, c, cx, cy, block heights, observations for the 2D points and tracks).
#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include "calibrate/opencv_model.h"
#include "camera_model.h"
#include "commands.h"
#include "common/camera_json.h"
#include "common/json_fields.h"
#include "project.h"

namespace {

using cib::adjust::InputError;
using nlohmann::json;

struct ExportImage {
  std::string id;
  cib::adjust::Pose<double> pose;  // thesis convention: cam_from_object, centre (m)
};

struct ExportPoint {
  std::string id;
  double xyz_m[3];
  double sigma_m[3];
};

struct ExportModel {
  cib::adjust::CameraIntrinsics camera;
  bool has_camera = false;
  std::vector<ExportImage> images;
  std::vector<ExportPoint> points;
  std::vector<cib::adjust::ObservationSpec> observations;  // from the project, may be empty
  std::vector<std::string> warnings;
};

std::string ReadText(const std::string& path, const std::string& field) {
  std::ifstream in(path);
  if (!in) throw InputError(field, "cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using Fields = cib::json_fields::Reader<InputError>;
using cib::json_fields::Indexed;

// The self-calibrated camera of a result overrides the project's where it has a value.
void ReadResultCamera(const json& j, ExportModel* m) {
  Fields r(j, "result.camera");
  cib::adjust::CameraIntrinsics& c = m->camera;
  c.c = r.Number("c", c.c);
  c.cx = r.Number("cx", c.cx);
  c.cy = r.Number("cy", c.cy);
  c.a = r.Number("a", c.a);
  c.b = r.Number("b", c.b);
  c.k1 = r.Number("k1", c.k1);
  c.k2 = r.Number("k2", c.k2);
  c.k3 = r.Number("k3", c.k3);
  c.p1 = r.Number("p1", c.p1);
  c.p2 = r.Number("p2", c.p2);
  if (r.Has("width") || r.Has("height")) {
    c.width = r.Integer("width", 1, cib::json_fields::kMaxImageSidePx);
    c.height = r.Integer("height", 1, cib::json_fields::kMaxImageSidePx);
    m->has_camera = true;
  }
}

ExportImage ReadImage(const json& j, const std::string& iw, const json& jb, const std::string& where, bool free_block,
                      double height, cib::adjust::RotationOrder order) {
  using namespace cib::adjust;
  Fields ri(j, iw);
  Fields rb(jb, where);
  ExportImage im;
  im.id = ri.Name("id");
  if (free_block) {
    im.pose = FreePose(DegToRad(ri.Number("omega")), DegToRad(ri.Number("phi")), DegToRad(ri.Number("kappa")),
                       ri.Number("X0"), ri.Number("Y0"), ri.Number("Z0"));
  } else {
    im.pose = CircularPose(DegToRad(rb.Number("omega")), DegToRad(rb.Number("phi")), DegToRad(rb.Number("kappa")),
                           rb.Number("radius", cib::json_fields::Positive()), rb.Number("height", height),
                           DegToRad(ri.Number("alpha")), DegToRad(ri.Number("theta", 0.0)), DegToRad(ri.Number("nu", 0.0)),
                           order);
  }
  return im;
}

ExportPoint ReadPoint(const json& j, const std::string& pw) {
  Fields r(j, pw);
  ExportPoint p;
  p.id = r.Name("id");
  p.xyz_m[0] = r.Number("X");
  p.xyz_m[1] = r.Number("Y");
  p.xyz_m[2] = r.Number("Z");
  const std::vector<double> sigma = r.Has("sigma") ? r.Numbers("sigma", 3) : std::vector<double>{0, 0, 0};
  for (int k = 0; k < 3; ++k) p.sigma_m[k] = sigma[k];
  return p;
}

// Builds the model from a result and an optional project (the project gives camera, heights,
// rotation order and observations; the result's values win where both have them).
ExportModel BuildModel(const std::string& result_json, const cib::adjust::Project* project) {
  using namespace cib::adjust;
  const json doc = cib::json_fields::Parse<InputError>(result_json, "result");
  Fields r(doc, "result");
  if (r.String("format", "") != "cib-result/1") r.Fail("format", "must be \"cib-result/1\"");
  ExportModel m;
  RotationOrder order = RotationOrder::kBlockThenImage;
  std::map<std::string, const BlockSpec*> spec_blocks;
  if (project) {
    m.camera = project->camera;
    m.has_camera = true;
    order = project->rotation_order;
    for (const BlockSpec& b : project->blocks) spec_blocks[b.id] = &b;
    m.observations = project->observations;
  }
  if (r.Has("camera")) ReadResultCamera(r.Object("camera"), &m);
  if (!m.has_camera) throw InputError("--project", "the result has no camera: give the project it was adjusted from");
  if (!(m.camera.c > 0.0)) throw InputError("camera.c", "must be > 0 (got " + cib::json_fields::Describe(m.camera.c) + ")");
  if (!(m.camera.a > 0.0)) throw InputError("camera.a", "must be > 0 (got " + cib::json_fields::Describe(m.camera.a) + ")");
  const json& blocks = r.Array("blocks", true);
  for (size_t bi = 0; bi < blocks.size(); ++bi) {
    const std::string where = Indexed("result.blocks", bi);
    Fields rb(blocks[bi], where);
    const std::string bid = rb.String("id", "");
    const BlockSpec* spec = spec_blocks.count(bid) ? spec_blocks.at(bid) : nullptr;
    const bool free_block = rb.Has("radius") ? false : (spec ? !spec->circular : true);
    const json& images = rb.Array("images", true);
    for (size_t ii = 0; ii < images.size(); ++ii)
      m.images.push_back(ReadImage(images[ii], Indexed(where + ".images", ii), blocks[bi], where, free_block,
                                   spec ? spec->height_m : 0.0, order));
  }
  const json& points = r.Array("points", false);
  for (size_t pi = 0; pi < points.size(); ++pi) m.points.push_back(ReadPoint(points[pi], Indexed("result.points", pi)));
  return m;
}

// COLMAP's cam_from_world rotation of a thesis pose: F R with F = diag(1, -1, -1) (see the top).
Eigen::Matrix3d ColmapRotation(const cib::adjust::Pose<double>& pose) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = pose.cam_from_object.m[i][j];
  return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal() * r;
}

// The COLMAP camera of the model, and a warning when it does not reproduce ours to 0.01 px.
cib::calibrate::OpenCvCamera ColmapCamera(ExportModel* m) {
  const cib::calibrate::OpenCvCamera fit = cib::calibrate::FitOpenCvToOurModel(m->camera);
  if (!(fit.fit_max_px <= 0.01))
    m->warnings.push_back("camera: COLMAP's FULL_OPENCV reproduces the camera only to " +
                          cib::json_fields::Describe(fit.fit_max_px) + " px at worst over the frame" +
                          (m->camera.b != 0.0 ? " (the skew b = " + cib::json_fields::Describe(m->camera.b) +
                                                    " has no counterpart in COLMAP)"
                                              : ""));
  return fit;
}

void WriteColmap(const ExportModel& m, const cib::calibrate::OpenCvCamera& o, const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("--colmap", "cannot create " + dir + ": " + ec.message());
  auto open = [&](const std::string& name) {
    std::ofstream out(fs::path(dir) / name);
    if (!out) throw InputError("--colmap", "cannot write " + (fs::path(dir) / name).string());
    out << std::setprecision(17);
    return out;
  };
  // Ids: COLMAP wants positive integers; images and points are numbered 1.. in result order.
  std::map<std::string, int> image_id, point_id;
  for (size_t i = 0; i < m.images.size(); ++i) image_id[m.images[i].id] = static_cast<int>(i) + 1;
  for (size_t i = 0; i < m.points.size(); ++i) point_id[m.points[i].id] = static_cast<int>(i) + 1;
  // 2D points per image (observations in project order) and the tracks of the 3D points.
  std::map<int, std::vector<std::pair<const cib::adjust::ObservationSpec*, int>>> obs_of_image;
  std::map<int, std::vector<std::pair<int, int>>> track;  // point id -> (image id, POINT2D_IDX)
  for (const auto& o : m.observations) {
    if (!image_id.count(o.image)) continue;
    const int iid = image_id.at(o.image);
    const int pid = point_id.count(o.point) ? point_id.at(o.point) : -1;
    auto& list = obs_of_image[iid];
    if (pid > 0) track[pid].push_back({iid, static_cast<int>(list.size())});
    list.push_back({&o, pid});
  }
  {
    auto out = open("cameras.txt");
    out << "# Camera list with one line of data per camera:\n"
        << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n# Number of cameras: 1\n"
        << "# FULL_OPENCV fitted to the cib camera: " << o.fit_rms_px << " px RMS, " << o.fit_max_px
        << " px at worst over the frame\n";
    out << "1 FULL_OPENCV " << m.camera.width << " " << m.camera.height << " " << o.fx << " " << o.fy << " "
        << o.cx + 0.5 << " " << o.cy + 0.5 << " " << o.k1 << " " << o.k2 << " " << o.p1 << " " << o.p2 << " " << o.k3
        << " " << o.k4 << " " << o.k5 << " " << o.k6 << "\n";
  }
  {
    auto out = open("images.txt");
    out << "# Image list with two lines of data per image:\n"
        << "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
        << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n# Number of images: " << m.images.size() << "\n";
    for (size_t i = 0; i < m.images.size(); ++i) {
      const Eigen::Matrix3d r = ColmapRotation(m.images[i].pose);
      Eigen::Quaterniond q(r);
      q.normalize();
      if (q.w() < 0) q.coeffs() *= -1.0;  // one of the two signs, fixed for reproducible files
      const Eigen::Vector3d c(m.images[i].pose.center[0], m.images[i].pose.center[1], m.images[i].pose.center[2]);
      const Eigen::Vector3d t = -r * c;
      const int iid = static_cast<int>(i) + 1;
      out << iid << " " << q.w() << " " << q.x() << " " << q.y() << " " << q.z() << " " << t.x() << " " << t.y()
          << " " << t.z() << " 1 " << m.images[i].id << "\n";
      bool first = true;
      if (obs_of_image.count(iid))
        for (const auto& [o, pid] : obs_of_image.at(iid)) {
          out << (first ? "" : " ") << o->u_px + 0.5 << " " << o->v_px + 0.5 << " " << pid;
          first = false;
        }
      out << "\n";
    }
  }
  {
    auto out = open("points3D.txt");
    out << "# 3D point list with one line of data per point:\n"
        << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
        << "# Number of points: " << m.points.size() << "\n";
    for (size_t i = 0; i < m.points.size(); ++i) {
      const ExportPoint& p = m.points[i];
      const int pid = static_cast<int>(i) + 1;
      // ERROR: COLMAP's mean reprojection error; here the RMS of the point's sigmas (m) would
      // mislead, so 0 is written; the sigmas go to the PLY.
      out << pid << " " << p.xyz_m[0] << " " << p.xyz_m[1] << " " << p.xyz_m[2] << " 255 255 255 0";
      if (track.count(pid))
        for (const auto& [iid, idx] : track.at(pid)) out << " " << iid << " " << idx;
      out << "\n";
    }
  }
}

void WritePly(const ExportModel& m, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError("--ply", "cannot write " + path);
  out << "ply\nformat ascii 1.0\ncomment cib export: adjusted points, object frame (m), sigma a-posteriori (m)\n"
      << "element vertex " << m.points.size() << "\n"
      << "property double x\nproperty double y\nproperty double z\n"
      << "property double sigma_x\nproperty double sigma_y\nproperty double sigma_z\n"
      << "end_header\n";
  out << std::setprecision(17);
  for (const ExportPoint& p : m.points)
    out << p.xyz_m[0] << " " << p.xyz_m[1] << " " << p.xyz_m[2] << " " << p.sigma_m[0] << " " << p.sigma_m[1] << " "
        << p.sigma_m[2] << "\n";
}

cib::cli::CommandRegistrar reg("export", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("export", "write a cib-result/1 as a COLMAP text model or a PLY of the points");
  auto result = std::make_shared<std::string>();
  auto project = std::make_shared<std::string>();
  auto colmap = std::make_shared<std::string>();
  auto ply = std::make_shared<std::string>();
  cmd->add_option("result", *result, "cib-result/1 JSON file")->required();
  cmd->add_option("--project", *project, "cib-project/1 the result came from (camera, observations)");
  cmd->add_option("--colmap", *colmap, "folder for cameras.txt, images.txt, points3D.txt");
  cmd->add_option("--ply", *ply, "PLY file of the points with their sigmas");
  return [=]() -> int {
    try {
      if (colmap->empty() == ply->empty()) throw InputError("--colmap/--ply", "give exactly one of them");
      std::unique_ptr<cib::adjust::Project> p;
      if (!project->empty()) {
        p = std::make_unique<cib::adjust::Project>(cib::adjust::LoadProject(*project));
      }
      ExportModel m;
      if (!colmap->empty()) {
        m = BuildModel(ReadText(*result, "result"), p.get());
        const cib::calibrate::OpenCvCamera camera = ColmapCamera(&m);
        for (const std::string& w : m.warnings) std::cerr << "cib export: warning: " << w << "\n";
        WriteColmap(m, camera, *colmap);
        std::cout << "wrote " << m.images.size() << " images and " << m.points.size() << " points to " << *colmap
                  << "\n";
      } else {
        // The PLY needs only the points: a result without camera is fine.
        const json doc = cib::json_fields::Parse<InputError>(ReadText(*result, "result"), "result");
        if (!p && !doc.contains("camera")) {
          cib::adjust::Project dummy;
          dummy.camera.c = 1.0;
          dummy.camera.width = dummy.camera.height = 1;
          m = BuildModel(doc.dump(), &dummy);
        } else {
          m = BuildModel(doc.dump(), p.get());
        }
        WritePly(m, *ply);
        std::cout << "wrote " << m.points.size() << " points to " << *ply << "\n";
      }
      return cib::cli::kExitOk;
    } catch (const InputError& e) {
      std::cerr << "cib export: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    } catch (const std::exception& e) {
      std::cerr << "cib export: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
  };
});

}  // namespace
