#include "json_document.h"

#include "geri/core/error.h"

#include <algorithm>
#include <iterator>
#include <set>
#include <vector>

namespace geri::detail {

std::string childPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string elementPath(const std::string& parent, size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

namespace {

// An input iterator over the text that publishes how far the parser has read, so the SAX
// handler can tell where each event's token lies (nlohmann's SAX events carry no position).
class TrackingIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  TrackingIterator(const char* p, const char** cursor) : p_(p), cursor_(cursor) {}
  reference operator*() const { return *p_; }
  TrackingIterator& operator++() {
    ++p_;
    *cursor_ = p_;
    return *this;
  }
  TrackingIterator operator++(int) {
    TrackingIterator old = *this;
    ++*this;
    return old;
  }
  bool operator==(const TrackingIterator& o) const { return p_ == o.p_; }
  bool operator!=(const TrackingIterator& o) const { return p_ != o.p_; }

 private:
  const char* p_;
  const char** cursor_;
};

// Offsets of the first character of every line, for offset → line/column by binary search.
std::vector<size_t> lineStarts(const std::string& text) {
  std::vector<size_t> starts{0};
  for (size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') starts.push_back(i + 1);
  return starts;
}

TextPosition positionAt(const std::vector<size_t>& starts, size_t offset) {
  const auto it = std::upper_bound(starts.begin(), starts.end(), offset);
  const size_t line = size_t(it - starts.begin());  // 1-based: starts[line-1] <= offset
  return TextPosition{int(line), int(offset - starts[line - 1]) + 1};
}

bool isScalarChar(char c) {
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '.' || c == '+' ||
         c == '-';
}

class LocatingSax {
 public:
  LocatingSax(const std::string& text, const std::string& file, const char** cursor, JsonDocument& doc)
      : text_(text), file_(file), cursor_(cursor), doc_(doc), lineStarts_(lineStarts(text)) {}

  bool null() { return addValue(nlohmann::ordered_json(nullptr), scalarStart()); }
  bool boolean(bool b) { return addValue(nlohmann::ordered_json(b), scalarStart()); }
  bool number_integer(int64_t v) { return addValue(nlohmann::ordered_json(v), scalarStart()); }
  bool number_unsigned(uint64_t v) { return addValue(nlohmann::ordered_json(v), scalarStart()); }
  bool number_float(double v, const std::string&) { return addValue(nlohmann::ordered_json(v), scalarStart()); }
  bool string(std::string& s) { return addValue(nlohmann::ordered_json(std::move(s)), stringStart()); }
  bool binary(nlohmann::ordered_json::binary_t&) { return addValue(nlohmann::ordered_json(), offset()); }

  bool start_object(std::size_t) {
    return openContainer(nlohmann::ordered_json::object(), offset() - 1);
  }
  bool key(std::string& k) {
    Frame& f = stack_.back();
    if (!f.keys.insert(k).second) {
      const TextPosition pos = positionAt(lineStarts_, stringStart());
      throw InputError({file_, pos.line, pos.column, childPath(f.path, k)},
                       "key \"" + k + "\" appears twice in this object; expected each key once");
    }
    f.pendingKey = k;
    f.pendingKeyOffset = stringStart();
    return true;
  }
  bool end_object() { return closeContainer(); }
  bool start_array(std::size_t) { return openContainer(nlohmann::ordered_json::array(), offset() - 1); }
  bool end_array() { return closeContainer(); }

  bool parse_error(std::size_t byte, const std::string& lastToken, const nlohmann::ordered_json::exception& ex) {
    // nlohmann's `byte` is one past the offending character; report the character itself.
    const TextPosition pos = positionAt(lineStarts_, byte > 0 ? byte - 1 : 0);
    // Keep the library's explanation; drop its exception tag, its own position and filler.
    std::string what = ex.what();
    auto dropThrough = [&what](const std::string& marker) {
      const auto at = what.find(marker);
      if (at != std::string::npos) what = what.substr(at + marker.size());
    };
    dropThrough("] ");
    if (what.rfind("parse error at line ", 0) == 0) dropThrough(": ");
    dropThrough("syntax error while parsing value - ");
    (void)lastToken;
    throw InputError({file_, pos.line, pos.column, ""}, "invalid JSON: " + what);
  }

 private:
  struct Frame {
    nlohmann::ordered_json value;
    std::string path;
    std::set<std::string> keys;
    std::string pendingKey;
    size_t pendingKeyOffset = 0;
  };

  size_t offset() const { return size_t(*cursor_ - text_.data()); }

  // Strings end at their closing quote (no look-ahead): walk back to the opening quote.
  size_t stringStart() const {
    size_t i = offset();
    if (i == 0) return 0;
    --i;  // closing quote
    while (i > 0) {
      --i;
      if (text_[i] == '"') {
        size_t backslashes = 0;
        for (size_t j = i; j > 0 && text_[j - 1] == '\\'; --j) ++backslashes;
        if (backslashes % 2 == 0) return i;
      }
    }
    return 0;
  }

  // Numbers and literals are recognised one character late: skip that, then walk back over the token.
  size_t scalarStart() const {
    size_t i = offset();
    if (i > 0 && (i > text_.size() || !isScalarChar(text_[i - 1]))) --i;
    while (i > 0 && isScalarChar(text_[i - 1])) --i;
    return i;
  }

  std::string nextPath(size_t& anchor, size_t valueStart) {
    if (stack_.empty()) {
      anchor = valueStart;
      return "";
    }
    Frame& f = stack_.back();
    if (f.value.is_object()) {
      anchor = f.pendingKeyOffset;  // point at the key: that is where a reader looks
      return childPath(f.path, f.pendingKey);
    }
    anchor = valueStart;
    return elementPath(f.path, f.value.size());
  }

  bool addValue(nlohmann::ordered_json v, size_t valueStart) {
    size_t anchor = 0;
    const std::string path = nextPath(anchor, valueStart);
    doc_.positions[path] = positionAt(lineStarts_, anchor);
    attach(std::move(v));
    return true;
  }

  void attach(nlohmann::ordered_json v) {
    if (stack_.empty()) {
      doc_.root = std::move(v);
      return;
    }
    Frame& f = stack_.back();
    if (f.value.is_object())
      f.value[f.pendingKey] = std::move(v);
    else
      f.value.push_back(std::move(v));
  }

  bool openContainer(nlohmann::ordered_json v, size_t valueStart) {
    size_t anchor = 0;
    Frame frame;
    frame.path = nextPath(anchor, valueStart);
    doc_.positions[frame.path] = positionAt(lineStarts_, anchor);
    frame.value = std::move(v);
    stack_.push_back(std::move(frame));
    return true;
  }

  bool closeContainer() {
    nlohmann::ordered_json v = std::move(stack_.back().value);
    stack_.pop_back();
    attach(std::move(v));
    return true;
  }

  const std::string& text_;
  const std::string& file_;
  const char** cursor_;
  JsonDocument& doc_;
  std::vector<Frame> stack_;
  std::vector<size_t> lineStarts_;
};

}  // namespace

JsonDocument parseJsonDocument(const std::string& text, const std::string& file) {
  JsonDocument doc;
  const char* cursor = text.data();
  LocatingSax sax(text, file, &cursor, doc);
  TrackingIterator first(text.data(), &cursor), last(text.data() + text.size(), &cursor);
  // Comments (// to the end of the line, /* … */) are read past, as editors and JSONC write
  // them; positions stay those of the text as written.
  nlohmann::ordered_json::sax_parse(first, last, &sax, nlohmann::ordered_json::input_format_t::json, true,
                                    /*ignore_comments=*/true);
  return doc;
}

}  // namespace geri::detail
