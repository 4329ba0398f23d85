// RAW files (the sensor's own values: NEF, CR2, CR3, ARW, DNG, ORF, RW2, RAF, ...) through LibRaw,
// for measurement without the camera's JPEG processing (tone curve, sharpening, noise reduction,
// compression: all of them move a target's edge).
//
// The image measured is the sensor's green, linear, at full resolution, so that its pixels are the
// JPEG's pixels and one calibration holds for both: at a green photosite its value; at a red or
// blue one the mean of the green photosites around it in 3 x 3 (four in a Bayer mosaic; X-Trans
// alike) — a linear interpolation, nothing sharpened, white-balanced or curved. Each colour's black
// level is taken off and the sensor's white level maps to 255 (8-bit grey, as the measurement takes
// it; saturation stays 255 so the frame checks see it). A sensor without a mosaic (a linear DNG, a
// monochrome body) gives the mean of its channels. The original file is never changed: the caller
// keeps it byte for byte.
#ifndef CIB_CAPTURE_RAW_IMAGE_H
#define CIB_CAPTURE_RAW_IMAGE_H

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace cib::capture {

struct RawDecode {
  cv::Mat grey;          // CV_8UC1, empty when the file could not be decoded
  std::string error;     // why not (LibRaw's reason), one line
  std::string mosaic;    // "bayer RGGB", "x-trans", "none"
  int black = 0;         // black level (mean over the colours) and white level, in sensor units
  int white = 0;
};

// By the file name's extension (case-insensitive): the makers' RAW formats and DNG.
bool IsRawFileName(const std::string& name);

RawDecode DecodeRaw(const std::vector<uint8_t>& bytes);

}  // namespace cib::capture

#endif
