// `cib measure DIR --out PROJECT.json`: measures a session folder (frames + session.json) and
// writes a cib-project/1 document for `cib adjust`, with the per-frame quality record under
// "measurement". Prints one line per frame that was set aside.
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.h"
#include "measure/session_folder.h"

namespace {

struct MeasureArgs {
  std::string dir, out;
  double max_blur = -1;
};

cib::cli::CommandRegistrar reg("measure", [](CLI::App& app) -> cib::cli::RunFn {
  auto args = std::make_shared<MeasureArgs>();
  auto* cmd = app.add_subcommand("measure", cib::cli::Summary("measure"));
  cmd->add_option("dir", args->dir, "session folder (session.json and frames)")->required();
  cmd->add_option("--out", args->out, "output project file (cib-project/1)")->required();
  cmd->add_option("--max-blur", args->max_blur, "frames with a larger edge spread (Gaussian sigma, px) are set aside; default 1.6");
  return [args]() -> int {
    cib::measure::MeasureOptions opt;
    if (args->max_blur > 0) opt.max_blur_sigma_px = args->max_blur;
    const cib::measure::SessionMeasurer m = cib::measure::MeasureFolder(args->dir, opt);
    const nlohmann::json project = m.ProjectDocument();
    std::ofstream out(args->out);
    if (!out) {
      std::cerr << "cib measure: --out: cannot write " << args->out << "\n";
      return cib::cli::kExitInvalidInput;
    }
    out << project.dump(1) << "\n";
    int frames = 0, bad = 0;
    for (const auto& q : m.Qualities()) {
      ++frames;
      if (q.usable()) continue;
      ++bad;
      std::cout << "frame " << q.image << " set aside:";
      for (const auto& f : q.flags) std::cout << " " << f;
      if (q.alpha_offset_deg != 0) std::cout << " (fits alpha " << std::showpos << q.alpha_offset_deg << std::noshowpos << " deg)";
      std::cout << "\n";
    }
    std::cout << "measured " << frames << " frames (" << bad << " set aside), " << project["observations"].size()
              << " observations of " << project["points"].size() << " points -> " << args->out << "\n";
    return cib::cli::kExitOk;
  };
});

}  // namespace
