#pragma once
/// @file
/// The manifest of a simulated capture take (`take.json`, written by `kinema mocap simulate` next
/// to the take's files; docs/mocap.md, "Take directories"): what was filmed and how, so that
/// `kinema mocap reconstruct` knows the wand, the L-frame and the frame rate.
///
///   {"format": "kinema-take", "version": 1, "motion": "walk.bvh", "frame_rate": 120,
///    "frames": 278, "first_frame": 0, "marker_set": "full", "marker_diameter_m": 0.014,
///    "noise_px": 0.2, "seed": 1, "images": true, "cameras": ["cam1", …],
///    "wand": {"a": 0.12, "b": 0.24}, "lframe": [[x, y, z], …]}
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"

namespace kinema::io {

/// What a take directory holds.
struct TakeManifest {
  std::string motion{};     ///< The source motion's file name (informational).
  double frame_rate = 0.0;  ///< Frames per second (> 0).
  int frames = 0;           ///< Frames filmed (≥ 1).
  int first_frame = 0;      ///< The source motion's frame filmed first.
  std::string marker_set{};
  double marker_diameter_m = 0.014;
  double noise_px = 0.0;  ///< σ of the 2-D centroid noise in blobs.json (pixels).
  std::uint64_t seed = 1;
  bool images = false;  ///< images/<camera>/<frame>.png were rendered.
  std::vector<std::string> cameras{};
  double wand_a = 0.0;  ///< Wand spacings |AB|, |BC| (metres).
  double wand_b = 0.0;
  std::vector<math::Vec3> lframe{};  ///< L-frame markers in the world (metres).
};

/// Parses take.json. Fails with kParse at `name`:line:column for syntax, a missing or unknown
/// field, a wrong type, a non-positive rate, frame count or wand spacing, or an unknown format.
[[nodiscard]] core::Result<TakeManifest> parse_take_manifest(std::string_view text,
                                                             std::string_view name = "<take>");
[[nodiscard]] core::Result<TakeManifest> read_take_manifest(const std::filesystem::path& file);
/// Formats take.json; kInvalidArgument for values the reader would refuse.
[[nodiscard]] core::Result<std::string> format_take_manifest(const TakeManifest& manifest);
[[nodiscard]] core::Result<void> write_take_manifest(const std::filesystem::path& file,
                                                     const TakeManifest& manifest);

}  // namespace kinema::io
