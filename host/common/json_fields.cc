#include "common/json_fields.h"

#include <cstdio>

namespace cib::json_fields {

std::string Describe(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", value);
  return buf;
}

std::string Describe(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return v.get<bool>() ? "true" : "false";
    case json::value_t::number_float: return Describe(v.get<double>());
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return v.dump();
    case json::value_t::string: {
      const std::string s = v.get<std::string>();
      return s.size() <= 40 ? json(s).dump() : json(s.substr(0, 37) + "...").dump();
    }
    case json::value_t::array: return v.empty() ? "an empty array" : "an array of " + std::to_string(v.size());
    case json::value_t::object: return "an object";
    default: return "a " + std::string(v.type_name());
  }
}

bool Bounds::Contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Bounds::Text() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi && !lo_open && !hi_open) return "must be in " + Describe(lo) + " .. " + Describe(hi);
  std::string t = "must be";
  if (has_lo) t += std::string(lo_open ? " > " : " >= ") + Describe(lo);
  if (has_lo && has_hi) t += " and";
  if (has_hi) t += std::string(hi_open ? " < " : " <= ") + Describe(hi);
  return has_lo || has_hi ? t : "must be a number";
}

Bounds Positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
Bounds NonNegative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
Bounds Within(double lo, double hi) { return {lo, hi, false, false}; }
Bounds AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
Bounds Below(double hi) { return {-std::numeric_limits<double>::infinity(), hi, false, true}; }

namespace {

// Where the parser is: a stack of containers, each with its key or index, kept by the parser's
// callback so that an error can say which field it was reading.
class PathTracker {
 public:
  bool On(int /*depth*/, json::parse_event_t event, const json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start: Push(false); break;
      case json::parse_event_t::array_start: Push(true); break;
      case json::parse_event_t::key: stack_.back().key = parsed.get<std::string>(); break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        stack_.pop_back();
        Done();
        break;
      case json::parse_event_t::value: Done(); break;
    }
    return true;
  }
  std::string Path() const {
    std::string p;
    for (const Level& l : stack_) {
      if (l.array) {
        p += "[" + std::to_string(l.index) + "]";
      } else if (!l.key.empty()) {
        p += (p.empty() ? "" : ".") + l.key;
      }
    }
    return p;
  }

 private:
  struct Level {
    bool array = false;
    size_t index = 0;  // next element of an array
    std::string key;   // key being read in an object
  };
  void Push(bool array) {
    Level l;
    l.array = array;
    stack_.push_back(l);
  }
  // A value (or a nested container) is complete: the next one in an array has the next index.
  void Done() {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().index;
  }
  std::vector<Level> stack_;
};

// nlohmann's message without its "[json.exception.parse_error.101] parse error at " prefix.
std::string Reword(const json::exception& e) {
  std::string w = e.what();
  const size_t close = w.find("] ");
  if (close != std::string::npos) w = w.substr(close + 2);
  for (const char* prefix : {"parse error at ", "parse error: "})
    if (w.rfind(prefix, 0) == 0) w = w.substr(std::string(prefix).size());
  const std::string overflow = "number overflow parsing ";
  const size_t o = w.find(overflow);
  if (o != std::string::npos) w = w.substr(o + overflow.size()) + " is out of range of a double (the largest is 1.8e308)";
  return "not valid JSON: " + w;
}

}  // namespace

json ParseText(const std::string& text) {
  PathTracker path;
  try {
    return json::parse(text, [&path](int depth, json::parse_event_t event, json& parsed) {
      return path.On(depth, event, parsed);
    });
  } catch (const json::exception& e) {
    throw TextError(path.Path(), Reword(e));
  }
}

}  // namespace cib::json_fields
