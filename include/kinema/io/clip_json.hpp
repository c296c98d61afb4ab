#pragma once
/// @file
/// The clip JSON format (docs/clip-format.md, schema docs/clip.schema.json): reading with
/// validation that names the JSON path, line and column of every error, and writing that reads
/// back to the same clip.
///
/// Units at this boundary are the library's: seconds and the properties' own units (radians for
/// angles). Values: scalar = number; vectors, colours, normals, quaternions ([w, x, y, z]) and
/// transforms ([tx, ty, tz, w, x, y, z]) = arrays; points = an array of [x, y, z] arrays.

#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/curve/clip.hpp"

namespace kinema::io {

/// Parses clip JSON into a description, checking syntax, field names and types, value shapes
/// and key order. Fails with kParse; the location is `file`:line:column and the message starts
/// with the JSON pointer of the offending value (e.g. "/tracks/0/keys/2/t: …").
[[nodiscard]] core::Result<curve::ClipDesc> parse_clip_json(std::string_view text,
                                                            std::string_view file = "<clip>");

/// parse_clip_json, then curve::Clip::build; a build failure is located at its track.
[[nodiscard]] core::Result<curve::Clip> build_clip_json(std::string_view text,
                                                        std::string_view file = "<clip>");

/// Reads and builds a clip file. Fails with kIo when the file cannot be read, else as
/// build_clip_json.
[[nodiscard]] core::Result<curve::Clip> read_clip_json(const std::filesystem::path& path);

/// The JSON text of a clip (one key per line; numbers written to round-trip exactly). Fields
/// equal to their defaults are left out, as are handles that the handle types compute.
[[nodiscard]] std::string format_clip_json(const curve::ClipDesc& clip);

/// Writes format_clip_json(clip) atomically (core::write_file_atomic).
[[nodiscard]] core::Result<void> write_clip_json(const std::filesystem::path& path,
                                                 const curve::ClipDesc& clip);

/// The JSON of one value of a `type` track (a number, or an array; points as [x, y, z] arrays):
/// the form `kinema anim sample` prints and clip files hold.
[[nodiscard]] std::string format_value(curve::TrackType type, std::span<const double> value);

/// One line of `kinema anim sample` output (no newline): {"t": t, "values": {"<target>": value,
/// …}} with `values` laid out by clip.layout().
[[nodiscard]] std::string format_sample(const curve::Clip& clip, double t,
                                        std::span<const double> values);

}  // namespace kinema::io
