// `cib network` (docs/adjust.md "cib network"): simulated sessions, one set-up each in its own frame,
// merged by their coded targets; set-up poses from the closed-form similarity near the truth, the
// adjusted network within 3 sigma of it, and every refusal naming the session.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "adjustment.h"
#include "network_merge.h"
#include "simulate_network.h"

namespace cib::adjust {
namespace {

namespace fs = std::filesystem;

std::string Strip(const std::string& id) { return id.substr(id.find('/') + 1); }

// Set-up k of a simulated network as the session a station would have written: its blocks in its
// own frame, points without coordinates, one scale distance of its own (its two targets farthest
// apart), its coded targets "T<n>" with code n (a target renamed "T12@S3" is uncoded).
std::vector<SessionInput> SplitSessions(const Project& network, const NetworkTruth& truth) {
  std::map<std::string, std::array<double, 3>> xyz;
  for (size_t t = 0; t < truth.point_ids.size(); ++t) xyz[truth.point_ids[t]] = truth.points[t];
  std::vector<SessionInput> out;
  for (size_t k = 0; k < network.setups.size(); ++k) {
    SessionInput s;
    s.name = s.where = network.setups[k].id;
    Project& p = s.project;
    p.camera = network.camera;
    p.sigma_px = network.sigma_px;
    std::set<std::string> images, points;
    for (const BlockSpec& b : network.blocks) {
      if (b.setup != static_cast<int>(k)) continue;
      BlockSpec c = b;
      c.id = Strip(b.id);
      c.setup = 0;
      for (ImageSpec& im : c.images) images.insert(im.id), im.id = Strip(im.id);
      p.blocks.push_back(c);
    }
    for (const ObservationSpec& o : network.observations)
      if (images.count(o.image)) {
        ObservationSpec c = o;
        c.image = Strip(o.image);
        p.observations.push_back(c);
        points.insert(o.point);
      }
    std::string lo, hi;
    for (const std::string& id : points) {
      PointSpec pt;
      pt.id = id;
      p.points.push_back(pt);
      if (id.find('@') == std::string::npos) s.code_of_point[id] = std::stoi(id.substr(1));
      if (lo.empty() || xyz[id][0] < xyz[lo][0]) lo = id;
      if (hi.empty() || xyz[id][0] > xyz[hi][0]) hi = id;
    }
    const auto &a = xyz[lo], &b = xyz[hi];
    p.distances.push_back({lo, hi, std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2])), 1e-4});
    project::ValidateProject(p);
    s.adjusted = AdjustedCoordinates(p);
    out.push_back(std::move(s));
  }
  return out;
}

struct Simulated {
  NetworkTruth truth;
  std::vector<SessionInput> sessions;
};

Simulated Simulate(int setups, int weak_setup = -1, int weak_targets = 3, uint64_t seed = 2) {
  NetworkScenario sc;
  sc.setups = setups;
  sc.weak_setup = weak_setup;
  sc.weak_targets = weak_targets;
  sc.seed = seed;
  Simulated s;
  const Project network = MakeNetworkProject(sc, &s.truth);
  s.sessions = SplitSessions(network, s.truth);
  return s;
}

TEST(NetworkMerge, ClosedFormPosesAreNearTheTruthAndTheAdjustmentWithinSigma) {
  const Simulated sim = Simulate(3);
  std::vector<Placement> placed;
  const Project p = MergeSessions(sim.sessions, MergeOptions{}, &placed);
  ASSERT_EQ(p.setups.size(), 3u);
  ASSERT_EQ(placed.size(), 2u);
  for (const Placement& pl : placed) {
    EXPECT_GT(pl.common_targets, 10);
    EXPECT_NEAR(pl.scale, 1.0, 0.01);
    EXPECT_LT(pl.rms_m, 0.05);
  }
  // Closed form: a few cm and a few tenths of a degree from the truth.
  for (size_t k = 1; k < 3; ++k) {
    const SetupSpec& su = p.setups[k];
    const auto& t = sim.truth.setups[k];
    EXPECT_NEAR(su.x0_m, t[3], 0.05);
    EXPECT_NEAR(su.z0_m, t[5], 0.05);
    EXPECT_NEAR(su.phi_deg, RadToDeg(t[1]), 0.5);
    EXPECT_NEAR(su.omega_deg, RadToDeg(t[0]), 0.5);
  }
  // Coded targets are one point across the sessions; blocks and images are renamed by set-up.
  EXPECT_EQ(p.blocks[2].id, "S2/I");
  EXPECT_EQ(p.blocks[2].setup, 1);
  std::set<std::string> ids;
  for (const PointSpec& pt : p.points) ids.insert(pt.id);
  EXPECT_EQ(ids.size(), p.points.size());
  Adjustment adj(p);
  const SolveReport rep = adj.Solve();
  ASSERT_TRUE(rep.converged);
  EXPECT_NEAR(adj.statistics().sigma0, 1.0, 0.1);
  for (int s = 1; s < 3; ++s)
    for (int k = 0; k < 6; ++k) {
      const double sigma = adj.Sigma(adj.setup_params(s), k);
      ASSERT_GT(sigma, 0.0);
      EXPECT_LT(std::abs(adj.setup_params(s)[k] - sim.truth.setups[s][k]), 3.0 * sigma) << "set-up " << s << " coord " << k;
    }
}

