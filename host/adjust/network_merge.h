// Sessions (one set-up each) merged into one network project (docs/adjust.md "cib network"):
//  1. every session is a cib-project/1 of one set-up, in its own frame, with the codes of its coded
//     targets (session.json "targets"); coded targets are matched across sessions by their codes,
//     every other point stays the session's own ("S2/P07");
//  2. blocks and images are renamed "<set-up>/<id>", the set-up being the session's name;
//  3. the set-up poses are initialised in closed form: the first session is the datum; then, again
//     and again, the unplaced session with the most coded targets in common with the placed ones is
//     placed by the similarity (Umeyama 1991, Eigen::umeyama; the least-squares solution Horn's
//     method gives) of its own adjusted target coordinates onto theirs. The scale of that similarity
//     scales the session's radii, heights and coordinates, so a session's own scale need not agree.
// Every refusal is a NetworkError naming the session and what is wrong.
#ifndef CIB_ADJUST_NETWORK_MERGE_H
#define CIB_ADJUST_NETWORK_MERGE_H

#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "project.h"

namespace cib::adjust {

class NetworkError : public std::runtime_error {
 public:
  NetworkError(const std::string& session, const std::string& problem)
      : std::runtime_error(session + ": " + problem), session_(session) {}
  const std::string& session() const { return session_; }

 private:
  std::string session_;
};

struct SessionInput {
  std::string name;                         // set-up id (the session folder's name)
  std::string where;                        // what messages name (the folder)
  Project project;                          // one set-up, in its own frame
  std::map<std::string, int> code_of_point;  // coded targets: point id -> code
  std::map<std::string, std::array<double, 3>> adjusted;  // adjusted coordinates (session frame), by point id
};

struct MergeOptions {
  int min_common_targets = 3;  // a similarity needs 3 points not on a line
  bool levelled = false;       // every set-up but the first declares itself levelled
};

// How one set-up was placed: onto which placed targets, how many, with what fit.
struct Placement {
  std::string setup;
  int common_targets = 0;
  double scale = 1.0;
  double rms_m = 0.0;  // rms residual of the similarity over the common targets (project frame)
};

Project MergeSessions(const std::vector<SessionInput>& sessions, const MergeOptions& options,
                      std::vector<Placement>* placements = nullptr);

// The adjusted coordinates of every point of a one-set-up project (its own adjustment, no
// statistics). Throws InputError as the adjustment does.
std::map<std::string, std::array<double, 3>> AdjustedCoordinates(const Project& project);

}  // namespace cib::adjust

#endif  // CIB_ADJUST_NETWORK_MERGE_H
