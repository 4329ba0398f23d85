// `cib network SESSION_DIR... --out PROJECT.json [--result RESULT.json]`: sessions (one set-up each)
// merged into one network project (adjust/network_merge.h), then, with --result, adjusted with
// every statistic and each set-up's pose and tie reported (docs/adjust.md "cib network").
// Exit 0 written (and converged), 1 not converged (result still written), 2 a session refused: one
// line naming the session and what is wrong, nothing written.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "adjustment.h"
#include "commands.h"
#include "network_merge.h"

namespace {

namespace fs = std::filesystem;
using namespace cib::adjust;

// The codes of a session's coded targets: session.json "targets" [{"point", "kind", "code"}].
std::map<std::string, int> ReadCodes(const fs::path& dir, const std::string& where) {
  std::map<std::string, int> codes;
  const fs::path path = dir / "session.json";
  std::ifstream in(path);
  if (!in) return codes;
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
    for (const nlohmann::json& t : doc.value("targets", nlohmann::json::array()))
      if (t.value("kind", "") == "coded") codes[t.at("point").get<std::string>()] = t.at("code").get<int>();
  } catch (const nlohmann::json::exception& e) {
    throw NetworkError(where, "session.json: targets: " + std::string(e.what()));
  }
  return codes;
}

SessionInput ReadSession(const std::string& dir_text) {
  const fs::path dir = fs::path(dir_text).lexically_normal();
  SessionInput s;
  s.where = dir_text;
  s.name = (dir.filename().empty() ? dir.parent_path().filename() : dir.filename()).string();
  if (!fs::is_directory(dir)) throw NetworkError(s.where, "not a session folder");
  if (!fs::exists(dir / "project.json")) throw NetworkError(s.where, "no project.json (run `cib measure` on it first)");
  try {
    s.project = LoadProject((dir / "project.json").string());
  } catch (const InputError& e) {
    throw NetworkError(s.where, std::string("project.json: ") + e.what());
  }
  s.code_of_point = ReadCodes(dir, s.where);
  if (!s.project.setups.empty() || s.code_of_point.empty()) return s;  // refused by MergeSessions, by name
  try {
    s.adjusted = AdjustedCoordinates(s.project);
  } catch (const InputError& e) {
    throw NetworkError(s.where, std::string("its own adjustment: ") + e.what());
  }
  return s;
}

int RunNetwork(const std::vector<std::string>& dirs, const std::string& out_path, const std::string& result_path,
               const MergeOptions& merge, bool quiet) {
  try {
    std::vector<SessionInput> sessions;
    for (const std::string& d : dirs) {
      if (!quiet) std::cerr << "cib network: reading " << d << "\n";
      sessions.push_back(ReadSession(d));
    }
    std::vector<Placement> placements;
    const Project project = MergeSessions(sessions, merge, &placements);
    if (!quiet)
      for (const Placement& pl : placements)
        std::cerr << "cib network: placed " << pl.setup << " on " << pl.common_targets << " common coded targets (scale "
                  << pl.scale << ", rms " << pl.rms_m << " m)\n";
    cib::project::SaveProject(project, out_path);
    if (result_path.empty()) return cib::cli::kExitOk;
    Adjustment adj(project);
    const SolveReport rep = adj.Solve();
    std::ofstream out(result_path);
    if (!out) throw InputError("--result", "cannot write " + result_path);
    const cib::project::Result result = adj.MakeResult(rep);
    out << cib::project::ResultToJson(result) << "\n";
    if (!quiet) {
      std::cout << (rep.converged ? "converged" : "NOT converged") << " in " << rep.iterations << " iterations, sigma0 = "
                << adj.statistics().sigma0 << ", redundancy = " << adj.statistics().redundancy << "\n"
                << SetupsText(adj);
    }
    for (const std::string& w : result.warnings)
      if (w.rfind("tie ", 0) == 0) std::cerr << "cib network: warning: " << w << "\n";
    return rep.converged ? cib::cli::kExitOk : cib::cli::kExitNotConverged;
  } catch (const NetworkError& e) {
    std::cerr << "cib network: " << e.what() << "\n";
  } catch (const InputError& e) {
    std::cerr << "cib network: " << e.what() << "\n";
  }
  return cib::cli::kExitInvalidInput;
}

cib::cli::CommandRegistrar reg("network", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("network", cib::cli::Summary("network"));
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto result = std::make_shared<std::string>();
  auto merge = std::make_shared<MergeOptions>();
  auto quiet = std::make_shared<bool>(false);
  cmd->add_option("sessions", *dirs, "session folders (project.json, session.json), one set-up each; the first is the datum")
      ->required();
  cmd->add_option("--out", *out, "the network's cib-project/1 to write")->required();
  cmd->add_option("--result", *result, "also adjust the network and write its cib-result/1 here");
  cmd->add_flag("--levelled", merge->levelled, "every set-up but the first was levelled (4 pose parameters)");
  cmd->add_option("--min-common", merge->min_common_targets, "coded targets a session must share to be placed")
      ->capture_default_str();
  cmd->add_flag("--quiet", *quiet, "no progress or summary");
  return [=]() { return RunNetwork(*dirs, *out, *result, *merge, *quiet); };
});

}  // namespace
