// Issue 16 end to end, on the firmware emulator with a realistic drive (a worm periodic error of
// 3' and 1' in two harmonics, a ratio error of 5e-5, backlash): two sessions are learned from, a
// third session applies the learned model (corrected stop targets, alpha from the model, alpha
// priors with the learned sigma). Checked against the emulator's own truth and against what
// `cib simulate heikkinen --alpha-prior` predicts:
//
//  * the learned periodic error and ratio scale are within 3 sigma of the plant's truth;
//  * before learning, alpha misses its nominal angle by many times the adjustment's own sigma of
//    alpha; with the model, the RMS of (adjusted alpha - nominal) is at most 1.5 x that sigma;
//  * the points of the third session are more precise with the priors than without by the ratio
//    the simulation predicts for the learned sigma (within 20 %);
//  * a session whose belt slipped (steps lost, detected by the firmware's lost-steps check) is
//    refused as learning input with its reason.
//
// Sessions are 2 x 32 stops (11.25 deg: 2.8125 worm turns, so the stops see 16 phases of the worm)
// on the 1:90 drive of the default station; the four sessions take about 3 minutes.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "adjust/simulate_heikkinen.h"
#include "station/block_adjuster.h"
#include "station/drive_learning.h"
#include "station/session_runner.h"
#include "station/session_store.h"

namespace cib::station {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kStops = 32;
constexpr double kPe1Steps = 40, kPe2Steps = 13, kRatioError = 5e-5;  // the plant's truth

class DriveLearningE2e : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("cib_drive_e2e_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    std::ofstream(root_ / "station.toml") << "[mechanics]\nmax_speed_deg_s = 60.0\nacceleration_deg_s2 = 120.0\n"
                                          << "[trigger]\nsettle_ms = 100.0\n[blocks]\nstops = " << kStops << "\n"
                                          << "[safety]\nheartbeat_timeout_ms = 0\n[drive]\nmodels = \"models\"\n";
    for (const char* id : {"L1", "L2"}) {
      const RunResult r = Run(id, {});
      ASSERT_EQ(r.exit_code, 0) << id << ": " << r.message;
    }
    learned_ = LearnDrive({Dir("L1"), Dir("L2")}, DriveLearningOptions{});
    SaveDriveModel((root_ / "models").string(), learned_.model);
    const RunResult r = Run("A3", {});
    ASSERT_EQ(r.exit_code, 0) << "A3: " << r.message;
  }
  static void TearDownTestSuite() {
    if (::testing::UnitTest::GetInstance()->failed_test_count() == 0) fs::remove_all(root_);
  }

  static std::string Dir(const std::string& id) { return (root_ / "sessions" / id).string(); }

  static RunResult Run(const std::string& id, const std::vector<std::string>& extra) {
    RunOptions o;
    o.config_path = (root_ / "station.toml").string();
    o.emulator = true;
    o.emulator_program = CIB_EMULATOR_PATH;
    o.emulator_args = {"--speed=0",
                       "--periodic-error=" + std::to_string(kPe1Steps),
                       "--periodic-phase-deg=40",
                       "--periodic-error-2=" + std::to_string(kPe2Steps),
                       "--periodic-phase-2-deg=-70",
                       "--ratio-error=" + std::to_string(kRatioError),
                       "--device-id=22",
                       "--seed=" + std::to_string(7 + id.size() + id.back())};
    o.emulator_args.insert(o.emulator_args.end(), extra.begin(), extra.end());
    o.output = (root_ / "sessions").string();
    o.session_id = id;
    o.wait_for_operator = false;
    o.bus = false;
    o.progress = false;
    return RunSession(o);
  }

