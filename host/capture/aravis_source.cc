#include "aravis_source.h"

#include <arv.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "camera_clock.h"
#include "camera_facts.h"

namespace cib::capture {
namespace {

// Aravis's device list is one global of the library.
std::mutex& ListMutex() {
  static std::mutex mu;
  return mu;
}

std::string Str(const char* s) { return s ? s : ""; }

std::string Fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

// A GError becomes the CameraError naming the source and what was being done; freed either way.
void Check(GError* error, const std::string& source, const std::string& what) {
  if (!error) return;
  const std::string message = Str(error->message);
  g_error_free(error);
  throw CameraError("camera " + source + ": " + what + ": " + message);
}

std::vector<std::string> TriggerSources(ArvCamera* camera, const std::string& source) {
  GError* error = nullptr;
  guint n = 0;
  const char** names = arv_camera_dup_available_trigger_sources(camera, &n, &error);
  Check(error, source, "reading its trigger sources");
  std::vector<std::string> out;
  for (guint i = 0; i < n; ++i) out.push_back(Str(names[i]));
  g_free(names);
  return out;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& e : v) s += (s.empty() ? "" : ", ") + e;
  return s.empty() ? "none" : s;
}

// Bits that carry the value in a 16-bit container.
int SignificantBits(ArvPixelFormat pf) {
  switch (pf) {
    case ARV_PIXEL_FORMAT_MONO_10: return 10;
    case ARV_PIXEL_FORMAT_MONO_12: return 12;
    case ARV_PIXEL_FORMAT_MONO_14: return 14;
    case ARV_PIXEL_FORMAT_MONO_16: return 16;
    default: return 0;
  }
}

int BayerToGrey(ArvPixelFormat pf) {
  // OpenCV names a mosaic by the second row's second and third pixels: GenICam RG is OpenCV's BG.
  switch (pf) {
    case ARV_PIXEL_FORMAT_BAYER_RG_8: return cv::COLOR_BayerBG2GRAY;
    case ARV_PIXEL_FORMAT_BAYER_BG_8: return cv::COLOR_BayerRG2GRAY;
    case ARV_PIXEL_FORMAT_BAYER_GR_8: return cv::COLOR_BayerGB2GRAY;
    case ARV_PIXEL_FORMAT_BAYER_GB_8: return cv::COLOR_BayerGR2GRAY;
    default: return -1;
  }
}

bool Convertible(ArvPixelFormat pf) {
  return pf == ARV_PIXEL_FORMAT_MONO_8 || SignificantBits(pf) > 0 || BayerToGrey(pf) >= 0 ||
         pf == ARV_PIXEL_FORMAT_RGB_8_PACKED || pf == ARV_PIXEL_FORMAT_BGR_8_PACKED;
}

// The buffer's image as 8-bit grey (empty: a format this source does not convert).
cv::Mat GreyOf(ArvBuffer* buffer) {
  const ArvPixelFormat pf = arv_buffer_get_image_pixel_format(buffer);
  const int w = arv_buffer_get_image_width(buffer), h = arv_buffer_get_image_height(buffer);
  size_t size = 0;
  void* data = const_cast<void*>(arv_buffer_get_image_data(buffer, &size));
  auto fits = [&](size_t bytes_per_px) { return data && w > 0 && h > 0 && size >= static_cast<size_t>(w) * h * bytes_per_px; };
  cv::Mat grey;
  if (pf == ARV_PIXEL_FORMAT_MONO_8 && fits(1)) {
    grey = cv::Mat(h, w, CV_8U, data).clone();
  } else if (const int bits = SignificantBits(pf); bits > 0 && fits(2)) {
    cv::Mat(h, w, CV_16U, data).convertTo(grey, CV_8U, 255.0 / ((1 << bits) - 1));
  } else if (const int code = BayerToGrey(pf); code >= 0 && fits(1)) {
    cv::cvtColor(cv::Mat(h, w, CV_8U, data), grey, code);
  } else if ((pf == ARV_PIXEL_FORMAT_RGB_8_PACKED || pf == ARV_PIXEL_FORMAT_BGR_8_PACKED) && fits(3)) {
    cv::cvtColor(cv::Mat(h, w, CV_8UC3, data), grey, pf == ARV_PIXEL_FORMAT_RGB_8_PACKED ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY);
  }
  return grey;
}

std::string DeviceId(const std::string& source) { return source.substr(std::string("aravis:").size()); }

// "aravis:" alone: the one camera there is.
std::string ResolveId(const std::string& source) {
  const std::string id = DeviceId(source);
  if (!id.empty()) return id;
  const std::vector<AravisDevice> all = ListAravisCameras();
  if (all.empty()) throw CameraError("camera " + source + ": Aravis sees no GenICam camera (`cib ports` lists what it sees)");
  if (all.size() > 1) {
    std::vector<std::string> ids;
    for (const AravisDevice& d : all) ids.push_back(d.id);
    throw CameraError("camera " + source + ": Aravis sees " + std::to_string(all.size()) +
                      " cameras; name one: aravis:" + Join(ids));
  }
  return all.front().id;
}

}  // namespace

