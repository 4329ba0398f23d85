#include "render/calibration_scenes.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "render/calibration_board.h"
#include "render/coded_marker.h"
#include "render/frame_renderer.h"
#include "render/scene_io.h"
#include "render/target_pattern.h"

namespace cib::render {

using adjust::CameraIntrinsics;
using adjust::Mat3;
using adjust::Pose;
using nlohmann::json;

namespace {

void Normalize(double v[3]) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  for (int k = 0; k < 3; ++k) v[k] /= n;
}
void Cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

json CameraPoseJson(const std::string& id, const Pose<double>& pose) {
  double o, p, k;
  adjust::OpkFromRotation(pose.cam_from_object, &o, &p, &k);
  return {{"id", id}, {"omega", adjust::RadToDeg(o)}, {"phi", adjust::RadToDeg(p)}, {"kappa", adjust::RadToDeg(k)}, {"X0", pose.center[0]}, {"Y0", pose.center[1]}, {"Z0", pose.center[2]}};
}

std::string ViewId(int k) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "V%02d", k);
  return buf;
}

// Views of the board: the camera on a sphere cap around the board normal (tilt up to max_tilt,
// azimuth by the golden angle so that tilts go every way), at a distance where the board fills most
// of the frame, aimed at points spread over the board so its corners reach the frame's edges (a
// board that must be seen whole fills less of it, so that it stays inside).
std::vector<Pose<double>> BoardViews(const CalibrationPlan& plan, const CalibrationBoard& board, std::mt19937_64& rng) {
  const BoardRect printed = board.printed();
  const double fill = board.detectable_in_part() ? 0.85 : 0.62;
  const double board_w = printed.width(), board_h = printed.height();
  const double mid_x = 0.5 * (printed.x0 + printed.x1), mid_y = 0.5 * (printed.y0 + printed.y1);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const CameraIntrinsics& cam = plan.camera;
  // Distance at which the board's larger side spans `fill` of the frame's smaller side.
  const double base = cam.c * std::max(board_w, board_h) / (fill * std::min(cam.width, cam.height));
  std::vector<Pose<double>> views;
  for (int k = 0; k < plan.images; ++k) {
    const double tilt = plan.max_tilt_deg <= 0 ? 0.0 : plan.max_tilt_deg * (0.5 + 0.5 * ((k % 3) + 1) / 3.0);
    const double az = adjust::DegToRad(137.508 * k);
    const double t = adjust::DegToRad(k == 0 && plan.max_tilt_deg > 0 ? 0.3 * plan.max_tilt_deg : tilt);
    const double dist = base * (1.0 + 0.08 * uni(rng));
    const double aim[3] = {mid_x + 0.12 * board_w * uni(rng), -mid_y + 0.12 * board_h * uni(rng), 0};
    const double dir[3] = {std::sin(t) * std::cos(az), std::sin(t) * std::sin(az), std::cos(t)};
    const double center[3] = {aim[0] + dist * dir[0], aim[1] + dist * dir[1], aim[2] + dist * dir[2]};
    const double roll = (plan.rolls ? 90.0 * (k % 4) : 0.0) + 4.0 * uni(rng);
    views.push_back(LookAtPose(center, aim, roll));
  }
  return views;
}

// Views of the field: stations spread across the front (centre, left, right, high, low, ...) at
// ~3.2 m, each photographed with the rolls 0, 90, 180, 270 deg (thesis 5.4: five stations, rolls).
std::vector<Pose<double>> FieldViews(const CalibrationPlan& plan, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const double tilt = std::tan(adjust::DegToRad(std::min(plan.max_tilt_deg, 35.0)));
  const double dist = 3.2;
  const double stations[][2] = {{0, 0}, {-1, 0}, {1, 0}, {0, 1}, {0, -1}, {-0.7, 0.7}, {0.7, -0.7}, {0.7, 0.7}, {-0.7, -0.7}};
  const int n_st = sizeof stations / sizeof stations[0];
  std::vector<Pose<double>> views;
  const int per_station = plan.rolls ? 4 : 1;
  for (int k = 0; k < plan.images; ++k) {
    const int s = (k / per_station) % n_st;
    const double aim[3] = {0.1 * uni(rng), 0.1 * uni(rng), 0.4};
    const double center[3] = {dist * tilt * stations[s][0] + 0.05 * uni(rng), dist * tilt * 0.7 * stations[s][1] + 0.05 * uni(rng),
                              0.4 + dist};
    const double roll = (plan.rolls ? 90.0 * (k % 4) : 0.0) + 3.0 * uni(rng);
    views.push_back(LookAtPose(center, aim, roll));
  }
  return views;
}

}  // namespace