  // alpha of a session adjusted without priors, against the nominal stop angles (k * 360 / stops).
  // mean_sigma is the arithmetic mean of the adjustment's sigma of alpha, rms_sigma its quadratic
  // mean: for errors that are the adjustment's noise alone E[rms^2] = rms_sigma^2, which is the
  // fair yardstick when the sigma differ (block II's alpha share the block's rotation against
  // block I, sigma about 8 x block I's, and no drive model can remove it). Per block too.
  struct Figures {
    double rms_deg = 0, mean_sigma_deg = 0, rms_sigma_deg = 0, mean_deg = 0;
  };
  struct Landing : Figures {
    std::map<std::string, Figures> blocks;  // the same per block
  };
  static Landing LandingOf(const std::string& id) {
    DriveLearning l = LearnDrive({Dir(id)}, DriveLearningOptions{});  // adjusts it with the priors removed
    const Drive drive;
    struct Sums {
      double ee = 0, e = 0, s = 0, ss = 0, n = 0;
      Figures Make() const { return {std::sqrt(ee / n), s / n, std::sqrt(ss / n), e / n}; }
    };
    Sums all;
    std::map<std::string, Sums> block;
    for (const DriveObservation& o : l.observations) {
      const int k = std::stoi(o.image.substr(o.image.find('-') + 1));
      const double alpha = o.y_deg + drive.Degrees(o.position) - drive.Degrees(o.datum);
      const double e = std::remainder(alpha - k * 360.0 / kStops, 360.0);
      for (Sums* x : {&all, &block[o.block]}) {
        x->ee += e * e;
        x->e += e;
        x->s += o.sigma_deg;
        x->ss += o.sigma_deg * o.sigma_deg;
        x->n += 1;
      }
    }
    Landing out;
    static_cast<Figures&>(out) = all.Make();
    for (const auto& [name, x] : block) out.blocks[name] = x.Make();
    return out;
  }
  static std::string Text(const Landing& l) {
    std::ostringstream o;
    o << l.rms_deg << " deg = " << l.rms_deg / l.mean_sigma_deg << " x mean sigma " << l.mean_sigma_deg << " = "
      << l.rms_deg / l.rms_sigma_deg << " x rms sigma " << l.rms_sigma_deg;
    for (const auto& [name, b] : l.blocks)
      o << "; block " << name << " " << b.rms_deg << " deg (mean " << b.mean_deg << ") = " << b.rms_deg / b.mean_sigma_deg
        << " x its mean sigma " << b.mean_sigma_deg;
    return o.str();
  }

  static fs::path root_;
  static DriveLearning learned_;
};

fs::path DriveLearningE2e::root_;
DriveLearning DriveLearningE2e::learned_;

TEST_F(DriveLearningE2e, LearnedPeriodicErrorAndScaleAreWithinThreeSigmaOfThePlantsTruth) {
  const DriveModel& m = learned_.model;
  const DriveModel truth = TruthDriveModel({Dir("L1"), Dir("L2")}, Drive(), 2);
  // The truth channel itself: the plant's amplitudes (microsteps of the bar) and ratio error.
  const double res = Drive().ResolutionDeg();
  EXPECT_NEAR(truth.harmonics[0].AmplitudeDeg(), kPe1Steps * res, 0.01 * kPe1Steps * res);
  EXPECT_NEAR(truth.harmonics[1].AmplitudeDeg(), kPe2Steps * res, 0.01 * kPe2Steps * res);
  EXPECT_NEAR(truth.scale, kRatioError, 0.01 * kRatioError);
  // The learning against it.
  ASSERT_EQ(m.harmonics.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_LE(std::abs(m.harmonics[k].cos_deg - truth.harmonics[k].cos_deg), 3 * m.harmonics[k].sigma_cos_deg) << k + 1;
    EXPECT_LE(std::abs(m.harmonics[k].sin_deg - truth.harmonics[k].sin_deg), 3 * m.harmonics[k].sigma_sin_deg) << k + 1;
    EXPECT_GT(m.harmonics[k].sigma_cos_deg, 0);
  }
  EXPECT_LE(std::abs(m.scale - truth.scale), 3 * m.sigma_scale);
  EXPECT_FALSE(m.backlash_estimated) << "every stop is approached from one side";
  EXPECT_EQ(m.device_id, 22);
  EXPECT_LT(m.rms_after_deg, m.rms_before_deg / 10);
  for (size_t k = 0; k < 2; ++k)
    std::cout << "[ drive    ] harmonic " << k + 1 << ": amplitude " << m.harmonics[k].AmplitudeDeg() * 60 << "' (truth "
              << truth.harmonics[k].AmplitudeDeg() * 60 << "'); cos " << m.harmonics[k].cos_deg * 60 << "' +- "
              << m.harmonics[k].sigma_cos_deg * 60 << "' (truth " << truth.harmonics[k].cos_deg * 60 << "'), sin "
              << m.harmonics[k].sin_deg * 60 << "' +- " << m.harmonics[k].sigma_sin_deg * 60 << "' (truth "
              << truth.harmonics[k].sin_deg * 60 << "')\n";
  std::cout << "[ drive    ] scale " << m.scale << " +- " << m.sigma_scale << " (truth " << truth.scale
            << "); residual RMS before " << m.rms_before_deg << " deg, after " << m.rms_after_deg
            << " deg; residual sigma (the priors' sigma) " << m.sigma_deg << " deg, sigma0 " << m.sigma0 << "\n";
}