std::vector<AravisDevice> ListAravisCameras(bool with_fake) {
  std::lock_guard<std::mutex> l(ListMutex());
  if (with_fake) arv_enable_interface("Fake");
  arv_update_device_list();
  std::vector<AravisDevice> out;
  for (unsigned i = 0; i < arv_get_n_devices(); ++i)
    out.push_back({Str(arv_get_device_id(i)), Str(arv_get_device_vendor(i)), Str(arv_get_device_model(i)),
                   Str(arv_get_device_serial_nbr(i)), Str(arv_get_device_address(i)), Str(arv_get_device_protocol(i))});
  return out;
}

struct AravisCamera::State {
  std::string source, id;
  CameraOptions options;
  CameraFacts facts;          // vendor, model, serial, exposure, gain as set
  std::string trigger_input;  // "Line1", "Software"
  std::string pixel_format;

  std::mutex camera_mu;  // the camera and stream: the thread (reopening) and Trigger()
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  std::atomic<bool> control_lost{false}, stop{false};

  std::mutex mu;  // what the thread hands over
  std::condition_variable cv;
  std::deque<CapturedImage> frames;
  std::deque<CameraNotice> notices;
  std::deque<ShotRequest> triggered;  // kHost: answered in order by the frames that come
  std::deque<int64_t> triggered_at;

  CameraClock clock;  // the thread's
  uint64_t seq = 0;

  void Open();
  void Close();
  void Configure();
  void ConfigureTrigger();
  void ConfigureExposureAndGain();
  void ConfigurePixelFormat();
  void StartStream();
  void Run();
  void Deliver(ArvBuffer* buffer, int64_t arrival_us);
  void Notice(CameraNotice n) {
    std::lock_guard<std::mutex> l(mu);
    notices.push_back(std::move(n));
    cv.notify_all();
  }
};

namespace {
void OnControlLost(ArvGvDevice*, gpointer data) {
  static_cast<AravisCamera::State*>(data)->control_lost = true;
}
}  // namespace

void AravisCamera::State::Open() {
  if (id == "Fake_1" || id.rfind("Fake", 0) == 0) arv_enable_interface("Fake");
  GError* error = nullptr;
  {
    std::lock_guard<std::mutex> l(ListMutex());
    camera = arv_camera_new(id.c_str(), &error);
  }
  if (error || !camera) {
    const std::string why = error ? Str(error->message) : "not found";
    if (error) g_error_free(error);
    camera = nullptr;
    throw CameraError("camera " + source + ": cannot open it (" + why +
                      "); `cib ports` lists the GenICam cameras Aravis sees, by their ids");
  }
  try {
    Configure();
    StartStream();
  } catch (...) {
    Close();
    throw;
  }
  if (arv_camera_is_gv_device(camera))
    g_signal_connect(arv_camera_get_device(camera), "control-lost", G_CALLBACK(OnControlLost), this);
  control_lost = false;
}

