#include "emulator_truth.h"

#include <nlohmann/json.hpp>

#include <fstream>

namespace cib::station {

void EmulatorTruthLog::ReadNew() {
  std::ifstream f(path_, std::ios::binary);
  if (!f) return;
  f.seekg(0, std::ios::end);
  const uint64_t size = static_cast<uint64_t>(f.tellg());
  if (size < offset_) offset_ = 0;  // a new file under the same name
  f.seekg(static_cast<std::streamoff>(offset_));
  std::string line;
  while (std::getline(f, line)) {
    if (f.eof()) break;  // a line still being written: read it next time
    offset_ += line.size() + 1;
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      Press p;
      p.t32 = j.at("t32").get<uint32_t>();
      p.ticks_per_us = j.at("ticks_per_us").get<uint32_t>();
      p.bar_error = j.at("bar_error").get<double>();
      presses_.push_back(p);
    } catch (const nlohmann::json::exception&) {
      // not a press record: skip it
    }
  }
}

std::optional<double> EmulatorTruthLog::BarErrorSteps(int64_t t_trigger_mcu_us) {
  ReadNew();
  for (auto it = presses_.rbegin(); it != presses_.rend(); ++it) {
    // t_trigger_us = floor(ticks / ticks_per_us), and the MCU's ticks are the emulator's mod 2^32.
    const uint32_t low = static_cast<uint32_t>(static_cast<uint64_t>(t_trigger_mcu_us) * it->ticks_per_us);
    if (static_cast<uint32_t>(it->t32 - low) < it->ticks_per_us) return it->bar_error;
  }
  return std::nullopt;
}

}  // namespace cib::station