CameraIntrinsics DefaultCalibrationCamera(bool barrel) {
  CameraIntrinsics cam;
  cam.width = 800;
  cam.height = 600;
  cam.c = 880.0;
  cam.cx = 403.7;
  cam.cy = 296.2;
  cam.a = 1.0015;
  cam.b = 0.0012;
  // At the frame corner (r ~ 500 px) the radial correction is ~ +-9 px (barrel: k1 > 0 pushes the
  // observation outward), with k2 and k3 bending the curve by ~ 1.5 and 0.3 px.
  const double s = barrel ? 1.0 : -1.0;
  cam.k1 = s * 7.0e-8;
  cam.k2 = -s * 4.0e-14;
  cam.k3 = s * 2.0e-20;
  cam.p1 = 1.2e-6;
  cam.p2 = -0.8e-6;
  return cam;
}

Pose<double> LookAtPose(const double center[3], const double target[3], double roll_deg) {
  // Camera axes in the object frame: -z along the viewing direction, y up (object Y projected).
  double f[3] = {target[0] - center[0], target[1] - center[1], target[2] - center[2]};
  Normalize(f);
  const double z[3] = {-f[0], -f[1], -f[2]};
  const double up[3] = {0, 1, 0};
  double x[3], y[3];
  Cross(up, z, x);
  Normalize(x);
  Cross(z, x, y);
  const double r = adjust::DegToRad(roll_deg), c = std::cos(r), s = std::sin(r);
  Pose<double> pose;
  for (int k = 0; k < 3; ++k) {
    pose.cam_from_object.m[0][k] = c * x[k] + s * y[k];
    pose.cam_from_object.m[1][k] = -s * x[k] + c * y[k];
    pose.cam_from_object.m[2][k] = z[k];
    pose.center[k] = center[k];
  }
  return pose;
}

Scene CalibrationFieldScene(const CameraIntrinsics& camera) {
  Scene scene;
  scene.name = "calibration-field";
  scene.camera = camera;
  // FrameRenderer wants a block; the field's views are free poses (WriteCalibrationSession).
  scene.blocks.push_back(BlockPlan{});
  scene.blocks.back().id = "F";
  scene.blocks.back().stops = 1;
  // 7 x 5 targets over 2.7 m x 1.9 m, every other one on a post at 0.35 or 0.7 m in front of the wall.
  const std::vector<int>& codes = UsableCodes();
  int n = 0;
  for (int row = 0; row < 5; ++row) {
    for (int col = 0; col < 7; ++col) {
      Target t;
      char buf[16];
      std::snprintf(buf, sizeof buf, "T%02d", n);
      t.id = buf;
      t.kind = TargetKind::kCoded;
      t.code = codes.at(n);
      t.center[0] = -1.35 + 0.45 * col;
      t.center[1] = -0.96 + 0.48 * row;
      t.center[2] = ((row + col) % 2 == 0) ? 0.0 : ((row * 7 + col) % 4 == 1 ? 0.35 : 0.7);
      t.normal[0] = 0, t.normal[1] = 0, t.normal[2] = 1;
      t.diameter_m = 0.05;
      scene.targets.push_back(t);
      ++n;
    }
  }
  scene.imaging.exposure_sigma = 0.0;
  return scene;
}

