// Reading a JSON document field by field, with refusals that name the field and the value: the one
// rule of docs/errors.md ("FIELD: must be … (got VALUE)", exit 2) in one place for every document of
// the project (scene, session, station description, result; the project has its own reader in
// host/adjust for now).
//
//   json doc = json_fields::Parse<SceneError>(text, "scene.json");  // syntax errors name a line and
//                                                                   // the field being read
//   json_fields::Reader<SceneError> r(doc.at("camera"), "camera", &warnings);
//   cam.width = r.Integer("width", 1, 100000);               // required: "camera.width: missing"
//   cam.c = r.Number("c", json_fields::Positive());          // "camera.c: must be > 0 (got -1)"
//   cam.k1 = r.Number("k1", 0.0);                            // optional, finite
//   r.WarnUnknown();                                         // "camera.k9: unknown field ignored"
//
// Error is the caller's exception type, constructed as Error(field, problem); its what() is then
// "FIELD: PROBLEM". Numbers must be finite; integers must be whole numbers within their bounds.
#ifndef CIB_COMMON_JSON_FIELDS_H
#define CIB_COMMON_JSON_FIELDS_H

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace cib::json_fields {

using nlohmann::json;

// A short text of a value for a message: 0, -1.5, 1e+308, "abc", an array of 3, an object, null.
std::string Describe(const json& value);
// A number as a message shows it (%.10g).
std::string Describe(double value);

// Closed or open bounds of a number, and their text ("> 0", "in 0 .. 1"). Only finite numbers are
// ever contained.
struct Bounds {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool Contains(double v) const;
  std::string Text() const;  // "must be > 0", "must be in 0 .. 255", "must be >= 0"
};
Bounds Positive();                          // > 0
Bounds NonNegative();                       // >= 0
Bounds Within(double lo, double hi);        // lo .. hi, closed
Bounds AtLeast(double lo);                  // >= lo
Bounds Below(double hi);                    // < hi

// A JSON text that does not parse: field() is the path being read when it failed ("" at the top),
// problem() says where and why ("line 3, column 12: '1e400' is out of range of a double").
class TextError : public std::runtime_error {
 public:
  TextError(std::string field, std::string problem)
      : std::runtime_error((field.empty() ? "" : field + ": ") + problem), field_(std::move(field)),
        problem_(std::move(problem)) {}
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string field_, problem_;
};
json ParseText(const std::string& text);

// ParseText with the caller's error type; `what` names the document ("session.json: camera.k1").
template <typename Error>
json Parse(const std::string& text, const std::string& what) {
  try {
    return ParseText(text);
  } catch (const TextError& e) {
    throw Error(e.field().empty() ? what : what + ": " + e.field(), e.problem());
  }
}

template <typename Error>
class Reader {
 public:
  // path: the JSON path of this object ("" for the document, "blocks[2]"); warnings may be null.
  Reader(const json& j, std::string path, std::vector<std::string>* warnings = nullptr)
      : j_(j), path_(std::move(path)), warnings_(warnings) {
    if (!j_.is_object()) throw Error(Here(), "must be an object (got " + Describe(j_) + ")");
  }

  std::string Field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const { throw Error(Field(key), problem); }
  // The key is present and not null (and counts as known).
  bool Has(const std::string& key) {
    used_.insert(key);
    return j_.contains(key) && !j_.at(key).is_null();
  }
  const json& Raw(const std::string& key) {
    if (!Has(key)) Fail(key, "missing");
    return j_.at(key);
  }

  // Required finite number within bounds.
  double Number(const std::string& key, const Bounds& b = Bounds()) {
    const json& v = Raw(key);
    if (!v.is_number()) Fail(key, "must be a number (got " + Describe(v) + ")");
    const double d = v.get<double>();
    if (!std::isfinite(d)) Fail(key, "must be finite (got " + Describe(v) + ")");
    if (!b.Contains(d)) Fail(key, b.Text() + " (got " + Describe(v) + ")");
    return d;
  }
  // Optional finite number within bounds (the fallback when absent).
  double Number(const std::string& key, double fallback, const Bounds& b = Bounds()) {
    return Has(key) ? Number(key, b) : fallback;
  }
  // Required whole number in lo .. hi.
  int Integer(const std::string& key, int lo, int hi) {
    const json& v = Raw(key);
    const std::string range = "must be a whole number in " + std::to_string(lo) + " .. " + std::to_string(hi);
    if (!v.is_number()) Fail(key, range + " (got " + Describe(v) + ")");
    const double d = v.get<double>();
    if (!(d == std::floor(d)) || d < lo || d > hi) Fail(key, range + " (got " + Describe(v) + ")");
    return static_cast<int>(d);
  }
  int Integer(const std::string& key, int fallback, int lo, int hi) { return Has(key) ? Integer(key, lo, hi) : fallback; }

  std::string String(const std::string& key) {
    const json& v = Raw(key);
    if (!v.is_string()) Fail(key, "must be a string (got " + Describe(v) + ")");
    return v.get<std::string>();
  }
  std::string String(const std::string& key, const std::string& fallback) { return Has(key) ? String(key) : fallback; }
  // A string that is not empty.
  std::string Name(const std::string& key) {
    std::string s = String(key);
    if (s.empty()) Fail(key, "must not be empty");
    return s;
  }
  bool Bool(const std::string& key, bool fallback) {
    if (!Has(key)) return fallback;
    const json& v = j_.at(key);
    if (!v.is_boolean()) Fail(key, "must be true or false (got " + Describe(v) + ")");
    return v.get<bool>();
  }

  // An array (empty when absent and not required).
  const json& Array(const std::string& key, bool required) {
    static const json kEmpty = json::array();
    if (!Has(key)) {
      if (required) Fail(key, "missing");
      return kEmpty;
    }
    const json& v = j_.at(key);
    if (!v.is_array()) Fail(key, "must be an array (got " + Describe(v) + ")");
    return v;
  }
  // An object (an empty one when absent).
  const json& Object(const std::string& key) {
    static const json kEmpty = json::object();
    if (!Has(key)) return kEmpty;
    const json& v = j_.at(key);
    if (!v.is_object()) Fail(key, "must be an object (got " + Describe(v) + ")");
    return v;
  }
  // Exactly n finite numbers.
  std::vector<double> Numbers(const std::string& key, size_t n) {
    const json& v = Raw(key);
    const std::string want = "must be an array of " + std::to_string(n) + " numbers";
    if (!v.is_array() || v.size() != n) Fail(key, want + " (got " + Describe(v) + ")");
    std::vector<double> out;
    for (size_t i = 0; i < n; ++i) {
      if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
        throw Error(Field(key) + "[" + std::to_string(i) + "]", "must be a finite number (got " + Describe(v[i]) + ")");
      out.push_back(v[i].get<double>());
    }
    return out;
  }

  // Warn about every key no accessor asked for.
  void WarnUnknown() const {
    if (!warnings_) return;
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) warnings_->push_back(Field(it.key()) + ": unknown field ignored");
  }

 private:
  std::string Here() const { return path_.empty() ? "(document)" : path_; }
  const json& j_;
  std::string path_;
  std::vector<std::string>* warnings_;
  std::set<std::string> used_;
};

// "base[i]"
inline std::string Indexed(const std::string& base, size_t i) { return base + "[" + std::to_string(i) + "]"; }

}  // namespace cib::json_fields

#endif
