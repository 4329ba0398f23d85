#include "measure/session_folder.h"

#include "capture/raw_image.h"

#include <unistd.h>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace cib::measure {
namespace {

// Runs f with the process's stderr (fd 2) sent to a temporary file and returns what was written
// there: libpng reports a damaged file on stderr by itself, through OpenCV. Process-wide, so only
// for single-threaded callers (the folder measurement of `cib measure`).
template <typename F>
std::string CaptureStderr(F f) {
  std::fflush(stderr);
  std::FILE* sink = std::tmpfile();
  const int saved = sink ? ::dup(2) : -1;
  if (saved < 0) {
    if (sink) std::fclose(sink);
    f();
    return "";
  }
  ::dup2(::fileno(sink), 2);
  f();
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::string text;
  std::rewind(sink);
  char buf[512];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, sink)) > 0 && text.size() < 4096) text.append(buf, n);
  std::fclose(sink);
  return text;
}

// The library's lines as one short clause: "libpng error: IHDR: CRC error\n" -> "libpng error: IHDR: CRC error".
std::string OneLine(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ';';
  while (!text.empty() && (text.back() == ';' || text.back() == ' ')) text.pop_back();
  return text.size() > 200 ? text.substr(0, 197) + "..." : text;
}

}  // namespace

cv::Mat ReadFrameFile(const std::string& path, std::string* why) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) {
    *why = "no such file";
    return {};
  }
  if (fs::is_directory(st)) {
    *why = "is a directory";
    return {};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *why = std::string("cannot open: ") + std::strerror(errno);
    return {};
  }
  const std::vector<uchar> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.empty()) {
    *why = "empty file";
    return {};
  }
  if (capture::IsRawFileName(path)) {  // the sensor's values through LibRaw: green, linear (raw_image.h)
    capture::RawDecode raw = capture::DecodeRaw(std::vector<uint8_t>(bytes.begin(), bytes.end()));
    if (raw.grey.empty()) *why = "a RAW file LibRaw cannot decode (" + std::to_string(bytes.size()) + " bytes): " + raw.error;
    return raw.grey;
  }
  cv::Mat decoded;
  const cv::utils::logging::LogLevel level = cv::utils::logging::getLogLevel();
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  const std::string noise = CaptureStderr([&] { decoded = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE); });
  cv::utils::logging::setLogLevel(level);
  if (decoded.empty()) {
    *why = "not an image OpenCV can decode (" + std::to_string(bytes.size()) + " bytes)" +
           (noise.empty() ? "" : ": " + OneLine(noise));
    return {};
  }
  return decoded;  // IMREAD_GRAYSCALE: 8-bit grey, as the measurement takes it
}

SessionMeasurer MeasureFolder(const std::string& dir, const MeasureOptions& options) {
  SessionMeasurer m(ReadSessionMeta(dir), options);
  const SessionMeta meta = m.meta();
  for (const auto& b : meta.blocks)
    for (const auto& im : b.images) {
      const std::string path = (std::filesystem::path(dir) / im.file).string();
      std::string why;
      const cv::Mat grey = ReadFrameFile(path, &why);
      if (grey.empty())
        m.AddUnreadable(im.id, im.file + " (" + why + ")");
      else
        m.AddFrame(im.id, grey);
    }
  return m;
}

}  // namespace cib::measure
