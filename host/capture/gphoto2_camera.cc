#include "gphoto2_camera.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <condition_variable>
#include <deque>
#include <future>
#include <mutex>

#include <gphoto2/gphoto2-result.h>
#include <opencv2/imgcodecs.hpp>

namespace cib::capture {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g s", s);
  return buf;
}
std::string Stem(const std::string& name) { return name.substr(0, name.rfind('.')); }
std::string Ext(const std::string& name) {
  const size_t dot = name.rfind('.');
  return dot == std::string::npos ? "" : Lower(name.substr(dot + 1));
}

// An original OpenCV decodes (JPEG, TIFF, PNG); RAW formats wait for a RAW decoder.
cv::Mat Decoded(const OriginalFile& f) {
  const std::string ext = Ext(f.name);
  if (ext != "jpg" && ext != "jpeg" && ext != "tif" && ext != "tiff" && ext != "png") return {};
  return cv::imdecode(f.bytes, cv::IMREAD_UNCHANGED);
}

}  // namespace

struct Gphoto2Camera::State {
  struct Job {
    bool trigger = false;
    ShotRequest request;                        // trigger
    std::function<void(Gphoto2Session&)> run;  // otherwise
  };
  struct Exposure {
    ShotRequest request;
    int64_t t_us = 0;  // when it was triggered
  };

  // Fixed when made.
  std::string source;
  Gphoto2Spec spec;
  CameraOptions options;
  Gphoto2Session::Options session_options;
  Gphoto2Timing timing;

  // Shared (mu).
  std::mutex mu;
  std::condition_variable cv;
  std::deque<Job> jobs;
  std::deque<CapturedImage> frames;
  std::deque<CameraNotice> notices;
  std::string described;
  bool stop = false;
  std::string call;          // the libgphoto2 call running, "" none
  int64_t call_started_us = 0;
  bool watchdog_fired = false;
  std::atomic<bool> cancel{false};
  std::promise<void> finished;

  // The camera's thread alone.
  std::unique_ptr<Gphoto2Session> session;
  std::string model;                 // of the camera first opened: what is looked for after an unplug
  std::deque<Exposure> exposures;    // triggered, exposure not reported yet
  std::vector<OriginalFile> group;   // the files of the exposure being fetched
  std::vector<std::string> group_paths;
  int64_t group_first_us = 0, group_last_us = 0;
  uint64_t count = 0;
  bool capture_complete_seen = false;  // this body reports capture-complete (else a file answers a trigger)

  void Notice(CameraNotice n) {
    std::lock_guard<std::mutex> l(mu);
    notices.push_back(std::move(n));
  }
  void Say(CameraNotice::Kind kind, const std::string& message) {
    CameraNotice n;
    n.kind = kind;
    n.t_us = HostTimeUs();
    n.message = message;
    Notice(n);
  }
  template <typename F>
  int Timed(const char* name, F f) {
    {
      std::lock_guard<std::mutex> l(mu);
      call = name;
      call_started_us = HostTimeUs();
    }
    const int r = f();
    std::lock_guard<std::mutex> l(mu);
    call.clear();
    return r;
  }
  bool Stopping() {
    std::lock_guard<std::mutex> l(mu);
    return stop || watchdog_fired;
  }

  void Open() {
    session = std::make_unique<Gphoto2Session>(spec, session_options);
    session->SetCancel(&cancel);
    if (model.empty()) model = session->camera().model;
    // Where captures go; a body without the setting stores where it always does.
    session->SetConfig("capturetarget", options.keep_on_card ? "Memory card" : "Internal RAM");
    std::lock_guard<std::mutex> l(mu);
    described = source + " (" + session->camera().model + " at " + session->camera().port + ")";
  }

  void Run();
  void RunJob(Job job);
  void TriggerNow(const ShotRequest& request);
  void Fetch(const Gphoto2Event& e);
  void Deliver();
  void Exposed(bool by_file);
  void Answer(const ShotRequest& request, int64_t t_us, bool ok, const std::string& message);
  void Unplugged(int code);
  void LookForTheCamera();
};

