// SESSION/report.txt: what a session did, for the operator. The acquisition counts come from the
// session folder (CountSession), so the report says what is on disk whatever stopped the session
// (an abort, a fault, a crash before a resume); the timing, the link and the adjustments come from
// the run that writes it.
#ifndef CIB_STATION_SESSION_REPORT_H
#define CIB_STATION_SESSION_REPORT_H

#include <string>

#include "link/clock_sync.h"
#include "link/link.h"
#include "station/acquisition.h"
#include "station/session_store.h"

namespace cib::station {

struct ReportInput {
  std::string session_dir;
  std::string outcome;           // "complete", "stopped: ..."
  SessionCounts disk;            // CountSession(session_dir)
  AcquisitionSummary run;        // this run's summary (Acquisition::SoFar), good_stops included
  double emulator_speed = 1.0;   // x wall time
  link::ClockFit clock;
  link::LinkStats link;
};

// The report's text.
std::string ReportText(const ReportInput& in);
// Writes it atomically to path.
void WriteReport(const std::string& path, const ReportInput& in);

}  // namespace cib::station

#endif
