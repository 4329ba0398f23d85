#include "virtual_station_camera.h"

#include <cstdlib>
#include <stdexcept>

#include "virtual_camera.h"

namespace cib::testing {

void ServedPictures::Add(int block, int stop, std::vector<uint8_t> bytes) {
  std::lock_guard<std::mutex> l(mu_);
  served_[{block, stop}].push_back(std::move(bytes));
}

std::vector<std::vector<uint8_t>> ServedPictures::Of(int block, int stop) const {
  std::lock_guard<std::mutex> l(mu_);
  auto it = served_.find({block, stop});
  return it == served_.end() ? std::vector<std::vector<uint8_t>>{} : it->second;
}

VirtualStationCamera::VirtualStationCamera(std::unique_ptr<capture::CameraSource> camera, const render::Scene& scene,
                                           const station::Drive& drive, const station::SessionPlan& plan,
                                           std::shared_ptr<ServedPictures> served)
    : camera_(std::move(camera)),
      gphoto2_(dynamic_cast<capture::Gphoto2Camera*>(camera_.get())),
      scene_(scene),
      renderer_(scene_),
      drive_(drive),
      served_(std::move(served)) {
  if (!gphoto2_) throw std::invalid_argument("VirtualStationCamera: the session's camera is not a gphoto2: source");
  for (size_t b = 0; b < plan.stops.size(); ++b)
    for (int32_t position : plan.stops[b]) pictures_[{static_cast<int>(b), position}] = PictureAt(static_cast<int>(b), position);
}

std::vector<uint8_t> VirtualStationCamera::PictureAt(int block, int32_t position) const {
  render::FrameConditions c;
  c.noise_grey = scene_.imaging.noise_grey;
  c.blur_px = scene_.imaging.blur_px;
  c.seed = static_cast<uint64_t>(position) * 2 + static_cast<uint64_t>(block);
  const cv::Mat image =
      renderer_.Render(render::BlockPose(scene_.blocks.at(static_cast<size_t>(block)), drive_.Degrees(position)), c).image;
  return VirtualCamera::Picture(image);
}

void VirtualStationCamera::OnShutter(const capture::Shot& shot) {
  if (trigger_mode() == capture::TriggerMode::kLine) Serve(shot.block, shot.stop, shot.position, true);
}

void VirtualStationCamera::Trigger(const capture::ShotRequest& request) {
  Serve(request.block, request.stop, request.position, false);
  camera_->Trigger(request);
}

void VirtualStationCamera::Serve(int block, int stop, int32_t position, bool inject) {
  // The bar stands within a microstep of its stop: the picture of the planned position nearest.
  auto planned = pictures_.lower_bound({block, position - 1});
  std::vector<uint8_t> picture = planned != pictures_.end() && planned->first.first == block &&
                                         std::abs(planned->first.second - position) <= 1
                                     ? planned->second
                                     : PictureAt(block, position);
  gphoto2_->Post([this, block, stop, inject, picture = std::move(picture)](capture::Gphoto2Session& session) {
    VirtualCamera::Serve(picture);
    served_->Add(block, stop, picture);
    if (inject) VirtualCamera::Inject(session);
  });
}

}  // namespace cib::testing
