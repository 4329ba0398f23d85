// Reading the fields of one JSON object of a cib-project/1 or cib-result/1 document: every error
// names the field's JSON path, and the keys nobody asked for become "unknown field ignored"
// warnings (the spec: "unknown fields are ignored with a warning, never an error"). Internal to
// host/project.
#ifndef CIB_PROJECT_JSON_READER_H
#define CIB_PROJECT_JSON_READER_H

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "project/project.h"  // InputError

namespace cib::project {

class ObjectReader {
 public:
  using json = nlohmann::json;
  ObjectReader(const json& j, std::string path, std::vector<std::string>* warnings)
      : j_(j), path_(std::move(path)), warnings_(warnings) {
    if (!j_.is_object()) throw InputError(path_.empty() ? "(document)" : path_, "must be an object" + Got(j_));
  }

  // ", got VALUE" for a refusal of a value of the wrong type (long values cut at 40 characters).
  static std::string Got(const json& v) {
    std::string text = v.dump();
    if (text.size() > 40) text = text.substr(0, 37) + "...";
    return ", got " + text;
  }

  std::string Field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  // Present and not null.
  bool Has(const std::string& key) {
    used_.insert(key);
    return j_.contains(key) && !j_.at(key).is_null();
  }
  const json& Raw(const std::string& key) {
    used_.insert(key);
    return j_.at(key);
  }
  double Number(const std::string& key, double fallback) {
    if (!Has(key)) return fallback;
    return RequiredNumber(key);
  }
  double RequiredNumber(const std::string& key) {
    used_.insert(key);
    if (!j_.contains(key)) throw InputError(Field(key), "missing");
    return NumberValue(j_.at(key), Field(key));
  }
  bool Bool(const std::string& key, bool fallback) {
    if (!Has(key)) return fallback;
    if (!j_.at(key).is_boolean()) throw InputError(Field(key), "must be true or false");
    return j_.at(key).get<bool>();
  }
  std::string String(const std::string& key, const std::string& fallback) {
    if (!Has(key)) return fallback;
    return RequiredString(key);
  }
  std::string RequiredString(const std::string& key) {
    used_.insert(key);
    if (!j_.contains(key)) throw InputError(Field(key), "missing");
    const json& v = j_.at(key);
    if (!v.is_string()) throw InputError(Field(key), "must be a string" + Got(v));
    return v.get<std::string>();
  }
  const json& Array(const std::string& key, bool required) {
    static const json kEmpty = json::array();
    used_.insert(key);
    if (!j_.contains(key) || j_.at(key).is_null()) {
      if (required) throw InputError(Field(key), "missing");
      return kEmpty;
    }
    if (!j_.at(key).is_array()) throw InputError(Field(key), "must be an array" + Got(j_.at(key)));
    return j_.at(key);
  }
  // Warn about every key that no Has/Number/... call asked for.
  void WarnUnknown() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) warnings_->push_back(Field(it.key()) + ": unknown field ignored");
  }

  // A finite number, or InputError naming `field`.
  static double NumberValue(const json& v, const std::string& field) {
    if (!v.is_number()) throw InputError(field, "must be a number" + Got(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw InputError(field, "must be finite");
    return d;
  }

 private:
  const json& j_;
  std::string path_;
  std::vector<std::string>* warnings_;
  std::set<std::string> used_;
};

inline std::string Indexed(const std::string& base, size_t i) { return base + "[" + std::to_string(i) + "]"; }

}  // namespace cib::project

#endif  // CIB_PROJECT_JSON_READER_H
