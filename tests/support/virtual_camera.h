// libgphoto2's virtual camera (tools/vcamera/build.sh) for the tests of the gphoto2 source: the real
// libgphoto2 and its ptp2 driver, talking PTP to the vusb port driver's emulated Nikon D750 in this
// process. VirtualCamera::Use() points libgphoto2 at it (IOLIBS, CAMLIBS) before its drivers are
// first loaded, with a folder of pictures of this process (VCAMERA_DIR) and the switches of
// tools/vcamera/vusb-test-switches.patch: unplugged, busy (silent), held by another program.
//
// What the virtual camera returns for every capture is the one picture of its folder, as it is when
// downloaded: SetPicture() writes it (a JPEG, padded to the size the camera announced when it was
// opened: a JPEG reader stops at its end marker). Inject() is what the shutter line does to a real
// camera: a new picture, reported as added (the driver's own opcode 0x9999).
#ifndef CIB_TESTS_SUPPORT_VIRTUAL_CAMERA_H
#define CIB_TESTS_SUPPORT_VIRTUAL_CAMERA_H

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "capture/gphoto2_session.h"

namespace cib::testing {

class VirtualCamera {
 public:
  // Where the virtual camera was built; "" (and *why) when it was not.
  static std::string BuildDir(std::string* why);
  // Sets this process up for it (once; before any libgphoto2 call of the process). False (and *why)
  // when it is not built.
  static bool Use(std::string* why);
  // This process's folder of the camera's pictures (its DCIM) and switches.
  static const std::string& dir();

  static void Unplug(bool unplugged);  // the cable pulled / plugged back
  static void Busy(bool busy);         // the camera stops answering (a body busy for long)
  static void Claimed(bool claimed);   // another program holds the camera (libgphoto2 cannot claim it)

  // `image` as the camera's file: a JPEG padded to the announced size.
  static std::vector<uint8_t> Picture(const cv::Mat& image, int quality = 92);
  // The picture of the next captures (bytes of Picture()).
  static void Serve(const std::vector<uint8_t>& picture);
  // Both: the picture of the next captures is `image`; its bytes.
  static std::vector<uint8_t> SetPicture(const cv::Mat& image, int quality = 92);
  // The shutter line's pulse: the camera takes a picture and reports it added (within a millisecond).
  static void Inject(capture::Gphoto2Session& session);

  static constexpr size_t kPictureBytes = 2 << 20;  // the size every picture has
};

}  // namespace cib::testing

#endif
