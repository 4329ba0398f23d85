#include "session_runner.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>

#include "bus/bridge.h"
#include "bus/channels.h"
#include "bus/command_auth.h"  // EpochNowUs
#include "cib/emergency_stop.hpp"
#include "cib/frame_meta.hpp"
#include "cib/session_state.hpp"
#include "capture/synthetic_camera.h"
#include "link/open_port.h"
#include "render/default_scene.h"
#include "render/scene_io.h"
#include "station/bus_recorder.h"
#include "station/drive_model.h"
#include "station/emulator_process.h"
#include "station/emulator_truth.h"
#include "station/progress.h"
#include "station/session_model.h"
#include "station/session_report.h"
#include "station/thumbnail.h"
#include "station/session_plan.h"

extern "C" {
#include "cib/codes.h"
}

namespace cib::station {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string TimestampId() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::gmtime(&t));
  return buf;
}

// A port that is not there, named before a session folder is made (instead of 20 s of waiting
// for a firmware that cannot answer). An explicit port that is refused is the user's input (exit 2,
// ConfigError); no station found by its USB ids is a station that is not connected (exit 1).
void CheckStationPort(const link::PortSelector& sel, bool explicit_port) {
  try {
    link::ChooseStationPort(sel);
  } catch (const link::PortError& e) {
    if (explicit_port) throw ConfigError("station.port", std::string("station.port: ") + e.what() + " (`cib ports` lists the serial ports)");
    throw AcquisitionError(std::string("no station: ") + e.what() + " (`cib ports` lists the serial ports; give [station] port or --port)");
  }
}

// The station's learned drive model, chosen by the firmware's identity before the first stop: with
// one, the plan becomes the corrected stop targets and the images' alpha the model's angles; a new
// session keeps a copy (drive-model.json) so that `cib resume` goes on with the same model.
void ApplyDriveModel(StationConfig* config, link::Link& lnk, SessionStore& store, bool resumed, const render::Scene& scene,
                     SessionPlan* plan, json* description, TerminalProgress& progress) {
  const std::string saved_path = store.dir() + "/drive-model.json";
  std::optional<DriveModel> saved;
  if (resumed && fs::exists(saved_path)) {
    std::ifstream f(saved_path);
    saved = DriveModel::FromJson(json::parse(f), saved_path);
  }
  std::optional<int64_t> device;
  const std::string dir = DriveModelsDir(*config);
  std::error_code ec;
  if (!saved && !dir.empty() && fs::is_directory(dir, ec)) {
    const link::IdentifyResult id = lnk.WaitIdentified(std::chrono::seconds(20));
    if (id.status == CIB_OK) device = id.reply.device_id;
  }
  const int64_t datum = NominalPlanFromConfig(*config).stops.at(0).at(0);
  config->applied_drive = ChooseAppliedDrive(*config, device, saved, datum);
  const AppliedDrive& a = config->applied_drive;
  progress.Line("drive model: " + a.model_source);
  progress.Line("alpha priors: " + a.prior_source);
  if (!a.model) return;
  if (!resumed) WriteFileAtomic(saved_path, a.model->ToJson().dump(1) + "\n");
  *plan = PlanFromConfig(*config);
  *description = SessionDescription(render::SessionSubjectOf(scene), *plan, *config);
  if (!resumed) store.SetPlan(*plan);
  WriteFileAtomic(store.dir() + "/session.json", description->dump(1) + "\n");
}


// The name of a session's folder ("sessions/A3/" gives "A3").
std::string SessionFolderName(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

}  // namespace

