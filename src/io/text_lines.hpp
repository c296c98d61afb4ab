#pragma once
// Private to io: text split into numbered lines, for the line-oriented readers (TRC, DeepLabCut
// CSV), whose errors name the line.
#include <cstdint>
#include <string_view>
#include <vector>

namespace kinema::io::detail {

struct TextLine {
  std::string_view text;    // without its LF or CRLF
  std::int64_t number = 0;  // 1-based
};

/// The lines of `text` (LF or CRLF); the last may lack a newline.
inline std::vector<TextLine> split_lines(std::string_view text) {
  std::vector<TextLine> lines;
  std::int64_t number = 1;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back({line, number++});
    start = end + 1;
  }
  return lines;
}

}  // namespace kinema::io::detail
