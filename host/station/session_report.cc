#include "station/session_report.h"

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "station/session_plan.h"

namespace cib::station {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

std::string Fmt(double v) {
  std::ostringstream o;
  o.precision(3);
  o << v;
  return o.str();
}

}  // namespace

std::string ReportText(const ReportInput& in) {
  const AcquisitionSummary& s = in.run;
  const SessionCounts& d = in.disk;
  std::ostringstream r;
  r << "CIB Station session report\n"
    << "session: " << in.session_dir << "\n"
    << "outcome: " << in.outcome << "\n\n"
    << "acquisition (counted in the session folder)\n"
    << "  stops with a stored frame: " << d.stops_with_frame << " of " << d.stops_planned << "\n"
    << "  stops with a usable frame: " << s.good_stops << "\n"
    << "  frames stored:             " << d.frames << "\n"
    << "  re-shot stops:             " << d.Events("reshoot") << "\n"
    << "  flagged stops:             " << d.Events("flagged") << "\n"
    << "  frames without a trigger:  " << d.Events("orphan_frame") << " (kept in frames/orphan-*.png)\n"
    << "  missed exposures:          " << d.Events("missed_exposure") << "\n"
    << "  firmware resets survived:  " << d.Events("firmware_reset") << "\n"
    << "  shutter-to-frame lag:      " << s.pairing_lag_ms << " ms\n"
    << (s.stop_wait_ms.empty() ? std::string()
                               : "  settled stop to next move: median " + Fmt(Median(s.stop_wait_ms)) + " ms, max " +
                                     Fmt(*std::max_element(s.stop_wait_ms.begin(), s.stop_wait_ms.end())) +
                                     " ms (stop-and-wait; of it the camera, trigger to exposure done: median " +
                                     Fmt(Median(s.exposure_ms)) + " ms)\n")
    << "  block shooting time:       I " << s.block_seconds[0] << " s, II " << s.block_seconds[1] << " s wall (x"
    << in.emulator_speed << " emulator speed); on the MCU clock I " << s.block_mcu_seconds[0] << " s, II "
    << s.block_mcu_seconds[1] << " s (program start to last trigger" << (s.resets ? ", since the last reset" : "")
    << "); physical limit " << s.block_limit_seconds[0] << " s (moves + settle + shutter)\n\n"
    << "link\n"
    << "  clock sync: residual " << in.clock.residual_us << " us, drift " << in.clock.drift_ppm()
    << " ppm, shortest round trip " << in.clock.min_rtt_us << " us\n"
    << "  frames: " << in.link.frames_ok << " good, " << in.link.crc_errors << " CRC errors, " << in.link.cobs_errors
    << " COBS errors; commands " << in.link.commands_sent << ", retransmits " << in.link.retransmits
    << "; event gaps " << in.link.gaps << ", resend requests " << in.link.resend_requests << "\n\n"
    << in.drive << "adjustments\n";
  for (const BlockSolution& b : s.solutions) {
    r << "  " << b.message << " (solve " << b.seconds << " s, " << b.latency_s
      << " s after the block's last frame) -> results/" << b.blocks << ".json";
    if (!b.report_files.empty()) r << ", plots/" << b.blocks << "/ (summary and plots, PNG and SVG)";
    r << "\n";
  }
  if (s.solutions.empty()) r << "  none\n";
  return r.str();
}

std::string DriveReportText(const StationConfig& config) {
  const AppliedDrive& a = config.applied_drive;
  std::ostringstream r;
  r << "drive\n  model: " << a.model_source << "\n";
  if (a.model && a.correct_stops) {
    const SessionPlan nominal = NominalPlanFromConfig(config), corrected = PlanFromConfig(config);
    int64_t largest = 0;
    for (size_t b = 0; b < nominal.stops.size(); ++b)
      for (size_t k = 0; k < nominal.stops[b].size(); ++k)
        largest = std::max<int64_t>(largest, std::abs(int64_t{corrected.stops[b][k]} - nominal.stops[b][k]));
    r << "  stops: corrected through the model to land on their nominal angles (largest correction " << largest
      << " microsteps = " << config.drive.Degrees(largest) * 60.0 << "'), approached from the same side\n";
  } else {
    r << "  stops: at their nominal microsteps\n";
  }
  r << "  initial alpha: " << (a.model ? "the model's angle of each stop" : "the nominal angle of each stop") << "\n";
  if (a.alpha_prior_deg > 0)
    r << "  alpha priors: sigma " << a.alpha_prior_deg << " deg, from " << a.prior_source << "\n\n";
  else
    r << "  alpha priors: " << a.prior_source << "\n\n";
  return r.str();
}

void WriteReport(const std::string& path, const ReportInput& in) { WriteFileAtomic(path, ReportText(in)); }

}  // namespace cib::station
