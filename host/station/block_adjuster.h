// The online adjustment of a session: as soon as a block is complete its observations are adjusted
// (block I alone), and after block II both together, warm-started from block I's solution.
#ifndef CIB_STATION_BLOCK_ADJUSTER_H
#define CIB_STATION_BLOCK_ADJUSTER_H

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace cib::station {

struct BlockSolution {
  std::string blocks;          // "I" or "I+II"
  nlohmann::json result;       // cib-result/1
  bool converged = false;
  int iterations = 0;
  double sigma0 = 0.0;
  int redundancy = 0;
  int n_points = 0, n_observations = 0, n_rejected = 0;
  double mean_point_sigma_m = 0.0;  // mean of sqrt(sx^2 + sy^2 + sz^2)
  double seconds = 0.0;             // solve and statistics (wall time)
  double latency_s = 0.0;           // from the block's last frame to this solution, written and published (s)
  std::vector<std::string> report_files;  // summary and plots written (AdjustBlocks' report_dir)
  std::string report_error;         // why the plots could not be drawn ("" = they were)
  double report_seconds = 0.0;      // writing them (wall time)
  std::string message;              // one line: "I+II: converged, sigma0 0.231, 1644 obs, 3 rejected"
};

// Adjust the blocks `block_ids` of a cib-project/1 document (other blocks and their observations
// are left out; points seen only there too). warm_start, if not null, is a cib-result/1 whose values
// become the initial values. alpha_prior_deg > 0 adds every image's alpha (known from the drive's
// microsteps) as a weighted observation with that sigma, as the station knows it to the drive's
// resolution. Data snooping rejects gross errors. Throws adjust::InputError for a project the engine
// refuses (e.g. no scale), with the engine's one-line message.
// progress, if given, is told of each step as it starts: (step 0 .. steps-1, steps, what), and
// (steps, steps, "done") at the end. report_dir, if not empty, gets the adjustment's report
// (adjust/report.h: summary.txt and the plots, PNG and SVG); a plot that cannot be drawn is
// reported in report_error, not thrown: the solution stands.
using AdjustProgress = std::function<void(int step, int steps, const std::string& what)>;
BlockSolution AdjustBlocks(const nlohmann::json& project, const std::vector<std::string>& block_ids,
                           const nlohmann::json* warm_start, double alpha_prior_deg,
                           const AdjustProgress& progress = nullptr, const std::string& report_dir = "");

}  // namespace cib::station

#endif
