// Emulator settings: flags, files and errors name the setting.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

extern "C" {
#include "settings.h"
}

namespace {

TEST(SimSettings, FlagsAndFile) {
  sim_settings s;
  sim_program p;
  settings_defaults(&s, &p);
  const char* path = "/tmp/cibfw_settings_test.conf";
  {
    std::ofstream f(path);
    f << "# comment\ngear-ratio = 10\nmiss-every = 3   # trailing comment\n";
  }
  std::string cfg = std::string("--config=") + path;
  char a0[] = "cibfw-sim", a2[] = "--switch-stuck", a3[] = "2", a4[] = "--speed=0";
  char* argv[] = {a0, cfg.data(), a2, a3, a4};
  ASSERT_EQ(settings_parse(&s, &p, 5, argv, stdout, stderr), 0);
  EXPECT_EQ(s.plant.gear_ratio, 10);
  EXPECT_EQ(s.plant.miss_every, 3);
  EXPECT_EQ(s.plant.switch_stuck, 2);
  EXPECT_EQ(p.speed, 0);
  std::remove(path);
}

TEST(SimSettings, ErrorsAreReported) {
  sim_settings s;
  sim_program p;
  settings_defaults(&s, &p);
  EXPECT_EQ(settings_set(&s, &p, "no-such-thing", "1"), -1);
  EXPECT_EQ(settings_set(&s, &p, "gear-ratio", "ten"), -2);
  char a0[] = "cibfw-sim", a1[] = "--bogus=1";
  char* argv[] = {a0, a1};
  EXPECT_EQ(settings_parse(&s, &p, 2, argv, stdout, stderr), -1);
}

TEST(SimSettings, ExampleFileLoads) {
  sim_settings s;
  sim_program p;
  settings_defaults(&s, &p);
  ASSERT_EQ(settings_load(&s, &p, CIBFW_EXAMPLE_CONF, stderr), 0);
  EXPECT_DOUBLE_EQ(s.plant.miss_probability, 0.02);
}

}  // namespace