int WriteCalibrationSession(const CalibrationPlan& plan, const std::string& dir) {
  namespace fs = std::filesystem;
  if (plan.images < 1 || plan.images > 200) throw SceneError("poses", "must be 1..200");
  if (!(plan.noise_grey >= 0)) throw SceneError("noise", "must be >= 0");
  std::mt19937_64 rng(plan.seed);
  fs::create_directories(dir);
  const CameraIntrinsics& cam = plan.camera;

  json meta = {{"format", "cib-calibration/1"},
               {"kind", plan.kind == CalibrationPlan::Kind::kBoard ? "board" : "field"},
               {"camera", {{"width", cam.width}, {"height", cam.height}, {"c", std::round(cam.c / 50.0) * 50.0}}},
               {"images", json::array()}};
  json truth = {{"format", "cib-project/1"},
                {"camera", CameraToJson(cam)},
                {"model", "basic"},
                {"blocks", json::array({{{"id", "F"}, {"type", "free"}, {"images", json::array()}}})},
                {"points", json::array()},
                {"observations", json::array()}};
  CheckImagingEffects(plan.effects, "imaging");
  if (plan.effects.motion_blur_deg > 0)
    throw SceneError("imaging.motion_blur_deg", "a calibration session has no bar: only station sessions take it");
  FrameConditions cond;
  cond.noise_grey = plan.noise_grey;
  cond.blur_px = plan.blur_px;
  cond.effects = plan.effects;

  auto write_frame = [&](int k, const Pose<double>& pose, const cv::Mat& img) {
    const std::string id = ViewId(k);
    const std::string path = (fs::path(dir) / (id + ".png")).string();
    if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": cannot write frame");
    meta["images"].push_back({{"id", id}, {"file", id + ".png"}});
    truth["blocks"][0]["images"].push_back(CameraPoseJson(id, pose));
  };

  if (plan.kind == CalibrationPlan::Kind::kBoard) {
    const std::unique_ptr<CalibrationBoard> board = CalibrationBoardFromJson(plan.board);
    const std::vector<BoardPoint> points = board->Points();
    meta["board"] = board->ToJson();
    for (const BoardPoint& p : points) {
      double xyz[3];
      p.Object(xyz);
      truth["points"].push_back({{"id", p.id}, {"X", xyz[0]}, {"Y", xyz[1]}, {"Z", xyz[2]}});
    }
    FrameRenderer::Patch patch;
    const BoardRect printed = board->printed();
    const double mid_x = 0.5 * (printed.x0 + printed.x1), mid_y = 0.5 * (printed.y0 + printed.y1);
    const double origin[3] = {mid_x, -mid_y, 0}, e1[3] = {1, 0, 0}, e2[3] = {0, 1, 0}, n[3] = {0, 0, 1};
    for (int k = 0; k < 3; ++k) patch.origin[k] = origin[k], patch.e1[k] = e1[k], patch.e2[k] = e2[k], patch.normal[k] = n[k];
    patch.half_w = 0.5 * printed.width() + board->margin();
    patch.half_h = 0.5 * printed.height() + board->margin();
    const std::vector<Pose<double>> views = BoardViews(plan, *board, rng);
    for (int k = 0; k < plan.images; ++k) {
      cv::Mat refl(cam.height, cam.width, CV_32F, cv::Scalar(Imaging{}.background));
      PaintPlanarPatch(cam, views[k], patch,
                       [&](double s, double t) { return board->Reflectance(mid_x + s, mid_y - t); }, refl);
      cond.seed = rng();
      write_frame(k, views[k], FinishFrame(refl, Imaging{}.white_grey, cond));
      for (const BoardPoint& p : points) {
        double xyz[3], u, v;
        p.Object(xyz);
        if (!adjust::ProjectToPixel(cam, views[k], xyz, &u, &v)) continue;
        if (u < 0 || v < 0 || u > cam.width - 1 || v > cam.height - 1) continue;
        truth["observations"].push_back({{"image", ViewId(k)}, {"point", p.id}, {"u", u}, {"v", v}});
      }
    }
  } else {
    const Scene scene = CalibrationFieldScene(cam);
    const FrameRenderer renderer(scene);
    std::normal_distribution<double> approx(0.0, 0.02);
    meta["targets"] = json::array();
    for (size_t i = 0; i < scene.targets.size(); ++i) {
      const Target& t = scene.targets[i];
      truth["points"].push_back({{"id", t.id}, {"X", t.center[0]}, {"Y", t.center[1]}, {"Z", t.center[2]}});
      json jt = {{"point", t.id},
                 {"code", t.code},
                 {"X", t.center[0] + approx(rng)},
                 {"Y", t.center[1] + approx(rng)},
                 {"Z", t.center[2] + approx(rng)}};
      meta["targets"].push_back(jt);
    }
    // Control: the four corner targets of the wall and the central one, surveyed to 0.1 mm.
    meta["control"] = json::array();
    for (const char* id : {"T00", "T06", "T28", "T34", "T16"}) {
      for (const Target& t : scene.targets)
        if (t.id == id)
          meta["control"].push_back(
              {{"point", t.id}, {"X", t.center[0]}, {"Y", t.center[1]}, {"Z", t.center[2]}, {"sigma", 0.0001}});
    }
    const std::vector<Pose<double>> views = FieldViews(plan, rng);
    for (int k = 0; k < plan.images; ++k) {
      cond.seed = rng();
      const RenderedFrame f = renderer.Render(views[k], cond);
      write_frame(k, views[k], f.image);
      for (const TargetTruth& t : f.truth)
        if (t.visible)
          truth["observations"].push_back(
              {{"image", ViewId(k)}, {"point", scene.targets[t.target].id}, {"u", t.u}, {"v", t.v}});
    }
  }
  meta["noise_grey"] = plan.noise_grey;
  std::ofstream(fs::path(dir) / "calibration.json") << meta.dump(1) << "\n";
  std::ofstream(fs::path(dir) / "truth.json") << truth.dump(1) << "\n";
  return plan.images;
}

}  // namespace cib::render