void AravisCamera::State::Configure() {
  GError* error = nullptr;
  facts.source = "genicam";
  facts.make = Str(arv_camera_get_vendor_name(camera, &error));
  Check(error, source, "reading its vendor");
  facts.model = Str(arv_camera_get_model_name(camera, &error));
  Check(error, source, "reading its model");
  facts.serial = Str(arv_camera_get_device_serial_number(camera, &error));
  if (error) g_clear_error(&error);  // not every camera has DeviceSerialNumber
  arv_camera_set_acquisition_mode(camera, ARV_ACQUISITION_MODE_CONTINUOUS, &error);
  Check(error, source, "setting continuous acquisition");
  ConfigureTrigger();
  ConfigureExposureAndGain();
  ConfigurePixelFormat();
  if (arv_camera_is_gv_device(camera)) {
    arv_camera_gv_auto_packet_size(camera, &error);  // the largest the path takes; the default otherwise
    if (error) g_clear_error(&error);
  }
}

void AravisCamera::State::ConfigureTrigger() {
  const std::vector<std::string> sources = TriggerSources(camera, source);
  const bool host = options.trigger == TriggerMode::kHost;
  trigger_input = host ? "Software" : options.trigger_line;
  bool found = false;
  for (const std::string& s : sources) found |= s == trigger_input;
  if (!found) {
    if (host)
      throw CameraError("camera " + source + ": it has no software trigger (its trigger sources: " + Join(sources) +
                        "): wire the firmware's shutter line to one and use [trigger] mode = \"cable\"");
    throw CameraError("camera " + source + ": camera.trigger_line: it has no trigger source \"" + trigger_input +
                      "\" (it has: " + Join(sources) + ")");
  }
  GError* error = nullptr;
  arv_camera_set_trigger(camera, trigger_input.c_str(), &error);
  Check(error, source, "setting the frame-start trigger on " + trigger_input);
}

void AravisCamera::State::ConfigureExposureAndGain() {
  GError* error = nullptr;
  const CameraSetting& ex = options.exposure_us;
  if (ex.kind == CameraSetting::Kind::kAuto) {
    if (!arv_camera_is_exposure_auto_available(camera, &error))
      throw CameraError("camera " + source + ": camera.exposure_us: \"auto\": it has no automatic exposure; give a value in microseconds");
    arv_camera_set_exposure_time_auto(camera, ARV_AUTO_CONTINUOUS, &error);
    Check(error, source, "setting automatic exposure");
  } else if (ex.kind == CameraSetting::Kind::kValue) {
    double lo = 0, hi = 0;
    arv_camera_get_exposure_time_bounds(camera, &lo, &hi, &error);
    Check(error, source, "reading its exposure range");
    if (!(ex.value >= lo && ex.value <= hi))
      throw CameraError("camera " + source + ": camera.exposure_us: must be in " + Fmt(lo) + " .. " + Fmt(hi) +
                        " for this camera (got " + Fmt(ex.value) + ")");
    if (arv_camera_is_exposure_auto_available(camera, nullptr)) arv_camera_set_exposure_time_auto(camera, ARV_AUTO_OFF, nullptr);
    arv_camera_set_exposure_time(camera, ex.value, &error);
    Check(error, source, "setting the exposure to " + Fmt(ex.value) + " us");
  }
  const double exposure = arv_camera_get_exposure_time(camera, &error);
  if (error) g_clear_error(&error);
  else facts.exposure_s = exposure * 1e-6;

  const CameraSetting& g = options.gain;
  if (g.kind == CameraSetting::Kind::kAuto) {
    if (!arv_camera_is_gain_auto_available(camera, &error))
      throw CameraError("camera " + source + ": camera.gain: \"auto\": it has no automatic gain; give a value");
    arv_camera_set_gain_auto(camera, ARV_AUTO_CONTINUOUS, &error);
    Check(error, source, "setting automatic gain");
  } else if (g.kind == CameraSetting::Kind::kValue) {
    if (!arv_camera_is_gain_available(camera, &error)) throw CameraError("camera " + source + ": camera.gain: it has no gain control");
    double lo = 0, hi = 0;
    arv_camera_get_gain_bounds(camera, &lo, &hi, &error);
    Check(error, source, "reading its gain range");
    if (!(g.value >= lo && g.value <= hi))
      throw CameraError("camera " + source + ": camera.gain: must be in " + Fmt(lo) + " .. " + Fmt(hi) +
                        " for this camera (got " + Fmt(g.value) + ")");
    if (arv_camera_is_gain_auto_available(camera, nullptr)) arv_camera_set_gain_auto(camera, ARV_AUTO_OFF, nullptr);
    arv_camera_set_gain(camera, g.value, &error);
    Check(error, source, "setting the gain to " + Fmt(g.value));
  }
  if (arv_camera_is_gain_available(camera, nullptr)) {
    const double gain = arv_camera_get_gain(camera, &error);
    if (error) g_clear_error(&error);
    else facts.gain = gain;
  }
}

