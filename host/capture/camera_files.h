// The one step every camera's files go through before their frame is handed on (camera_source.h,
// promise 2), whatever the source (gphoto2:, files:, ...): call DescribeFiles once a frame's
// originals are in CapturedImage::originals.
//  * EXIF and maker notes of each original (exif.h): the camera's facts as metadata["camera"]
//    (camera_facts.h; the first file that has them, completed by the others of the exposure);
//  * a RAW original (raw_image.h) becomes the image measured (decoded_from), linear and unsharpened,
//    in place of the camera's JPEG; metadata["measured"] says which file and how ("raw: bayer RGGB,
//    black 512, white 15520" or "jpeg");
//  * a RAW that LibRaw cannot decode is said in metadata["raw_error"] and the JPEG of the same
//    exposure, if any, is measured instead; with nothing decodable the image stays empty (the
//    acquisition then stops on that frame, naming the file and the reason).
// Files are never changed: the originals stay byte for byte as the camera wrote them.
#ifndef CIB_CAPTURE_CAMERA_FILES_H
#define CIB_CAPTURE_CAMERA_FILES_H

#include <string>

#include <opencv2/core.hpp>

#include "camera_source.h"

namespace cib::capture {

void DescribeFiles(CapturedImage* frame);

// A stored frame file as it is measured (8-bit grey): a RAW through LibRaw, anything else through
// OpenCV; empty when it cannot be read (measure/session_folder.h says why, for `cib measure`).
cv::Mat ReadStoredFrame(const std::string& path);

}  // namespace cib::capture

#endif
