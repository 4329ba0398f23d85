// The link's state as a bus message: a link to the fake firmware reports its port, state, boot id,
// clock fit and counters, and the message survives LCM encoding.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "fake_firmware.h"
#include "link_status.h"
#include "open_port.h"

using namespace std::chrono_literals;

TEST(LinkStatus, ReportsStateClockAndCounters) {
  cib::testing::FakeFirmware fw({});
  fw.Start();
  cib::link::LinkOptions lo;
  lo.ping_period_ms = 10;
  cib::link::Link link([&] { cib::link::PortSelector s; s.path = fw.path(); return cib::link::OpenStationPort(s); }, lo);
  link.Start();
  ASSERT_EQ(link.WaitIdentified(5s).status, 0);
  cib::move m{};
  ASSERT_EQ(link.Send(m).get().status, 0);
  for (int i = 0; i < 500 && !link.clock().valid; ++i) std::this_thread::sleep_for(10ms);
  const cib::link_status s = cib::bus::MakeLinkStatus(link);
  EXPECT_EQ(s.state, "ready");
  EXPECT_NE(s.port.find(fw.path()), std::string::npos) << s.port;
  EXPECT_EQ(s.boot_id, fw.boot_id());
  EXPECT_EQ(s.clock_valid, 1);
  EXPECT_GE(s.clock_residual_us, 0);
  EXPECT_EQ(s.commands_acked, 1);
  std::vector<uint8_t> buf(static_cast<size_t>(s.getEncodedSize()));
  ASSERT_GT(s.encode(buf.data(), 0, static_cast<int>(buf.size())), 0);
  cib::link_status back;
  ASSERT_GT(back.decode(buf.data(), 0, static_cast<int>(buf.size())), 0);
  EXPECT_EQ(back.state, "ready");
  EXPECT_EQ(back.boot_id, s.boot_id);
  link.Stop();
  fw.Stop();
}
