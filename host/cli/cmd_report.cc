// `cib report PROJECT.json --out DIR [--result RESULT.json]`: adjusts the project (warm-started from a
// previous result if given) and writes DIR/summary.txt and the plots of report_plots.h (PNG and
// SVG; --format png,svg,pdf to choose).
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "report.h"

namespace {

cib::cli::CommandRegistrar reg("report", [](CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "adjust a cib-project/1 and write a text summary and plots");
  auto project = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto result = std::make_shared<std::string>();
  auto snoop = std::make_shared<bool>(false);
  auto formats = std::make_shared<std::string>("png,svg");
  cmd->add_option("project", *project, "cib-project/1 JSON file")->required();
  cmd->add_option("--out", *out, "output folder")->required();
  cmd->add_option("--result", *result, "previous cib-result/1 (initial values)");
  cmd->add_flag("--snoop", *snoop, "data snooping before the report");
  cmd->add_option("--format", *formats, "plot formats, comma separated: png, svg, pdf (default png,svg)");
  return [=]() -> int {
    using namespace cib::adjust;
    unsigned plot_formats = 0;
    try {
      plot_formats = cib::plot::ParseFormats(*formats);
    } catch (const cib::plot::PlotError& e) {
      std::cerr << "cib report: --format: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
    try {
      Project p = LoadProject(*project);
      for (const std::string& w : p.warnings) std::cerr << "cib report: warning: " << w << "\n";
      if (!result->empty()) {
        std::ifstream in(*result);
        if (!in) throw InputError("--result", "cannot read " + *result);
        std::stringstream ss;
        ss << in.rdbuf();
        Adjustment::ApplyWarmStart(&p, ss.str());
      }
      Adjustment adj(std::move(p));
      const SolveReport rep = adj.Solve();
      if (!rep.converged) {
        std::cerr << "cib report: the adjustment did not converge: " << rep.message << "\n";
        return cib::cli::kExitNotConverged;
      }
      if (*snoop) adj.Snoop();
      for (const std::string& f : WriteReport(adj, rep, *out, plot_formats)) std::cout << "wrote " << f << "\n";
      return cib::cli::kExitOk;
    } catch (const cib::plot::PlotError& e) {  // e.g. PLplot's devices not installed
      std::cerr << "cib report: " << e.what() << "\n";
      return cib::cli::kExitNotConverged;
    } catch (const InputError& e) {
      std::cerr << "cib report: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
  };
});

}  // namespace
