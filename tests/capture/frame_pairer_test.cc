// Frame <-> trigger pairing: a block with shutter-lag jitter, late trigger events, dropped and
// spurious frames. Every frame is paired with its own stop or reported; none is paired by guess.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "frame_pairer.h"

namespace cib::capture {
namespace {

struct Sim {
  std::vector<Shot> shots;
  std::vector<Frame> frames;  // frame id = "B-stop" of the shot it belongs to, "spurious" otherwise
  std::set<std::string> dropped;
};

// A block: stops 1.5 s apart, frame 80 +- 5 ms (lag_us +- jitter_us) after the exposure start, the
// trigger event reaching the host 5..60 ms after the shutter edge (sometimes after the frame itself).
Sim MakeBlock(int stops, double drop_rate, uint32_t seed, int64_t lag_us = 80000, double jitter_us = 5000.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> jitter(0.0, jitter_us);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Sim sim;
  uint64_t seq = 0;
  for (int k = 0; k < stops; ++k) {
    Shot s;
    s.block = 1;
    s.stop = k;
    s.position = k * 9600;
    s.exposure_confirmed = true;
    s.t_trigger_us = 1000000 + k * 1500000;
    s.t_exposure_us = s.t_trigger_us + 40000;
    s.t_received_us = s.t_trigger_us + 5000 + static_cast<int64_t>(u(rng) * 55000);
    sim.shots.push_back(s);
    const std::string id = "1-" + std::to_string(k);
    if (u(rng) < drop_rate) {
      sim.dropped.insert(id);
      continue;
    }
    // A camera reports its files in the order it took them.
    const int64_t t = s.t_exposure_us + lag_us + static_cast<int64_t>(jitter(rng));
    sim.frames.push_back({seq++, sim.frames.empty() ? t : std::max(t, sim.frames.back().t_us + 1000), id});
  }
  return sim;
}

// Feeds shots and frames to the pairer in the order they reach the host, polling every 10 ms.
PairerUpdate Replay(Sim& sim, FramePairer& pairer, int64_t end_us) {
  PairerUpdate all;
  size_t is = 0, jf = 0;
  for (int64_t t = 0; t <= end_us; t += 10000) {
    while (is < sim.shots.size() && sim.shots[is].t_received_us <= t) pairer.AddShot(sim.shots[is++]);
    while (jf < sim.frames.size() && sim.frames[jf].t_us <= t) pairer.AddFrame(sim.frames[jf++]);
    PairerUpdate u = pairer.Poll(t);
    all.paired.insert(all.paired.end(), u.paired.begin(), u.paired.end());
    all.timed_out.insert(all.timed_out.end(), u.timed_out.begin(), u.timed_out.end());
    all.orphans.insert(all.orphans.end(), u.orphans.begin(), u.orphans.end());
  }
  return all;
}

TEST(FramePairer, EveryFrameOfABlockGoesToItsOwnStop) {
  Sim sim = MakeBlock(30, 0.0, 1);
  FramePairer pairer;
  const PairerUpdate u = Replay(sim, pairer, 60000000);
  ASSERT_EQ(u.paired.size(), 30u);
  for (const Pair& p : u.paired) EXPECT_EQ(p.frame.id, "1-" + std::to_string(p.shot.stop));
  EXPECT_TRUE(u.timed_out.empty());
  EXPECT_TRUE(u.orphans.empty());
  EXPECT_NEAR(pairer.lag_us(), 80000.0, 4000.0);
  EXPECT_GT(pairer.lag_spread_us(), 1000.0);
  EXPECT_LT(pairer.window_us(), 60000);  // narrowed from the initial 1 s
  EXPECT_EQ(pairer.pending_shots(), 0u);
}

// A DSLR on a release cable reports each file 2.1 s +- 0.4 s after its exposure (a large file
// delays the next one's report), later than the next shot: by order, every frame goes to its own stop.
TEST(FramePairer, AFrameLaterThanTheNextShotGoesToItsOwnStopByOrder) {
  Sim sim = MakeBlock(30, 0.0, 4, 2100000, 400000.0);
  PairerOptions o;
  o.by_order = true;
  o.initial_window_us = 5000000;
  FramePairer pairer(o);
  const PairerUpdate u = Replay(sim, pairer, 60000000);
  for (const Shot& t : u.timed_out) ADD_FAILURE() << "timed out " << t.stop;
  for (const Frame& f : u.orphans) ADD_FAILURE() << "orphan " << f.id << " at " << f.t_us;
  ASSERT_EQ(u.paired.size(), 30u);
  for (const Pair& p : u.paired) EXPECT_EQ(p.frame.id, "1-" + std::to_string(p.shot.stop));
  EXPECT_NEAR(pairer.lag_us(), 2100000.0, 400000.0);
  // By time, the frames go to the shots nearest to them, often the next ones.
  Sim again = MakeBlock(30, 0.0, 4, 2100000, 400000.0);
  FramePairer by_time;
  const PairerUpdate t = Replay(again, by_time, 60000000);
  int own = 0;
  for (const Pair& p : t.paired) own += p.frame.id == "1-" + std::to_string(p.shot.stop);
  EXPECT_LT(own, 30);
}

// By order, a camera that is gone gives up its shots at once, and a shot older than the longest lag
// with a frame after it times out without waiting for the frame timeout.
TEST(FramePairer, ByOrderShotsAreGivenUpWithTheCameraOrOnceTooOld) {
  PairerOptions o;
  o.by_order = true;
  o.initial_window_us = 3000000;
  FramePairer pairer(o);
  Shot a, b;
  a.stop = 0;
  a.t_trigger_us = a.t_received_us = 1000000;
  b.stop = 1;
  b.t_trigger_us = b.t_received_us = 2500000;
  pairer.AddShot(a);
  pairer.AddShot(b);
  EXPECT_EQ(pairer.ExpireShots().size(), 2u);
  EXPECT_EQ(pairer.pending_shots(), 0u);
  pairer.AddShot(a);
  pairer.AddShot(b);
  pairer.AddFrame({0, 4500000, "late"});  // 3.5 s after a: too late for it; 2 s after b: b's
  const PairerUpdate u = pairer.Poll(4500000);
  ASSERT_EQ(u.timed_out.size(), 1u);
  EXPECT_EQ(u.timed_out[0].stop, 0);
  ASSERT_EQ(u.paired.size(), 1u);
  EXPECT_EQ(u.paired[0].shot.stop, 1);
}

TEST(FramePairer, DroppedFramesTimeOutTheirShotsAndNothingElse) {
  Sim sim = MakeBlock(200, 0.05, 2);
  ASSERT_GT(sim.dropped.size(), 3u);
  FramePairer pairer;
  const PairerUpdate u = Replay(sim, pairer, 320000000);
  for (const Pair& p : u.paired) EXPECT_EQ(p.frame.id, "1-" + std::to_string(p.shot.stop));
  std::set<std::string> timed_out;
  for (const Shot& s : u.timed_out) timed_out.insert("1-" + std::to_string(s.stop));
  EXPECT_EQ(timed_out, sim.dropped);
  EXPECT_EQ(u.paired.size() + u.timed_out.size(), 200u);
  EXPECT_TRUE(u.orphans.empty());
}

TEST(FramePairer, AFrameWithoutATriggerIsKeptAsideNotPaired) {
  Sim sim = MakeBlock(10, 0.0, 3);
  // A spurious frame half-way between stops 4 and 5 (someone pressed the camera's button).
  sim.frames.push_back({1000, sim.shots[4].t_exposure_us + 750000, "spurious"});
  std::sort(sim.frames.begin(), sim.frames.end(), [](const Frame& a, const Frame& b) { return a.t_us < b.t_us; });
  for (size_t i = 0; i < sim.frames.size(); ++i) sim.frames[i].camera_seq = i;
  FramePairer pairer;
  const PairerUpdate u = Replay(sim, pairer, 30000000);
  ASSERT_EQ(u.orphans.size(), 1u);
  EXPECT_EQ(u.orphans[0].id, "spurious");
  ASSERT_EQ(u.paired.size(), 10u);
  for (const Pair& p : u.paired) EXPECT_EQ(p.frame.id, "1-" + std::to_string(p.shot.stop));
}

TEST(FramePairer, AFrameBetweenTwoCloseShotsIsNotGuessed) {
  PairerOptions o;
  o.initial_window_us = 100000;
  FramePairer pairer(o);
  Shot a, b;
  a.stop = 0;
  a.t_trigger_us = 1000000;
  a.t_received_us = 1000000;
  b.stop = 1;
  b.t_trigger_us = 1030000;  // a re-trigger 30 ms later
  b.t_received_us = 1030000;
  pairer.AddShot(a);
  pairer.AddShot(b);
  pairer.AddFrame({0, 1015000, "x"});
  PairerUpdate u = pairer.Poll(1020000);
  EXPECT_TRUE(u.paired.empty());
  u = pairer.Poll(1015000 + o.orphan_grace_us + 1);
  ASSERT_EQ(u.orphans.size(), 1u);
  EXPECT_TRUE(u.paired.empty());
}

TEST(FramePairer, AFrameThatArrivesBeforeItsTriggerEventStillPairs) {
  FramePairer pairer;
  pairer.AddFrame({0, 1120000, "late-event"});
  EXPECT_TRUE(pairer.Poll(1125000).paired.empty());
  Shot s;
  s.stop = 3;
  s.t_trigger_us = 1000000;
  s.t_exposure_us = 1040000;
  s.t_received_us = 1200000;  // the serial link was slow
  pairer.AddShot(s);
  const PairerUpdate u = pairer.Poll(1200000);
  ASSERT_EQ(u.paired.size(), 1u);
  EXPECT_EQ(u.paired[0].shot.stop, 3);
  EXPECT_EQ(u.paired[0].lag_us, 80000);
}

}  // namespace
}  // namespace cib::capture
