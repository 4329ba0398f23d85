// `cib export`: the COLMAP text model must reproduce the observations. The test builds a project
// whose observations are the exact projections (thesis convention, camera_model.h) of known points,
// a result with the same values, runs the real `cib export`, reads cameras.txt / images.txt /
// points3D.txt back and projects every point with COLMAP's own conventions (PINHOLE, camera looking
// along +z with v down, quaternion world-to-camera, pixel (0, 0) the top-left corner). A sign error
// in the frame change, the quaternion, the translation or the half-pixel shift moves them by far more
// than the 1e-6 px asserted here.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "camera_model.h"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;
using namespace cib::adjust;

struct Fixture {
  fs::path dir;
  json project, result;
  int n_obs = 0;
};

// Two circular blocks (II turned 180 degrees and 0.1 m higher) and a free image; points on a
// cylinder of 3 m radius around the axis.
Fixture MakeFixture(const std::string& name) {
  Fixture f;
  f.dir = fs::temp_directory_path() / ("cib_export_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(f.dir);
  fs::create_directories(f.dir);
  CameraIntrinsics cam;
  cam.width = 1280;
  cam.height = 1024;
  cam.c = 1400.0;
  cam.cx = 639.5;
  cam.cy = 511.5;
  cam.a = 1.002;  // affinity: fy = c / a
  // The default scene's lens (render/default_scene.cc): COLMAP's FULL_OPENCV must carry it.
  cam.k1 = -2.5e-8, cam.k2 = 1.0e-14, cam.p1 = 1.0e-7, cam.p2 = -0.8e-7;
  f.project = {{"format", "cib-project/1"},
               {"camera", {{"width", cam.width}, {"height", cam.height}, {"c", cam.c}, {"cx", cam.cx},
                           {"cy", cam.cy}, {"a", cam.a}, {"k1", cam.k1}, {"k2", cam.k2}, {"p1", cam.p1},
                           {"p2", cam.p2}}},
               {"model", "tilt-roll"}};
  std::vector<std::array<double, 3>> pts;
  for (int k = 0; k < 60; ++k) {
    const double ang = 2.0 * kPi * k / 60.0;
    pts.push_back({3.0 * std::cos(ang), -0.8 + 0.03 * (k % 50), -3.0 * std::sin(ang)});
  }
  f.project["points"] = json::array();
  f.result["points"] = json::array();
  for (size_t k = 0; k < pts.size(); ++k) {
    const std::string id = "P" + std::to_string(k);
    f.project["points"].push_back({{"id", id}, {"X", pts[k][0]}, {"Y", pts[k][1]}, {"Z", pts[k][2]}});
    f.result["points"].push_back(
        {{"id", id}, {"X", pts[k][0]}, {"Y", pts[k][1]}, {"Z", pts[k][2]}, {"sigma", {0.001, 0.002, 0.003 + k * 1e-5}}});
  }
  f.project["blocks"] = json::array();
  f.result["blocks"] = json::array();
  f.project["observations"] = json::array();
  f.result["observations"] = json::array();
  auto observe = [&](const std::string& image, const Pose<double>& pose) {
    for (size_t k = 0; k < pts.size(); ++k) {
      double u, v;
      if (!ProjectToPixel(cam, pose, pts[k].data(), &u, &v)) continue;
      if (u < 0 || v < 0 || u > cam.width - 1 || v > cam.height - 1) continue;
      f.project["observations"].push_back({{"image", image}, {"point", "P" + std::to_string(k)}, {"u", u}, {"v", v}});
      // The exact projection: our residual is 0.
      f.result["observations"].push_back({{"image", image}, {"point", "P" + std::to_string(k)}, {"vx", 0.0}, {"vy", 0.0}});
      ++f.n_obs;
    }
  };
  struct B {
    const char* id;
    double omega, phi, kappa, radius, height;
  };
  for (const B& b : {B{"I", 0.3, 1.1, -0.4, 0.5, 0.0}, B{"II", -0.2, 180.7, 0.5, 0.49, 0.1}}) {
    json pb = {{"id", b.id}, {"type", "circular"}, {"omega", b.omega}, {"phi", b.phi}, {"kappa", b.kappa},
               {"radius", b.radius}, {"height", b.height}, {"images", json::array()}};
    json rb = {{"id", b.id}, {"omega", b.omega}, {"phi", b.phi}, {"kappa", b.kappa}, {"radius", b.radius},
               {"images", json::array()}};
    if (std::string(b.id) == "II") rb["height"] = b.height;  // block I: height from the project
    for (int i = 0; i < 12; ++i) {
      const std::string iid = std::string(b.id) + "-" + std::to_string(i);
      const double alpha = 30.0 * i + 0.01 * i, theta = 0.05 * (i % 3), nu = -0.04 * (i % 4);
      pb["images"].push_back({{"id", iid}, {"alpha", alpha}});
      rb["images"].push_back({{"id", iid}, {"alpha", alpha}, {"theta", theta}, {"nu", nu}});
      observe(iid, CircularPose(DegToRad(b.omega), DegToRad(b.phi), DegToRad(b.kappa), b.radius, b.height,
                                DegToRad(alpha), DegToRad(theta), DegToRad(nu)));
    }
    f.project["blocks"].push_back(pb);
    f.result["blocks"].push_back(rb);
  }
  json fi = {{"id", "L"}, {"omega", 3.0}, {"phi", -20.0}, {"kappa", -7.0}, {"X0", 0.3}, {"Y0", 0.1}, {"Z0", 0.2}};
  f.project["blocks"].push_back({{"id", "F"}, {"type", "free"}, {"images", {fi}}});
  f.result["blocks"].push_back({{"id", "F"}, {"images", {fi}}});
  observe("L", FreePose(DegToRad(3.0), DegToRad(-20.0), DegToRad(-7.0), 0.3, 0.1, 0.2));
  f.result["format"] = "cib-result/1";
  std::ofstream(f.dir / "project.json") << f.project.dump(1);
  std::ofstream(f.dir / "result.json") << f.result.dump(1);
  return f;
}

int RunCib(const std::string& args) {
  const std::string cmd = std::string(CIB_CLI_PATH) + " " + args + " > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::vector<std::string> DataLines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  std::string l;
  while (std::getline(in, l))
    if (l.empty() || l[0] != '#') lines.push_back(l);
  return lines;
}

TEST(Export, ColmapModelReprojectsObservations) {
  Fixture f = MakeFixture("colmap");
  ASSERT_GT(f.n_obs, 100);
  const fs::path out = f.dir / "colmap";
  ASSERT_EQ(RunCib("export " + (f.dir / "result.json").string() + " --project " + (f.dir / "project.json").string() +
                   " --colmap " + out.string()),
            0);
  // cameras.txt: one FULL_OPENCV camera (fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6).
  const auto cams = DataLines(out / "cameras.txt");
  ASSERT_EQ(cams.size(), 1u);
  std::istringstream cs(cams[0]);
  int cam_id, w, h;
  std::string model;
  double fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6;
  cs >> cam_id >> model >> w >> h >> fx >> fy >> cx >> cy >> k1 >> k2 >> p1 >> p2 >> k3 >> k4 >> k5 >> k6;
  ASSERT_TRUE(cs) << cams[0];
  EXPECT_EQ(model, "FULL_OPENCV");
  EXPECT_EQ(w, 1280);
  EXPECT_EQ(h, 1024);
  // COLMAP's FULL_OPENCV projection (colmap/sensor/models.h), written out here independently.
  auto project = [&](const Eigen::Vector3d& pc, double* u, double* v) {
    const double x = pc.x() / pc.z(), y = pc.y() / pc.z(), r2 = x * x + y * y;
    const double radial = (1 + r2 * (k1 + r2 * (k2 + r2 * k3))) / (1 + r2 * (k4 + r2 * (k5 + r2 * k6)));
    *u = fx * (x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x)) + cx;
    *v = fy * (y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y) + cy;
  };
  // points3D.txt
  std::map<int, Eigen::Vector3d> points;
  std::map<int, std::vector<std::pair<int, int>>> tracks;
  for (const std::string& l : DataLines(out / "points3D.txt")) {
    std::istringstream ps(l);
    int id, r, g, b;
    double x, y, z, err;
    ps >> id >> x >> y >> z >> r >> g >> b >> err;
    points[id] = Eigen::Vector3d(x, y, z);
    int iid, idx;
    while (ps >> iid >> idx) tracks[id].push_back({iid, idx});
  }
  EXPECT_EQ(points.size(), 60u);
  // images.txt: pose line then the 2D points; project each 2D point's 3D point the COLMAP way.
  const auto imgs = DataLines(out / "images.txt");
  ASSERT_EQ(imgs.size(), 2u * 25u);
  int n_checked = 0;
  double max_err = 0.0;
  std::map<int, std::vector<Eigen::Vector3d>> points2d;  // image id -> (x, y, point id)
  for (size_t k = 0; k < imgs.size(); k += 2) {
    std::istringstream is(imgs[k]);
    int iid, cid;
    double qw, qx, qy, qz, tx, ty, tz;
    std::string name;
    is >> iid >> qw >> qx >> qy >> qz >> tx >> ty >> tz >> cid >> name;
    EXPECT_EQ(cid, 1);
    EXPECT_NEAR(qw * qw + qx * qx + qy * qy + qz * qz, 1.0, 1e-12);
    const Eigen::Matrix3d r = Eigen::Quaterniond(qw, qx, qy, qz).toRotationMatrix();
    const Eigen::Vector3d t(tx, ty, tz);
    std::istringstream p2(imgs[k + 1]);
    double u, v;
    int pid;
    while (p2 >> u >> v >> pid) {
      points2d[iid].push_back(Eigen::Vector3d(u, v, pid));
      ASSERT_TRUE(points.count(pid)) << "2D point refers to unknown 3D point " << pid;
      const Eigen::Vector3d pc = r * points.at(pid) + t;
      ASSERT_GT(pc.z(), 0.0) << "COLMAP camera looks along +z";
      double up, vp;
      project(pc, &up, &vp);
      max_err = std::max({max_err, std::abs(up - u), std::abs(vp - v)});
      ++n_checked;
    }
  }
  EXPECT_EQ(n_checked, f.n_obs);
  // The fit of FULL_OPENCV to our lens model is exact to a few thousandths of a pixel (the frame's
  // corners); a PINHOLE camera that drops the distortion is off by pixels there.
  EXPECT_LT(max_err, 0.01) << "max reprojection error (px)";
  std::printf("COLMAP reprojection: max error %.3g px over %d observations\n", max_err, n_checked);
  // Tracks point at the 2D points that name the same 3D point.
  for (const auto& [pid, tr] : tracks)
    for (const auto& [iid, idx] : tr) {
      ASSERT_LT(idx, static_cast<int>(points2d[iid].size()));
      EXPECT_EQ(static_cast<int>(points2d[iid][idx].z()), pid);
    }
  fs::remove_all(f.dir);
}

