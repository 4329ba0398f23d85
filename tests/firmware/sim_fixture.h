// In-process fixture: the firmware core on the emulator's machine (sim.c + plant.c), driven by
// direct calls into the core or by frames through the virtual UART. Same sources as cibfw-sim.
#pragma once

#include <gtest/gtest.h>

#include <functional>

#include "fw_wire.h"

extern "C" {
#include "block.h"
#include "config.h"
#include "core.h"
#include "homing.h"
#include "motion.h"
#include "safety.h"
#include "sim.h"
#include "stepper.h"
#include "trigger.h"
}

namespace cibtest {

// The plant matching TestConfigure(): 32000 microsteps per bar revolution, switch edge at 0.
inline sim_settings TestSimSettings() {
  sim_settings s;
  sim_defaults(&s);
  s.plant.microsteps_per_rev = 3200;
  s.plant.gear_ratio = 10;
  s.plant.start_position = 12000;
  s.plant.switch_position = 0;
  s.plant.switch_width = 8000;
  s.plant.backlash = 24;
  return s;
}

class SimTest : public ::testing::Test {
 protected:
  void Boot(const sim_settings& s) { sim_init(&s, &SimTest::Tx, this); }
  void Boot() { Boot(TestSimSettings()); }
  void Configure(const cib_configure& m) {
    int32_t detail;  // the configure message is the firmware's configuration (config.h)
    ASSERT_EQ(core_configure(&m, &detail), CIB_OK) << "detail " << detail;
  }
  // Run until pred() holds or timeout_us of virtual time passed; returns pred().
  bool RunUntil(const std::function<bool()>& pred, uint64_t timeout_us) {
    const uint64_t end = sim_now_us() + timeout_us;
    while (sim_now_us() < end) {
      sim_step();
      if (pred()) return true;
    }
    return pred();
  }
  void RunFor(uint64_t us) { RunUntil([] { return false; }, us); }
  bool Idle() { return !motion_busy() && !homing_active() && !block_active(nullptr) && !trigger_busy(); }
  // Home with the default switch; asserts success.
  void Home() {
    ASSERT_EQ(homing_start(0), CIB_OK);
    ASSERT_TRUE(RunUntil([] { return !homing_active(); }, 20000000));
    ASSERT_TRUE(homing_homed());
  }
  // Send a frame to the firmware through the virtual line.
  void Send(const Bytes& wire) { sim_host_write(wire.data(), wire.size()); }
  uint16_t next_seq_ = 1000;
  bool synced_ = false;
  void Command(const Bytes& payload) {
    uint8_t flags = CIB_FLAG_RELIABLE | (synced_ ? 0 : CIB_FLAG_SYNC);
    synced_ = true;
    Send(Frame(next_seq_++, flags, payload));
  }

  Received rx_;
  Decoder dec_;

 private:
  static void Tx(void* ctx, const uint8_t* data, size_t len) {
    auto* self = static_cast<SimTest*>(ctx);
    self->dec_.Feed(data, len, self->rx_);
  }
};

}  // namespace cibtest
