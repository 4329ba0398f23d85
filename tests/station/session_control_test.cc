// SessionControl: the operator's pause / resume / abort / emergency stop of a running session, and
// how the bus commands map onto it (the sessions themselves: tests/daemon/daemon_test.cc).
#include <gtest/gtest.h>

#include <thread>

#include "station/session_control.h"

extern "C" {
#include "cib/codes.h"
}

namespace cib::station {
namespace {

TEST(SessionControl, PauseAndResumeAndTheirRefusals) {
  SessionControl c;
  EXPECT_FALSE(c.pause_requested());
  EXPECT_NE(c.Resume(), "");  // not paused
  EXPECT_EQ(c.Pause(), "");
  EXPECT_TRUE(c.pause_requested());
  EXPECT_EQ(c.Resume(), "");
  EXPECT_FALSE(c.pause_requested());
  EXPECT_EQ(c.stop_requested(), SessionControl::Stop::kNone);
}

TEST(SessionControl, AnAbortIsFinalAndAnEmergencyStopOverridesIt) {
  SessionControl c;
  EXPECT_EQ(c.Abort(), "");
  EXPECT_EQ(c.stop_requested(), SessionControl::Stop::kAbort);
  EXPECT_NE(c.Pause(), "");   // stopping: no more pauses
  EXPECT_NE(c.Resume(), "");  // nor resumes: `cib resume` continues it later
  EXPECT_EQ(c.EmergencyStop(), "");
  EXPECT_EQ(c.stop_requested(), SessionControl::Stop::kEmergency);
  EXPECT_EQ(c.Abort(), "");  // an abort after an e-stop does not weaken it
  EXPECT_EQ(c.stop_requested(), SessionControl::Stop::kEmergency);
}

TEST(SessionControl, TheEmergencyStopIsSentOnceOnTheCallersThread) {
  SessionControl c;
  int sent = 0;
  std::thread::id on;
  c.SetEmergencyStopper([&] {
    ++sent;
    on = std::this_thread::get_id();
  });
  EXPECT_EQ(c.EmergencyStop(), "");
  EXPECT_EQ(c.EmergencyStop(), "");
  EXPECT_EQ(sent, 1);
  EXPECT_EQ(on, std::this_thread::get_id());
}

TEST(SessionControl, AnEmergencyStopAskedBeforeTheLinkIsUpIsSentWhenItIs) {
  SessionControl c;
  EXPECT_EQ(c.EmergencyStop(), "");
  int sent = 0;
  c.SetEmergencyStopper([&] { ++sent; });
  EXPECT_EQ(sent, 1);
  c.SetEmergencyStopper(nullptr);  // the session's link goes away
  EXPECT_EQ(c.EmergencyStop(), "");
  EXPECT_EQ(sent, 1);
}

TEST(SessionControl, BusCommandsMapOntoTheControl) {
  SessionControl c;
  int status = -1;
  std::string field, message;
  auto reply = [&](int s, const std::string& f, const std::string& m) {
    status = s;
    field = f;
    message = m;
  };
  cib::station_command cmd{};
  cmd.action = cib::station_command::JOG;
  EXPECT_FALSE(AnswerSessionCommand(c, cmd, reply));  // not a session command: left to the caller
  EXPECT_EQ(status, -1);
  cmd.action = cib::station_command::RESUME;
  ASSERT_TRUE(AnswerSessionCommand(c, cmd, reply));
  EXPECT_EQ(status, CIB_ERR_BUSY);
  EXPECT_EQ(field, "action");
  EXPECT_NE(message.find("not paused"), std::string::npos) << message;
  cmd.action = cib::station_command::PAUSE;
  ASSERT_TRUE(AnswerSessionCommand(c, cmd, reply));
  EXPECT_EQ(status, CIB_OK);
  EXPECT_TRUE(c.pause_requested());
  cmd.action = cib::station_command::STOP;  // during a session: a controlled, resumable abort
  ASSERT_TRUE(AnswerSessionCommand(c, cmd, reply));
  EXPECT_EQ(status, CIB_OK);
  EXPECT_EQ(c.stop_requested(), SessionControl::Stop::kAbort);
  EXPECT_NE(message.find("cib resume"), std::string::npos) << message;
  int sent = 0;
  c.SetEmergencyStopper([&] { ++sent; });
  cmd.action = cib::station_command::ESTOP;
  ASSERT_TRUE(AnswerSessionCommand(c, cmd, reply));
  EXPECT_EQ(status, CIB_OK);
  EXPECT_EQ(sent, 1);
  EXPECT_EQ(c.stop_requested(), SessionControl::Stop::kEmergency);
}

}  // namespace
}  // namespace cib::station