RunResult RunSession(const RunOptions& o) {
  RunResult result;
  TerminalProgress progress(stderr, o.progress, ::isatty(STDERR_FILENO) != 0);
  std::unique_ptr<EmulatorProcess> emulator;
  SessionControl own_control;
  SessionControl* const control = o.control ? o.control : &own_control;
  try {
    if (o.resume_dir.empty() && !o.session_id.empty()) {
      const std::string problem = SessionIdProblem(o.session_id);
      if (!problem.empty()) throw ConfigError("--session", "--session: " + problem);
    }
    if (!o.resume_dir.empty() && !fs::exists(fs::path(o.resume_dir) / "manifest.json"))
      throw ConfigError("session", "session: " + o.resume_dir + " is not a session folder (it has no manifest.json)");
    StationConfig config;
    const std::string config_path = !o.resume_dir.empty() ? o.resume_dir + "/station.toml" : o.config_path;
    if (!config_path.empty()) config = LoadStationConfig(config_path);
    if (!o.output.empty()) config.output_folder = o.output;
    if (!o.port.empty()) config.port = o.port;
    // What the session records it ran with: every key, the defaults and the command line's overrides
    // included (the emulator's pty and the heartbeat scaled to its speed are this run's, not kept).
    const std::string ran_with = "# the configuration this session ran with (" +
                                 (config_path.empty() ? std::string("defaults") : config_path) + ", then the command line)\n" +
                                 StationConfigToml(config);

    // The synthetic camera's scene (and what the measurement knows of the targets).
    render::Scene scene = config.scene.empty() ? render::DefaultScene() : render::ReadSceneFile(config.scene);
    SessionPlan plan = PlanFromConfig(config);  // nominal until the firmware identifies (below)
    json description = SessionDescription(render::SessionSubjectOf(scene), plan, config);

    // The emulator may run its clock `--speed` times faster than the wall; the host's heartbeats come
    // in wall time, so the firmware's heartbeat timeout, which runs on the MCU clock, is scaled up.
    double speed = 1.0;
    for (const std::string& a : o.emulator_args)
      if (a.rfind("--speed=", 0) == 0) speed = std::max(1.0, std::atof(a.c_str() + 8));
    // Under QEMU the image runs in deterministic virtual time that skips its idle periods (see
    // EmulatorProcess::Qemu): host heartbeats cannot keep pace with that clock, so it gets none.
    if (o.qemu && config.heartbeat_timeout_ms > 0) {
      config.heartbeat_timeout_ms = 0;
      progress.Line("QEMU: no host heartbeat (the image's virtual time skips its idle periods)");
    }
    const double heartbeat_wall_ms = config.heartbeat_timeout_ms;
    config.heartbeat_timeout_ms *= speed;

    std::unique_ptr<EmulatorTruthLog> truth;
    if (o.emulator) {
      std::vector<std::string> args = {"--microsteps-per-rev=" + std::to_string(config.drive.microsteps_per_rev),
                                       "--gear-ratio=" + std::to_string(config.drive.gear_ratio)};
      args.insert(args.end(), o.emulator_args.begin(), o.emulator_args.end());
      const std::string link = (fs::temp_directory_path() / ("cib-emulator-" + std::to_string(::getpid()))).string();
      if (!o.qemu) {
        // The simulated world's truth: the synthetic camera renders each frame where the bar really is.
        truth = std::make_unique<EmulatorTruthLog>(link + ".truth.jsonl");
        fs::remove(truth->path());
        args.push_back("--truth-log=" + truth->path());
      }
      if (o.qemu) {
        if (speed != 1.0) throw ConfigError("--emulator-arg", "--emulator-arg=--speed: QEMU runs the image in real time (--speed is cibfw-sim's)");
        emulator = EmulatorProcess::Qemu(o.qemu_program.empty() ? EmulatorProcess::DefaultQemu() : o.qemu_program,
                                         o.qemu_image.empty() ? EmulatorProcess::DefaultQemuImage() : o.qemu_image, args,
                                         link);
      } else {
        emulator = std::make_unique<EmulatorProcess>(
            o.emulator_program.empty() ? EmulatorProcess::DefaultProgram() : o.emulator_program, args, link);
      }
      emulator->Start();
      config.port = emulator->link_path();
      progress.Line(std::string(o.qemu ? "QEMU mps2-an385" : "emulator") + ": " + emulator->pty() + " (" +
                    emulator->link_path() + ")");
    }

    link::PortSelector sel;
    sel.path = config.port;
    sel.usb_vid = config.usb_vid;
    sel.usb_pid = config.usb_pid;
    sel.serial = config.usb_serial;
    CheckStationPort(sel, sel.path != "auto" && !sel.path.empty());

    // The camera before the session directory: one that cannot be opened leaves nothing behind.
    // The session's id: its folder's name (a resumed session keeps its own).
    const std::string session_name = !o.resume_dir.empty() ? SessionFolderName(o.resume_dir)
                                     : o.session_id.empty() ? TimestampId()
                                                            : o.session_id;
    std::unique_ptr<capture::CameraSource> camera;
    if (config.camera_source == "synthetic") {
      capture::SyntheticCameraOptions co;
      co.drop_rate = o.camera_drop_rate;
      // Each session its own sensor noise (two sessions of one station are not the same pictures),
      // reproducible from its id.
      co.seed = std::hash<std::string>{}(session_name);
      if (truth)
        co.bar_error_deg = [&truth, drive = config.drive](const capture::Shot& s) -> std::optional<double> {
          const std::optional<double> e = truth->BarErrorSteps(s.t_trigger_mcu_us);
          if (!e) return std::nullopt;
          return *e * drive.ResolutionDeg();
        };
      camera = std::make_unique<capture::SyntheticCamera>(scene, config.drive, co);
    } else {
      capture::CameraOptions co;
      co.trigger = config.trigger_usb ? capture::TriggerMode::kHost : capture::TriggerMode::kLine;
      co.keep_on_card = config.keep_on_card;
      co.busy_timeout_s = config.busy_timeout_s;
      co.trigger_line = config.trigger_line;
      co.exposure_us = config.exposure_us;
      co.gain = config.gain;
      camera = capture::OpenCameraSource(config.camera_source, co);
      progress.Line("camera: " + camera->Describe());
    }
    if (o.wrap_camera) camera = o.wrap_camera(std::move(camera));

    std::optional<SessionStore> store;
    std::optional<SessionState> resume;
    if (!o.resume_dir.empty()) {
      resume = SessionStore::Load(o.resume_dir);
      for (const auto& w : resume->warnings) progress.Line("resume: " + w);
      store.emplace(SessionStore::OpenForAppend(o.resume_dir));
    } else {
      store.emplace(SessionStore::Create(config.output_folder, session_name, plan, ran_with));
    }
    result.session_dir = store->dir();
    progress.Line("session: " + result.session_dir);
    WriteFileAtomic(store->dir() + "/session.json", description.dump(1) + "\n");

    // The LCM bus: optional, a bus that cannot start is reported and the session goes on.
    std::unique_ptr<bus::Bridge> bridge;
    std::unique_ptr<BusRecorder> recorder;
    if (o.bus) {
      bus::BridgeOptions bo;
      bo.key = LoadStationKey(config);  // a key that cannot be used is a configuration error
      try {
        bridge = std::make_unique<bus::Bridge>(
            config.lcm_url,
            [answer = o.answer_commands, control](const cib::station_command& c, bus::Bridge::Reply reply) {
              if (!answer) return;
              if (AnswerSessionCommand(*control, c, reply)) return;
              reply(CIB_ERR_BUSY, "", "a session is running: commands go to cibd");
            },
            [&](const std::string& e) { progress.Line("bus: " + e); }, bo);
        bridge->Start();
        // The session's bus recorded beside its frames, for lcm-logplayer and `cib replay`.
        try {
          recorder = std::make_unique<BusRecorder>(config.lcm_url, store->dir() + "/bus.lcmlog");
        } catch (const std::exception& e) {
          progress.Line(std::string("bus: not recorded (") + e.what() + ")");
        }
      } catch (const std::exception& e) {
        progress.Line(std::string("bus: not available (") + e.what() + "); continuing without it");
        bridge.reset();
      }
    }

    Inbox inbox;
    if (bridge)
      inbox.SetObserver([&](const link::Incoming& m) { bridge->RepublishFirmware(m.type, m.payload.data(), m.payload.size()); });
    // Every identification of the firmware, for what learns from the session (which station's drive).
    FirmwareRecord firmware(store->dir());
    link::Link::Callbacks link_callbacks = inbox.Callbacks();
    link_callbacks.on_identified = [&firmware](const link::IdentifyResult& r) {
      if (r.status != CIB_OK) return;
      FirmwareIdentity id;
      id.device_id = r.reply.device_id;
      id.boot_id = r.reply.boot_id;
      id.build_id = r.reply.build_id;
      id.port = r.reply.port;
      id.firmware_version = r.reply.firmware_version;
      firmware.Add(id);
    };
    link::LinkOptions lo;
    if (heartbeat_wall_ms > 0) lo.heartbeat_period_ms = std::max(10, static_cast<int>(heartbeat_wall_ms / 10));
    link::Link lnk([sel] { return link::OpenStationPort(sel); }, lo, link_callbacks);
    lnk.Start();
    ApplyDriveModel(&config, lnk, *store, !o.resume_dir.empty(), scene, &plan, &description, progress);
    // An emergency stop goes out at once from the thread that asks for it; the link is thread-safe.
    control->SetEmergencyStopper([&lnk] {
      cib::emergency_stop m{};
      m.host_time_us = link::HostNowUs();
      m.source = 0;
      lnk.Send(m, [](const link::CommandResult&) {});
    });
    struct Unhook {
      SessionControl* c;
      ~Unhook() { c->SetEmergencyStopper(nullptr); }
    } unhook{control};

    // The session's state: one model, published at every change, drawn by the progress bars.
    SessionModel model(store->dir(), static_cast<int>(plan.stops.size()), config.stops_per_block);
    auto publish = [&](const cib::session_state& st) {
      if (bridge) bridge->Publish(bus::kSessionChannel, st);
      if (o.on_state) o.on_state(st);
    };
    AcquisitionCallbacks cb;
    cb.on_state = [&](const std::string& state, const std::string& message) { progress.Line("[" + state + "] " + message); };
    // The acquisition's status at every change: the model, its bar on the terminal, the bus.
    cb.on_status = [&](const AcquisitionStatus& a) {
      const cib::session_state& st = model.Status(a, bus::EpochNowUs());
      if (a.phase == Phase::kBlock || a.phase == Phase::kReshoot) progress.Show(st);
      publish(st);
    };
    cb.on_adjust_progress = [&](const std::string& blocks, int step, int steps, const std::string& what) {
      progress.Adjust(blocks, step, steps, what);
    };
    cb.on_frame = [&](const FrameRecord& r, const measure::FrameQuality& q) {
      if (!q.usable()) {
        std::string flags;
        for (const auto& f : q.flags) flags += " " + f;
        progress.Line("  " + r.image_id + ": unusable frame (" + flags.substr(flags.empty() ? 0 : 1) + ")");
      }
      const std::string thumbnail = o.thumbnails ? WriteThumbnail(store->dir(), r, q) : "";
      if (bridge) {
        cib::frame_meta fm{};
        fm.utime = r.t_exposure_host_us;
        fm.session = store->dir();
        fm.image_id = r.image_id;
        fm.block = static_cast<int16_t>(r.block);
        fm.stop = static_cast<int16_t>(r.stop);
        fm.attempt = static_cast<int8_t>(r.attempt);
        fm.position = r.position;
        fm.alpha_deg = r.alpha_deg;
        fm.alpha_sigma_deg = r.alpha_sigma_deg;
        fm.t_exposure_host_us = r.t_exposure_host_us;
        fm.path = r.file;
        bridge->Publish(bus::kFrameChannel, fm);
      }
      publish(model.Frame(r, q, thumbnail, bus::EpochNowUs()));
    };
    cb.on_solution = [&](const BlockSolution& s) {
      progress.Line("  adjustment " + s.message);
      const int64_t now = bus::EpochNowUs();
      if (bridge) bridge->Publish(bus::kSolutionChannel, SolutionMessage(s, store->dir(), now));
      publish(model.Solution(s, now));
    };
    cb.wait_for_turn = [&](int) {
      if (o.turn_by_command) return control->WaitForTurn();
      if (!o.wait_for_operator) return true;
      std::fprintf(stderr, "Turn the camera 180 degrees on the bar, then press Enter (q to stop): ");
      std::string answer;
      if (!std::getline(std::cin, answer)) return false;
      return answer != "q";
    };

    LinkAdapter station_link(lnk, inbox);
    Acquisition acq(config, station_link, *camera, *store, description, cb);
    acq.SetControl(control);
    std::string outcome = "complete";
    try {
      acq.Run(resume ? &*resume : nullptr);
    } catch (const SessionAborted& e) {
      outcome = std::string("stopped: ") + e.what();
      store->SetState("aborted");
      result.aborted = true;
      result.exit_code = 1;
    } catch (const AcquisitionError& e) {
      outcome = std::string("stopped: ") + e.what();
      store->SetState("fault");
      store->RecordEvent("stopped", {{"message", e.what()}, {"code", e.code()}});
      result.exit_code = 1;
      model.Fault(e.code(), e.what(), bus::EpochNowUs());
    }
    result.summary = acq.SoFar();
    model.Status(acq.status(), bus::EpochNowUs());
    publish(model.state());
    result.state = model.state();
    ReportInput report;
    report.session_dir = store->dir();
    report.outcome = outcome;
    report.run = result.summary;
    report.emulator_speed = speed;
    report.clock = lnk.clock();
    report.link = lnk.stats();
    report.drive = DriveReportText(config);
    lnk.Stop();
    if (truth && fs::exists(truth->path())) {
      // Kept with the session: what the simulated drive really did at each press (benchmarks, tests).
      std::error_code ec;
      fs::copy_file(truth->path(), store->dir() + "/emulator-truth.jsonl", fs::copy_options::overwrite_existing, ec);
    }
    recorder.reset();
    if (bridge) bridge->Stop();
    report.disk = CountSession(store->dir());
    result.report_path = store->dir() + "/report.txt";
    WriteReport(result.report_path, report);
    const bool converged = !result.summary.solutions.empty() && result.summary.solutions.back().converged;
    if (result.exit_code == 0 && !converged) result.exit_code = 1;
    result.message = outcome;
    if (!result.summary.solutions.empty()) result.message += "; " + result.summary.solutions.back().message;
  } catch (const DriveModelError& e) {
    result.exit_code = 2;
    result.message = std::string("drive model: ") + e.what();
  } catch (const ConfigError& e) {
    result.exit_code = 2;
    result.message = e.what();
  } catch (const render::SceneError& e) {
    result.exit_code = 2;
    result.message = std::string("scene: ") + e.what();
  } catch (const std::exception& e) {
    result.exit_code = result.exit_code ? result.exit_code : 1;
    result.message = e.what();
  }
  return result;
}

}  // namespace cib::station