void Gphoto2Camera::State::Run() {
  int events_in_a_row = 0;
  while (!Stopping()) {
    if (!session) {
      LookForTheCamera();
      continue;
    }
    bool job_waiting;
    {
      std::lock_guard<std::mutex> l(mu);
      job_waiting = !jobs.empty();
    }
    Gphoto2Event e;
    const int wait_ms = job_waiting || !group.empty() ? 0 : timing.event_poll_ms;
    const int r = Timed("gp_camera_wait_for_event", [&] { return session->WaitForEvent(wait_ms, &e); });
    if (r < GP_OK) {
      if (Gphoto2Session::Lost(r)) {
        Unplugged(r);
      } else {
        Say(CameraNotice::Kind::kFault, "camera " + model + ": waiting for its events failed: " + session->Text(r));
        std::lock_guard<std::mutex> l(mu);
        watchdog_fired = true;  // the source cannot go on
      }
      continue;
    }
    if (e.kind == Gphoto2Event::Kind::kFileAdded) Fetch(e);
    if (e.kind == Gphoto2Event::Kind::kCaptureComplete) {
      capture_complete_seen = true;
      Exposed(false);
    }
    // The camera's events first, but not for ever: a body that reports every change of a setting
    // must not hold the requests back.
    if (e.kind != Gphoto2Event::Kind::kTimeout && ++events_in_a_row < 20) continue;
    events_in_a_row = 0;
    if (!group.empty() && HostTimeUs() - group_last_us > timing.companion_ms * 1000LL) Deliver();
    Job job;
    {
      std::lock_guard<std::mutex> l(mu);
      if (jobs.empty()) continue;
      job = std::move(jobs.front());
      jobs.pop_front();
    }
    RunJob(std::move(job));
  }
  if (!group.empty()) Deliver();
  session.reset();
}

void Gphoto2Camera::State::RunJob(Job job) {
  if (job.trigger) {
    TriggerNow(job.request);
  } else if (session) {
    job.run(*session);
  }
}

