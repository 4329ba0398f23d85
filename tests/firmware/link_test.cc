// The link module through the virtual UART: acks, duplicates, order, e-stop, ping, identify,
// resend, status, corrupted frames.
#include "sim_fixture.h"

extern "C" {
#include "cib_link_types.h"
#include "link.h"
}

namespace cibtest {
namespace {

class LinkTest : public SimTest {
 protected:
  void SetUp() override { Boot(); }
  void Settle() { RunFor(50000); }
};

TEST_F(LinkTest, IdentifyListsTypesAndBootId) {
  cib_identify_request q{};
  q.protocol_version = 1;
  Send(Frame(0, 0, Encode(q)));
  Settle();
  ASSERT_EQ(rx_.identities.size(), 1u);
  const cib_identify_reply& r = rx_.identities[0];
  EXPECT_EQ(r.n_types, CIB_N_LINK_TYPES);
  EXPECT_EQ(r.type_fingerprints[0], __cib_identify_request_get_hash());
  EXPECT_EQ(r.type_fingerprints[CIB_N_LINK_TYPES - 1], __cib_exposure_done_get_hash());  // the last appended
  EXPECT_EQ(r.boot_id, core_boot_id());
  EXPECT_EQ(r.clock_hz, 72000000);
  EXPECT_EQ(r.port, CIB_IDENTIFY_REPLY_PORT_HOST);
  EXPECT_TRUE(r.capabilities & CIB_IDENTIFY_REPLY_CAP_SCURVE);
}

TEST_F(LinkTest, CommandAckedWithCodeAndDuplicateGetsSameAck) {
  cib_configure c = TestConfigure();
  c.max_speed = 0;  // invalid
  const Bytes bad = Encode(c);
  Send(Frame(7, CIB_FLAG_RELIABLE | CIB_FLAG_SYNC, bad));
  Settle();
  ASSERT_EQ(rx_.acks.size(), 1u);
  EXPECT_EQ(rx_.acks[0].command_seq, 7);
  EXPECT_EQ(rx_.acks[0].status, CIB_ERR_CONFIG_SPEED);
  EXPECT_EQ(rx_.acks[0].command_type, __cib_configure_get_hash());
  EXPECT_EQ(rx_.acks[0].boot_id, core_boot_id());
  // Retransmission: not executed again, same stored ack.
  Send(Frame(7, CIB_FLAG_RELIABLE | CIB_FLAG_SYNC | CIB_FLAG_RESENT, bad));
  Settle();
  ASSERT_EQ(rx_.acks.size(), 2u);
  EXPECT_EQ(rx_.acks[1].mcu_time_us, rx_.acks[0].mcu_time_us);
  // Next in order executes.
  Send(Frame(8, CIB_FLAG_RELIABLE, Encode(TestConfigure())));
  Settle();
  ASSERT_EQ(rx_.acks.size(), 3u);
  EXPECT_EQ(rx_.acks[2].status, CIB_OK);
  EXPECT_TRUE(core_configured());
}

TEST_F(LinkTest, RefusalsHaveTheirCodes) {
  cib_home h{};
  Command(Encode(h));  // not configured yet
  Settle();
  ASSERT_EQ(rx_.acks.size(), 1u);
  EXPECT_EQ(rx_.acks.back().status, CIB_ERR_NOT_CONFIGURED);
  Command(Encode(TestConfigure()));
  cib_run_block b{};
  b.n_stops = 30;
  b.direction = 1;
  Command(Encode(b));  // not homed
  Settle();
  EXPECT_EQ(rx_.acks.back().status, CIB_ERR_NOT_HOMED);
  cib_program_control pc{};
  pc.action = CIB_PROGRAM_CONTROL_PAUSE;
  Command(Encode(pc));
  Settle();
  EXPECT_EQ(rx_.acks.back().status, CIB_ERR_NOT_RUNNING);
  cib_move m{};
  m.target = 20000;
  Command(Encode(m));
  Command(Encode(m));  // second while the first runs
  Settle();
  EXPECT_EQ(rx_.acks.back().status, CIB_ERR_BUSY);
  cib_emergency_stop e{};
  Command(Encode(e));
  Settle();
  Command(Encode(m));
  Settle();
  EXPECT_EQ(rx_.acks.back().status, CIB_ERR_FAULT_LATCHED);
  // Garbage inside a valid frame: unknown fingerprint.
  Command(Bytes{1, 2, 3, 4, 5, 6, 7, 8, 9});
  Settle();
  EXPECT_EQ(rx_.acks.back().status, CIB_ERR_UNKNOWN_TYPE);
}

TEST_F(LinkTest, OutOfOrderDroppedButEstopExecuted) {
  Send(Frame(100, CIB_FLAG_RELIABLE | CIB_FLAG_SYNC, Encode(TestConfigure())));
  Settle();
  cib_move m{};
  m.target = 30000;
  Send(Frame(101, CIB_FLAG_RELIABLE, Encode(m)));
  RunFor(300000);
  ASSERT_TRUE(motion_busy());
  const size_t acks = rx_.acks.size();
  Send(Frame(105, CIB_FLAG_RELIABLE, Encode(m)));  // gap: dropped, no ack
  Settle();
  EXPECT_EQ(rx_.acks.size(), acks);
  cib_emergency_stop e{};
  e.source = 1;
  Send(Frame(110, CIB_FLAG_RELIABLE, Encode(e)));  // gap too, but safety does not wait
  Settle();
  EXPECT_FALSE(motion_busy());
  EXPECT_FALSE(plant_get()->enabled);
  ASSERT_FALSE(rx_.faults.empty());
  EXPECT_EQ(rx_.faults.back().code, CIB_FAULT_ESTOP_COMMAND);
  EXPECT_EQ(rx_.faults.back().detail, 1);
}

TEST_F(LinkTest, PingPong) {
  cib_ping p{};
  p.host_time_us = 123456789;
  p.id = 42;
  Send(Frame(0, 0, Encode(p)));
  Settle();
  ASSERT_EQ(rx_.pongs.size(), 1u);
  EXPECT_EQ(rx_.pongs[0].host_time_us, 123456789);
  EXPECT_EQ(rx_.pongs[0].id, 42);
  EXPECT_GT(rx_.pongs[0].mcu_time_us, 0);
  EXPECT_LE(static_cast<uint64_t>(rx_.pongs[0].mcu_time_us), sim_now_us());
}

TEST_F(LinkTest, StatusPeriodicWithBootId) {
  RunFor(1000000);
  EXPECT_GE(rx_.statuses.size(), 5u);
  EXPECT_EQ(rx_.statuses.back().boot_id, core_boot_id());
  EXPECT_EQ(rx_.statuses.back().state, CIB_STATUS_STATE_IDLE);
}

TEST_F(LinkTest, ResendFromRingAndLostReported) {
  // Make 20 fault events (each emergency stop + clear makes one): more than the 16-slot ring.
  cib_configure c = TestConfigure();
  Command(Encode(c));
  for (int i = 0; i < 20; i++) {
    Command(Encode(cib_emergency_stop{}));
    Command(Encode(cib_clear_fault{0, -1}));
    Settle();
  }
  ASSERT_EQ(rx_.faults.size(), 20u);
  const size_t before = rx_.faults.size();
  cib_resend_request r{};
  r.first_seq = 0;
  r.last_seq = 19;
  Send(Frame(0, 0, Encode(r)));
  Settle();
  // 16 resent from the ring + one EVENTS_LOST naming the 4 that are gone.
  ASSERT_EQ(rx_.faults.size(), before + 17);
  EXPECT_EQ(rx_.faults.back().code, CIB_FAULT_EVENTS_LOST);
  EXPECT_EQ(rx_.faults.back().detail, 4);
}

TEST_F(LinkTest, CorruptFramesCountedNotExecuted) {
  Bytes w = Frame(1, CIB_FLAG_RELIABLE | CIB_FLAG_SYNC, Encode(TestConfigure()));
  w[5] ^= 0x10;
  Send(w);
  Settle();
  EXPECT_TRUE(rx_.acks.empty());
  EXPECT_FALSE(core_configured());
  EXPECT_EQ(link_errors(), 1u);
  RunFor(300000);
  EXPECT_EQ(rx_.statuses.back().link_errors, 1);
}

}  // namespace
}  // namespace cibtest
