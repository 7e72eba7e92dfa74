#include "scene/json_parse.h"

#include <vector>

#include "scene/scene_error.h"

namespace paprsek {
namespace {

using json = nlohmann::json;

/// A SAX handler that builds the tree itself (iteratively, so deep nesting cannot overflow the
/// stack) and knows at every moment the JSON path of the value being read.
class TreeBuilder {
 public:
  TreeBuilder(const std::string& text, const std::string& source) : text_(text), source_(source) {}

  bool null() { return add(json(nullptr)); }
  bool boolean(bool v) { return add(json(v)); }
  bool number_integer(json::number_integer_t v) { return add(json(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return add(json(v)); }
  bool number_float(json::number_float_t v, const json::string_t&) { return add(json(v)); }
  bool string(json::string_t& v) { return add(json(std::move(v))); }
  bool binary(json::binary_t& v) { return add(json::binary(std::move(v))); }
  bool start_object(std::size_t) { return open(json::object()); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(json::string_t& k) {
    Frame& f = frames_.back();
    if (f.node->contains(k))
      throw SceneError(source_, childPath(k), "key given twice in the same object");
    f.key = k;
    return true;
  }

  bool parse_error(std::size_t byte, const std::string& token,
                   const nlohmann::detail::exception& e) {
    if (e.id == 406)  // out_of_range: number overflow
      throw SceneError(source_, pendingPath(),
                       "'" + token + "' overflows a double: numbers must be finite");
    // Line and column of the byte the parser stopped at.
    size_t line = 1, col = 1;
    for (size_t i = 0; i + 1 < byte && i < text_.size(); ++i) {
      if (text_[i] == '\n')
        ++line, col = 1;
      else
        ++col;
    }
    std::string what = e.what();
    const size_t colon = what.find(": ");
    if (colon != std::string::npos) what = what.substr(colon + 2);
    throw SceneError(source_, "",
                     "malformed JSON at line " + std::to_string(line) + ", column " +
                         std::to_string(col) + ": " + what);
  }

  json take() { return std::move(root_); }

 private:
  struct Frame {
    json* node;
    std::string key;   // objects: the key of the value being read
    size_t count = 0;  // arrays: elements added so far
  };

  json* place(json&& v) {
    if (frames_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Frame& f = frames_.back();
    if (f.node->is_array()) {
      ++f.count;
      f.node->push_back(std::move(v));
      return &f.node->back();
    }
    return &((*f.node)[f.key] = std::move(v));
  }
  bool add(json&& v) {
    place(std::move(v));
    return true;
  }
  // A container's children are added while it is the last element of its parent, so the
  // pointers on the stack stay valid.
  bool open(json&& v) {
    frames_.push_back({place(std::move(v))});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return true;
  }

  static void append(std::string& path, const Frame& f, bool pending) {
    if (f.node->is_array())
      path += "[" + std::to_string(pending ? f.count : f.count - 1) + "]";
    else
      path += (path.empty() ? "" : ".") + f.key;
  }
  /// Path of the value about to be added to the innermost container.
  std::string pendingPath() const {
    std::string path;
    for (size_t i = 0; i < frames_.size(); ++i) append(path, frames_[i], i + 1 == frames_.size());
    return path;
  }
  std::string childPath(const std::string& k) const {
    std::string path;
    for (size_t i = 0; i + 1 < frames_.size(); ++i) append(path, frames_[i], false);
    return path + (path.empty() ? "" : ".") + k;
  }

  const std::string& text_;
  const std::string& source_;
  json root_;
  std::vector<Frame> frames_;
};

}  // namespace

json parseJson(const std::string& text, const std::string& source) {
  TreeBuilder builder(text, source);
  // Errors are thrown from the handler; sax_parse returns false only if it gave up otherwise.
  if (!json::sax_parse(text, &builder)) throw SceneError(source, "", "malformed JSON");
  return builder.take();
}

}  // namespace paprsek
