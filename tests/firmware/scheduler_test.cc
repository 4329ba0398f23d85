// The scheduler (core/scheduler.c): the core's channels on the emulator's one compare. The earliest
// armed wake is what the port is asked to program, wrap-safe; a disarmed channel drops out. (That
// every channel fires at its wake is what the motion and trigger tests measure to the tick.)
#include "sim_fixture.h"

extern "C" {
#include "scheduler.h"
}

namespace cibtest {
namespace {

class SchedulerTest : public SimTest {};

TEST_F(SchedulerTest, TheEarliestArmedWakeIsProgrammedAcrossTheWrap) {
  Boot();
  uint32_t wake = 0;
  ASSERT_TRUE(sched_next_wake(&wake)) << "core_init arms the housekeeping tick";
  const uint32_t tick = wake;
  const uint32_t now = timer_read_time();
  // The step channel armed 2^31 - 1 ticks ahead wraps the 32-bit counter: later than the tick.
  sched_arm(CIB_TIMER_STEP, now + 0x7fffffffu);
  ASSERT_TRUE(sched_next_wake(&wake));
  EXPECT_EQ(wake, tick);
  // The trigger channel armed before the tick becomes the earliest ...
  sched_arm(CIB_TIMER_TRIGGER, tick - 100);
  ASSERT_TRUE(sched_next_wake(&wake));
  EXPECT_EQ(wake, tick - 100);
  // ... and drops out when disarmed, as does the step channel.
  sched_disarm(CIB_TIMER_TRIGGER);
  sched_disarm(CIB_TIMER_STEP);
  ASSERT_TRUE(sched_next_wake(&wake));
  EXPECT_EQ(wake, tick);
}

}  // namespace
}  // namespace cibtest