TEST_F(DriveLearningE2e, WithTheModelTheStopsLandOnTheirNominalAnglesWithinWhatTheAdjustmentCanSee) {
  const Landing before = LandingOf("L1"), after = LandingOf("A3");
  std::cout << "[ landing  ] RMS(alpha - nominal) before: " << Text(before) << "\n[ landing  ] with the model: " << Text(after)
            << "\n";
  EXPECT_GT(before.rms_deg, 5 * before.rms_sigma_deg) << "the drive's error is many times what the adjustment sees";
  EXPECT_GT(before.blocks.at("I").rms_deg, 5 * before.blocks.at("I").mean_sigma_deg);
  EXPECT_LE(after.rms_deg, 1.5 * after.rms_sigma_deg);
  // Block I holds the datum, so no block rotation enters its alpha: the drive's landing alone.
  EXPECT_LE(after.blocks.at("I").rms_deg, 1.5 * after.blocks.at("I").mean_sigma_deg);
  // And the session says what it applied.
  std::ifstream report(Dir("A3") + "/report.txt");
  std::stringstream ss;
  ss << report.rdbuf();
  EXPECT_NE(ss.str().find("stops: corrected through the model"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("alpha priors: sigma"), std::string::npos) << ss.str();
  EXPECT_NE(ss.str().find("the drive model's residual sigma"), std::string::npos) << ss.str();
  EXPECT_TRUE(fs::exists(Dir("A3") + "/drive-model.json"));
}

TEST_F(DriveLearningE2e, PointsGainWhatTheSimulationPredictsForTheLearnedSigma) {
  const cib::project::Project project = cib::project::LoadProject(Dir("A3") + "/project.json");
  const double sigma = learned_.model.sigma_deg;
  ASSERT_EQ(project.blocks[0].prior.alpha_deg.value_or(0.0), sigma) << "the session's project carries the priors";
  const BlockSolution with = AdjustBlocks(project, {"I", "II"}, nullptr, sigma);
  const BlockSolution without = AdjustBlocks(WithoutAlphaPriors(project), {"I", "II"}, nullptr, 0.0);
  ASSERT_TRUE(with.converged && without.converged);
  const double measured = with.mean_point_sigma_m / without.mean_point_sigma_m;
  // The simulation at the session's precision of alpha: its image noise scaled so that its formal
  // sigma of alpha (no priors) is the session's.
  const Landing session = LandingOf("A3");
  adjust::HeikkinenScenario s;
  s.images_per_block = kStops;
  s.runs = 8;
  s.noise_px = 0.02;
  double sim_alpha = 0;
  for (const auto& b : adjust::RunHeikkinen(s).formal) sim_alpha += b.alpha_mean_deg / 2;
  s.noise_px *= session.mean_sigma_deg / sim_alpha;
  auto mean_formal = [](const adjust::HeikkinenSummary& h) {
    double sum = 0;
    for (const auto& bin : h.points_by_distance) sum += bin.formal_mean_m;
    return sum / static_cast<double>(h.points_by_distance.size());
  };
  const double free = mean_formal(adjust::RunHeikkinen(s));
  s.alpha_prior_deg = sigma;
  const double prior = mean_formal(adjust::RunHeikkinen(s));
  const double predicted = prior / free;
  std::cout << "[ precision] points with / without priors: session " << measured << " (" << with.mean_point_sigma_m * 1e3
            << " / " << without.mean_point_sigma_m * 1e3 << " mm), simulation " << predicted << " (noise "
            << s.noise_px << " px, alpha prior " << sigma << " deg)\n";
  EXPECT_LT(measured, 1.0);
  EXPECT_NEAR(measured / predicted, 1.0, 0.2);
}

TEST_F(DriveLearningE2e, ASessionWithASlippedBeltIsRefusedWithItsReason) {
  // 200 pulses lost during block I (the motor stalls): the firmware's lost-steps check sees the
  // switch edge off when the bar passes it on the way to block II, and the session stops.
  const RunResult r = Run("slipped", {"--lose-steps-at=250000", "--lose-steps=200"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.message.find("LOST_STEPS"), std::string::npos) << r.message;
  const DriveLearning l = LearnDrive({Dir("slipped"), Dir("L1")}, DriveLearningOptions{});
  ASSERT_EQ(l.sessions.size(), 2u);
  EXPECT_FALSE(l.sessions[0].used);
  EXPECT_NE(l.sessions[0].refused.find("lost steps"), std::string::npos) << l.sessions[0].refused;
  EXPECT_TRUE(l.sessions[1].used) << l.sessions[1].refused;
  // Alone, there is nothing to learn from: an error naming the reason.
  try {
    LearnDrive({Dir("slipped")}, DriveLearningOptions{});
    ADD_FAILURE() << "learned from a slipped session";
  } catch (const DriveLearningError& e) {
    EXPECT_NE(std::string(e.what()).find("lost steps"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cib::station
