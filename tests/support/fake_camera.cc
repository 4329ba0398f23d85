#include "support/fake_camera.h"

#include <chrono>
#include <thread>

#include "render/frame_renderer.h"

namespace cib::testing {
namespace {

// Frames by (scene, block, position): rendering is the slow part of a test session.
cv::Mat Rendered(const render::Scene& scene, int block, double alpha_deg, int32_t position) {
  static std::mutex mu;
  static std::map<std::tuple<std::string, int, int32_t>, cv::Mat> cache;
  std::lock_guard<std::mutex> l(mu);
  const auto key = std::make_tuple(scene.name, block, position);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  render::FrameConditions c;
  c.noise_grey = scene.imaging.noise_grey;
  c.blur_px = scene.imaging.blur_px;
  c.seed = static_cast<uint64_t>(position) * 2 + static_cast<uint64_t>(block);
  cv::Mat image = render::FrameRenderer(scene).Render(render::BlockPose(scene.blocks[static_cast<size_t>(block)], alpha_deg), c).image;
  cache[key] = image;
  return image;
}

}  // namespace

FakeCamera::FakeCamera(const render::Scene& scene, const station::Drive& drive, const station::SessionPlan& plan,
                       int64_t lag_us, capture::TriggerMode mode)
    : scene_(scene), drive_(drive), lag_us_(lag_us), mode_(mode) {
  for (size_t b = 0; b < plan.stops.size() && b < scene.blocks.size(); ++b)
    for (int32_t position : plan.stops[b]) Rendered(scene_, static_cast<int>(b), drive_.Degrees(position), position);
}

void FakeCamera::OnShutter(const capture::Shot& shot) {
  if (mode_ == capture::TriggerMode::kLine) Expose(shot);
}

void FakeCamera::Trigger(const capture::ShotRequest& request) {
  capture::Shot shot;
  shot.block = request.block;
  shot.stop = request.stop;
  shot.position = request.position;
  shot.t_trigger_us = capture::HostTimeUs();
  const bool exposed = Expose(shot);
  std::lock_guard<std::mutex> l(mu_);
  if (unplugged_) return;  // its notice is the unplug
  notices_.push_back({capture::CameraNotice::Kind::kExposed, request.block, request.stop, shot.t_trigger_us + 1000, exposed,
                      exposed ? "" : "fake camera: the capture failed"});
}

bool FakeCamera::Expose(const capture::Shot& shot) {
  std::lock_guard<std::mutex> l(mu_);
  shutters_.push_back({shot.block, shot.stop});
  if (unplugged_) return false;
  auto drop = drops_.find({shot.block, shot.stop});
  if (drop != drops_.end() && drop->second > 0) {
    --drop->second;
    return false;
  }
  capture::CapturedImage out;
  out.image = Rendered(scene_, shot.block, drive_.Degrees(shot.position), shot.position);
  out.frame.camera_seq = count_++;
  out.frame.t_us = shot.ReferenceUs() + lag_us_;
  out.frame.id = "fake#" + std::to_string(out.frame.camera_seq);
  ready_.push_back(std::move(out));
  return true;
}

std::optional<capture::CapturedImage> FakeCamera::Next(int timeout_ms) {
  {
    std::lock_guard<std::mutex> l(mu_);
    if (!ready_.empty()) {
      capture::CapturedImage out = std::move(ready_.front());
      ready_.pop_front();
      return out;
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeout_ms, 5)));
  return std::nullopt;
}

void FakeCamera::Drop(int block, int stop, int times) {
  std::lock_guard<std::mutex> l(mu_);
  drops_[{block, stop}] += times;
}

std::vector<std::pair<int, int>> FakeCamera::shutters() const {
  std::lock_guard<std::mutex> l(mu_);
  return shutters_;
}

void FakeCamera::Unplug() {
  std::lock_guard<std::mutex> l(mu_);
  unplugged_ = true;  // what it delivered before stays delivered; no shutter edge brings a frame now
  notices_.push_back({capture::CameraNotice::Kind::kUnplugged, -1, -1, capture::HostTimeUs(), false, "fake camera unplugged"});
}

void FakeCamera::Plug() {
  std::lock_guard<std::mutex> l(mu_);
  unplugged_ = false;
  notices_.push_back({capture::CameraNotice::Kind::kBack, -1, -1, capture::HostTimeUs(), true, "fake camera back"});
}

void FakeCamera::Fault(const std::string& message) {
  std::lock_guard<std::mutex> l(mu_);
  notices_.push_back({capture::CameraNotice::Kind::kFault, -1, -1, capture::HostTimeUs(), false, message});
}

std::optional<capture::CameraNotice> FakeCamera::NextNotice() {
  std::lock_guard<std::mutex> l(mu_);
  if (notices_.empty()) return std::nullopt;
  capture::CameraNotice n = notices_.front();
  notices_.pop_front();
  return n;
}

}  // namespace cib::testing
