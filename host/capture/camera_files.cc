#include "camera_files.h"

#include <fstream>
#include <iterator>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "exif.h"
#include "raw_image.h"

namespace cib::capture {
namespace {

// Fields the first file did not say, from another file of the same exposure.
void Complete(CameraFacts* into, const CameraFacts& from) {
  auto fill = [](std::string* a, const std::string& b) {
    if (a->empty()) *a = b;
  };
  auto fill_n = [](std::optional<double>* a, const std::optional<double>& b) {
    if (!*a) *a = b;
  };
  fill(&into->make, from.make), fill(&into->model, from.model), fill(&into->serial, from.serial);
  fill(&into->lens, from.lens), fill(&into->time, from.time), fill(&into->source, from.source);
  fill_n(&into->focal_length_mm, from.focal_length_mm), fill_n(&into->exposure_s, from.exposure_s);
  fill_n(&into->f_number, from.f_number), fill_n(&into->iso, from.iso), fill_n(&into->gain, from.gain);
}

}  // namespace

void DescribeFiles(CapturedImage* frame) {
  CameraFacts facts = CameraFactsFromJson(frame->metadata.value("camera", nlohmann::json::object()));
  for (const OriginalFile& o : frame->originals) {
    const ExifRead e = ReadExif(o.bytes);
    if (e.ok) Complete(&facts, e.facts);
  }
  if (!facts.empty()) frame->metadata["camera"] = CameraFactsToJson(facts);

  for (size_t i = 0; i < frame->originals.size(); ++i) {
    const OriginalFile& o = frame->originals[i];
    if (!IsRawFileName(o.name)) continue;
    const RawDecode d = DecodeRaw(o.bytes);
    if (d.grey.empty()) {
      frame->metadata["raw_error"] = o.name + ": " + d.error;
      continue;
    }
    frame->image = d.grey;
    frame->decoded_from = static_cast<int>(i);
    frame->metadata["measured"] = o.name + " (raw: " + d.mosaic + ", black " + std::to_string(d.black) + ", white " +
                                  std::to_string(d.white) + ", green, linear)";
    return;
  }
  // No RAW measured: the image the source decoded (a JPEG), or the first original OpenCV decodes.
  if (frame->image.empty())
    for (size_t i = 0; i < frame->originals.size(); ++i) {
      const OriginalFile& o = frame->originals[i];
      if (IsRawFileName(o.name)) continue;
      cv::Mat m = cv::imdecode(o.bytes, cv::IMREAD_GRAYSCALE);
      if (m.empty()) continue;
      frame->image = m;
      frame->decoded_from = static_cast<int>(i);
      break;
    }
  if (frame->decoded_from >= 0 && frame->decoded_from < static_cast<int>(frame->originals.size()))
    frame->metadata["measured"] = frame->originals[static_cast<size_t>(frame->decoded_from)].name;
}

cv::Mat ReadStoredFrame(const std::string& path) {
  if (!IsRawFileName(path)) return cv::imread(path, cv::IMREAD_GRAYSCALE);
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  return DecodeRaw(std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>())).grey;
}

}  // namespace cib::capture
