#pragma once
// What every command shares (internal to the cli library): the one-line failure, and the parsers
// of list-like arguments ("a,b,c", "x,y,z", "WIDTHxHEIGHT", "A:B"), each returning a Result whose
// message is ready for stderr.
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rot_commands.hpp"

#include "kinema/core/error.hpp"
#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/pipeline/solve_take.hpp"
#include "kinema/skeleton/marker_set.hpp"
#include "kinema/skeleton/motion.hpp"

namespace kinema::cli::detail {

/// Writes `who` (e.g. "kinema mocap simulate: ") and `message` as one line on the error stream
/// and returns kExitUsage.
int fail(const CommandContext& context, std::string_view who, std::string_view message);
/// The same with an error's "<location>: <message>".
int fail(const CommandContext& context, std::string_view who, const core::Error& error);

/// The extension of a path, lower-case with its dot (".c3d" for "Walk.C3D"; "" when none).
[[nodiscard]] std::string lower_extension(std::string_view path);

/// The marker set `name_or_file` names: a marker-set JSON file when such a file exists
/// (io/marker_set_json.hpp), else a built-in set's name (skeleton::builtin_marker_set). Fails as
/// those do.
[[nodiscard]] core::Result<skeleton::MarkerSet> marker_set_of(const std::string& name_or_file);

/// A BVH figure to fit, in metres: the file read and its lengths scaled by `unit` — "m", "cm",
/// "mm", "in", "cmu" (the CMU database's 0.0254 / 0.45 m) or "auto", the first of m, cm, mm, cmu,
/// in in which its rest pose stands 0.8–2.6 m tall (the studio's staging rule). Also returns the
/// metres per file unit. Fails as read_bvh does, and with kInvalidArgument naming `option` for an
/// unknown unit or a figure no unit makes a person.
/// Parses a `--floor` value into `options`: "auto", "none" or a world height in metres. Fails
/// with kInvalidArgument saying so for anything else.
[[nodiscard]] core::Result<void> parse_floor_option(const std::string& text,
                                                    mocap::SolveOptions& options);

struct FigureFile {
  skeleton::Motion motion;
  double unit_m = 1.0;
};
[[nodiscard]] core::Result<FigureFile> read_figure(const std::string& file, const std::string& unit,
                                                   std::string_view option);

/// Comma-separated finite numbers ("0, 0.5,1.25"; spaces around an entry allowed). Fails with
/// kInvalidArgument "entry N ('x') is not a finite number" for the first bad entry.
[[nodiscard]] core::Result<std::vector<double>> parse_number_list(std::string_view text);

/// Exactly `count` comma-separated finite numbers. Fails with kInvalidArgument "<usage>, got
/// '<text>'" otherwise (usage: "--target must be X,Y (two finite numbers)").
[[nodiscard]] core::Result<std::vector<double>> parse_numbers(std::string_view text,
                                                              std::size_t count,
                                                              std::string_view usage);

/// "x,y,z" → a point; fails like parse_numbers.
[[nodiscard]] core::Result<math::Vec3> parse_point(std::string_view text, std::string_view usage);

/// "WIDTHxHEIGHT" in whole pixels, each side in [min_side, max_side]. Fails with
/// kInvalidArgument "<flag> must be WIDTHxHEIGHT in pixels (e.g. 1280x1024), not '<text>'".
[[nodiscard]] core::Result<std::pair<int, int>> parse_resolution(std::string_view text,
                                                                 std::string_view flag,
                                                                 int min_side, int max_side);

/// "A:B" → frames [A, B) of `count` (A left out: 0; B left out: count; the empty text: all).
/// Fails with kInvalidArgument "<flag> must be A:B, frames A (included) to B (excluded) of the
/// <count> in the motion, not '<text>'".
[[nodiscard]] core::Result<std::pair<std::size_t, std::size_t>> parse_frame_range(
    std::string_view text, std::size_t count, std::string_view flag);

}  // namespace kinema::cli::detail
