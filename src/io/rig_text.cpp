#include "rig_text.hpp"

#include <fmt/format.h>

namespace kinema::io::detail {

Nesting bracket_nesting(std::string_view text, int limit) {
  Nesting out;
  int depth = 0;
  std::int64_t line = 1;
  char quote = 0;  // inside a '…' or "…" string (or its triple form)
  bool triple = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (quote != 0) {
      if (c == '\\' && quote == '"') {
        ++i;
        continue;
      }
      if (c == quote) {
        if (!triple)
          quote = 0;
        else if (text.substr(i, 3) == std::string(3, quote)) {
          quote = 0;
          i += 2;
        }
      } else if (c == '\n' && !triple) {
        quote = 0;  // an unterminated string: toml11 reports it
      }
      continue;
    }
    if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
      if (i < text.size()) ++line;
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
      triple = text.substr(i, 3) == std::string(3, c);
      if (triple) i += 2;
      continue;
    }
    if (c == '[' || c == '{') {
      if (++depth > out.depth) out.depth = depth;
      if (depth > limit && out.line == 0) out.line = line;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return out;
}

core::SourceLocation first_invalid_text_byte(std::string_view text, std::string_view file) {
  std::int64_t line = 1;
  std::int64_t column = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    const auto b = static_cast<unsigned char>(text[i]);
    std::size_t length = 0;
    std::uint32_t cp = 0;
    if (b < 0x80) {
      length = 1;
      cp = b;
    } else if ((b & 0xE0) == 0xC0) {
      length = 2;
      cp = b & 0x1F;
    } else if ((b & 0xF0) == 0xE0) {
      length = 3;
      cp = b & 0x0F;
    } else if ((b & 0xF8) == 0xF0) {
      length = 4;
      cp = b & 0x07;
    }
    bool ok = length > 0 && i + length <= text.size();
    for (std::size_t k = 1; ok && k < length; ++k) {
      const auto c = static_cast<unsigned char>(text[i + k]);
      ok = (c & 0xC0) == 0x80;
      cp = (cp << 6) | (c & 0x3F);
    }
    static constexpr std::uint32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
    ok = ok && cp >= kMin[length] && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    ok = ok && !((cp < 0x20 && cp != '\t' && cp != '\n' && cp != '\r') || cp == 0x7F);
    if (!ok) {
      core::SourceLocation loc;
      loc.file = std::string(file);
      loc.line = line;
      loc.column = column;
      return loc;
    }
    if (cp == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += length;
  }
  return {};
}

Nesting yaml_inline_block_nesting(std::string_view text) {
  Nesting out;
  std::int64_t line = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && text[i] == ' ') ++i;
    int run = 0;
    while (i + 1 < text.size() && (text[i] == '-' || text[i] == '?' || text[i] == ':') &&
           text[i + 1] == ' ') {
      ++run;
      i += 2;
      while (i < text.size() && text[i] == ' ') ++i;
    }
    if (run > out.depth) {
      out.depth = run;
      out.line = line;
    }
    while (i < text.size() && text[i] != '\n') ++i;
    ++i;
    ++line;
  }
  return out;
}

std::string shortest(double v) { return fmt::format("{}", v); }

}  // namespace kinema::io::detail