void ExpectRefusal(const std::vector<SessionInput>& sessions, const std::string& session, const std::string& words) {
  try {
    MergeSessions(sessions, MergeOptions{});
    FAIL() << "no refusal: " << words;
  } catch (const NetworkError& e) {
    EXPECT_EQ(e.session(), session) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(NetworkMerge, RefusalsNameTheSession) {
  const Simulated sim = Simulate(2);
  std::vector<SessionInput> dup = sim.sessions;
  dup[1].name = dup[0].name;
  ExpectRefusal(dup, "S2", "duplicate set-up \"S1\"");
  std::vector<SessionInput> same = sim.sessions;
  same.push_back(same[1]);
  same[2].name = same[2].where = "S2-again";
  ExpectRefusal(same, "S2-again", "the same session as S2");
  std::vector<SessionInput> cam = sim.sessions;
  cam[1].project.camera.c += 5.0;
  ExpectRefusal(cam, "S2", "camera differs");
  std::vector<SessionInput> uncoded = sim.sessions;
  uncoded[1].code_of_point.clear();
  ExpectRefusal(uncoded, "S2", "no coded targets");
  ExpectRefusal({sim.sessions[0]}, "S1", "at least 2 sessions");
  const Simulated untied = Simulate(2, 1, 0);
  ExpectRefusal(untied.sessions, "S2", "no coded targets in common");
  const Simulated two = Simulate(2, 1, 2);
  ExpectRefusal(two.sessions, "S2", "only 2 coded target(s) in common");
}

// --- the command ---

struct CmdResult {
  int code;
  std::string out, err;
};

std::string Dir() {
  const std::string d = fs::temp_directory_path() / ("cib_network_test_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

CmdResult Cib(const std::string& args) {
  static int calls = 0;
  const std::string base = Dir() + "/call" + std::to_string(calls++);
  const int status = std::system((std::string(CIB_EXE) + " " + args + " >" + base + ".out 2>" + base + ".err").c_str());
  auto read = [](const std::string& f) {
    std::ifstream in(f);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  return {WEXITSTATUS(status), read(base + ".out"), read(base + ".err")};
}

// A session folder as the station writes it: project.json and session.json's targets with codes.
std::string WriteSession(const SessionInput& s, const std::string& root) {
  const std::string dir = root + "/" + s.name;
  fs::create_directories(dir);
  SaveProject(s.project, dir + "/project.json");
  nlohmann::json targets = nlohmann::json::array();
  for (const PointSpec& pt : s.project.points) {
    const auto it = s.code_of_point.find(pt.id);
    if (it != s.code_of_point.end()) targets.push_back({{"point", pt.id}, {"kind", "coded"}, {"code", it->second}});
    else targets.push_back({{"point", pt.id}, {"kind", "uncoded"}});
  }
  std::ofstream(dir + "/session.json") << nlohmann::json{{"targets", targets}}.dump(1) << "\n";
  return dir;
}

TEST(NetworkCommand, MergesAdjustsAndNamesTheWeakTie) {
  const Simulated sim = Simulate(3, 2, 3);
  const std::string root = Dir() + "/weak";
  std::string dirs;
  for (const SessionInput& s : sim.sessions) dirs += " " + WriteSession(s, root);
  const CmdResult r = Cib("network" + dirs + " --out " + root + "/network.json --result " + root + "/result.json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Project p = LoadProject(root + "/network.json");
  EXPECT_EQ(p.setups.size(), 3u);
  const project::Result res = project::LoadResult(root + "/result.json");
  ASSERT_EQ(res.setups.size(), 3u);
  EXPECT_NE(r.err.find("warning: tie"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("S3"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("WEAK"), std::string::npos) << r.out;
  int weak = 0;
  for (const project::TieResult& t : res.ties) weak += t.weak;
  EXPECT_EQ(weak, 1);
}

TEST(NetworkCommand, RefusesWithExit2NamingTheSession) {
  const Simulated sim = Simulate(2);
  const std::string root = Dir() + "/refuse";
  const std::string s1 = WriteSession(sim.sessions[0], root), s2 = WriteSession(sim.sessions[1], root);
  CmdResult r = Cib("network " + s1 + " " + s1 + " --out " + root + "/n.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("duplicate set-up"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(root + "/n.json"));
  fs::create_directories(root + "/empty");
  r = Cib("network " + s1 + " " + root + "/empty --out " + root + "/n.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(root + "/empty: no project.json"), std::string::npos) << r.err;
  r = Cib("network " + s1 + " " + root + "/nowhere --out " + root + "/n.json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("nowhere: not a session folder"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(root + "/n.json"));
  r = Cib("network " + s1 + " " + s2 + " --out " + root + "/n.json --quiet");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(root + "/n.json"));
}

}  // namespace
}  // namespace cib::adjust
