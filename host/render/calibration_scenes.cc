#include "render/calibration_scenes.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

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

// The reflectance of the printed ChArUco board at board coordinates (x, y) (m): black squares,
// markers (black border, data bits) in the white squares, a white margin of one square around.
class BoardPattern {
 public:
  explicit BoardPattern(const BoardDesign& d) : d_(d), board_(MakeCharucoBoard(d)) {
    marker_of_square_.assign(d.squares_x * d.squares_y, -1);
    const auto& dict = board_->dictionary;
    for (size_t m = 0; m < board_->objPoints.size(); ++m) {
      const cv::Point3f c0 = board_->objPoints[m][0];
      const int sx = static_cast<int>(c0.x / d.square_m), sy = static_cast<int>(c0.y / d.square_m);
      marker_of_square_[sy * d.squares_x + sx] = static_cast<int>(m);
      bits_.push_back(cv::aruco::Dictionary::getBitsFromByteList(dict->bytesList.rowRange(board_->ids[m], board_->ids[m] + 1),
                                                                 dict->markerSize));
    }
    cells_ = dict->markerSize + 2;
  }
  double width() const { return d_.squares_x * d_.square_m; }
  double height() const { return d_.squares_y * d_.square_m; }
  float Reflectance(double x, double y) const {
    const double margin = d_.square_m;
    if (x < -margin || y < -margin || x > width() + margin || y > height() + margin) return -1.0f;
    if (x < 0 || y < 0 || x >= width() || y >= height()) return kWhite;
    const int sx = static_cast<int>(x / d_.square_m), sy = static_cast<int>(y / d_.square_m);
    const int m = marker_of_square_[sy * d_.squares_x + sx];
    if (m < 0) return kBlack;
    const cv::Point3f c0 = board_->objPoints[m][0];
    const double side = d_.marker_m;
    const double mx = (x - c0.x) / side, my = (y - c0.y) / side;  // 0..1 across the marker
    if (mx < 0 || my < 0 || mx >= 1 || my >= 1) return kWhite;
    const int col = static_cast<int>(mx * cells_), row = static_cast<int>(my * cells_);
    if (col == 0 || row == 0 || col == cells_ - 1 || row == cells_ - 1) return kBlack;  // marker border
    return bits_[m].at<unsigned char>(row - 1, col - 1) ? kWhite : kBlack;
  }

