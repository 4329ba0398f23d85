// The emulator's drive (ports/host/plant.c): the bar follows the worm wheel with a ratio error and a
// periodic error of two harmonics of the worm's turn, behind the backlash; every shutter press is
// reported with the bar's truth, against which the drive learning is tested. And the board's fixed
// identity goes out in identify_reply.
#include <cmath>
#include <vector>

#include "sim_fixture.h"

extern "C" {
#include "board/timer.h"
}

namespace cibtest {
namespace {

constexpr double kTwoPi = 6.283185307179586;

sim_settings RealisticDrive() {
  sim_settings s = TestSimSettings();  // 3200 x 1:10, backlash 24
  s.plant.periodic_error = 4.4;        // 3 arcmin of the bar at 32000 microsteps per revolution
  s.plant.periodic_phase_deg = 40;
  s.plant.periodic_error_2 = 1.5;
  s.plant.periodic_phase_2_deg = -70;
  s.plant.ratio_error = 2e-4;
  s.plant.shutter_jitter_us = 0;
  return s;
}

// The plant's own model, written out: where the bar is for a wheel position g.
double TrueBar(const plant_settings& p, double g) {
  const double u = g / p.microsteps_per_rev;
  return g * (1 + p.ratio_error) + p.periodic_error * std::sin(kTwoPi * (u + p.periodic_phase_deg / 360)) +
         p.periodic_error_2 * std::sin(kTwoPi * (2 * u + p.periodic_phase_2_deg / 360));
}

struct Press {
  uint64_t t;
  double bar, error;
};
std::vector<Press> presses;
void OnPress(uint64_t t, double bar, double error) { presses.push_back({t, bar, error}); }

class PlantTest : public SimTest {
 protected:
  void SendIdentify() {
    cib_identify_request q{};
    q.protocol_version = 1;
    Send(Frame(0, 0, Encode(q)));
    RunFor(50000);
  }
};

TEST_F(PlantTest, TheBarFollowsTheWheelWithRatioAndPeriodicError) {
  const sim_settings s = RealisticDrive();
  Boot(s);
  Configure(TestConfigure());
  // Approached forward, the wheel rests on its back flank: g = motor - backlash / 2.
  for (int32_t target : {13000, 14111, 17777, 25003}) {
    ASSERT_EQ(motion_move_to(target, 0, 1), CIB_OK);
    ASSERT_TRUE(RunUntil([] { return !motion_busy(); }, 5000000));
    const plant_state* st = plant_get();
    const double g = st->motor - s.plant.backlash / 2;
    EXPECT_NEAR(st->bar, TrueBar(s.plant, g), 1e-3) << target;  // the sine table's interpolation
    EXPECT_EQ(st->commanded, st->motor) << "no step lost";
  }
}

TEST_F(PlantTest, EveryPressReportsTheBarsTruthAndLostStepsShowInIt) {
  sim_settings s = RealisticDrive();
  s.plant.lose_steps_at = 3000;  // a slipped belt: 40 pulses that do not move the motor
  s.plant.lose_steps = 40;
  Boot(s);
  presses.clear();
  plant_on_press(OnPress);
  Configure(TestConfigure());
  ASSERT_EQ(motion_move_to(12000 + 2000, 0, 1), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !motion_busy(); }, 5000000));
  ASSERT_EQ(trigger_start(0, 0), CIB_OK);
  ASSERT_TRUE(RunUntil([] { return !trigger_busy(); }, 10000000));
  ASSERT_EQ(presses.size(), 1u);
  const plant_state* st = plant_get();
  EXPECT_EQ(st->commanded - st->motor, 40);
  EXPECT_DOUBLE_EQ(presses[0].bar, st->bar);
  EXPECT_NEAR(presses[0].error, st->bar - st->commanded, 1e-9);
  // The press time is the shutter edge the trigger event reports (ticks, truncated to us there).
  ASSERT_EQ(rx_.triggers.size(), 1u);
  EXPECT_EQ(presses[0].t / CIB_TICKS_PER_US, static_cast<uint64_t>(rx_.triggers[0].t_trigger_us));
  plant_on_press(nullptr);
}

TEST_F(PlantTest, TheBoardsIdentityIsFixedAcrossResets) {
  sim_settings s = TestSimSettings();
  s.device_id = 0x5EED0016;
  Boot(s);
  SendIdentify();
  sim_reset(0);
  SendIdentify();
  ASSERT_EQ(rx_.identities.size(), 2u);
  EXPECT_EQ(rx_.identities[0].device_id, 0x5EED0016);
  EXPECT_EQ(rx_.identities[1].device_id, 0x5EED0016);
  EXPECT_NE(rx_.identities[0].boot_id, rx_.identities[1].boot_id);
}

}  // namespace
}  // namespace cibtest
