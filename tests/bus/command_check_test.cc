// Range checks of bus commands: each field of each action at and beyond its bounds.
#include <gtest/gtest.h>

#include <cmath>

#include "cib/codes.h"
#include "command_check.h"

using cib::station_command;
using namespace cib::bus;

namespace {

station_command Cmd(int8_t action) {
  station_command c{};
  c.action = action;
  c.client = "test";
  return c;
}

TEST(CommandCheck, ArgumentFreeActionsPass) {
  for (int8_t a : {station_command::HOME, station_command::STOP, station_command::ESTOP, station_command::PAUSE,
                   station_command::RESUME, station_command::ABORT, station_command::STATUS, station_command::CLEAR_FAULT})
    EXPECT_TRUE(CheckCommand(Cmd(a)).ok()) << ActionName(a);
}

TEST(CommandCheck, UnknownActionIsRefused) {
  const CommandCheck r = CheckCommand(Cmd(42));
  EXPECT_EQ(r.status, CIB_ERR_BAD_ARGUMENT);
  EXPECT_EQ(r.field, "action");
  EXPECT_NE(r.message.find("42"), std::string::npos);
}

TEST(CommandCheck, JogAngleAndRelative) {
  station_command c = Cmd(station_command::JOG);
  c.angle_deg = 360;
  EXPECT_TRUE(CheckCommand(c).ok());
  c.angle_deg = -360;
  EXPECT_TRUE(CheckCommand(c).ok());
  c.angle_deg = 360.5;
  CommandCheck r = CheckCommand(c);
  EXPECT_EQ(r.field, "angle_deg");
  EXPECT_NE(r.message.find("360.5"), std::string::npos) << r.message;
  c.angle_deg = std::nan("");
  EXPECT_EQ(CheckCommand(c).field, "angle_deg");
  c.angle_deg = 10;
  c.relative = 2;
  EXPECT_EQ(CheckCommand(c).field, "relative");
}

TEST(CommandCheck, RunBlockRanges) {
  station_command c = Cmd(station_command::RUN_BLOCK);
  c.block = 1;
  c.n_stops = 30;
  c.stop = 29;
  EXPECT_TRUE(CheckCommand(c).ok());
  c.stop = 30;
  EXPECT_EQ(CheckCommand(c).field, "stop");
  c.stop = 0;
  c.n_stops = 0;
  EXPECT_EQ(CheckCommand(c).field, "n_stops");
  c.n_stops = 1001;
  EXPECT_EQ(CheckCommand(c).field, "n_stops");
  c.n_stops = 30;
  c.block = -1;
  EXPECT_EQ(CheckCommand(c).field, "block");
  CommandLimits lim;
  lim.max_block = 1;
  c.block = 2;
  EXPECT_EQ(CheckCommand(c, lim).field, "block");
}

TEST(CommandCheck, ShootRanges) {
  station_command c = Cmd(station_command::SHOOT);
  c.block = 0;
  c.stop = 5;
  c.angle_deg = 359.9;
  EXPECT_TRUE(CheckCommand(c).ok());
  c.angle_deg = 360;
  EXPECT_EQ(CheckCommand(c).field, "angle_deg");
  c.angle_deg = 0;
  c.stop = -1;
  EXPECT_EQ(CheckCommand(c).field, "stop");
}

TEST(CommandCheck, OverlongClientIsRefused) {
  station_command c = Cmd(station_command::HOME);
  c.client.assign(500, 'x');
  EXPECT_EQ(CheckCommand(c).field, "client");
}

}  // namespace
