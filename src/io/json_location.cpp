#include "kinema/io/json_location.hpp"

#include <iterator>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace kinema::io {
namespace {

// A forward iterator over the text that publishes how far the parser has read.
class TrackingIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  TrackingIterator(const char* p, std::size_t* reached) : p_(p), reached_(reached) {}
  reference operator*() const { return *p_; }
  TrackingIterator& operator++() {
    ++p_;
    ++*reached_;
    return *this;
  }
  TrackingIterator operator++(int) {
    TrackingIterator old = *this;
    ++*this;
    return old;
  }
  bool operator==(const TrackingIterator& other) const { return p_ == other.p_; }
  bool operator!=(const TrackingIterator& other) const { return p_ != other.p_; }

 private:
  const char* p_;
  std::size_t* reached_;
};

std::vector<std::string> split_pointer(std::string_view pointer) {
  std::vector<std::string> tokens;
  if (pointer.empty()) return tokens;
  std::size_t i = pointer.front() == '/' ? 1 : 0;
  std::string token;
  for (; i <= pointer.size(); ++i) {
    if (i == pointer.size() || pointer[i] == '/') {
      tokens.push_back(token);
      token.clear();
    } else if (pointer[i] == '~' && i + 1 < pointer.size()) {
      token.push_back(pointer[i + 1] == '1' ? '/' : '~');
      ++i;
    } else {
      token.push_back(pointer[i]);
    }
  }
  return tokens;
}

// SAX handler keeping the path of the current value; remembers where the deepest matching
// prefix of the target starts.
class Locator : public nlohmann::json_sax<nlohmann::json> {
 public:
  Locator(std::vector<std::string> target, const std::size_t* reached)
      : target_(std::move(target)), reached_(reached) {}

  bool null() override { return scalar(); }
  bool boolean(bool) override { return scalar(); }
  bool number_integer(number_integer_t) override { return scalar(); }
  bool number_unsigned(number_unsigned_t) override { return scalar(); }
  bool number_float(number_float_t, const string_t&) override { return scalar(); }
  bool string(string_t&) override { return scalar(); }
  bool binary(binary_t&) override { return scalar(); }
  bool start_object(std::size_t) override {
    value();
    frames_.push_back({false, 0, {}});
    return true;
  }
  bool key(string_t& k) override {
    frames_.back().key = k;
    return true;
  }
  bool end_object() override {
    frames_.pop_back();
    advance();
    return true;
  }
  bool start_array(std::size_t) override {
    value();
    frames_.push_back({true, 0, {}});
    return true;
  }
  bool end_array() override {
    frames_.pop_back();
    advance();
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;
  }

  [[nodiscard]] std::size_t best_offset() const { return best_offset_; }
  [[nodiscard]] bool found() const { return best_depth_ >= 0; }

 private:
  struct Frame {
    bool array;
    std::size_t index;
    std::string key;
  };
  // A value starts here: compare its path with the target.
  bool value() {
    std::size_t depth = 0;
    bool matches = frames_.size() <= target_.size();
    for (; matches && depth < frames_.size(); ++depth) {
      const Frame& f = frames_[depth];
      const std::string token = f.array ? std::to_string(f.index) : f.key;
      matches = token == target_[depth];
    }
    if (matches && static_cast<int>(frames_.size()) > best_depth_) {
      best_depth_ = static_cast<int>(frames_.size());
      // The parser has read one character past the token's first one at most.
      best_offset_ = *reached_ > 0 ? *reached_ - 1 : 0;
    }
    return true;
  }
  bool scalar() {
    value();
    advance();
    return true;
  }
  // A value just ended: the enclosing array moves to its next element.
  void advance() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }

  std::vector<std::string> target_;
  const std::size_t* reached_;
  std::vector<Frame> frames_;
  int best_depth_ = -1;
  std::size_t best_offset_ = 0;
};

}  // namespace

core::SourceLocation location_of_offset(std::string_view text, std::size_t offset,
                                        std::string_view file) {
  core::SourceLocation where;
  where.file = std::string(file);
  offset = std::min(offset, text.size());
  where.line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') ++where.line, line_start = i + 1;
  }
  where.column = static_cast<std::int64_t>(offset - line_start) + 1;
  return where;
}

core::SourceLocation locate_json_pointer(std::string_view text, std::string_view pointer,
                                         std::string_view file) {
  std::size_t reached = 0;
  Locator locator(split_pointer(pointer), &reached);
  TrackingIterator first(text.data(), &reached), last(text.data() + text.size(), &reached);
  (void)nlohmann::json::sax_parse(first, last, &locator);
  if (!locator.found()) {
    core::SourceLocation where;
    where.file = std::string(file);
    return where;
  }
  // Step back over whitespace to the token itself.
  std::size_t offset = locator.best_offset();
  while (offset > 0 && offset < text.size() &&
         (text[offset] == ' ' || text[offset] == '\n' || text[offset] == '\r' ||
          text[offset] == '\t')) {
    --offset;
  }
  return location_of_offset(text, offset, file);
}

}  // namespace kinema::io

#include "json_reader.hpp"

namespace kinema::io::detail {

core::Result<json> parse_json_document(std::string_view text, std::string_view file) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // nlohmann's message carries its own position prefix; keep the sentence after it.
    std::string message = e.what();
    if (const auto at = message.find("syntax error"); at != std::string::npos)
      message = message.substr(at);
    const std::size_t offset = e.byte > 0 ? e.byte - 1 : 0;
    return core::parse_error("not valid JSON: " + message, location_of_offset(text, offset, file));
  } catch (const json::exception& e) {
    return core::parse_error(std::string("not valid JSON: ") + e.what(),
                             location_of_offset(text, 0, file));
  }
}

}  // namespace kinema::io::detail
