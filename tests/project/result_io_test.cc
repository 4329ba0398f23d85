// cib-result/1 in memory and as text: a round trip keeps every field, errors name the field, and the
// warm start takes a result's values by id.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "project/result.h"

namespace cib::project {
namespace {

Result Sample() {
  Result r;
  r.converged = true;
  r.iterations = 7;
  r.sigma0 = 0.231;
  r.redundancy = 11873;
  r.model = BlockModel::kTiltRoll;
  BlockResult b;
  b.id = "I";
  b.omega_deg = 0.0012, b.phi_deg = -0.004, b.kappa_deg = 0.0008, b.radius_m = 0.4993, b.height_m = 0.01;
  b.sigma_omega_deg = 0.0031, b.sigma_phi_deg = 0.0035, b.sigma_kappa_deg = 0.0027, b.sigma_radius_m = 0.00011;
  b.sigma_height_m = 0.0002;
  b.correlation = {{"omega", "phi", "kappa", "radius", "height"}, {{1, 0.1, 0, 0, 0}, {0.1, 1, 0, 0, 0}, {0, 0, 1, 0, 0},
                                                                   {0, 0, 0, 1, 0.5}, {0, 0, 0, 0.5, 1}}};
  b.mean_correlation[2][4] = 0.37;
  ImageResult im;
  im.id = "I-01";
  im.alpha_deg = 12.0031, im.sigma_alpha_deg = 0.0008, im.theta_deg = 0.01, im.nu_deg = -0.02;
  im.sigma_theta_deg = 0.001, im.sigma_nu_deg = 0.002;
  b.images.push_back(im);
  r.blocks.push_back(b);
  BlockResult f;
  f.id = "F";
  f.circular = false;
  ImageResult fi;
  fi.id = "L";
  fi.omega_deg = 3, fi.phi_deg = 90, fi.kappa_deg = -7, fi.x0_m = 30, fi.y0_m = -30, fi.z0_m = 475;
  fi.sigma_phi_deg = 0.01, fi.sigma_x0_m = 0.1, fi.sigma_y0_m = 0.2, fi.sigma_z0_m = 0.3;
  fi.sigma_rotation_deg = {0.01, 0.02, 0.03};
  fi.gimbal_lock = true;  // omega and kappa without sigma
  f.images.push_back(fi);
  r.blocks.push_back(f);
  CameraResult cam;
  cam.camera.c = 1400.5, cam.camera.k1 = 1e-8;
  cam.estimated = {"c", "k1"};
  cam.sigma = {0.3, std::nullopt};
  r.camera = cam;
  r.points.push_back({"P17", {3.1, 0.4, -6.0}, {0.0011, 0.0004, 0.0019}});
  ObservationResult o;
  o.image = "I-01", o.point = "P17";
  o.v_px = std::array<double, 2>{0.12, -0.05};
  o.r = std::array<double, 2>{0.83, 0.79};
  o.w = std::array<double, 2>{0.71, -0.30};
  o.controllability = std::array<double, 2>{4.5, 4.6};
  o.sensitivity = std::array<double, 2>{1.9, 2.1};
  r.observations.push_back(o);
  ObservationResult rejected;
  rejected.image = "L", rejected.point = "P17", rejected.rejected = true, rejected.reason = "total_reflection";
  r.observations.push_back(rejected);
  r.interface = {{"type", "plane"}, {"offset", -1.0}};
  r.warnings = {"camera: c and k1 are highly correlated (rho = 0.95)"};
  r.seconds = 0.012;
  return r;
}

TEST(ResultIo, RoundTripKeepsEveryField) {
  const Result r = Sample();
  const nlohmann::json doc = ResultDocument(r);
  EXPECT_EQ(doc["format"], "cib-result/1");
  EXPECT_TRUE(doc["blocks"][1]["images"][0]["sigma"]["omega"].is_null());
  EXPECT_TRUE(doc["camera"]["sigma"]["k1"].is_null());
  EXPECT_TRUE(doc["observations"][1]["vx"].is_null());
  EXPECT_EQ(doc["observations"][1]["reason"], "total_reflection");
  EXPECT_FALSE(doc.contains("housing"));
  const Result back = ParseResult(doc.dump());
  EXPECT_EQ(ResultDocument(back), doc);
  EXPECT_DOUBLE_EQ(*back.blocks[0].sigma_height_m, 0.0002);
  EXPECT_DOUBLE_EQ(back.blocks[0].mean_correlation[2][4], 0.37);
  EXPECT_FALSE(back.observations[1].v_px.has_value());
}

TEST(ResultIo, ErrorsNameTheField) {
  nlohmann::json doc = ResultDocument(Sample());
  doc["blocks"][0]["images"][0]["alpha"] = "twelve";
  try {
    ParseResult(doc.dump(), "--warm-start");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "--warm-start.blocks[0].images[0].alpha") << e.what();
  }
  try {
    ParseResult(R"({"format": "cib-project/1"})", "--warm-start");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "--warm-start.format");
  }
  EXPECT_THROW(ParseResult("[1, 2", "r"), InputError);
}

TEST(ResultIo, WarmStartTakesValuesById) {
  Project p;
  BlockSpec b;
  b.id = "I";
  b.radius_m = 0.5;
  ImageSpec im;
  im.id = "I-01";
  b.images.push_back(im);
  p.blocks.push_back(b);
  PointSpec pt;
  pt.id = "P17";
  p.points.push_back(pt);
  PointSpec control;
  control.id = "C1", control.has_xyz = true, control.control = true;
  p.points.push_back(control);
  Result r = Sample();
  r.points.push_back({"C1", {9, 9, 9}, {0, 0, 0}});
  ApplyWarmStart(r, &p);
  EXPECT_DOUBLE_EQ(p.blocks[0].radius_m, 0.4993);
  EXPECT_DOUBLE_EQ(p.blocks[0].height_m, 0.01);
  EXPECT_DOUBLE_EQ(p.blocks[0].images[0].alpha_deg, 12.0031);
  EXPECT_DOUBLE_EQ(p.blocks[0].images[0].nu_deg, -0.02);
  EXPECT_TRUE(p.points[0].has_xyz);
  EXPECT_DOUBLE_EQ(p.points[0].xyz_m[2], -6.0);
  EXPECT_DOUBLE_EQ(p.points[1].xyz_m[0], 0.0);  // a control point keeps its given coordinates
}

}  // namespace
}  // namespace cib::project
