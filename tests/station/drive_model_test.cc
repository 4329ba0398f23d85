// The drive model (station/drive_model.h), its fit (FitDriveModel) and how a session applies it
// (station/drive_application.h, PlanFromConfig), on made-up numbers: no emulator, no adjustment.
// The end-to-end proof against the emulator's truth is tests/e2e/drive_learning_test.cc.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "station/drive_application.h"
#include "station/drive_learning.h"
#include "station/drive_model.h"
#include "station/session_plan.h"
#include "station/station_config.h"

namespace cib::station {
namespace {
namespace fs = std::filesystem;

DriveModel Worm() {
  DriveModel m;
  m.device_id = 0x16;
  m.scale = 5e-5;
  m.harmonics = {{1, 0.03, -0.04, 1e-4, 1e-4}, {2, -0.01, 0.005, 1e-4, 1e-4}};
  m.sigma_deg = 0.0017;
  m.learned_utc = "2026-12-18T10:00:00Z";
  m.sessions = {"L1", "L2"};
  return m;
}

TEST(DriveModel, TheTargetIsTheMicrostepWhoseModelledAngleIsNearest) {
  const DriveModel m = Worm();
  const Drive& d = m.drive;
  for (double angle : {0.0, 11.25, 93.7, 180.0, 348.75}) {
    const int32_t p = m.TargetFor(angle, 0);
    const double miss = std::abs(m.AngleDeg(p, 0) - angle);
    EXPECT_LE(miss, d.ResolutionDeg() / 2 * 1.001) << angle;
    for (int32_t q : {p - 1, p + 1}) EXPECT_GE(std::abs(m.AngleDeg(q, 0) - angle), miss) << angle;
  }
  // The correction is the drive's error where the bar lands (up to 3' of periodic error and 1' of
  // scale over a revolution): target = nominal - (E(target) - E(datum)), to a microstep.
  const int64_t nominal = d.Microsteps(90.0), target = m.TargetFor(90.0, 0);
  EXPECT_NEAR(static_cast<double>(target - nominal) * d.ResolutionDeg(), -(m.ErrorDeg(target) - m.ErrorDeg(0)),
              d.ResolutionDeg());
  EXPECT_GT(std::abs(target - nominal), 30);
  // From another datum, the angle is measured from it.
  const int64_t datum = 12345;
  EXPECT_NEAR(m.AngleDeg(m.TargetFor(45.0, datum), datum), 45.0, d.ResolutionDeg());
}

TEST(DriveModel, JsonRoundTripAndRefusalsNameTheField) {
  const DriveModel m = Worm();
  const DriveModel r = DriveModel::FromJson(m.ToJson(), "m.json");
  EXPECT_EQ(r.device_id, m.device_id);
  ASSERT_EQ(r.harmonics.size(), 2u);
  EXPECT_DOUBLE_EQ(r.harmonics[1].cos_deg, m.harmonics[1].cos_deg);
  EXPECT_DOUBLE_EQ(r.scale, m.scale);
  EXPECT_DOUBLE_EQ(r.sigma_deg, m.sigma_deg);
  EXPECT_DOUBLE_EQ(r.AngleDeg(123456, 0), m.AngleDeg(123456, 0));
  nlohmann::json bad = m.ToJson();
  bad["harmonics"][1]["sin"] = "x";
  try {
    DriveModel::FromJson(bad, "m.json");
    ADD_FAILURE() << "accepted a harmonic that is not a number";
  } catch (const DriveModelError& e) {
    EXPECT_NE(std::string(e.what()).find("harmonics[1].sin"), std::string::npos) << e.what();
  }
  bad = m.ToJson();
  bad["sigma"] = 0;
  EXPECT_THROW(DriveModel::FromJson(bad, "m.json"), DriveModelError);
}

// Observations of a drive whose error is the model's, with Gaussian noise of sigma: the fit finds
// its harmonics and scale within 3 sigma, and a residual sigma near the noise.
TEST(FitDriveModel, RecoversTheHarmonicsAndScaleOfNoisyObservations) {
  const DriveModel truth = Worm();
  const Drive d;
  std::mt19937 rng(3);
  const double sigma = 0.002;
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<DriveObservation> obs;
  for (const char* block : {"I", "II"})
    for (int k = (block[1] ? 0 : 1); k < 32; ++k) {
      DriveObservation o;
      o.session = "S";
      o.block = block;
      o.datum_block = !block[1];
      o.image = std::string(block) + "-" + std::to_string(k);
      o.position = d.Microsteps(k * 11.25);
      o.datum = 0;
      const double offset = block[1] ? 0.01 : 0.0;  // block II's own constant
      o.y_deg = truth.ErrorDeg(o.position) - truth.ErrorDeg(0) + offset + noise(rng);
      o.sigma_deg = sigma;
      obs.push_back(o);
    }
  std::vector<std::string> notes;
  const DriveModel m = FitDriveModel(&obs, d, 2, &notes);
  ASSERT_EQ(m.harmonics.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(m.harmonics[k].cos_deg, truth.harmonics[k].cos_deg, 3 * m.harmonics[k].sigma_cos_deg) << k;
    EXPECT_NEAR(m.harmonics[k].sin_deg, truth.harmonics[k].sin_deg, 3 * m.harmonics[k].sigma_sin_deg) << k;
  }
  EXPECT_NEAR(m.scale, truth.scale, 3 * m.sigma_scale);
  ASSERT_EQ(m.offsets.size(), 1u);
  EXPECT_NEAR(m.offsets[0].value_deg, 0.01, 3 * m.offsets[0].sigma_deg);
  EXPECT_NEAR(m.sigma_deg, sigma, 0.35 * sigma);
  EXPECT_NEAR(m.sigma0, 1.0, 0.35);
  EXPECT_LT(m.rms_after_deg, m.rms_before_deg / 5);
  EXPECT_FALSE(m.backlash_estimated);
  EXPECT_FALSE(notes.empty()) << "says backlash was not observable";
}

TEST(FitDriveModel, StopsAtOneWormPhaseCannotDetermineHarmonics) {
  const Drive d;
  std::vector<DriveObservation> obs;
  for (int k = 1; k < 30; ++k) {  // 12 deg = 3 worm turns: every stop at phase 0
    DriveObservation o;
    o.session = "S";
    o.block = "I";
    o.image = "I-" + std::to_string(k);
    o.position = d.Microsteps(k * 12.0);
    o.sigma_deg = 0.002;
    obs.push_back(o);
  }
  try {
    FitDriveModel(&obs, d, 2);
    ADD_FAILURE() << "fitted harmonics from one phase";
  } catch (const DriveLearningError& e) {
    EXPECT_NE(std::string(e.what()).find("1 distinct phase"), std::string::npos) << e.what();
  }
}

class AppliedDriveTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cib_applied_drive_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  StationConfig Config(const std::string& drive_section) {
    std::ofstream(dir_ / "station.toml") << "[blocks]\nstops = 32\n[drive]\nmodels = \"models\"\n" << drive_section;
    return LoadStationConfig((dir_ / "station.toml").string());
  }
  fs::path dir_;
};

TEST_F(AppliedDriveTest, WithoutAModelTheDriveIsNominalAndThePriorsHaveItsResolution) {
  StationConfig c = Config("");
  const AppliedDrive a = ChooseAppliedDrive(c, 0x16, std::nullopt, 0);
  EXPECT_FALSE(a.model);
  EXPECT_DOUBLE_EQ(a.alpha_prior_deg, c.drive.ResolutionDeg());
  EXPECT_NE(a.model_source.find("no models folder"), std::string::npos) << a.model_source;
  EXPECT_NE(a.prior_source.find("not the drive's accuracy"), std::string::npos) << a.prior_source;
  c.applied_drive = a;
  const SessionPlan plan = PlanFromConfig(c), nominal = NominalPlanFromConfig(c);
  EXPECT_EQ(plan.stops, nominal.stops);
  EXPECT_DOUBLE_EQ(a.AlphaDeg(c.drive, 8931), c.drive.Degrees(8931));
  // A folder without this firmware's model: still none, and the reason names the firmware.
  fs::create_directories(dir_ / "models");
  EXPECT_NE(ChooseAppliedDrive(c, 0x16, std::nullopt, 0).model_source.find("0x0000000000000016"), std::string::npos);
}

TEST_F(AppliedDriveTest, TheFirmwaresModelCorrectsStopsGivesAlphaAndPriors) {
  StationConfig c = Config("");
  SaveDriveModel((dir_ / "models").string(), Worm());
  EXPECT_FALSE(ChooseAppliedDrive(c, 0x17, std::nullopt, 0).model) << "another firmware's model is not used";
  c.applied_drive = ChooseAppliedDrive(c, 0x16, std::nullopt, 0);
  const AppliedDrive& a = c.applied_drive;
  ASSERT_TRUE(a.model);
  EXPECT_TRUE(a.correct_stops);
  EXPECT_DOUBLE_EQ(a.alpha_prior_deg, Worm().sigma_deg);
  EXPECT_NE(a.prior_source.find("residual sigma"), std::string::npos) << a.prior_source;
  const SessionPlan plan = PlanFromConfig(c), nominal = NominalPlanFromConfig(c);
  ASSERT_EQ(plan.stops.size(), nominal.stops.size());
  int moved = 0;
  for (size_t b = 0; b < plan.stops.size(); ++b)
    for (size_t k = 0; k < plan.stops[b].size(); ++k) {
      const double angle = c.drive.Degrees(nominal.stops[b][k]);  // the nominal angle from the datum (0)
      EXPECT_NEAR(a.AlphaDeg(c.drive, plan.stops[b][k]), angle, c.drive.ResolutionDeg()) << b << "/" << k;
      moved += plan.stops[b][k] != nominal.stops[b][k];
    }
  EXPECT_GT(moved, 50) << "a 3' worm error moves nearly every stop";
}

TEST_F(AppliedDriveTest, TheConfigurationChoosesPriorsAndCorrection) {
  SaveDriveModel((dir_ / "models").string(), Worm());
  StationConfig c = Config("alpha_prior_deg = 0.005\ncorrect_stops = false\n");
  c.applied_drive = ChooseAppliedDrive(c, 0x16, std::nullopt, 0);
  EXPECT_TRUE(c.applied_drive.model);
  EXPECT_FALSE(c.applied_drive.correct_stops);
  EXPECT_DOUBLE_EQ(c.applied_drive.alpha_prior_deg, 0.005);
  EXPECT_NE(c.applied_drive.prior_source.find("station.toml"), std::string::npos);
  EXPECT_EQ(PlanFromConfig(c).stops, NominalPlanFromConfig(c).stops);
  c = Config("alpha_prior_deg = 0\n");
  EXPECT_EQ(ChooseAppliedDrive(c, 0x16, std::nullopt, 0).alpha_prior_deg, 0);
}

TEST_F(AppliedDriveTest, AModelOfAnotherGeometryOrADamagedFileIsRefused) {
  DriveModel other = Worm();
  other.drive.gear_ratio = 180;
  SaveDriveModel((dir_ / "models").string(), other);
  const StationConfig c = Config("");
  try {
    ChooseAppliedDrive(c, 0x16, std::nullopt, 0);
    ADD_FAILURE() << "applied a model of a 1:180 drive to a 1:90 station";
  } catch (const DriveModelError& e) {
    EXPECT_NE(std::string(e.what()).find("learn it again"), std::string::npos) << e.what();
  }
  std::ofstream(DriveModelPath((dir_ / "models").string(), 0x16)) << "{ not json";
  EXPECT_THROW(ChooseAppliedDrive(c, 0x16, std::nullopt, 0), DriveModelError);
  // A resumed session goes on with the model it kept, whatever the folder holds now.
  const AppliedDrive a = ChooseAppliedDrive(c, std::nullopt, Worm(), 0);
  ASSERT_TRUE(a.model);
  EXPECT_NE(a.model_source.find("drive-model.json"), std::string::npos);
}

}  // namespace
}  // namespace cib::station
