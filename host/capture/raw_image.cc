#include "raw_image.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <memory>
#include <set>

#include <libraw/libraw.h>
#include <opencv2/imgproc.hpp>

namespace cib::capture {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string MosaicName(LibRaw& raw) {
  const unsigned filters = raw.imgdata.idata.filters;
  if (!filters) return "none";
  if (filters == 9) return "x-trans";
  if (filters < 1000) return "mosaic " + std::to_string(filters);
  static const char* kNames = "RGBG";
  std::string p = "bayer ";
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) p += kNames[raw.COLOR(r, c) & 3];
  return p;
}

// The sensor values less each colour's black level (float), and where the green photosites are.
void SensorPlanes(LibRaw& raw, cv::Mat* values, cv::Mat* green, double* black_mean) {
  const libraw_image_sizes_t& sz = raw.imgdata.sizes;
  const int h = sz.iheight, w = sz.iwidth;
  const libraw_colordata_t& col = raw.imgdata.color;
  std::array<double, 4> black{};
  for (int c = 0; c < 4; ++c) black[static_cast<size_t>(c)] = static_cast<double>(col.black + col.cblack[c]);
  *black_mean = (black[0] + black[1] + black[2] + black[3]) / 4.0;
  *values = cv::Mat(h, w, CV_32F);
  *green = cv::Mat(h, w, CV_32F, cv::Scalar(0));
  const bool mosaic = raw.imgdata.idata.filters != 0;
  const int colors = std::max(1, std::min(4, raw.imgdata.idata.colors));
  for (int y = 0; y < h; ++y) {
    float* v = values->ptr<float>(y);
    float* g = green->ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const ushort* px = raw.imgdata.image[static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)];
      if (mosaic) {
        const int c = raw.COLOR(y, x) & 3;
        v[x] = static_cast<float>(std::max(0.0, px[c] - black[static_cast<size_t>(c)]));
        g[x] = (c == 1 || c == 3) ? 1.0f : 0.0f;
      } else {
        double sum = 0;
        for (int c = 0; c < colors; ++c) sum += std::max(0.0, px[c] - black[static_cast<size_t>(c)]);
        v[x] = static_cast<float>(sum / colors);
        g[x] = 1.0f;
      }
    }
  }
}

}  // namespace

bool IsRawFileName(const std::string& name) {
  static const std::set<std::string> kRaw = {"3fr", "ari", "arw", "bay", "cr2", "cr3", "crw", "dcr", "dng", "erf",
                                             "fff", "iiq", "k25", "kdc", "mef", "mos", "mrw", "nef", "nrw", "orf",
                                             "pef", "raf", "raw", "rw2", "rwl", "sr2", "srf", "srw", "x3f"};
  const size_t dot = name.rfind('.');
  return dot != std::string::npos && kRaw.count(Lower(name.substr(dot + 1))) > 0;
}

RawDecode DecodeRaw(const std::vector<uint8_t>& bytes) {
  RawDecode out;
  if (bytes.empty()) {
    out.error = "empty file";
    return out;
  }
  auto raw = std::make_unique<LibRaw>();  // large: not on the stack
  std::vector<uint8_t> copy(bytes);       // LibRaw 0.20 takes a non-const buffer
  int rc = raw->open_buffer(copy.data(), copy.size());
  if (rc == LIBRAW_SUCCESS) rc = raw->unpack();
  if (rc == LIBRAW_SUCCESS) rc = raw->raw2image();
  if (rc != LIBRAW_SUCCESS) {
    out.error = std::string("LibRaw: ") + libraw_strerror(rc);
    return out;
  }
  if (raw->imgdata.sizes.iwidth < 2 || raw->imgdata.sizes.iheight < 2 || !raw->imgdata.image) {
    out.error = "LibRaw: no image in the file";
    return out;
  }
  out.mosaic = MosaicName(*raw);
  cv::Mat values, green;
  double black = 0;
  SensorPlanes(*raw, &values, &green, &black);
  out.black = static_cast<int>(black);
  out.white = static_cast<int>(raw->imgdata.color.maximum);
  const double range = static_cast<double>(raw->imgdata.color.maximum) - black;
  if (!(range > 0)) {
    out.error = "LibRaw: the file gives no white level above its black level";
    return out;
  }
  // Green at every photosite: the mean of the green ones around a red or blue one.
  cv::Mat gsum, gcount;
  cv::boxFilter(values.mul(green), gsum, CV_32F, {3, 3}, {-1, -1}, false, cv::BORDER_REFLECT);
  cv::boxFilter(green, gcount, CV_32F, {3, 3}, {-1, -1}, false, cv::BORDER_REFLECT);
  cv::Mat interpolated = gsum / cv::max(gcount, 1e-6f);
  cv::Mat full = values.mul(green) + interpolated.mul(1.0f - green);
  full.convertTo(out.grey, CV_8U, 255.0 / range);  // saturates at 255
  return out;
}

}  // namespace cib::capture
