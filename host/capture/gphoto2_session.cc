#include "gphoto2_session.h"

#include <dirent.h>  // opendir: /proc and /proc/PID/fd
#include <unistd.h>  // readlink

#include <algorithm>
#include <cctype>
#include <cstdlib>  // free: libgphoto2's event data
#include <fstream>
#include <mutex>
#include <regex>  // the port of a claimed camera

#include <gphoto2/gphoto2.h>

namespace cib::capture {
namespace {

void OnError(GPContext*, const char* text, void* data) {
  static_cast<Gphoto2Session::Hooks*>(data)->last_error = text ? text : "";
}

GPContextFeedback OnCancel(GPContext*, void* data) {
  const std::atomic<bool>* cancel = static_cast<Gphoto2Session::Hooks*>(data)->cancel;
  return cancel && cancel->load() ? GP_CONTEXT_FEEDBACK_CANCEL : GP_CONTEXT_FEEDBACK_OK;
}

// libgphoto2 loads its camera and port drivers into these lists; loading is slow (it opens every
// driver), so it is done once per process.
struct Drivers {
  std::mutex mu;
  CameraAbilitiesList* abilities = nullptr;
  GPPortInfoList* ports = nullptr;
};
Drivers& LoadedDrivers(GPContext* context) {
  static Drivers d;
  std::lock_guard<std::mutex> l(d.mu);
  if (!d.abilities) {
    gp_abilities_list_new(&d.abilities);
    gp_abilities_list_load(d.abilities, context);
    gp_port_info_list_new(&d.ports);
    gp_port_info_list_load(d.ports);
  }
  return d;
}

std::vector<DetectedCamera> Detect(GPContext* context) {
  std::vector<DetectedCamera> found;
  CameraList* list = nullptr;
  gp_list_new(&list);
  if (gp_camera_autodetect(list, context) >= GP_OK) {
    for (int i = 0; i < gp_list_count(list); ++i) {
      const char *model = nullptr, *port = nullptr;
      gp_list_get_name(list, i, &model);
      gp_list_get_value(list, i, &port);
      found.push_back({model ? model : "", port ? port : ""});
    }
  }
  gp_list_free(list);
  return found;
}

std::string Listed(const std::vector<DetectedCamera>& cameras) {
  std::string s;
  for (const DetectedCamera& c : cameras) s += (s.empty() ? "" : ", ") + c.model + " at " + c.port;
  return s;
}

std::string Trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

}  // namespace

std::vector<DetectedCamera> DetectGphoto2Cameras() {
  GPContext* context = gp_context_new();
  std::vector<DetectedCamera> found = Detect(context);
  gp_context_unref(context);
  return found;
}

std::vector<std::string> ProcessesHolding(const std::string& device_path, const std::string& proc_root) {
  std::vector<std::string> holders;
  DIR* proc = ::opendir(proc_root.c_str());
  if (!proc) return holders;
  while (const dirent* p = ::readdir(proc)) {
    const std::string pid = p->d_name;
    if (pid.empty() || !std::all_of(pid.begin(), pid.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
      continue;
    const std::string fd_dir = proc_root + "/" + pid + "/fd";
    DIR* fds = ::opendir(fd_dir.c_str());
    if (!fds) continue;  // another user's process: not ours to read
    bool holds = false;
    while (const dirent* f = ::readdir(fds)) {
      char target[4096];
      const ssize_t n = ::readlink((fd_dir + "/" + f->d_name).c_str(), target, sizeof target - 1);
      if (n > 0 && std::string(target, static_cast<size_t>(n)) == device_path) holds = true;
    }
    ::closedir(fds);
    if (!holds) continue;
    std::ifstream comm(proc_root + "/" + pid + "/comm");
    std::string name;
    std::getline(comm, name);
    holders.push_back((name.empty() ? "?" : Trimmed(name)) + " (pid " + pid + ")");
  }
  ::closedir(proc);
  return holders;
}

std::string ClaimAdvice(const std::string& port, const std::string& usb_device_root, const std::string& proc_root) {
  std::smatch m;
  if (!std::regex_match(port, m, std::regex("usb:([0-9]{3}),([0-9]{3})")))
    return "another program holds it; end it and start again";
  const std::string node = usb_device_root + "/" + m[1].str() + "/" + m[2].str();
  const std::vector<std::string> holders = ProcessesHolding(node, proc_root);
  if (holders.empty())
    return "no process of this user has " + node + " open: another user's program or a kernel driver holds it, "
           "or this user may not open it (ls -l " + node + ")";
  std::string who;
  bool gvfs = false;
  for (const std::string& h : holders) {
    who += (who.empty() ? "" : ", ") + h;
    gvfs |= h.find("gvfs") != std::string::npos;
  }
  if (gvfs)
    return "it is held by " + who + ": the desktop mounted the camera. Free it with `gio mount -s gphoto2` (or end "
           "that process) and keep the desktop from taking it again with "
           "`systemctl --user mask --now gvfs-gphoto2-volume-monitor`, then start again";
  return "it is held by " + who + ": end that program (another camera tool?), then start again";
}

Gphoto2Session::Gphoto2Session(const Gphoto2Spec& spec, const Options& options) {
  context_ = gp_context_new();
  gp_context_set_error_func(context_, OnError, &hooks_);
  gp_context_set_cancel_func(context_, OnCancel, &hooks_);
  const std::vector<DetectedCamera> cameras = Detect(context_);
  const std::string wanted = !spec.model.empty() ? "\"" + spec.model + "\"" : !spec.port.empty() ? "a camera at " + spec.port : "";
  for (const DetectedCamera& c : cameras)
    if ((spec.model.empty() || c.model == spec.model) && (spec.port.empty() || c.port == spec.port)) {
      camera_ = c;
      break;
    }
  auto fail = [&](const std::string& why) {
    gp_context_unref(context_);
    throw CameraError("gphoto2: " + why);
  };
  if (cameras.empty())
    fail("no camera found: is it on, its USB cable in, and in PC / tethering (PTP) mode? `cib ports` lists what libgphoto2 sees");
  if (camera_.model.empty()) fail("no " + wanted + " among the cameras found (" + Listed(cameras) + ")");

  Drivers& d = LoadedDrivers(context_);
  {
    std::lock_guard<std::mutex> l(d.mu);
    CameraAbilities abilities;
    GPPortInfo port;
    const int a = gp_abilities_list_lookup_model(d.abilities, camera_.model.c_str());
    const int p = gp_port_info_list_lookup_path(d.ports, camera_.port.c_str());
    if (a < GP_OK || p < GP_OK) fail(camera_.model + " at " + camera_.port + ": libgphoto2 lost it between detection and opening");
    gp_abilities_list_get_abilities(d.abilities, a, &abilities);
    gp_port_info_list_get_info(d.ports, p, &port);
    gp_camera_new(&handle_);
    gp_camera_set_abilities(handle_, abilities);
    gp_camera_set_port_info(handle_, port);
  }
  const int r = gp_camera_init(handle_, context_);
  if (r < GP_OK) {
    const std::string why = r == GP_ERROR_IO_USB_CLAIM
                                ? "could not claim the USB device: " + ClaimAdvice(camera_.port, options.usb_device_root, options.proc_root)
                                : Text(r);
    gp_camera_unref(handle_);
    handle_ = nullptr;
    fail(camera_.model + " at " + camera_.port + ": " + why);
  }
}

Gphoto2Session::~Gphoto2Session() {
  if (handle_) {
    gp_camera_exit(handle_, context_);
    gp_camera_unref(handle_);
  }
  gp_context_unref(context_);
}

bool Gphoto2Session::Lost(int code) {
  return code == GP_ERROR_IO || code == GP_ERROR_IO_READ || code == GP_ERROR_IO_WRITE || code == GP_ERROR_IO_USB_FIND ||
         code == GP_ERROR_IO_UPDATE || code == GP_ERROR_IO_INIT;
}

std::string Gphoto2Session::Text(int code) const {
  std::string t = gp_result_as_string(code);
  if (!hooks_.last_error.empty() && hooks_.last_error != t) t += " (" + Trimmed(hooks_.last_error) + ")";
  return t;
}

int Gphoto2Session::TriggerCapture() {
  hooks_.last_error.clear();
  return gp_camera_trigger_capture(handle_, context_);
}

int Gphoto2Session::WaitForEvent(int timeout_ms, Gphoto2Event* event) {
  hooks_.last_error.clear();
  CameraEventType type = GP_EVENT_UNKNOWN;
  void* data = nullptr;
  const int r = gp_camera_wait_for_event(handle_, timeout_ms, &type, &data, context_);
  *event = Gphoto2Event{};
  if (r >= GP_OK) {
    switch (type) {
      case GP_EVENT_TIMEOUT: event->kind = Gphoto2Event::Kind::kTimeout; break;
      case GP_EVENT_FILE_ADDED: {
        const auto* path = static_cast<const CameraFilePath*>(data);
        event->kind = Gphoto2Event::Kind::kFileAdded;
        event->folder = path->folder;
        event->name = path->name;
        break;
      }
      case GP_EVENT_CAPTURE_COMPLETE: event->kind = Gphoto2Event::Kind::kCaptureComplete; break;
      default: event->kind = Gphoto2Event::Kind::kOther; break;
    }
  }
  std::free(data);
  return r;
}

int Gphoto2Session::Download(const std::string& folder, const std::string& name, std::vector<uint8_t>* bytes) {
  hooks_.last_error.clear();
  CameraFile* file = nullptr;
  gp_file_new(&file);
  int r = gp_camera_file_get(handle_, folder.c_str(), name.c_str(), GP_FILE_TYPE_NORMAL, file, context_);
  if (r >= GP_OK) {
    const char* data = nullptr;
    unsigned long size = 0;
    r = gp_file_get_data_and_size(file, &data, &size);
    if (r >= GP_OK) bytes->assign(reinterpret_cast<const uint8_t*>(data), reinterpret_cast<const uint8_t*>(data) + size);
  }
  gp_file_unref(file);
  return r;
}

int Gphoto2Session::Delete(const std::string& folder, const std::string& name) {
  hooks_.last_error.clear();
  return gp_camera_file_delete(handle_, folder.c_str(), name.c_str(), context_);
}

int Gphoto2Session::SetConfig(const std::string& name, const std::string& value) {
  hooks_.last_error.clear();
  CameraWidget* widget = nullptr;
  int r = gp_camera_get_single_config(handle_, name.c_str(), &widget, context_);
  if (r < GP_OK) return r;
  CameraWidgetType type;
  gp_widget_get_type(widget, &type);
  if (type == GP_WIDGET_RADIO || type == GP_WIDGET_MENU) {
    bool known = false;
    for (int i = 0; i < gp_widget_count_choices(widget); ++i) {
      const char* choice = nullptr;
      gp_widget_get_choice(widget, i, &choice);
      known |= choice && value == choice;
    }
    r = known ? gp_widget_set_value(widget, value.c_str()) : GP_ERROR_BAD_PARAMETERS;
  } else if (type == GP_WIDGET_TEXT) {
    r = gp_widget_set_value(widget, value.c_str());
  } else {
    r = GP_ERROR_NOT_SUPPORTED;  // toggles, ranges, dates: not needed yet
  }
  if (r >= GP_OK) r = gp_camera_set_single_config(handle_, name.c_str(), widget, context_);
  gp_widget_free(widget);
  return r;
}

}  // namespace cib::capture
