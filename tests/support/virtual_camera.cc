#include "virtual_camera.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include <opencv2/imgcodecs.hpp>

namespace cib::testing {
namespace fs = std::filesystem;

namespace {

void Switch(const char* name, bool on) {
  const fs::path p = fs::path(VirtualCamera::dir()).parent_path() / name;
  if (on) std::ofstream(p) << "on\n";
  else fs::remove(p);
}

void WriteAtomic(const fs::path& path, const std::vector<uint8_t>& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  std::ofstream(tmp, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  fs::rename(tmp, path);
}

}  // namespace

std::string VirtualCamera::BuildDir(std::string* why) {
  const std::string dir = CIB_VCAMERA_BUILD_DIR;
  if (fs::exists(fs::path(dir) / "iolibs" / "vusb.so") && fs::exists(fs::path(dir) / "camlibs" / "ptp2.so")) return dir;
  if (why) *why = "libgphoto2's virtual camera is not built in " + dir + ": run tools/setup-debian.sh (or tools/vcamera/build.sh)";
  return "";
}

const std::string& VirtualCamera::dir() {
  static const std::string d = (fs::temp_directory_path() / ("cib_vcamera_" + std::to_string(::getpid())) / "pictures").string();
  return d;
}

bool VirtualCamera::Use(std::string* why) {
  static std::string problem = [] {
    std::string why_not;
    const std::string build = BuildDir(&why_not);
    if (build.empty()) return why_not;
    const fs::path root = fs::path(dir()).parent_path();
    fs::create_directories(fs::path(dir()) / "DCIM");
    fs::create_directories(root / "home");
    ::setenv("IOLIBS", (build + "/iolibs").c_str(), 1);
    ::setenv("CAMLIBS", (build + "/camlibs").c_str(), 1);
    ::setenv("VCAMERA_DIR", dir().c_str(), 1);
    ::setenv("VCAMERA_STORE_FULL_AT", "1000000", 1);  // a session takes more than the 26 pictures of a card
    ::setenv("VCAMERA_UNPLUGGED", (root / "unplugged").c_str(), 1);
    ::setenv("VCAMERA_BUSY", (root / "busy").c_str(), 1);
    ::setenv("VCAMERA_CLAIMED", (root / "claimed").c_str(), 1);
    ::setenv("HOME", (root / "home").c_str(), 1);  // libgphoto2 keeps its settings in ~/.gphoto
    SetPicture(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)));
    return std::string();
  }();
  if (!problem.empty() && why) *why = problem;
  return problem.empty();
}

void VirtualCamera::Unplug(bool unplugged) { Switch("unplugged", unplugged); }
void VirtualCamera::Busy(bool busy) { Switch("busy", busy); }
void VirtualCamera::Claimed(bool claimed) { Switch("claimed", claimed); }

std::vector<uint8_t> VirtualCamera::Picture(const cv::Mat& image, int quality) {
  std::vector<uint8_t> jpeg;
  cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality});
  if (jpeg.size() > kPictureBytes)
    throw std::runtime_error("virtual camera: a " + std::to_string(jpeg.size()) + "-byte JPEG does not fit its " +
                             std::to_string(kPictureBytes) + " bytes");
  jpeg.resize(kPictureBytes, 0);
  return jpeg;
}

void VirtualCamera::Serve(const std::vector<uint8_t>& picture) { WriteAtomic(fs::path(dir()) / "DCIM" / "picture.jpg", picture); }

std::vector<uint8_t> VirtualCamera::SetPicture(const cv::Mat& image, int quality) {
  std::vector<uint8_t> picture = Picture(image, quality);
  Serve(picture);
  return picture;
}

void VirtualCamera::Inject(capture::Gphoto2Session& session) {
  const int r = session.SetConfig("opcode", "0x9999,0x0,0x1");  // objectadded, after 1 ms
  if (r < 0) throw std::runtime_error("virtual camera: the capture could not be injected: " + session.Text(r));
  // The event is due when the camera's thread next looks for events, before its next request.
  std::this_thread::sleep_for(std::chrono::milliseconds(3));
}

}  // namespace cib::testing
