#include "camera_source.h"

#include "aravis_source.h"
#include "camera_files.h"
#include "raw_image.h"
#include "gphoto2_camera.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <cctype>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

namespace cib::capture {
namespace fs = std::filesystem;

int64_t HostTimeUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

namespace {

// A V4L2 device or a GStreamer pipeline: frames grabbed as the camera delivers them.
class VideoCaptureSource : public CameraSource {
 public:
  VideoCaptureSource(std::string spec, const std::string& target, int api) : spec_(std::move(spec)), api_(api) {
    if (!capture_.open(target, api) || !capture_.isOpened())
      throw CameraError("cannot open camera " + spec_ + " (device missing, busy, or OpenCV built without this backend)");
  }
  std::string Describe() const override { return spec_; }
  std::optional<CapturedImage> Next(int timeout_ms) override {
    if (api_ == cv::CAP_V4L2) {
      // V4L2 can wait with a timeout (VideoCapture::waitAny), so a camera that stopped delivering
      // is noticed; other backends block in grab() until their own timeout.
      std::vector<int> ready;
      std::vector<cv::VideoCapture> one{capture_};
      if (!cv::VideoCapture::waitAny(one, ready, static_cast<int64_t>(timeout_ms) * 1000000) || ready.empty())
        return std::nullopt;
    }
    if (!capture_.grab()) return std::nullopt;
    CapturedImage out;
    out.frame.t_us = HostTimeUs();
    if (!capture_.retrieve(out.image) || out.image.empty()) throw CameraError(spec_ + ": frame could not be decoded");
    out.frame.camera_seq = count_++;
    out.frame.id = spec_ + "#" + std::to_string(out.frame.camera_seq);
    return out;
  }

 private:
  std::string spec_;
  int api_;
  cv::VideoCapture capture_;
  uint64_t count_ = 0;
};

// An image sequence: replays the images of a folder in name order, stamped when read.
class FileSequenceSource : public CameraSource {
 public:
  FileSequenceSource(std::string spec, const std::string& dir) : spec_(std::move(spec)) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw CameraError("cannot open camera " + spec_ + ": " + dir + " is not a folder");
    for (const auto& e : fs::directory_iterator(dir)) {
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff" || ext == ".pgm" ||
          IsRawFileName(ext))
        files_.push_back(e.path().string());
    }
    std::sort(files_.begin(), files_.end());
    if (files_.empty())
      throw CameraError("cannot open camera " + spec_ + ": no images (png, jpg, tif, pgm, or a RAW: nef, cr2, dng, ...) in " + dir);
  }
  std::string Describe() const override { return spec_; }
  std::optional<CapturedImage> Next(int timeout_ms) override {
    if (next_ >= files_.size()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
      return std::nullopt;  // the sequence is over: like a camera that stopped delivering
    }
    // Each file is an original, kept byte for byte, with its EXIF; a RAW is measured through LibRaw.
    CapturedImage out;
    std::ifstream in(files_[next_], std::ios::binary);
    out.originals.push_back({fs::path(files_[next_]).filename().string(),
                             std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>())});
    DescribeFiles(&out);
    if (out.image.empty())
      throw CameraError(spec_ + ": " + files_[next_] + " is not a readable image" +
                        (out.metadata.contains("raw_error") ? " (" + out.metadata["raw_error"].get<std::string>() + ")" : ""));
    out.frame.camera_seq = next_;
    out.frame.t_us = HostTimeUs();
    out.frame.id = files_[next_];
    ++next_;
    return out;
  }

 private:
  std::string spec_;
  std::vector<std::string> files_;
  size_t next_ = 0;
};

}  // namespace

std::unique_ptr<CameraSource> OpenCameraSource(const std::string& spec, const CameraOptions& options) {
  auto starts = [&](const char* p) { return spec.rfind(p, 0) == 0; };
  if (starts("gphoto2:")) return std::make_unique<Gphoto2Camera>(spec, options);
  if (starts("aravis:")) return std::make_unique<AravisCamera>(spec, options);
  if (options.trigger == TriggerMode::kHost)
    throw CameraError("camera " + spec + ": only a gphoto2: or aravis: camera can be triggered by the host ([trigger] mode)");
  if (starts("v4l2:")) return std::make_unique<VideoCaptureSource>(spec, spec.substr(5), cv::CAP_V4L2);
  if (starts("gstreamer:")) return std::make_unique<VideoCaptureSource>(spec, spec.substr(10), cv::CAP_GSTREAMER);
  if (starts("files:")) return std::make_unique<FileSequenceSource>(spec, spec.substr(6));
  if (spec == "synthetic") throw CameraError("the synthetic camera needs a scene: use MakeSyntheticCamera");
  throw CameraError("unknown camera source \"" + spec +
                    "\" (gphoto2:, gphoto2:MODEL, gphoto2:usb:BUS,DEV, aravis:, aravis:DEVICE-ID, v4l2:/dev/videoN, gstreamer:PIPELINE, files:DIR, synthetic)");
}

}  // namespace cib::capture