// The real COLMAP library (PyPI pycolmap, in the tree's .venv: tools/setup-debian.sh) reads the
// model and reprojects every observation within 0.05 px of our residual (0 here: the observations
// are exact projections); the pose priors it is given are the adjusted projection centres.
TEST(Export, PycolmapReadsTheModelAndItsPosePriors) {
  const std::string python = std::string(CIB_SOURCE_DIR) + "/.venv/bin/python";
  if (std::system((python + " -c 'import pycolmap' > /dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << "pycolmap is not in " << python << " (tools/setup-debian.sh installs tools/requirements.txt)";
  Fixture f = MakeFixture("pycolmap");
  const fs::path out = f.dir / "colmap";
  ASSERT_EQ(RunCib("export " + (f.dir / "result.json").string() + " --project " + (f.dir / "project.json").string() +
                   " --colmap " + out.string()),
            0);
  const std::string scripts = std::string(CIB_SOURCE_DIR) + "/tools/scripts/";
  const std::string check = python + " " + scripts + "colmap_check.py " + out.string() + " " +
                            (f.dir / "result.json").string() + " --max-diff 0.05 --json > " + (f.dir / "check.json").string();
  EXPECT_EQ(std::system(check.c_str()), 0);
  const json c = json::parse(std::ifstream(f.dir / "check.json"));
  EXPECT_EQ(c["model"], "FULL_OPENCV");
  EXPECT_EQ(c["observations"].get<int>(), f.n_obs);
  EXPECT_LT(c["colmap_max_px"].get<double>(), 0.05);
  const fs::path db = f.dir / "database.db";
  ASSERT_EQ(std::system((python + " " + scripts + "colmap_database.py " + out.string() + " " + db.string() + " > /dev/null").c_str()), 0);
  // Read back: one CARTESIAN prior per image, at the image's projection centre.
  const std::string read = python + " -c \"import pycolmap, numpy; d = pycolmap.Database.open('" + db.string() +
                           "'); r = pycolmap.Reconstruction('" + out.string() + "'); p = d.read_all_pose_priors(); "
                           "c = {im.data_id.id: im.projection_center() for im in r.images.values()}; "
                           "print(len(p), max(float(numpy.linalg.norm(q.position - c[q.corr_data_id.id])) for q in p))\" > " +
                           (f.dir / "priors.txt").string();
  ASSERT_EQ(std::system(read.c_str()), 0);
  int n = 0;
  double worst = 1;
  std::ifstream(f.dir / "priors.txt") >> n >> worst;
  EXPECT_EQ(n, 25);
  EXPECT_LT(worst, 1e-9) << "pose prior far from the projection centre (m)";
  fs::remove_all(f.dir);
}

TEST(Export, PlyHasPointsAndSigmas) {
  Fixture f = MakeFixture("ply");
  const fs::path ply = f.dir / "points.ply";
  ASSERT_EQ(RunCib("export " + (f.dir / "result.json").string() + " --ply " + ply.string()), 0);
  std::ifstream in(ply);
  std::string line;
  int n_vertex = -1;
  std::vector<std::string> props;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    std::string a, b, c;
    ls >> a >> b >> c;
    if (a == "element" && b == "vertex") n_vertex = std::stoi(c);
    if (a == "property") props.push_back(c);
  }
  EXPECT_EQ(n_vertex, 60);
  EXPECT_EQ(props, (std::vector<std::string>{"x", "y", "z", "sigma_x", "sigma_y", "sigma_z"}));
  int n = 0;
  double x, y, z, sx, sy, sz;
  while (in >> x >> y >> z >> sx >> sy >> sz) {
    const json& p = f.result["points"][n];
    EXPECT_DOUBLE_EQ(x, p["X"].get<double>());
    EXPECT_DOUBLE_EQ(sz, p["sigma"][2].get<double>());
    ++n;
  }
  EXPECT_EQ(n, 60);
  fs::remove_all(f.dir);
}

TEST(Export, RefusesBadInvocations) {
  Fixture f = MakeFixture("bad");
  // A COLMAP model needs the camera: the result alone does not have it.
  EXPECT_EQ(RunCib("export " + (f.dir / "result.json").string() + " --colmap " + (f.dir / "c").string()), 2);
  // Exactly one output.
  EXPECT_EQ(RunCib("export " + (f.dir / "result.json").string()), 2);
  std::ofstream(f.dir / "bad.json") << "{\"format\": \"cib-project/1\"}";
  EXPECT_EQ(RunCib("export " + (f.dir / "bad.json").string() + " --ply " + (f.dir / "p.ply").string()), 2);
  fs::remove_all(f.dir);
}

}  // namespace
