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
//   * PINHOLE fx = c, fy = c / a (affinity of eq. 17: y_l = a y), cx' = cx + 0.5, cy' = cy + 0.5.
//     The skew b and the distortion k1..p2 (eq. 20) have no place in PINHOLE: they are left out
//     with a warning (the 2D points written are the observed ones, so COLMAP sees the residual).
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

#include "camera_model.h"
#include "project.h"
#include "commands.h"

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

double Num(const json& j, const std::string& key, const std::string& where, double fallback, bool required) {
  if (j.contains(key) && j.at(key).is_number()) return j.at(key).get<double>();
  if (required) throw InputError(where + "." + key, "missing or not a number");
  return fallback;
}

// Builds the model from a result and an optional project (the project gives camera, heights,
// rotation order and observations; the result's values win where both have them).
ExportModel BuildModel(const std::string& result_json, const cib::adjust::Project* project) {
  using namespace cib::adjust;
  json doc;
  try {
    doc = json::parse(result_json);
  } catch (const json::parse_error& e) {
    throw InputError("result", std::string("not valid JSON: ") + e.what());
  }
  if (doc.value("format", "") != "cib-result/1") throw InputError("result.format", "must be \"cib-result/1\"");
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
  if (doc.contains("camera") && doc["camera"].is_object()) {  // self-calibrated intrinsics
    const json& c = doc["camera"];
    m.camera.c = Num(c, "c", "result.camera", m.camera.c, false);
    m.camera.cx = Num(c, "cx", "result.camera", m.camera.cx, false);
    m.camera.cy = Num(c, "cy", "result.camera", m.camera.cy, false);
    m.camera.k1 = Num(c, "k1", "result.camera", m.camera.k1, false);
    m.camera.k2 = Num(c, "k2", "result.camera", m.camera.k2, false);
    if (c.contains("width") && c.contains("height")) {
      m.camera.width = c["width"].get<int>();
      m.camera.height = c["height"].get<int>();
      m.has_camera = true;
    }
  }
  if (!m.has_camera) throw InputError("--project", "the result has no camera: give the project it was adjusted from");
  if (!(m.camera.c > 0.0)) throw InputError("camera.c", "must be > 0");
  if (!(m.camera.a > 0.0)) throw InputError("camera.a", "must be > 0");
  if (m.camera.b != 0.0 || m.camera.k1 != 0.0 || m.camera.k2 != 0.0 || m.camera.k3 != 0.0 || m.camera.p1 != 0.0 ||
      m.camera.p2 != 0.0)
    m.warnings.push_back("camera: skew b and distortion k1..p2 are not representable in PINHOLE and are left out");

  if (!doc.contains("blocks") || !doc["blocks"].is_array()) throw InputError("result.blocks", "missing");
  for (size_t bi = 0; bi < doc["blocks"].size(); ++bi) {
    const json& jb = doc["blocks"][bi];
    const std::string where = "result.blocks[" + std::to_string(bi) + "]";
    const std::string bid = jb.value("id", "");
    const BlockSpec* spec = spec_blocks.count(bid) ? spec_blocks.at(bid) : nullptr;
    const bool free_block = jb.contains("radius") ? false : (spec ? !spec->circular : true);
    if (!jb.contains("images") || !jb["images"].is_array()) throw InputError(where + ".images", "missing");
    for (size_t ii = 0; ii < jb["images"].size(); ++ii) {
      const json& ji = jb["images"][ii];
      const std::string iw = where + ".images[" + std::to_string(ii) + "]";
      ExportImage im;
      im.id = ji.value("id", "");
      if (im.id.empty()) throw InputError(iw + ".id", "missing");
      if (free_block) {
        im.pose = FreePose(DegToRad(Num(ji, "omega", iw, 0, true)), DegToRad(Num(ji, "phi", iw, 0, true)),
                           DegToRad(Num(ji, "kappa", iw, 0, true)), Num(ji, "X0", iw, 0, true),
                           Num(ji, "Y0", iw, 0, true), Num(ji, "Z0", iw, 0, true));
      } else {
        const double height = Num(jb, "height", where, spec ? spec->height_m : 0.0, false);
        im.pose = CircularPose(DegToRad(Num(jb, "omega", where, 0, true)), DegToRad(Num(jb, "phi", where, 0, true)),
                               DegToRad(Num(jb, "kappa", where, 0, true)), Num(jb, "radius", where, 0, true), height,
                               DegToRad(Num(ji, "alpha", iw, 0, true)), DegToRad(Num(ji, "theta", iw, 0, false)),
                               DegToRad(Num(ji, "nu", iw, 0, false)), order);
      }
      m.images.push_back(im);
    }
  }
  if (doc.contains("points") && doc["points"].is_array()) {
    for (size_t pi = 0; pi < doc["points"].size(); ++pi) {
      const json& jp = doc["points"][pi];
      const std::string pw = "result.points[" + std::to_string(pi) + "]";
      ExportPoint p;
      p.id = jp.value("id", "");
      p.xyz_m[0] = Num(jp, "X", pw, 0, true);
      p.xyz_m[1] = Num(jp, "Y", pw, 0, true);
      p.xyz_m[2] = Num(jp, "Z", pw, 0, true);
      for (int k = 0; k < 3; ++k)
        p.sigma_m[k] = jp.contains("sigma") && jp["sigma"].is_array() && jp["sigma"].size() == 3
                           ? jp["sigma"][k].get<double>()
                           : 0.0;
      m.points.push_back(p);
    }
  }
  return m;
}

// COLMAP's cam_from_world rotation of a thesis pose: F R with F = diag(1, -1, -1) (see the top).
Eigen::Matrix3d ColmapRotation(const cib::adjust::Pose<double>& pose) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = pose.cam_from_object.m[i][j];
  return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal() * r;
}

void WriteColmap(const ExportModel& m, const std::string& dir) {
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
        << "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n# Number of cameras: 1\n";
    out << "1 PINHOLE " << m.camera.width << " " << m.camera.height << " " << m.camera.c << " "
        << m.camera.c / m.camera.a << " " << m.camera.cx + 0.5 << " " << m.camera.cy + 0.5 << "\n";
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
  auto* cmd = app.add_subcommand("export", cib::cli::Summary("export"));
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
        for (const std::string& w : m.warnings) std::cerr << "cib export: warning: " << w << "\n";
        WriteColmap(m, *colmap);
        std::cout << "wrote " << m.images.size() << " images and " << m.points.size() << " points to " << *colmap
                  << "\n";
      } else {
        // The PLY needs only the points: a result without camera is fine.
        json doc = json::parse(ReadText(*result, "result"), nullptr, false);
        if (doc.is_discarded()) throw InputError("result", "not valid JSON");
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
