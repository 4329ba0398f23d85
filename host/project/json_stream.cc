#include "project/json_stream.h"

#include "project/project.h"  // InputError

namespace cib::project {

using nlohmann::json;

json StreamedDocument::Parse(std::istream& in, const std::string& document, const std::string& streamed_key,
                             const ElementFn& on_element) {
  StreamedDocument doc(document, streamed_key, on_element);
  json::sax_parse(in, &doc);
  return std::move(doc.root_);
}

json StreamedDocument::Parse(const std::string& text, const std::string& streamed_key, const ElementFn& on_element) {
  StreamedDocument doc("(document)", streamed_key, on_element);
  json::sax_parse(text, &doc);
  return std::move(doc.root_);
}

std::string StreamedDocument::ChildPath() const {
  if (stack_.empty()) return "(document)";
  const Frame& f = stack_.back();
  if (f.array) return f.path + "[" + std::to_string(f.index) + "]";
  return f.path.empty() ? f.key : f.path + "." + f.key;
}

json* StreamedDocument::Insert(json v) {
  if (stack_.empty()) {
    root_ = std::move(v);
    return &root_;
  }
  Frame& f = stack_.back();
  if (f.streamed) {  // a whole element that is no container: handed over at once
    on_element_(v, f.index, ChildPath());
    ++f.index;
    return nullptr;
  }
  if (f.array) {
    f.value->push_back(std::move(v));
    ++f.index;
    return &f.value->back();
  }
  json& slot = (*f.value)[f.key];
  slot = std::move(v);
  return &slot;
}

bool StreamedDocument::Open(json container, bool array) {
  Frame f;
  f.array = array;
  f.path = ChildPath();
  if (stack_.size() == 1 && !stack_.back().array && array && stack_.back().key == streamed_key_) {
    Insert(json::array());  // the document keeps the key, with no elements
    f.streamed = true;
  } else if (!stack_.empty() && stack_.back().streamed) {
    element_ = std::move(container);  // the root of one streamed element
    f.value = &element_;
  } else {
    f.value = Insert(std::move(container));
    if (stack_.empty()) f.path.clear();
  }
  stack_.push_back(std::move(f));
  return true;
}

bool StreamedDocument::Close() {
  stack_.pop_back();
  if (!stack_.empty() && stack_.back().streamed) {
    Frame& s = stack_.back();
    on_element_(element_, s.index, s.path + "[" + std::to_string(s.index) + "]");
    ++s.index;
    element_ = nullptr;
  }
  return true;
}

bool StreamedDocument::parse_error(std::size_t, const std::string& last_token, const nlohmann::detail::exception& ex) {
  if (ex.id == 406)  // out_of_range: number overflow ("1e400")
    throw InputError(ChildPath(), "number out of range: " + last_token + " (must be a finite number)");
  throw InputError(document_, std::string("not valid JSON: ") + ex.what());
}

}  // namespace cib::project
