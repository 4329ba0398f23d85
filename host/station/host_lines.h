// Optional GPIO lines of the host computer (e.g. a Raspberry Pi beside the station): an operator
// button (start / pause), the MCU's reset line, and a direct camera trigger. Lines are given as
// "CHIP:LINE" where CHIP is a gpiochip name, path or number and LINE an offset or a line name
// ("gpiochip0:17", "gpiochip0:OPERATOR_BUTTON").
//
// The logic that uses the lines (debouncing the button, pulsing reset) talks to the DigitalLine
// interface, so it is tested without hardware; GpiodLine is the libgpiod (1.6 API) implementation.
// An absent chip or line is an error naming it (this also is what happens on a machine without
// GPIO, like the CI machines).
#ifndef CIB_STATION_HOST_LINES_H
#define CIB_STATION_HOST_LINES_H

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace cib::station {

class GpioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One digital line, input or output.
class DigitalLine {
 public:
  virtual ~DigitalLine() = default;
  virtual bool Read() = 0;              // input level (true = active)
  virtual void Write(bool active) = 0;  // output level
};

// Open a line with libgpiod. Throws GpioError naming the chip or line that is missing or busy.
std::unique_ptr<DigitalLine> OpenGpioInput(const std::string& spec, bool active_low, const std::string& consumer);
std::unique_ptr<DigitalLine> OpenGpioOutput(const std::string& spec, bool active_low, const std::string& consumer);

// The operator button: a press (stable for debounce_us after an edge) toggles between "start /
// continue" and "pause" requests. Call Poll regularly with the current time.
class OperatorButton {
 public:
  enum class Request { kNone, kStart, kPause };
  OperatorButton(DigitalLine& line, int64_t debounce_us) : line_(line), debounce_us_(debounce_us) {}
  // The request made by a press completed at now_us, or kNone.
  Request Poll(int64_t now_us);
  bool running() const { return running_; }

 private:
  DigitalLine& line_;
  int64_t debounce_us_;
  bool stable_ = false;        // debounced level
  bool last_raw_ = false;
  int64_t raw_since_us_ = 0;   // when the raw level last changed
  bool running_ = false;       // what the last press asked for
};

}  // namespace cib::station

#endif
