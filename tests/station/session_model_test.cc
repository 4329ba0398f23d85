// The session's one state model (host/station/session_model.h): what each event changes, the time
// left from the pace of the good stops, the fault with its advice, the JSON the page reads.
#include "station/session_model.h"

#include <gtest/gtest.h>

extern "C" {
#include "cib/codes.h"
}

using namespace cib::station;

namespace {

FrameRecord Frame(int block, int stop, int attempt) {
  FrameRecord f;
  f.block = block;
  f.stop = stop;
  f.attempt = attempt;
  f.image_id = std::string(block == 0 ? "I-" : "II-") + (stop < 10 ? "0" : "") + std::to_string(stop);
  return f;
}

}  // namespace

AcquisitionStatus At(Phase phase, int block, int done, int total, int frames = 0, int reshoots = 0) {
  AcquisitionStatus a;
  a.phase = phase;
  a.message = PhaseName(phase);
  a.block = block;
  a.stops_done = done;
  a.stops_total = total;
  a.frames_stored = frames;
  a.reshoots = reshoots;
  return a;
}

// The acquisition's status is the model's phase, stop k of n and counts; the time left comes from
// the pace of the stops done; the last frame from the frames.
TEST(SessionModel, FollowsTheAcquisitionsStatusAndItsLastFrame) {
  SessionModel m("sessions/s1", 2, 10);
  EXPECT_EQ(m.state().state, "idle");
  EXPECT_EQ(m.state().block, -1);
  EXPECT_EQ(m.Status(At(Phase::kBlock, 0, 0, 10), 1000).state, "block");
  m.Status(At(Phase::kBlock, 0, 1, 10, 1), 1'000'000);
  EXPECT_LT(m.state().eta_s, 0) << "unknown after one stop";
  m.Status(At(Phase::kBlock, 0, 2, 10, 2), 3'000'000);  // 2 s per stop
  EXPECT_NEAR(m.state().eta_s, 2.0 * (8 + 10), 1e-9) << "8 left in block I, 10 in block II";
  EXPECT_EQ(m.state().frames, 2);
  cib::measure::FrameQuality good;
  good.targets_found = 12;
  m.Frame(Frame(0, 1, 0), good, "thumbs/I-01.jpg", 3'100'000);
  cib::measure::FrameQuality black;
  black.flags = {"black"};
  const cib::session_state& s = m.Frame(Frame(0, 2, 1), black, "thumbs/I-02.jpg", 3'200'000);
  EXPECT_EQ(s.last_image, "I-02");
  EXPECT_EQ(s.last_thumbnail, "thumbs/I-02.jpg");
  EXPECT_EQ(s.last_usable, 0);
  EXPECT_EQ(s.last_reshot, 1);
  EXPECT_EQ(m.Status(At(Phase::kReshoot, 0, 2, 10, 3, 1), 3'300'000).reshoots, 1);
  EXPECT_EQ(m.Status(At(Phase::kTurn, 0, 10, 10, 11, 1), 4'000'000).state, "turn");
  EXPECT_EQ(m.Status(At(Phase::kBlock, 1, 0, 10, 11, 1), 4'100'000).stops_done, 0) << "a new block starts at 0";
  EXPECT_EQ(m.state().block, 1);
  EXPECT_EQ(m.Status(At(Phase::kDone, 1, 10, 10, 21, 1), 5'000'000).eta_s, 0);
}

TEST(SessionModel, CarriesEachBlocksSolutionAndTheFaultWithWhatToDo) {
  SessionModel m("s", 2, 8);
  BlockSolution b;
  b.blocks = "I";
  b.converged = true;
  b.sigma0 = 0.9;
  b.n_points = 40;
  b.mean_point_sigma_m = 0.0012;
  b.max_point_sigma_m = 0.004;
  b.report_files = {"plots/I/summary.txt"};
  m.Solution(b, 10);
  b.blocks = "I+II";
  b.report_files.clear();
  const cib::session_state& s = m.Solution(b, 20);
  ASSERT_EQ(s.n_solutions, 2);
  EXPECT_EQ(s.solutions[0].plots_path, "plots/I");
  EXPECT_EQ(s.solutions[1].plots_path, "") << "no plots written";
  EXPECT_EQ(s.solutions[1].result_path, "results/I+II.json");
  m.Fault(CIB_FAULT_HOME_NOT_FOUND, "homing: switch not found", 30);
  EXPECT_NE(m.state().advice.find("home switch"), std::string::npos) << m.state().advice;
  const nlohmann::json j = SessionStateJson(m.state());
  EXPECT_EQ(j["fault"]["name"], "FAULT_HOME_NOT_FOUND");
  EXPECT_EQ(j["solutions"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["solutions"][0]["max_point_sigma_mm"].get<double>(), 4.0);
  EXPECT_EQ(j["blocks"], 2);
  for (int code : {CIB_FAULT_ESTOP_INPUT, CIB_FAULT_LOST_STEPS, CIB_FAULT_HEARTBEAT, CIB_LINK_CLOSED})
    EXPECT_FALSE(FaultAdvice(code).empty()) << code;
  EXPECT_EQ(FaultAdvice(0), "");
}