void Gphoto2Camera::State::TriggerNow(const ShotRequest& request) {
  const int64_t t = HostTimeUs();
  const int64_t give_up = t + static_cast<int64_t>(options.busy_timeout_s * 1e6);
  int r;
  while (true) {
    r = Timed("gp_camera_trigger_capture", [&] { return session->TriggerCapture(); });
    if (r != GP_ERROR_CAMERA_BUSY || HostTimeUs() > give_up || Stopping()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (r >= GP_OK) {
    exposures.push_back({request, t});
  } else if (Gphoto2Session::Lost(r)) {
    Answer(request, t, false, "camera unplugged before it was triggered");
    Unplugged(r);
  } else if (r == GP_ERROR_CAMERA_BUSY) {
    Answer(request, t, false, "camera busy");
    Say(CameraNotice::Kind::kFault, "camera " + model + " busy for " + Seconds(options.busy_timeout_s) +
                                        " (a low battery makes some bodies busy; check it): " + session->Text(r));
    std::lock_guard<std::mutex> l(mu);
    watchdog_fired = true;
  } else {
    Answer(request, t, false, "the camera refused the trigger: " + session->Text(r));
  }
}

void Gphoto2Camera::State::Answer(const ShotRequest& request, int64_t t_us, bool ok, const std::string& message) {
  CameraNotice n;
  n.kind = CameraNotice::Kind::kExposed;
  n.block = request.block;
  n.stop = request.stop;
  n.t_us = t_us;
  n.ok = ok;
  n.message = message;
  Notice(n);
}

void Gphoto2Camera::State::Exposed(bool by_file) {
  // A body that never reports capture-complete: its file answers the trigger.
  if (exposures.empty() || (by_file && capture_complete_seen)) return;
  const Exposure x = exposures.front();
  exposures.pop_front();
  Answer(x.request, x.t_us, true, "");
}

void Gphoto2Camera::State::Fetch(const Gphoto2Event& e) {
  const int64_t t = HostTimeUs();
  if (!group.empty() && Stem(e.name) != Stem(group.front().name)) Deliver();
  OriginalFile f;
  f.name = e.name;
  const int r = Timed("gp_camera_file_get", [&] { return session->Download(e.folder, e.name, &f.bytes); });
  if (r < GP_OK) {
    // The frame is lost: its shot times out in the pairer and the stop is shot again.
    if (Gphoto2Session::Lost(r)) Unplugged(r);
    return;
  }
  if (!options.keep_on_card) Timed("gp_camera_file_delete", [&] { return session->Delete(e.folder, e.name); });
  if (group.empty()) group_first_us = t;
  group_last_us = HostTimeUs();
  group.push_back(std::move(f));
  group_paths.push_back(e.folder + "/" + e.name);
}

void Gphoto2Camera::State::Deliver() {
  CapturedImage out;
  for (size_t i = 0; i < group.size() && out.image.empty(); ++i) {
    out.image = Decoded(group[i]);
    if (!out.image.empty()) out.decoded_from = static_cast<int>(i);
  }
  out.frame.camera_seq = count++;
  out.frame.t_us = group_first_us;
  out.frame.id = group_paths.front();
  out.metadata = {{"camera", model}, {"camera_files", group_paths}};
  out.originals = std::move(group);
  group.clear();
  group_paths.clear();
  Exposed(true);
  std::lock_guard<std::mutex> l(mu);
  frames.push_back(std::move(out));
  cv.notify_all();
}

void Gphoto2Camera::State::Unplugged(int code) {
  const std::string why = session ? session->Text(code) : gp_result_as_string(code);
  if (!group.empty()) Deliver();  // what was downloaded in full is kept
  exposures.clear();              // their shots time out in the pairer
  session.reset();
  std::deque<Job> dropped;
  {
    std::lock_guard<std::mutex> l(mu);
    dropped.swap(jobs);
    described = source + " (" + model + ", unplugged)";
  }
  for (const Job& j : dropped)
    if (j.trigger) Answer(j.request, HostTimeUs(), false, "camera unplugged");
  Say(CameraNotice::Kind::kUnplugged, "camera " + model + " unplugged or its USB connection broke (" + why +
                                          "): waiting for it to come back");
}

void Gphoto2Camera::State::LookForTheCamera() {
  {
    std::unique_lock<std::mutex> l(mu);
    cv.wait_for(l, std::chrono::milliseconds(timing.reconnect_period_ms), [&] { return stop; });
  }
  for (const DetectedCamera& c : DetectGphoto2Cameras()) {
    if (c.model != model) continue;
    Gphoto2Spec back;
    back.model = c.model;
    back.port = c.port;
    try {
      spec = back;
      Open();
      std::deque<Job> stale;
      {
        std::lock_guard<std::mutex> l(mu);
        stale.swap(jobs);  // asked while it was gone
      }
      for (const Job& j : stale)
        if (j.trigger) Answer(j.request, HostTimeUs(), false, "camera unplugged");
      Say(CameraNotice::Kind::kBack, "camera " + c.model + " back at " + c.port);
    } catch (const CameraError& e) {
      session.reset();  // e.g. the desktop took it when it came back: said once per try
      Say(CameraNotice::Kind::kUnplugged, e.what());
    }
    return;
  }
}

Gphoto2Camera::Gphoto2Camera(const std::string& source, const CameraOptions& options,
                             const Gphoto2Session::Options& session, const Gphoto2Timing& timing)
    : state_(std::make_shared<State>()) {
  state_->source = source;
  const std::string problem = ParseGphoto2Spec(source, &state_->spec);
  if (!problem.empty()) throw CameraError("camera " + source + ": " + problem);
  state_->options = options;
  state_->session_options = session;
  state_->timing = timing;
  state_->Open();  // on this thread: a camera that cannot be opened is the caller's error
  std::shared_ptr<State> s = state_;
  thread_ = std::thread([s] {
    s->Run();
    s->finished.set_value();
  });
}

Gphoto2Camera::~Gphoto2Camera() {
  std::future<void> done = state_->finished.get_future();
  {
    std::lock_guard<std::mutex> l(state_->mu);
    state_->stop = true;
  }
  state_->cancel = true;
  state_->cv.notify_all();
  // A libgphoto2 call that never returns must not hang the station: its thread is left to it (it
  // owns what it uses), and the session ends without it.
  if (done.wait_for(std::chrono::seconds(5)) == std::future_status::ready)
    thread_.join();
  else
    thread_.detach();
}

std::string Gphoto2Camera::Describe() const {
  std::lock_guard<std::mutex> l(state_->mu);
  return state_->described;
}

TriggerMode Gphoto2Camera::trigger_mode() const { return state_->options.trigger; }

void Gphoto2Camera::Trigger(const ShotRequest& request) {
  State::Job job;
  job.trigger = true;
  job.request = request;
  std::lock_guard<std::mutex> l(state_->mu);
  state_->jobs.push_back(std::move(job));
}

void Gphoto2Camera::Post(std::function<void(Gphoto2Session&)> run) {
  State::Job job;
  job.run = std::move(run);
  std::lock_guard<std::mutex> l(state_->mu);
  state_->jobs.push_back(std::move(job));
}

std::optional<CapturedImage> Gphoto2Camera::Next(int timeout_ms) {
  std::unique_lock<std::mutex> l(state_->mu);
  state_->cv.wait_for(l, std::chrono::milliseconds(timeout_ms), [&] { return !state_->frames.empty(); });
  if (state_->frames.empty()) return std::nullopt;
  CapturedImage out = std::move(state_->frames.front());
  state_->frames.pop_front();
  return out;
}

std::optional<CameraNotice> Gphoto2Camera::NextNotice() {
  std::lock_guard<std::mutex> l(state_->mu);
  // The watchdog: a call that has not returned within the busy timeout.
  const int64_t now = HostTimeUs();
  if (!state_->watchdog_fired && !state_->call.empty() &&
      now - state_->call_started_us > static_cast<int64_t>(state_->options.busy_timeout_s * 1e6)) {
    state_->watchdog_fired = true;
    state_->cancel = true;
    CameraNotice n;
    n.kind = CameraNotice::Kind::kFault;
    n.t_us = now;
    n.message = "camera " + state_->model + " busy or silent: " + state_->call + " has not returned in " +
                Seconds(state_->options.busy_timeout_s) +
                " (a low battery makes some bodies busy for long; check the camera and its battery)";
    state_->notices.push_back(n);
  }
  if (state_->notices.empty()) return std::nullopt;
  CameraNotice n = std::move(state_->notices.front());
  state_->notices.pop_front();
  return n;
}

}  // namespace cib::capture
