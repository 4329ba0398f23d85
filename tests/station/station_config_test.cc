// Station configuration: defaults, conversions, and a one-line error naming the key for every kind
// of bad value.
#include <gtest/gtest.h>

#include "station_config.h"

namespace cib::station {
namespace {

std::string ErrorOf(const std::string& toml) {
  try {
    ParseStationConfig(toml, "station.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(StationConfig, EmptyDocumentGivesTheDefaults) {
  const StationConfig c = ParseStationConfig("", "station.toml");
  EXPECT_EQ(c.port, "auto");
  EXPECT_EQ(c.drive.MicrostepsPerBarRev(), 3200 * 90);
  EXPECT_EQ(c.stops_per_block, 30);
  EXPECT_EQ(c.blocks, 2);
}

TEST(StationConfig, ReadsEverySection) {
  const StationConfig c = ParseStationConfig(R"(
[station]
port = "/dev/pts/7"
[mechanics]
microsteps_per_rev = 6400
gear_ratio = 50
max_speed_deg_s = 20
acceleration_deg_s2 = 40.5
backlash_takeup_deg = 0.25
approach_direction = -1
[homing]
direction = 1
fast_speed_deg_s = 12
slow_speed_deg_s = 0.5
[trigger]
settle_ms = 800
retries = 3
[camera]
source = "files:/data/frames"
max_reshoots = 1
[blocks]
positions_deg = [0, 90, 180, 270]
count = 1
[output]
folder = "/tmp/s"
)",
                                             "station.toml");
  EXPECT_EQ(c.port, "/dev/pts/7");
  EXPECT_EQ(c.drive.MicrostepsPerBarRev(), 320000);
  EXPECT_DOUBLE_EQ(c.acceleration_deg_s2, 40.5);
  EXPECT_EQ(c.approach_direction, -1);
  EXPECT_EQ(c.homing_direction, 1);
  EXPECT_DOUBLE_EQ(c.settle_ms, 800.0);
  EXPECT_EQ(c.trigger_retries, 3);
  EXPECT_EQ(c.camera_source, "files:/data/frames");
  EXPECT_EQ(c.stops_per_block, 4);
  EXPECT_EQ(c.blocks, 1);
}

TEST(StationConfig, BadValuesNameTheKey) {
  EXPECT_EQ(ErrorOf("[mechanics]\ngear_ratio = -3\n"),
            "station.toml: mechanics.gear_ratio: must be an integer in 1 .. 10000 (got -3)");
  EXPECT_EQ(ErrorOf("[mechanics]\ngear_ratio = \"ninety\"\n"), "station.toml: mechanics.gear_ratio: must be an integer");
  EXPECT_EQ(ErrorOf("[mechanics]\nmax_speed_deg_s = 0\n"),
            "station.toml: mechanics.max_speed_deg_s: must be in 0.001 .. 3600 (got 0)");
  EXPECT_EQ(ErrorOf("[mechanics]\ngear_raito = 90\n"), "station.toml: mechanics.gear_raito: unknown key");
  EXPECT_EQ(ErrorOf("[mechanic]\ngear_ratio = 90\n"), "station.toml: mechanic: unknown section");
  EXPECT_EQ(ErrorOf("[homing]\ndirection = 0\n"), "station.toml: homing.direction: must be +1 or -1 (got 0)");
  EXPECT_EQ(ErrorOf("[homing]\nfast_speed_deg_s = 1\nslow_speed_deg_s = 2\n"),
            "station.toml: homing.slow_speed_deg_s: must not exceed homing.fast_speed_deg_s");
  EXPECT_EQ(ErrorOf("[camera]\nsource = \"webcam\"\n"),
            "station.toml: camera.source: must be \"synthetic\", \"gphoto2:\" (or gphoto2:MODEL, gphoto2:usb:BUS,DEV), "
            "\"aravis:\" (or aravis:DEVICE-ID), \"v4l2:/dev/videoN\", \"gstreamer:PIPELINE\" or \"files:DIR\" (got \"webcam\")");
  EXPECT_EQ(ErrorOf("[blocks]\npositions_deg = [0, 400]\n"),
            "station.toml: blocks.positions_deg[1]: must be in 0 .. 360 (degrees)");
  EXPECT_EQ(ErrorOf("[station]\nport = \"/dev/ttyS0\"\n"),
            "station.toml: station.port: refusing /dev/ttyS0: on-board UARTs are consoles here, not the station");
  EXPECT_EQ(ErrorOf("[mechanics]\nmicrosteps_per_rev = 1000000\ngear_ratio = 2000\n"),
            "station.toml: mechanics.gear_ratio: microsteps_per_rev * gear_ratio must stay below 2^30 (positions "
            "are int32 microsteps)");
}

TEST(StationConfig, ATetheredCameraAndItsTriggerMode) {
  const StationConfig c = ParseStationConfig(R"(
[camera]
source = "gphoto2:usb:001,007"
keep_on_card = true
busy_timeout_s = 30
[trigger]
mode = "usb"
)",
                                             "station.toml");
  EXPECT_EQ(c.camera_source, "gphoto2:usb:001,007");
  EXPECT_TRUE(c.keep_on_card);
  EXPECT_DOUBLE_EQ(c.busy_timeout_s, 30.0);
  EXPECT_TRUE(c.trigger_usb);
  EXPECT_FALSE(ParseStationConfig("[camera]\nsource = \"gphoto2:Nikon DSC D750\"\n", "station.toml").trigger_usb);
  EXPECT_NE(ErrorOf("[trigger]\nmode = \"wifi\"\n").find("station.toml: trigger.mode: must be \"cable\""), std::string::npos);
  EXPECT_NE(ErrorOf("[trigger]\nmode = \"usb\"\n").find("trigger.mode: \"usb\" needs a gphoto2: camera"), std::string::npos);
  EXPECT_NE(ErrorOf("[camera]\nsource = \"gphoto2:usb:1,7\"\n").find("camera.source: the port must be usb:BUS,DEV"),
            std::string::npos);
  EXPECT_NE(ErrorOf("[camera]\nkeep_on_card = 1\n").find("camera.keep_on_card: must be true or false"), std::string::npos);
}

TEST(StationConfig, AGenICamCameraIsTriggeredBySoftwareAndTheModesMatchTheirCameras) {
  const StationConfig c = ParseStationConfig(R"(
[camera]
source = "aravis:Aravis-Fake-GV01"
trigger_line = "Line1"
exposure_us = 2500
gain = "auto"
[trigger]
mode = "software"
)",
                                             "station.toml");
  EXPECT_TRUE(c.trigger_usb);
  EXPECT_EQ(c.trigger_line, "Line1");
  EXPECT_EQ(c.exposure_us.kind, capture::CameraSetting::Kind::kValue);
  EXPECT_DOUBLE_EQ(c.exposure_us.value, 2500.0);
  EXPECT_EQ(c.gain.kind, capture::CameraSetting::Kind::kAuto);
  EXPECT_EQ(ErrorOf("[camera]\nsource = \"aravis:\"\n[trigger]\nmode = \"usb\"\n"),
            "station.toml: trigger.mode: \"usb\" needs a gphoto2: camera ([camera] source); an aravis: camera is "
            "triggered with \"software\" (got \"aravis:\")");
  EXPECT_EQ(ErrorOf("[camera]\nsource = \"gphoto2:\"\n[trigger]\nmode = \"software\"\n"),
            "station.toml: trigger.mode: \"software\" needs an aravis: camera ([camera] source); a gphoto2: camera is "
            "triggered with \"usb\" (got \"gphoto2:\")");
  EXPECT_EQ(ErrorOf("[camera]\nexposure_us = \"long\"\n"),
            "station.toml: camera.exposure_us: must be a number in 0 .. 3.6e+09 or \"auto\" (got \"long\")");
  EXPECT_EQ(ErrorOf("[camera]\ntrigger_line = \"\"\n"),
            "station.toml: camera.trigger_line: must name the camera's trigger input (e.g. \"Line0\")");
}

// What a session records (StationConfigToml) reads back to the configuration it ran with, every key.
TEST(StationConfig, TheWrittenConfigurationReadsBackToTheSameOne) {
  const std::string given = R"(
[station]
port = "/dev/pts/7"
[mechanics]
gear_ratio = 50
acceleration_deg_s2 = 40.5
approach_direction = -1
[trigger]
mode = "usb"
settle_ms = 350.25
[camera]
source = "gphoto2:Nikon DSC \"D750\""
keep_on_card = true
exposure_us = 0.1
[blocks]
positions_deg = [0, 10.5, 200]
[output]
folder = "sessions\\field"
)";
  const StationConfig a = ParseStationConfig(given, "station.toml");
  const std::string written = StationConfigToml(a);
  const StationConfig b = ParseStationConfig(written, "recorded station.toml");
  EXPECT_EQ(StationConfigToml(b), written);
  EXPECT_EQ(b.port, "/dev/pts/7");
  EXPECT_EQ(b.drive.gear_ratio, 50);
  EXPECT_DOUBLE_EQ(b.acceleration_deg_s2, 40.5);
  EXPECT_EQ(b.approach_direction, -1);
  EXPECT_TRUE(b.trigger_usb);
  EXPECT_DOUBLE_EQ(b.settle_ms, 350.25);
  EXPECT_EQ(b.camera_source, "gphoto2:Nikon DSC \"D750\"");
  EXPECT_TRUE(b.keep_on_card);
  EXPECT_TRUE(b.exposure_us == a.exposure_us);
  EXPECT_EQ(b.positions_deg, (std::vector<double>{0, 10.5, 200}));
  EXPECT_EQ(b.stops_per_block, 3);
  EXPECT_EQ(b.output_folder, "sessions\\field");
  // Defaults are written too: a default session's record is not empty.
  const std::string defaults = StationConfigToml(StationConfig{});
  EXPECT_NE(defaults.find("[trigger]\nmode = \"cable\"\n"), std::string::npos) << defaults;
  EXPECT_NE(defaults.find("stops = 30\n"), std::string::npos) << defaults;
  EXPECT_EQ(defaults.find("exposure_us"), std::string::npos) << "a setting not given stays out: " << defaults;
}

TEST(StationConfig, SyntaxErrorsGiveLineAndColumn) {
  const std::string e = ErrorOf("[mechanics]\ngear_ratio = = 3\n");
  EXPECT_EQ(e.rfind("station.toml:2:", 0), 0u) << e;
}

TEST(StationConfig, MissingFileIsAClearError) {
  try {
    LoadStationConfig("/nonexistent/station.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/station.toml: cannot read the station configuration");
  }
}

TEST(Drive, ConvertsBetweenDegreesAndMicrosteps) {
  Drive d{3200, 90};
  EXPECT_EQ(d.Microsteps(12.0), 9600);
  EXPECT_DOUBLE_EQ(d.Degrees(9600), 12.0);
  EXPECT_EQ(d.Microsteps(360.0), 288000);
  EXPECT_NEAR(d.ResolutionDeg(), 0.00125, 1e-12);
  // Round trip of every stop of a 30-stop block within half a microstep.
  for (int k = 0; k < 30; ++k) EXPECT_NEAR(d.Degrees(d.Microsteps(k * 12.0)), k * 12.0, d.ResolutionDeg() / 2);
}

}  // namespace
}  // namespace cib::station
