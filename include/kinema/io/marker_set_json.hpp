#pragma once
/// @file
/// User marker sets (skeleton/marker_set.hpp: the virtual studio places them, labelling fits them)
/// as JSON:
///
///   {"name": "lab set", "diameter_m": 0.014,
///    "markers": [{"name": "LKNE", "ride": "left_knee", "anchor": "left_knee",
///                 "offset": [-0.055, 0, 0]},
///                {"name": "LTHI", "ride": "left_hip", "anchor": "left_hip", "toward": "left_knee",
///                 "along": 0.5, "offset": [-0.08, 0, 0]}]}
///
/// `ride`, `anchor` and `toward` are joint roles (pelvis, left_knee, …; docs/mocap.md) or joint
/// names of the skeleton; `offset` is (right, forward, up) in the placement pose's body frame,
/// metres.
#include <filesystem>
#include <string>
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/skeleton/marker_set.hpp"

namespace kinema::io {

/// Parses a marker set. Fails with kParse at `name`:line:column for syntax, a missing or unknown
/// field, an empty or repeated marker name, an `along` outside [0, 1], a non-positive diameter or
/// an offset that is not three finite numbers.
[[nodiscard]] core::Result<skeleton::MarkerSet> parse_marker_set_json(
    std::string_view text, std::string_view name = "<marker set>");
[[nodiscard]] core::Result<skeleton::MarkerSet> read_marker_set_json(
    const std::filesystem::path& file);
/// The JSON of a set (any built-in one, e.g. to start a lab's own from it).
[[nodiscard]] std::string format_marker_set_json(const skeleton::MarkerSet& set);

}  // namespace kinema::io
