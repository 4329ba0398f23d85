// The online adjustment of a session: as soon as a block is complete its observations are adjusted
// (block I alone), and after block II both together, warm-started from block I's solution.
#ifndef CIB_STATION_BLOCK_ADJUSTER_H
#define CIB_STATION_BLOCK_ADJUSTER_H

#include <functional>
#include <string>
#include <vector>

#include "project/project.h"
#include "project/result.h"

namespace cib::station {

struct BlockSolution {
  std::string blocks;          // "I" or "I+II"
  project::Result result;      // cib-result/1
  bool converged = false;
  int iterations = 0;
  double sigma0 = 0.0;
  int redundancy = 0;
  int n_points = 0, n_observations = 0, n_rejected = 0;
  double mean_point_sigma_m = 0.0;  // mean of sqrt(sx^2 + sy^2 + sz^2)
  double max_point_sigma_m = 0.0;   // the largest of them (the worst point)
  double seconds = 0.0;             // solve and statistics (wall time)
  double latency_s = 0.0;           // from the block's last frame to this solution, written and published (s)
  std::vector<std::string> report_files;  // summary and plots written (AdjustBlocks' report_dir)
  std::string report_error;         // why the plots could not be drawn ("" = they were)
  double report_seconds = 0.0;      // writing them (wall time)
  std::string message;              // one line: "I+II: converged, sigma0 0.231, 1644 obs, 3 rejected"
  // With alpha_covariance asked: the a-posteriori covariance of the circular images' alpha (deg^2),
  // rows in the order of alpha_images (blocks and images as in the result). The alpha of one
  // adjustment are correlated (a block's common rotation, its link with phi0): a fit to them needs it.
  std::vector<std::string> alpha_images;
  std::vector<std::vector<double>> alpha_covariance_deg2;
};

// Adjust the blocks `block_ids` of a project (other blocks and their observations are left out;
// points seen only there too: project::Restrict). warm_start, if not null, is a result whose values
// become the initial values. alpha_prior_deg > 0 adds every image's alpha (known from the drive's
// microsteps) as a weighted observation with that sigma, as the station knows it to the drive's
// resolution. Data snooping rejects gross errors. Throws adjust::InputError for a project the engine
// refuses (e.g. no scale), with the engine's one-line message.
// progress, if given, is told of each step as it starts: (step 0 .. steps-1, steps, what), and
// (steps, steps, "done") at the end. report_dir, if not empty, gets the adjustment's report
// (adjust/report.h: summary.txt and the plots, PNG and SVG); a plot that cannot be drawn is
// reported in report_error, not thrown: the solution stands. measurement, if given, is the
// measurement's record (the project document's "measurement"): its points left out for weak rays
// are explained in the message.
using AdjustProgress = std::function<void(int step, int steps, const std::string& what)>;
// The project with every circular block's alpha as a weighted observation of sigma (cib-project/1
// block "prior": {"alpha": sigma}); sigma <= 0 leaves the project as it is.
project::Project WithAlphaPriors(project::Project project, double sigma_deg);
// The project with every block's alpha prior removed (to see the alpha the images alone give).
project::Project WithoutAlphaPriors(project::Project project);
// alpha_covariance: fill BlockSolution's alpha_images and alpha_covariance_deg2.
BlockSolution AdjustBlocks(const project::Project& project, const std::vector<std::string>& block_ids,
                           const project::Result* warm_start, double alpha_prior_deg,
                           const AdjustProgress& progress = nullptr, const std::string& report_dir = "",
                           const nlohmann::json& measurement = nullptr, bool alpha_covariance = false);

}  // namespace cib::station

#endif
