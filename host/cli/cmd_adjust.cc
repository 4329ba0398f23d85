// `cib adjust PROJECT.json --out RESULT.json`: the spec's contract (cib-project/1 in, cib-result/1
// out; exit 0 converged, 1 not converged with the result still written, 2 invalid input with a
// one-line message naming the field and no result file).
#include <fstream>
#include <iostream>

#include "adjustment.h"
#include "commands.h"

namespace {

int RunAdjust(const std::string& project_path, const std::string& out_path, const std::string& warm_start,
              bool snoop, bool no_stats, bool verbose, bool quiet, int max_iterations, bool no_staged) {
  using namespace cib::adjust;
  try {
    Project project = LoadProject(project_path);
    for (const std::string& w : project.warnings) std::cerr << "cib adjust: warning: " << w << "\n";
    if (!warm_start.empty()) cib::project::ApplyWarmStart(cib::project::LoadResult(warm_start, "--warm-start"), &project);
    AdjustOptions options;
    options.snooping = snoop;
    options.statistics = !no_stats;
    options.verbose = verbose;
    options.max_iterations = max_iterations;
    options.staged_fallback = !no_staged;
    Adjustment adj(std::move(project), options);
    SolveReport rep = adj.Solve();
    int rejected = 0;
    if (rep.converged && snoop) rejected = adj.Snoop();
    std::ofstream out(out_path);
    if (!out) throw InputError("--out", "cannot write " + out_path);
    const cib::project::Result result = adj.MakeResult(rep);
    out << cib::project::ResultToJson(result) << "\n";
    for (const std::string& w : result.warnings)  // a network's weak ties (docs/adjust.md "Set-ups")
      if (w.rfind("tie ", 0) == 0) std::cerr << "cib adjust: warning: " << w << "\n";
    if (!quiet) {
      std::cout << (rep.converged ? "converged" : "NOT converged") << " in " << rep.iterations << " iterations"
                << (rep.staged ? " (staged)" : "") << ", sigma0 = " << adj.statistics().sigma0
                << ", redundancy = " << adj.statistics().redundancy;
      if (snoop) std::cout << ", rejected = " << rejected;
      std::cout << ", " << rep.seconds << " s\n";
    }
    return rep.converged ? cib::cli::kExitOk : cib::cli::kExitNotConverged;
  } catch (const InputError& e) {
    std::cerr << "cib adjust: " << e.what() << "\n";
    return cib::cli::kExitInvalidInput;
  }
}

cib::cli::CommandRegistrar reg("adjust", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("adjust", cib::cli::Summary("adjust"));
  auto project = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto warm = std::make_shared<std::string>();
  auto snoop = std::make_shared<bool>(false);
  auto no_stats = std::make_shared<bool>(false);
  auto verbose = std::make_shared<bool>(false);
  auto quiet = std::make_shared<bool>(false);
  auto max_it = std::make_shared<int>(100);
  auto no_staged = std::make_shared<bool>(false);
  cmd->add_option("--max-iterations", *max_it, "iteration limit of the solver")->capture_default_str();
  cmd->add_flag("--no-staged", *no_staged, "no staged fallback (thesis 6.1) when the direct solve fails");
  cmd->add_option("project", *project, "cib-project/1 JSON file")->required();
  cmd->add_option("--out", *out, "cib-result/1 JSON file to write")->required();
  cmd->add_option("--warm-start", *warm, "previous cib-result/1: initial values by id");
  cmd->add_flag("--snoop", *snoop, "data snooping with iterative rejection (alpha 0.001)");
  cmd->add_flag("--no-stats", *no_stats, "skip covariances and reliability");
  cmd->add_flag("--verbose", *verbose, "print the solver's iterations");
  cmd->add_flag("--quiet", *quiet, "no summary line");
  return [=]() { return RunAdjust(*project, *out, *warm, *snoop, *no_stats, *verbose, *quiet, *max_it, *no_staged); };
});

}  // namespace
