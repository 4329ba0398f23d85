// Initial values of water points without coordinates (host/adjust/refraction/refracted_intersection.h,
// used by the engine's intersection in problem_builder.cc): the rays are refracted at the surface
// before they are intersected. A tank (flat surface, circular block) and Okamoto's stereopair (wave
// surface) with their check points given without coordinates: the refracted intersection is far
// closer to the truth than the straight one (which lands near the apparent depth), and the
// adjustment (from the true orientations) converges to the same solution as the project with its
// given coordinates and perturbed orientations. Bad rays refuse the
// project with a message naming the point.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "adjustment.h"
#include "okamoto_engine.h"
#include "refracted_intersection.h"
#include "snell.h"
#include "tank_engine.h"

namespace cib::adjust::refraction {
namespace {

// The project with the coordinates of every non-control point (no "sigma") removed.
nlohmann::json WithoutCheckPointCoordinates(nlohmann::json doc) {
  for (nlohmann::json& pt : doc["points"])
    if (!pt.contains("sigma")) pt.erase("X"), pt.erase("Y"), pt.erase("Z");
  return doc;
}

// Mean distance of the initial values of the points without coordinates from the truth, and the
// mean error along `up` (signed: > 0 means too high).
struct InitialError {
  double mean_distance = 0.0, mean_up = 0.0;
  int points = 0;
};
template <typename Truth>
InitialError ErrorOfInitialValues(const Adjustment& adj, const Truth& truth, const Eigen::Vector3d& up) {
  InitialError e;
  const Project& p = adj.project();
  for (size_t k = 0; k < p.points.size(); ++k) {
    if (p.points[k].has_xyz) continue;
    const double* x = adj.point_params(static_cast<int>(k));
    const Eigen::Vector3d d = Eigen::Vector3d(x[0], x[1], x[2]) - truth(k);
    e.mean_distance += d.norm();
    e.mean_up += d.dot(up);
    ++e.points;
  }
  e.mean_distance /= e.points;
  e.mean_up /= e.points;
  return e;
}

double MaxPointDifference(const Adjustment& a, const Adjustment& b) {
  double worst = 0.0;
  for (size_t k = 0; k < a.project().points.size(); ++k)
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(a.point_params(static_cast<int>(k))[c] - b.point_params(static_cast<int>(k))[c]));
  return worst;
}

TEST(RefractIntoWater, PlaneRayContinuesAsTheTracedRay) {
  InterfaceModel m;
  m.type = InterfaceType::kPlane;
  m.plane.normal = Eigen::Vector3d(0, 1, 0);
  m.plane.offset_m = -0.8;
  m.plane.n = 1.333;
  const Eigen::Vector3d c(0.3, 0.1, -0.2), d = Eigen::Vector3d(0.7, -0.5, 0.2).normalized();
  Eigen::Vector3d o = c, t = d, p, s;
  ASSERT_EQ(RefractIntoWater(m, "I", &o, &t), WaterRayStatus::kOk);
  ASSERT_TRUE(TraceThroughPlane(c, d, m.plane, 0.6, &p, &s));
  EXPECT_LT((o - s).norm(), 1e-12);
  EXPECT_NEAR(t.norm(), 1.0, 1e-14);
  EXPECT_LT((p - s).normalized().cross(t).norm(), 1e-12);  // the traced point lies on the water ray
  EXPECT_NEAR(HeightAboveSurface(m, "I", p), -0.6, 1e-12);
  // Upwards: misses; camera under the surface; n < 1 (refused by the project reader, possible for a
  // model built in code) and a grazing ray: total reflection.
  o = c, t = -d;
  EXPECT_EQ(RefractIntoWater(m, "I", &o, &t), WaterRayStatus::kMissesSurface);
  EXPECT_EQ(o, c);  // untouched
  o = Eigen::Vector3d(0, -1, 0), t = d;
  EXPECT_EQ(RefractIntoWater(m, "I", &o, &t), WaterRayStatus::kCameraNotInAir);
  m.plane.n = 0.7;
  o = c, t = Eigen::Vector3d(1, -0.2, 0).normalized();
  EXPECT_EQ(RefractIntoWater(m, "I", &o, &t), WaterRayStatus::kTotalReflection);
}

TEST(RefractedIntersection, TankCheckPointsWithoutCoordinates) {
  const TankScenario sc = MakeTankScenario(3, 0.2);
  const nlohmann::json given = nlohmann::json::parse(TankProjectJson(sc, true));
  // The orientations start at the truth, so the intersection's error is the ray model's alone (a
  // bar of 0.5 m sees a target 2-3 m away under 10-20 deg: 0.5 deg of pose error moves the
  // intersection by decimetres along the ray).
  nlohmann::json bare = WithoutCheckPointCoordinates(given);
  nlohmann::json& block = bare["blocks"][0];
  block["omega"] = RadToDeg(sc.block_true[0]), block["phi"] = RadToDeg(sc.block_true[1]);
  block["kappa"] = RadToDeg(sc.block_true[2]), block["radius"] = sc.block_true[3];
  for (size_t i = 0; i < block["images"].size(); ++i) block["images"][i]["alpha"] = RadToDeg(sc.alpha_true_rad[i]);
  nlohmann::json straight_doc = bare;
  straight_doc["interface"] = nullptr;  // what the engine did before: straight rays
  auto truth = [&](size_t k) { return Eigen::Vector3d(sc.targets[k].xyz_m[0], sc.targets[k].xyz_m[1], sc.targets[k].xyz_m[2]); };
  const Eigen::Vector3d up = sc.surface.normal;

  Adjustment refracted(ParseProject(bare.dump()));
  const Adjustment straight(ParseProject(straight_doc.dump()));
  const InitialError er = ErrorOfInitialValues(refracted, truth, up);
  const InitialError es = ErrorOfInitialValues(straight, truth, up);
  ASSERT_GT(er.points, 150);
  std::printf("tank: %d points, initial error refracted %.4f m (up %+.4f), straight %.4f m (up %+.4f)\n", er.points,
              er.mean_distance, er.mean_up, es.mean_distance, es.mean_up);
  // The straight rays meet near the apparent depth: depth (1 - 1/n) too high, 5-23 cm here.
  EXPECT_GT(es.mean_up, 0.08);
  EXPECT_LT(er.mean_distance, 0.05 * es.mean_distance) << er.mean_distance << " vs " << es.mean_distance;
  EXPECT_LT(std::abs(er.mean_up), 0.05 * es.mean_up);
  for (size_t o = 0; o < refracted.project().observations.size(); ++o)
    EXPECT_EQ(refracted.refraction_status(static_cast<int>(o)), RefractionStatus::kOk);

  const SolveReport rb = refracted.Solve();
  ASSERT_TRUE(rb.converged) << rb.message;
  Adjustment from_given(ParseProject(given.dump()));
  const SolveReport rg = from_given.Solve();
  ASSERT_TRUE(rg.converged) << rg.message;
  EXPECT_LT(MaxPointDifference(refracted, from_given), 1e-6);
  EXPECT_NEAR(refracted.statistics().sigma0, from_given.statistics().sigma0, 1e-6);
}

TEST(RefractedIntersection, OkamotoWaveCheckPointsWithoutCoordinates) {
  for (const bool simultaneous : {true, false}) {
    OkamotoOptions o;
    o.simultaneous = simultaneous;
    const OkamotoScenario sc = MakeOkamotoScenario(o);
    const nlohmann::json given = nlohmann::json::parse(OkamotoProjectJson(sc));
    nlohmann::json bare = WithoutCheckPointCoordinates(given);  // orientations at the truth (as above)
    for (size_t i = 0; i < sc.images.size(); ++i) {
      nlohmann::json& im = bare["blocks"][0]["images"][i];
      const OkamotoImageTruth& t = sc.images[i];
      im["omega"] = t.omega_deg, im["phi"] = t.phi_deg, im["kappa"] = t.kappa_deg;
      im["X0"] = t.x0_m, im["Y0"] = t.y0_m, im["Z0"] = t.z0_m;
    }
    nlohmann::json straight_doc = bare;
    straight_doc["interface"] = nullptr;
    auto truth = [&](size_t k) { return Eigen::Vector3d(sc.points[k].xyz_m[0], sc.points[k].xyz_m[1], sc.points[k].xyz_m[2]); };
    const Eigen::Vector3d up(0, 0, 1);
    AdjustOptions opts;
    opts.staged_fallback = false;
    Adjustment refracted(ParseProject(bare.dump()), opts);
    const Adjustment straight(ParseProject(straight_doc.dump()), opts);
    const InitialError er = ErrorOfInitialValues(refracted, truth, up);
    const InitialError es = ErrorOfInitialValues(straight, truth, up);
    ASSERT_GT(er.points, 200);
    std::printf("okamoto %s: %d points, initial error refracted %.3f m (up %+.3f), straight %.3f m (up %+.3f)\n",
                simultaneous ? "simultaneous" : "non-simultaneous", er.points, er.mean_distance, er.mean_up,
                es.mean_distance, es.mean_up);
    // 10 m deep: the apparent depth is 10 / 1.333, the straight rays meet about 2.5 m too high.
    EXPECT_GT(es.mean_up, 2.0);
    // Non-simultaneous: the right image's rays are traced through the left image's waves (the initial
    // values of its per-image coefficients), so its initial points are less good.
    EXPECT_LT(er.mean_distance, (simultaneous ? 0.05 : 0.2) * es.mean_distance) << er.mean_distance << " vs " << es.mean_distance;

    const SolveReport rb = refracted.Solve();
    ASSERT_TRUE(rb.converged) << rb.message;
    Adjustment from_given(ParseProject(given.dump()), opts);
    const SolveReport rg = from_given.Solve();
    ASSERT_TRUE(rg.converged) << rg.message;
    EXPECT_LT(MaxPointDifference(refracted, from_given), 1e-5) << "simultaneous " << simultaneous;
  }
}

// The project is refused with a one-line message naming the point and the image.
void ExpectRefused(const nlohmann::json& doc, const std::string& phrase) {
  try {
    Adjustment adj(ParseProject(doc.dump()));
    FAIL() << "accepted; expected: " << phrase;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(phrase), std::string::npos) << what;
    EXPECT_NE(what.find("point \""), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(RefractedIntersection, RaysThatCannotEnterTheWaterAreRefusedNamingThePoint) {
  const TankScenario sc = MakeTankScenario(3, 0.2);
  const nlohmann::json bare = WithoutCheckPointCoordinates(nlohmann::json::parse(TankProjectJson(sc, true)));
  nlohmann::json doc = bare;
  doc["interface"]["offset"] = 5.0;  // the surface above the station
  ExpectRefused(doc, "not above the water surface");
  doc = bare;
  doc["interface"]["normal"] = {1.0, 0.0, 0.0};  // a vertical wall X = -10 m: rays looking +X miss it
  doc["interface"]["offset"] = -10.0;
  ExpectRefused(doc, "misses the water surface");
}

}  // namespace
}  // namespace cib::adjust::refraction
