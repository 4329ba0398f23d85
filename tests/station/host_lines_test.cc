// Host GPIO lines: the button logic through a fake line, and clear errors for absent chips and
// lines (this machine has no GPIO chip, which is exactly the absent case).
#include <gtest/gtest.h>

#include "host_lines.h"

namespace cib::station {
namespace {

struct FakeLine : DigitalLine {
  bool level = false;
  bool Read() override { return level; }
  void Write(bool active) override { level = active; }
};

TEST(OperatorButton, APressTogglesStartAndPauseAfterDebouncing) {
  FakeLine line;
  OperatorButton button(line, 10000);
  int64_t t = 0;
  auto step = [&](bool level, int64_t dt) {
    line.level = level;
    OperatorButton::Request r = OperatorButton::Request::kNone;
    for (int64_t end = t + dt; t < end; t += 1000) {
      const auto q = button.Poll(t);
      if (q != OperatorButton::Request::kNone) {
        EXPECT_EQ(r, OperatorButton::Request::kNone) << "two requests from one press";
        r = q;
      }
    }
    return r;
  };
  EXPECT_EQ(step(false, 50000), OperatorButton::Request::kNone);
  EXPECT_EQ(step(true, 50000), OperatorButton::Request::kStart);
  EXPECT_EQ(step(false, 50000), OperatorButton::Request::kNone);
  // Contact bounce: 3 ms pulses never last the debounce time.
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(step(true, 3000), OperatorButton::Request::kNone);
    EXPECT_EQ(step(false, 3000), OperatorButton::Request::kNone);
  }
  EXPECT_TRUE(button.running());
  EXPECT_EQ(step(true, 50000), OperatorButton::Request::kPause);
  EXPECT_FALSE(button.running());
}

TEST(HostLines, AnAbsentChipOrLineIsNamed) {
  try {
    OpenGpioInput("gpiochip7:17", false, "cib-test");
    FAIL() << "a GPIO chip was found; this test expects a machine without gpiochip7";
  } catch (const GpioError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("GPIO chip \"gpiochip7\" not found", 0), 0u) << e.what();
  }
  try {
    OpenGpioOutput("17", false, "cib-test");
    FAIL();
  } catch (const GpioError& e) {
    EXPECT_STREQ(e.what(), "GPIO line \"17\": expected CHIP:LINE, e.g. gpiochip0:17");
  }
}

}  // namespace
}  // namespace cib::station