void AravisCamera::State::ConfigurePixelFormat() {
  GError* error = nullptr;
  if (arv_camera_is_enumeration_entry_available(camera, "PixelFormat", "Mono8", nullptr)) {
    arv_camera_set_pixel_format(camera, ARV_PIXEL_FORMAT_MONO_8, &error);
    Check(error, source, "setting the pixel format Mono8");
  }
  const ArvPixelFormat pf = arv_camera_get_pixel_format(camera, &error);
  Check(error, source, "reading its pixel format");
  pixel_format = Str(arv_camera_get_pixel_format_as_string(camera, nullptr));
  if (!Convertible(pf))
    throw CameraError("camera " + source + ": its pixel format " + pixel_format +
                      " is not one this source converts (Mono8..16, Bayer 8-bit, RGB8, BGR8): set one of those with the camera's tool");
}

void AravisCamera::State::StartStream() {
  GError* error = nullptr;
  stream = arv_camera_create_stream(camera, nullptr, nullptr, &error);
  Check(error, source, "creating its stream");
  const guint payload = arv_camera_get_payload(camera, &error);
  Check(error, source, "reading its payload size");
  for (int i = 0; i < 8; ++i) arv_stream_push_buffer(stream, arv_buffer_new(payload, nullptr));
  arv_camera_start_acquisition(camera, &error);
  Check(error, source, "starting the acquisition");
}

void AravisCamera::State::Close() {
  if (camera) {
    g_signal_handlers_disconnect_by_data(arv_camera_get_device(camera), this);
    if (stream) arv_camera_stop_acquisition(camera, nullptr);
  }
  if (stream) g_object_unref(stream);
  if (camera) g_object_unref(camera);
  stream = nullptr;
  camera = nullptr;
}

void AravisCamera::State::Deliver(ArvBuffer* buffer, int64_t arrival_us) {
  CapturedImage out;
  out.image = GreyOf(buffer);
  const uint64_t t_cam_ns = arv_buffer_get_timestamp(buffer);
  int64_t t_us = arrival_us;
  if (t_cam_ns > 0) {
    const int64_t t_cam_us = static_cast<int64_t>(t_cam_ns / 1000);
    clock.AddFrame(t_cam_us, arrival_us);
    t_us = clock.HostFromCamera(t_cam_us);
  }
  out.frame.camera_seq = seq++;
  out.frame.t_us = t_us;
  out.frame.id = source + "#" + std::to_string(arv_buffer_get_frame_id(buffer));
  out.metadata["camera"] = CameraFactsToJson(facts);
  out.metadata["genicam"] = {{"device_id", id},
                             {"frame_id", arv_buffer_get_frame_id(buffer)},
                             {"timestamp_ns", t_cam_ns},
                             {"pixel_format", pixel_format},
                             {"trigger", trigger_input}};
  std::lock_guard<std::mutex> l(mu);
  if (!triggered.empty()) {
    CameraNotice n;
    n.kind = CameraNotice::Kind::kExposed;
    n.block = triggered.front().block, n.stop = triggered.front().stop;
    n.t_us = triggered_at.front();
    notices.push_back(n);
    triggered.pop_front();
    triggered_at.pop_front();
  }
  frames.push_back(std::move(out));
  cv.notify_all();
}

