// `cib measure DIR --out PROJECT.json`: measures a session folder (frames + session.json) and
// writes a cib-project/1 document for `cib adjust`, with the per-frame quality record under
// "measurement". Prints one line per frame that was set aside; a frame that could not be read is a
// warning on stderr, "unreadable: FILE (reason)". Exit 2: the metadata or an option is refused (the
// field and the value named); exit 1: no frame was usable, nothing to adjust (no project written).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.h"
#include "common/json_fields.h"
#include "measure/session_folder.h"

namespace {

struct MeasureArgs {
  std::string dir, out;
  std::optional<double> max_blur;
};

// Refuses an --out that cannot be written before the frames are measured.
void CheckOutput(const std::string& out) {
  namespace fs = std::filesystem;
  const fs::path p(out);
  std::error_code ec;
  if (fs::is_directory(p, ec)) throw cib::measure::MeasureError("--out", out + " is a directory, not a file");
  const fs::path parent = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) throw cib::measure::MeasureError("--out", "folder " + parent.string() + " does not exist");
}

void PrintSetAside(const cib::measure::FrameQuality& q) {
  if (!q.flags.empty() && q.flags.front() == "unreadable") {
    std::cerr << "cib measure: warning: unreadable: " << (q.notes.empty() ? q.image : q.notes.front()) << "\n";
    return;
  }
  std::cout << "frame " << q.image << " set aside:";
  for (const auto& f : q.flags) std::cout << " " << f;
  if (q.alpha_offset_deg != 0) std::cout << " (fits alpha " << std::showpos << q.alpha_offset_deg << std::noshowpos << " deg)";
  std::cout << "\n";
}

int Measure(const MeasureArgs& args) {
  cib::measure::MeasureOptions opt;
  if (args.max_blur) {
    if (!cib::json_fields::Positive().Contains(*args.max_blur))
      throw cib::measure::MeasureError("--max-blur", "must be > 0 px (got " + cib::json_fields::Describe(*args.max_blur) + ")");
    opt.max_blur_sigma_px = *args.max_blur;
  }
  CheckOutput(args.out);
  const cib::measure::SessionMeasurer m = cib::measure::MeasureFolder(args.dir, opt);
  for (const std::string& w : m.meta().warnings) std::cerr << "cib measure: warning: " << w << "\n";
  int frames = 0, bad = 0;
  for (const auto& q : m.Qualities()) {
    ++frames;
    if (q.usable()) continue;
    ++bad;
    PrintSetAside(q);
  }
  const nlohmann::json project = m.Project();
  if (project["blocks"].empty() || project["observations"].empty()) {
    std::cerr << "cib measure: nothing to adjust: " << (frames - bad) << " of " << frames
              << " frames usable, no target measured in two of them with rays that intersect; " << args.out
              << " not written\n";
    return cib::cli::kExitNotConverged;
  }
  std::ofstream out(args.out);
  out << project.dump(1) << "\n";
  out.close();
  if (!out) {
    std::cerr << "cib measure: --out: cannot write " << args.out << "\n";
    return cib::cli::kExitNotConverged;
  }
  std::cout << "measured " << frames << " frames (" << bad << " set aside), " << project["observations"].size()
            << " observations of " << project["points"].size() << " points -> " << args.out << "\n";
  return cib::cli::kExitOk;
}

cib::cli::CommandRegistrar reg("measure", [](CLI::App& app) -> cib::cli::RunFn {
  auto args = std::make_shared<MeasureArgs>();
  auto* cmd = app.add_subcommand("measure", "measure a session folder of frames into a cib-project/1 document");
  cmd->add_option("dir", args->dir, "session folder (session.json and frames)")->required();
  cmd->add_option("--out", args->out, "output project file (cib-project/1)")->required();
  cmd->add_option("--max-blur", args->max_blur, "frames with a larger edge spread (Gaussian sigma, px) are set aside; default 1.6");
  return [args]() -> int {
    try {
      return Measure(*args);
    } catch (const cib::measure::MeasureError& e) {
      std::cerr << "cib measure: " << e.what() << "\n";
      return cib::cli::kExitInvalidInput;
    }
  };
});

}  // namespace
