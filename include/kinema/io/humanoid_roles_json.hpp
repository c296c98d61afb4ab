#pragma once
/// @file
/// Humanoid role files (skeleton/humanoid.hpp) as JSON. An override file maps roles to joint
/// names, `null` marking a role absent:
///
///   {"left_hip": "Bip01 L Thigh", "left_finger": null}
///
/// The document `kinema bvh roles --json` prints is read as well (its `roles` object is the
/// overrides; its `found_by` is checked and otherwise ignored), so a printed map can be edited and
/// given back:
///
///   {"roles": {"pelvis": "Hips", …, "left_toe": null}, "found_by": {"pelvis": "name", …}}
#include <filesystem>
#include <string>
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::io {

/// Parses role overrides. Fails with kParse at `name`:line:column for syntax, a document that is
/// not an object, an unknown role (the message lists the roles), a joint name that is not a
/// non-empty string or null, or (in the printed form) an unknown field or `found_by` value.
[[nodiscard]] core::Result<skeleton::RoleOverrides> parse_role_overrides_json(
    std::string_view text, std::string_view name = "<roles>");
/// Reads and parses a role override file.
[[nodiscard]] core::Result<skeleton::RoleOverrides> read_role_overrides_json(
    const std::filesystem::path& file);

/// The printed map of `skeleton`: every role in order under "roles" (joint name or null) and
/// "found_by" (name, structure, override or absent). Reads back with parse_role_overrides_json.
[[nodiscard]] std::string format_humanoid_map_json(const skeleton::HumanoidMap& map,
                                                   const skeleton::Skeleton& skeleton);
/// The overrides as an override file (roles in enum order; later duplicates win).
[[nodiscard]] std::string format_role_overrides_json(const skeleton::RoleOverrides& overrides);

}  // namespace kinema::io