void AravisCamera::State::Run() {
  auto last_try = std::chrono::steady_clock::now();
  while (!stop) {
    if (control_lost) {
      {
        std::lock_guard<std::mutex> l(camera_mu);
        Close();
      }
      {
        std::lock_guard<std::mutex> l(mu);
        triggered.clear(), triggered_at.clear();
      }
      Notice({CameraNotice::Kind::kUnplugged, -1, -1, HostTimeUs(), true, "camera " + source + " stopped answering (control lost)"});
      control_lost = false;
      last_try = std::chrono::steady_clock::now();
    }
    ArvStream* s = nullptr;
    {
      std::lock_guard<std::mutex> l(camera_mu);
      s = stream ? ARV_STREAM(g_object_ref(stream)) : nullptr;
    }
    if (!s) {  // gone: look for it again every second
      if (std::chrono::steady_clock::now() - last_try < std::chrono::seconds(1)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        continue;
      }
      last_try = std::chrono::steady_clock::now();
      try {
        std::lock_guard<std::mutex> l(camera_mu);
        Open();
      } catch (const CameraError&) {
        continue;
      }
      clock = CameraClock();  // its clock may have started again
      Notice({CameraNotice::Kind::kBack, -1, -1, HostTimeUs(), true, "camera " + source + " is back"});
      continue;
    }
    ArvBuffer* buffer = arv_stream_timeout_pop_buffer(s, 50000);
    if (buffer) {
      const int64_t arrival = HostTimeUs();
      if (arv_buffer_get_status(buffer) == ARV_BUFFER_STATUS_SUCCESS) Deliver(buffer, arrival);
      arv_stream_push_buffer(s, buffer);
    }
    g_object_unref(s);
  }
}

AravisCamera::AravisCamera(const std::string& source, const CameraOptions& options) : state_(std::make_shared<State>()) {
  state_->source = source;
  state_->options = options;
  state_->id = ResolveId(source);
  state_->Open();
  std::shared_ptr<State> st = state_;
  thread_ = std::thread([st] { st->Run(); });
}

AravisCamera::~AravisCamera() {
  state_->stop = true;
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> l(state_->camera_mu);
  state_->Close();
}

std::string AravisCamera::Describe() const {
  const State& s = *state_;
  std::string d = s.source + " (" + s.facts.make + " " + s.facts.model;
  if (!s.facts.serial.empty()) d += ", serial " + s.facts.serial;
  d += ", trigger " + s.trigger_input + ", " + s.pixel_format;
  if (s.facts.exposure_s) d += ", exposure " + Fmt(*s.facts.exposure_s * 1e6) + " us";
  if (s.facts.gain) d += ", gain " + Fmt(*s.facts.gain);
  return d + ")";
}

TriggerMode AravisCamera::trigger_mode() const { return state_->options.trigger; }

void AravisCamera::Trigger(const ShotRequest& request) {
  if (state_->options.trigger != TriggerMode::kHost) return;
  const int64_t now = HostTimeUs();
  GError* error = nullptr;
  {
    std::lock_guard<std::mutex> l(state_->camera_mu);
    if (!state_->camera) {
      state_->Notice({CameraNotice::Kind::kExposed, request.block, request.stop, now, false, "the camera is not there"});
      return;
    }
    std::lock_guard<std::mutex> q(state_->mu);
    state_->triggered.push_back(request);
    state_->triggered_at.push_back(now);
    arv_camera_software_trigger(state_->camera, &error);
  }
  if (error) {
    const std::string why = Str(error->message);
    g_error_free(error);
    std::lock_guard<std::mutex> q(state_->mu);
    state_->triggered.pop_back();
    state_->triggered_at.pop_back();
    state_->notices.push_back({CameraNotice::Kind::kExposed, request.block, request.stop, now, false,
                               "camera " + state_->source + " refused the software trigger: " + why});
  }
}

std::optional<CapturedImage> AravisCamera::Next(int timeout_ms) {
  std::unique_lock<std::mutex> l(state_->mu);
  state_->cv.wait_for(l, std::chrono::milliseconds(timeout_ms), [&] { return !state_->frames.empty(); });
  if (state_->frames.empty()) return std::nullopt;
  CapturedImage out = std::move(state_->frames.front());
  state_->frames.pop_front();
  return out;
}

std::optional<CameraNotice> AravisCamera::NextNotice() {
  std::lock_guard<std::mutex> l(state_->mu);
  if (state_->notices.empty()) return std::nullopt;
  CameraNotice n = std::move(state_->notices.front());
  state_->notices.pop_front();
  return n;
}

}  // namespace cib::capture
