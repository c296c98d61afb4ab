#pragma once
// Shared pieces of the rig readers and writers (internal): the located camera checks and the
// guards run on untrusted text before a recursive parser (toml11, yaml-cpp) sees it.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "kinema/core/error.hpp"
#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/observation.hpp"
#include "kinema/mocap/camera/rig.hpp"

namespace kinema::io::detail {

/// Checks every camera of a rig that was read (Camera::validate, unique names); `where(i)` locates
/// camera i in the file.
template <class Where>
core::Result<void> check_cameras(const mocap::Rig& rig, Where where) {
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const mocap::Camera& c = rig.cameras[i];
    if (auto v = c.validate(); !v) {
      core::Error e = v.error();  // the message names the camera
      e.location = where(i);
      return e;
    }
    if (mocap::find_camera(std::span(rig.cameras).first(i), c.name))
      return core::invalid_argument("two cameras are named '" + c.name + "'", where(i));
  }
  return core::ok();
}

/// The deepest nesting of brackets and braces (TOML arrays and inline tables, YAML flow
/// collections) outside strings and comments, and the line of its first excess over `limit`.
struct Nesting {
  int depth = 0;
  std::int64_t line = 0;
};
[[nodiscard]] Nesting bracket_nesting(std::string_view text, int limit);

/// YAML also nests block collections on one line ("- - - x", "? ? x"): the longest such run of
/// indicators at a line's start, and its line.
[[nodiscard]] Nesting yaml_inline_block_nesting(std::string_view text);

/// The first byte that is not UTF-8 text, or a control character other than tab, LF and CR (TOML
/// forbids both), located at its line and column in `file`; line 0 when the text is clean.
[[nodiscard]] core::SourceLocation first_invalid_text_byte(std::string_view text,
                                                           std::string_view file);

/// Numbers for text output: the shortest form that reads back to the same double.
[[nodiscard]] std::string shortest(double v);

}  // namespace kinema::io::detail
