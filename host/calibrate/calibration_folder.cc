#include "calibrate/calibration_folder.h"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>

namespace cib::calibrate {

using nlohmann::json;

namespace {

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CalibrationError(path + ": cannot read");
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw CalibrationError(path + ": not valid JSON: " + e.what());
  }
}

double Number(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number()) throw CalibrationError(where + "." + key + ": a number is required");
  return j[key].get<double>();
}

}  // namespace

CalibrationFolder ReadCalibrationFolder(const std::string& dir) {
  namespace fs = std::filesystem;
  CalibrationFolder f;
  f.dir = dir;
  const std::string path = (fs::path(dir) / "calibration.json").string();
  if (!fs::exists(path)) throw CalibrationError(path + ": missing (render one with `cib render --calibration` or see docs/calibration.md)");
  f.doc = ReadJson(path);
  if (f.doc.value("format", "") != "cib-calibration/1") throw CalibrationError(path + ": format: must be \"cib-calibration/1\"");
  f.kind = f.doc.value("kind", "");
  if (f.kind != "board" && f.kind != "field") throw CalibrationError(path + ": kind: must be \"board\" or \"field\"");
  if (!f.doc.contains("camera") || !f.doc["camera"].is_object()) throw CalibrationError(path + ": camera: an object is required");
  const json& cam = f.doc["camera"];
  f.nominal.width = static_cast<int>(Number(cam, "width", "camera"));
  f.nominal.height = static_cast<int>(Number(cam, "height", "camera"));
  f.nominal.c = Number(cam, "c", "camera");
  if (f.nominal.width <= 0 || f.nominal.height <= 0 || !(f.nominal.c > 0))
    throw CalibrationError(path + ": camera: width, height and c must be positive");
  f.nominal.cx = cam.value("cx", 0.5 * (f.nominal.width - 1));
  f.nominal.cy = cam.value("cy", 0.5 * (f.nominal.height - 1));
  if (!f.doc.contains("images") || !f.doc["images"].is_array()) throw CalibrationError(path + ": images: a list is required");
  for (const json& im : f.doc["images"]) {
    if (!im.contains("id") || !im.contains("file")) throw CalibrationError(path + ": images: every image needs an id and a file");
    f.images.push_back(im["id"].get<std::string>());
    f.files.push_back((fs::path(dir) / im["file"].get<std::string>()).string());
  }
  return f;
}

cv::Mat ReadFrame(const CalibrationFolder& folder, size_t image) {
  cv::Mat img = cv::imread(folder.files.at(image), cv::IMREAD_GRAYSCALE);
  if (img.empty()) throw CalibrationError(folder.files[image] + ": cannot read the image");
  if (img.cols != folder.nominal.width || img.rows != folder.nominal.height)
    throw CalibrationError(folder.files[image] + ": image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                           ", calibration.json says " + std::to_string(folder.nominal.width) + "x" +
                           std::to_string(folder.nominal.height));
  return img;
}

std::vector<KnownPoint> ReadKnownPoints(const json& list, const std::string& what) {
  std::vector<KnownPoint> out;
  if (!list.is_array()) throw CalibrationError(what + ": a list of points is required");
  for (size_t i = 0; i < list.size(); ++i) {
    const json& p = list[i];
    const std::string where = what + "[" + std::to_string(i) + "]";
    KnownPoint k;
    if (p.contains("point")) k.id = p["point"].get<std::string>();
    else if (p.contains("id")) k.id = p["id"].get<std::string>();
    else throw CalibrationError(where + ": a point id (\"id\" or \"point\") is required");
    k.xyz[0] = Number(p, "X", where);
    k.xyz[1] = Number(p, "Y", where);
    k.xyz[2] = Number(p, "Z", where);
    if (p.contains("sigma")) {
      const json& s = p["sigma"];
      k.sigma_m = s.is_array() ? s.at(0).get<double>() : s.get<double>();
      if (!(k.sigma_m >= 0)) throw CalibrationError(where + ".sigma: must be >= 0");
    }
    out.push_back(k);
  }
  return out;
}

std::vector<KnownPoint> ReadControlFile(const std::string& path) {
  const json doc = ReadJson(path);
  const json& list = doc.is_array() ? doc : (doc.contains("control") ? doc["control"] : doc.value("points", json()));
  return ReadKnownPoints(list, path);
}

}  // namespace cib::calibrate
