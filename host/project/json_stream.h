// Reading a JSON document without holding all of it: a SAX handler (nlohmann::json_sax) that builds
// the document as a DOM except for the elements of one top-level array (a project's "observations":
// half a million of them must not exist as JSON values at once), which it hands one at a time to a
// callback as each is complete. It knows the JSON path of the value being read, so that what the
// JSON library refuses without naming a field (a number out of range, such as 1e400) is an
// InputError naming it. Internal to host/project.
#ifndef CIB_PROJECT_JSON_STREAM_H
#define CIB_PROJECT_JSON_STREAM_H

#include <functional>
#include <istream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace cib::project {

class StreamedDocument : public nlohmann::json_sax<nlohmann::json> {
 public:
  using json = nlohmann::json;
  // element: one element of the top-level array `streamed_key`, index its position, path its JSON
  // path ("observations[12]"). The document's `streamed_key` holds an empty array.
  using ElementFn = std::function<void(const json& element, size_t index, const std::string& path)>;

  // Parses the whole input; throws InputError (`document`, the file's name or "(document)", for JSON
  // that is not valid; the value's path for a number out of range). Returns the document without
  // the streamed elements.
  static json Parse(std::istream& in, const std::string& document, const std::string& streamed_key,
                    const ElementFn& on_element);
  static json Parse(const std::string& text, const std::string& streamed_key, const ElementFn& on_element);

  bool null() override { return Value(nullptr); }
  bool boolean(bool v) override { return Value(v); }
  bool number_integer(number_integer_t v) override { return Value(v); }
  bool number_unsigned(number_unsigned_t v) override { return Value(v); }
  bool number_float(number_float_t v, const string_t&) override { return Value(v); }
  bool string(string_t& v) override { return Value(std::move(v)); }
  bool binary(binary_t& v) override { return Value(json::binary(std::move(v))); }
  bool start_object(std::size_t) override { return Open(json::object(), false); }
  bool key(string_t& k) override {
    stack_.back().key = std::move(k);
    return true;
  }
  bool end_object() override { return Close(); }
  bool start_array(std::size_t) override { return Open(json::array(), true); }
  bool end_array() override { return Close(); }
  bool parse_error(std::size_t position, const std::string& last_token, const nlohmann::detail::exception& ex) override;

 private:
  StreamedDocument(std::string document, std::string streamed_key, const ElementFn& on_element)
      : document_(std::move(document)), streamed_key_(std::move(streamed_key)), on_element_(on_element) {}

  // An open array or object: the value (null for the streamed array itself), the key of the value
  // being read in an object, the count of elements so far in an array, and its path.
  struct Frame {
    json* value = nullptr;
    bool array = false, streamed = false;
    std::string key;
    size_t index = 0;
    std::string path;
  };
  std::string ChildPath() const;  // path of the value about to be read
  json* Insert(json v);           // stores v where the next value goes; its address (null if streamed)
  template <typename V>
  bool Value(V&& v) {
    Insert(json(std::forward<V>(v)));
    return true;
  }
  bool Open(json container, bool array);
  bool Close();

  std::string document_;
  std::string streamed_key_;
  const ElementFn& on_element_;
  json root_;
  json element_;  // the streamed element being built
  std::vector<Frame> stack_;
};

}  // namespace cib::project

#endif  // CIB_PROJECT_JSON_STREAM_H
