#include "support/board_truth.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>

namespace cib::testing {

BoardAcceptance CompareWithTruth(const std::string& truth_json, const std::vector<calibrate::ImagePoints>& views,
                                 bool symmetric, int board_points) {
  std::ifstream in(truth_json);
  const nlohmann::json truth = nlohmann::json::parse(in);
  std::map<std::string, std::map<int, cv::Point2d>> exact;  // image -> point index -> uv
  for (const auto& o : truth["observations"])
    exact[o["image"].get<std::string>()][std::stoi(o["point"].get<std::string>().substr(1))] = {o["u"].get<double>(),
                                                                                                o["v"].get<double>()};
  BoardAcceptance a;
  a.views = static_cast<int>(truth["blocks"][0]["images"].size());
  for (const auto& [image, pts] : exact) a.in_frame += static_cast<int>(pts.size());
  double ss = 0, ss_ratio = 0;
  int n_ratio = 0;
  for (const calibrate::ImagePoints& v : views) {
    if (v.points.empty()) continue;
    ++a.views_detected;
    const auto& t = exact[v.image];
    auto truth_id = [&](const std::string& id, int turn) {
      const int k = std::stoi(id.substr(1));
      return turn ? board_points - 1 - k : k;
    };
    // The labelling of this view: as detected, or turned by 180 deg when the board allows it.
    int best_turn = 0, best_hits = -1;
    for (int turn = 0; turn <= (symmetric ? 1 : 0); ++turn) {
      int hits = 0;
      for (size_t i = 0; i < v.points.size(); ++i) {
        const auto it = t.find(truth_id(v.points[i], turn));
        hits += it != t.end() && cv::norm(v.uv[i] - it->second) < 1.0;
      }
      if (hits > best_hits) best_hits = hits, best_turn = turn;
    }
    for (size_t i = 0; i < v.points.size(); ++i) {
      const auto it = t.find(truth_id(v.points[i], best_turn));
      if (it == t.end() || cv::norm(v.uv[i] - it->second) >= 1.0) {
        ++a.wrong;
        continue;
      }
      ++a.found;
      const cv::Point2d d = v.uv[i] - it->second;
      ss += d.dot(d);
      a.max_px = std::max(a.max_px, std::hypot(d.x, d.y));
      if (v.sigma.size() == v.points.size() && v.sigma[i] > 0) {
        ss_ratio += d.dot(d) / (v.sigma[i] * v.sigma[i]);
        n_ratio += 2;
      }
    }
  }
  a.rms_px = a.found ? std::sqrt(ss / (2 * a.found)) : 0.0;
  a.rms_ratio = n_ratio ? std::sqrt(ss_ratio / n_ratio) : 0.0;
  return a;
}

}  // namespace cib::testing
