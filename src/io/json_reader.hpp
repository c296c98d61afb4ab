#pragma once
// Shared pieces of the io module's JSON readers (internal): typed access with located errors.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinema/core/result.hpp"
#include "kinema/io/json_location.hpp"
#include "kinema/math/types.hpp"

/// Binds `var` to a Result and returns its error from the enclosing function on failure.
#define KINEMA_GET(var, expr) \
  auto var = (expr);          \
  if (!var) return var.error()

namespace kinema::io::detail {

using json = nlohmann::json;

/// Parses JSON text; a syntax error is located at its line and column.
[[nodiscard]] core::Result<json> parse_json_document(std::string_view text, std::string_view file);

/// Walks a parsed document, failing with the JSON pointer, line and column of the offending value.
/// The JSON readers of the io module derive from it.
class JsonReader {
 public:
  JsonReader(std::string_view text, std::string_view file) : text_(text), file_(file) {}

  [[nodiscard]] core::Error fail(const std::string& pointer, const std::string& message) const {
    return core::make_error(core::ErrorCode::kParse,
                            fmt::format("{}: {}", pointer.empty() ? "/" : pointer, message),
                            locate_json_pointer(text_, pointer, file_));
  }

  // Rejects fields outside `known` (typos would otherwise be silently ignored).
  [[nodiscard]] std::optional<core::Error> only(
      const json& object, const std::string& pointer,
      std::initializer_list<std::string_view> known) const {
    for (const auto& [name, value] : object.items()) {
      if (std::find(known.begin(), known.end(), name) == known.end()) {
        std::string list;
        for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        return fail(pointer + "/" + name,
                    fmt::format("unknown field '{}'; this object takes {}", name, list));
      }
    }
    return std::nullopt;
  }

  [[nodiscard]] core::Result<double> number(const json& j, const std::string& pointer) const {
    if (!j.is_number())
      return fail(pointer, fmt::format("expected a number, found {}", describe(j)));
    const double v = j.get<double>();
    if (!std::isfinite(v)) return fail(pointer, "the number is not finite");
    return v;
  }

  [[nodiscard]] core::Result<std::string> string(const json& j, const std::string& pointer) const {
    if (!j.is_string())
      return fail(pointer, fmt::format("expected a string, found {}", describe(j)));
    return j.get<std::string>();
  }

  /// A list of distinct, non-empty names (cameras, markers, joints: `what` says which).
  [[nodiscard]] core::Result<std::vector<std::string>> names(const json& j,
                                                             const std::string& pointer,
                                                             std::string_view what) const {
    if (!j.is_array())
      return fail(pointer,
                  fmt::format("expected an array of {} names, found {}", what, describe(j)));
    std::vector<std::string> out;
    for (std::size_t i = 0; i < j.size(); ++i) {
      const std::string at = fmt::format("{}/{}", pointer, i);
      auto s = string(j[i], at);
      if (!s) return s.error();
      if (s->empty()) return fail(at, fmt::format("a {} name must not be empty", what));
      if (std::find(out.begin(), out.end(), *s) != out.end())
        return fail(at, fmt::format("the {} '{}' is listed twice", what, *s));
      out.push_back(std::move(*s));
    }
    return out;
  }

  [[nodiscard]] core::Result<bool> boolean(const json& j, const std::string& pointer) const {
    if (!j.is_boolean())
      return fail(pointer, fmt::format("expected true or false, found {}", describe(j)));
    return j.get<bool>();
  }

  template <class Enum, class Parse>
  [[nodiscard]] core::Result<Enum> enumeration(const json& j, const std::string& pointer,
                                               Parse parse) const {
    auto s = string(j, pointer);
    if (!s) return s.error();
    auto e = parse(*s);
    if (!e) return fail(pointer, e.error().message);
    return *e;
  }

  /// [x, y, z] of finite numbers.
  [[nodiscard]] core::Result<math::Vec3> vec3(const json& j, const std::string& pointer) const {
    if (!j.is_array() || j.size() != 3)
      return fail(pointer, fmt::format("expected [x, y, z], found {}", describe(j)));
    math::Vec3 v;
    for (std::size_t c = 0; c < 3; ++c) {
      auto x = number(j[c], fmt::format("{}/{}", pointer, c));
      if (!x) return x.error();
      v[static_cast<Eigen::Index>(c)] = *x;
    }
    return v;
  }

  /// A positive whole number of pixels (an image size), at most 10⁶.
  [[nodiscard]] core::Result<int> pixel_count(const json& j, const std::string& pointer) const {
    if (!j.is_number_integer() || j.get<std::int64_t>() <= 0 || j.get<std::int64_t>() > 1'000'000)
      return fail(pointer,
                  fmt::format("expected a positive whole number of pixels, found {}", describe(j)));
    return static_cast<int>(j.get<std::int64_t>());
  }

  /// [u, v] of finite numbers.
  [[nodiscard]] core::Result<math::Vec2> vec2(const json& j, const std::string& pointer) const {
    if (!j.is_array() || j.size() != 2)
      return fail(pointer, fmt::format("expected [u, v], found {}", describe(j)));
    KINEMA_GET(u, number(j[0], pointer + "/0"));
    KINEMA_GET(v, number(j[1], pointer + "/1"));
    return math::Vec2(*u, *v);
  }

  static std::string describe(const json& j) {
    switch (j.type()) {
      case json::value_t::null:
        return "null";
      case json::value_t::boolean:
        return j.get<bool>() ? "true" : "false";
      case json::value_t::string:
        return fmt::format("the string \"{}\"", j.get<std::string>());
      case json::value_t::array:
        return fmt::format("an array of {}", j.size());
      case json::value_t::object:
        return "an object";
      default:
        return "a number";
    }
  }

 protected:
  std::string_view text_;
  std::string_view file_;
};

}  // namespace kinema::io::detail
