// `cib adjust PROJECT.json --out RESULT.json`: the spec's contract (cib-project/1 in, cib-result/1
// out; exit 0 converged, 1 not converged or a failure with the result still written and the reason
// on stderr, 2 invalid input with a one-line message naming the field and no result file).
#include <fstream>
#include <iostream>
#include <memory>
#include <vector>

#include "adjustment.h"
#include "commands.h"

namespace {

struct AdjustArgs {
  std::string project, out, warm_start, table;
  bool snoop = false, no_stats = false, verbose = false, quiet = false, no_staged = false;
  int max_iterations = 100;
};

void Warn(const std::vector<std::string>& warnings, size_t from) {
  for (size_t i = from; i < warnings.size(); ++i) std::cerr << "cib adjust: warning: " << warnings[i] << "\n";
}

int RunAdjust(const AdjustArgs& a) {
  using namespace cib::adjust;
  try {
    Project project = LoadProject(a.project);
    Warn(project.warnings, 0);
    const size_t warned = project.warnings.size();
    if (!a.warm_start.empty()) cib::project::ApplyWarmStart(cib::project::LoadResult(a.warm_start, "--warm-start"), &project);
    AdjustOptions options;
    options.snooping = a.snoop;
    options.statistics = !a.no_stats;
    options.verbose = a.verbose;
    options.max_iterations = a.max_iterations;
    options.staged_fallback = !a.no_staged;
    Adjustment adj(std::move(project), options);
    Warn(adj.project().warnings, warned);  // the engine's (suspicious camera values, ...)
    SolveReport rep = adj.Solve();
    int rejected = 0;
    if (rep.converged && a.snoop) rejected = adj.Snoop();
    const cib::project::Result result = adj.MakeResult(rep);
    std::ofstream out(a.out);
    if (!out) throw InputError("--out", "cannot write " + a.out);
    out << cib::project::ResultToJson(result) << "\n";
    if (!a.table.empty()) cib::project::SaveObservationTable(adj.project(), result, a.table);
    if (!rep.failure.empty()) std::cerr << "cib adjust: " << rep.failure << "\n";
    for (const std::string& w : result.warnings)  // a network's weak ties (docs/adjust.md "Set-ups")
      if (w.rfind("tie ", 0) == 0) std::cerr << "cib adjust: warning: " << w << "\n";
    if (!a.quiet) {
      std::cout << (rep.converged ? "converged" : "NOT converged") << " in " << rep.iterations << " iterations"
                << (rep.staged ? " (staged)" : "") << ", sigma0 = " << result.sigma0
                << ", redundancy = " << adj.statistics().redundancy;
      if (a.snoop) std::cout << ", rejected = " << rejected;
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
  auto a = std::make_shared<AdjustArgs>();
  cmd->add_option("--max-iterations", a->max_iterations, "iteration limit of the solver")->capture_default_str();
  cmd->add_flag("--no-staged", a->no_staged, "no staged fallback (thesis 6.1) when the direct solve fails");
  cmd->add_option("project", a->project, "cib-project/1 JSON file")->required();
  cmd->add_option("--out", a->out, "cib-result/1 JSON file to write (compact)")->required();
  cmd->add_option("--warm-start", a->warm_start, "previous cib-result/1: initial values by id");
  cmd->add_option("--table", a->table, "also write the per-observation statistics as CSV");
  cmd->add_flag("--snoop", a->snoop, "data snooping with iterative rejection (alpha 0.001)");
  cmd->add_flag("--no-stats", a->no_stats, "skip covariances and reliability");
  cmd->add_flag("--verbose", a->verbose, "print the solver's iterations");
  cmd->add_flag("--quiet", a->quiet, "no summary line");
  return [a]() { return RunAdjust(*a); };
});

}  // namespace
