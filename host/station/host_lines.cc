#include "host_lines.h"

#include <gpiod.h>

#include <cerrno>
#include <cstring>

namespace cib::station {
namespace {

class GpiodLine : public DigitalLine {
 public:
  GpiodLine(const std::string& spec, bool output, bool active_low, const std::string& consumer) {
    const size_t colon = spec.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == spec.size())
      throw GpioError("GPIO line \"" + spec + "\": expected CHIP:LINE, e.g. gpiochip0:17");
    const std::string chip_name = spec.substr(0, colon), line_name = spec.substr(colon + 1);
    chip_ = gpiod_chip_open_lookup(chip_name.c_str());
    if (!chip_) throw GpioError("GPIO chip \"" + chip_name + "\" not found (" + std::strerror(errno) + ")");
    char* end = nullptr;
    const unsigned long offset = std::strtoul(line_name.c_str(), &end, 10);
    line_ = (end && *end == '\0') ? gpiod_chip_get_line(chip_, static_cast<unsigned>(offset))
                                  : gpiod_chip_find_line(chip_, line_name.c_str());
    if (!line_) {
      gpiod_chip_close(chip_);
      throw GpioError("GPIO line \"" + line_name + "\" not found on chip \"" + chip_name + "\"");
    }
    const int flags = active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
    const int rc = output ? gpiod_line_request_output_flags(line_, consumer.c_str(), flags, 0)
                          : gpiod_line_request_input_flags(line_, consumer.c_str(), flags);
    if (rc != 0) {
      gpiod_chip_close(chip_);
      throw GpioError("GPIO line \"" + spec + "\" cannot be requested (" + std::strerror(errno) + "; in use?)");
    }
  }
  ~GpiodLine() override {
    gpiod_line_release(line_);
    gpiod_chip_close(chip_);
  }
  bool Read() override {
    const int v = gpiod_line_get_value(line_);
    if (v < 0) throw GpioError(std::string("GPIO read failed: ") + std::strerror(errno));
    return v == 1;
  }
  void Write(bool active) override {
    if (gpiod_line_set_value(line_, active ? 1 : 0) != 0)
      throw GpioError(std::string("GPIO write failed: ") + std::strerror(errno));
  }

 private:
  gpiod_chip* chip_ = nullptr;
  gpiod_line* line_ = nullptr;
};

}  // namespace

std::unique_ptr<DigitalLine> OpenGpioInput(const std::string& spec, bool active_low, const std::string& consumer) {
  return std::make_unique<GpiodLine>(spec, false, active_low, consumer);
}

std::unique_ptr<DigitalLine> OpenGpioOutput(const std::string& spec, bool active_low, const std::string& consumer) {
  return std::make_unique<GpiodLine>(spec, true, active_low, consumer);
}

OperatorButton::Request OperatorButton::Poll(int64_t now_us) {
  const bool raw = line_.Read();
  if (raw != last_raw_) {
    last_raw_ = raw;
    raw_since_us_ = now_us;
    return Request::kNone;
  }
  if (raw == stable_ || now_us - raw_since_us_ < debounce_us_) return Request::kNone;
  stable_ = raw;
  if (!stable_) return Request::kNone;  // release: nothing to do
  running_ = !running_;
  return running_ ? Request::kStart : Request::kPause;
}

}  // namespace cib::station
