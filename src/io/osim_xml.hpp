#pragma once
// Private to io: helpers shared by the OpenSim XML readers (models, setup files): element text,
// number lists, booleans and names, with errors at file:line naming the element.
#include <fast_float/fast_float.h>
#include <fmt/format.h>
#include <tinyxml2.h>

#include <cctype>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"

namespace kinema::io::detail {

using tinyxml2::XMLElement;

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

inline std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i >= s.size()) break;
    const std::size_t start = i;
    while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    out.push_back(s.substr(start, i - start));
  }
  return out;
}

// "<Tag name="x">" for messages.
inline std::string describe(const XMLElement* e) {
  const char* n = e->Attribute("name");
  return n != nullptr ? fmt::format("<{} name=\"{}\">", e->Name(), n)
                      : fmt::format("<{}>", e->Name());
}

inline std::string text_of(const XMLElement* e) {
  const char* t = e->GetText();
  return t != nullptr ? std::string(trim(t)) : std::string();
}

// Joins `path` onto the component path `owner` (unless absolute) and folds "." and "..".
inline std::string resolve_path(std::string_view owner, std::string_view path) {
  std::vector<std::string_view> parts;
  const auto push_all = [&parts](std::string_view p) {
    std::size_t i = 0;
    while (i <= p.size()) {
      std::size_t j = p.find('/', i);
      if (j == std::string_view::npos) j = p.size();
      const std::string_view part = p.substr(i, j - i);
      if (part == "..") {
        if (!parts.empty()) parts.pop_back();
      } else if (!part.empty() && part != ".") {
        parts.push_back(part);
      }
      i = j + 1;
    }
  };
  if (path.empty() || path.front() != '/') push_all(owner);
  push_all(path);
  std::string out;
  for (std::string_view p : parts) {
    out += '/';
    out += p;
  }
  return out.empty() ? "/" : out;
}

class XmlReader {
 public:
  explicit XmlReader(std::string_view name) : name_(name) {}

  core::Error error(const XMLElement* at, core::ErrorCode code, std::string message) const {
    return core::make_error(code, std::move(message),
                            {std::string(name_), at != nullptr ? at->GetLineNum() : 0, 0, -1});
  }

  core::Result<std::vector<double>> numbers(const XMLElement* e, std::string_view context) const {
    std::vector<double> values;
    const std::string t = text_of(e);
    for (std::string_view w : words(t)) {
      if (!w.empty() && w.front() == '+') w.remove_prefix(1);
      double v = 0;
      const auto r = fast_float::from_chars(w.data(), w.data() + w.size(), v);
      if (r.ec != std::errc() || r.ptr != w.data() + w.size() || !std::isfinite(v)) {
        return error(e, core::ErrorCode::kParse,
                     fmt::format("<{}> of {}: '{}' is not a finite number", e->Name(), context, w));
      }
      values.push_back(v);
    }
    return values;
  }

  // Exactly `count` numbers in child `tag` of `parent`; `fallback` when the child is absent.
  core::Result<std::vector<double>> child_numbers(const XMLElement* parent, const char* tag,
                                                  std::size_t count,
                                                  std::vector<double> fallback) const {
    const XMLElement* e = parent->FirstChildElement(tag);
    if (e == nullptr) return fallback;
    auto v = numbers(e, describe(parent));
    if (!v) return v.error();
    if (v->size() != count) {
      return error(e, core::ErrorCode::kParse,
                   fmt::format("<{}> of {} needs {} numbers, found {}", tag, describe(parent),
                               count, v->size()));
    }
    return v;
  }

  core::Result<double> child_number(const XMLElement* parent, const char* tag,
                                    double fallback) const {
    auto v = child_numbers(parent, tag, 1, {fallback});
    if (!v) return v.error();
    return (*v)[0];
  }

  core::Result<bool> child_bool(const XMLElement* parent, const char* tag, bool fallback) const {
    const XMLElement* e = parent->FirstChildElement(tag);
    if (e == nullptr) return fallback;
    const std::string t = text_of(e);
    if (t == "true" || t == "1") return true;
    if (t == "false" || t == "0") return false;
    return error(
        e, core::ErrorCode::kParse,
        fmt::format("<{}> of {} is '{}'; it must be true or false", tag, describe(parent), t));
  }

  core::Result<std::string> name_of(const XMLElement* e) const {
    const char* n = e->Attribute("name");
    if (n == nullptr || *n == '\0')
      return error(e, core::ErrorCode::kParse,
                   fmt::format("<{}> needs a name attribute", e->Name()));
    return std::string(n);
  }

 private:
  std::string_view name_;
};

}  // namespace kinema::io::detail