 private:
  BoardDesign d_;
  cv::Ptr<cv::aruco::CharucoBoard> board_;
  std::vector<int> marker_of_square_;
  std::vector<cv::Mat> bits_;
  int cells_ = 6;
};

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
// of the frame, aimed at points spread over the board so its corners reach the frame's edges.
std::vector<Pose<double>> BoardViews(const CalibrationPlan& plan, double board_w, double board_h, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const CameraIntrinsics& cam = plan.camera;
  // Distance at which the board's larger side spans ~85 % of the frame's smaller side.
  const double base = cam.c * std::max(board_w, board_h) / (0.85 * std::min(cam.width, cam.height));
  std::vector<Pose<double>> views;
  for (int k = 0; k < plan.images; ++k) {
    const double tilt = plan.max_tilt_deg <= 0 ? 0.0 : plan.max_tilt_deg * (0.5 + 0.5 * ((k % 3) + 1) / 3.0);
    const double az = adjust::DegToRad(137.508 * k);
    const double t = adjust::DegToRad(k == 0 && plan.max_tilt_deg > 0 ? 0.3 * plan.max_tilt_deg : tilt);
    const double dist = base * (1.0 + 0.08 * uni(rng));
    const double aim[3] = {0.5 * board_w + 0.12 * board_w * uni(rng), -0.5 * board_h + 0.12 * board_h * uni(rng), 0};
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

json BoardDesignToJson(const BoardDesign& d) {
  return {{"squares_x", d.squares_x}, {"squares_y", d.squares_y}, {"square", d.square_m}, {"marker", d.marker_m},
          {"dictionary", d.dictionary}};
}

BoardDesign BoardDesignFromJson(const json& j) {
  BoardDesign d;
  if (!j.is_object()) throw SceneError("board", "must be an object");
  d.squares_x = j.value("squares_x", d.squares_x);
  d.squares_y = j.value("squares_y", d.squares_y);
  d.square_m = j.value("square", d.square_m);
  d.marker_m = j.value("marker", d.marker_m);
  d.dictionary = j.value("dictionary", d.dictionary);
  if (d.squares_x < 3 || d.squares_y < 3) throw SceneError("board.squares_x", "a ChArUco board needs at least 3 x 3 squares");
  if (!(d.square_m > 0) || !(d.marker_m > 0) || d.marker_m >= d.square_m)
    throw SceneError("board.marker", "need 0 < marker < square");
  return d;
}

cv::Ptr<cv::aruco::CharucoBoard> MakeCharucoBoard(const BoardDesign& d) {
  return cv::aruco::CharucoBoard::create(d.squares_x, d.squares_y, static_cast<float>(d.square_m),
                                         static_cast<float>(d.marker_m), cv::aruco::getPredefinedDictionary(d.dictionary));
}

void BoardCornerObject(const cv::aruco::CharucoBoard& board, int id, double xyz[3]) {
  const cv::Point3f& p = board.chessboardCorners.at(id);
  xyz[0] = p.x;
  xyz[1] = -p.y;
  xyz[2] = 0.0;
}

std::string BoardCornerId(int id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "B%03d", id);
  return buf;
}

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
      scene.field.targets.push_back(t);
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
  FrameConditions cond;
  cond.noise_grey = plan.noise_grey;
  cond.blur_px = plan.blur_px;

  auto write_frame = [&](int k, const Pose<double>& pose, const cv::Mat& img) {
    const std::string id = ViewId(k);
    const std::string path = (fs::path(dir) / (id + ".png")).string();
    if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": cannot write frame");
    meta["images"].push_back({{"id", id}, {"file", id + ".png"}});
    truth["blocks"][0]["images"].push_back(CameraPoseJson(id, pose));
  };

  if (plan.kind == CalibrationPlan::Kind::kBoard) {
    const BoardPattern pattern(plan.board);
    const auto board = MakeCharucoBoard(plan.board);
    meta["board"] = BoardDesignToJson(plan.board);
    for (size_t i = 0; i < board->chessboardCorners.size(); ++i) {
      double xyz[3];
      BoardCornerObject(*board, static_cast<int>(i), xyz);
      truth["points"].push_back({{"id", BoardCornerId(static_cast<int>(i))}, {"X", xyz[0]}, {"Y", xyz[1]}, {"Z", xyz[2]}});
    }
    FrameRenderer::Patch patch;
    const double w = pattern.width(), h = pattern.height(), margin = plan.board.square_m;
    const double origin[3] = {0.5 * w, -0.5 * h, 0}, e1[3] = {1, 0, 0}, e2[3] = {0, 1, 0}, n[3] = {0, 0, 1};
    for (int k = 0; k < 3; ++k) patch.origin[k] = origin[k], patch.e1[k] = e1[k], patch.e2[k] = e2[k], patch.normal[k] = n[k];
    patch.half_w = 0.5 * w + margin;
    patch.half_h = 0.5 * h + margin;
    const std::vector<Pose<double>> views = BoardViews(plan, w, h, rng);
    for (int k = 0; k < plan.images; ++k) {
      cv::Mat refl(cam.height, cam.width, CV_32F, cv::Scalar(Imaging{}.background));
      PaintPlanarPatch(cam, views[k], patch,
                       [&](double s, double t) { return pattern.Reflectance(0.5 * w + s, 0.5 * h - t); }, refl);
      cond.seed = rng();
      write_frame(k, views[k], FinishFrame(refl, Imaging{}.white_grey, cond));
      for (size_t i = 0; i < board->chessboardCorners.size(); ++i) {
        double xyz[3], u, v;
        BoardCornerObject(*board, static_cast<int>(i), xyz);
        if (!adjust::ProjectToPixel(cam, views[k], xyz, &u, &v)) continue;
        if (u < 0 || v < 0 || u > cam.width - 1 || v > cam.height - 1) continue;
        truth["observations"].push_back({{"image", ViewId(k)}, {"point", BoardCornerId(static_cast<int>(i))}, {"u", u}, {"v", v}});
      }
    }
  } else {
    const Scene scene = CalibrationFieldScene(cam);
    const FrameRenderer renderer(scene);
    std::normal_distribution<double> approx(0.0, 0.02);
    meta["targets"] = json::array();
    for (size_t i = 0; i < scene.field.targets.size(); ++i) {
      const Target& t = scene.field.targets[i];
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
      for (const Target& t : scene.field.targets)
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
              {{"image", ViewId(k)}, {"point", scene.field.targets[t.target].id}, {"u", t.u}, {"v", t.v}});
    }
  }
  meta["noise_grey"] = plan.noise_grey;
  std::ofstream(fs::path(dir) / "calibration.json") << meta.dump(1) << "\n";
  std::ofstream(fs::path(dir) / "truth.json") << truth.dump(1) << "\n";
  return plan.images;
}

}  // namespace cib::render
