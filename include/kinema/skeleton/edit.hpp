#pragma once
/// @file
/// Tree edits on a skeleton description: re-rooting and subtree extraction. Both work on
/// descriptions (before build) and return a new description; the input is not modified.
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::skeleton {

/// Makes joint `new_root` the root of its tree. The edges on the path from the old root to
/// `new_root` are reversed: a reversed joint's offset is inverted and its articulation undone —
/// channels in reverse order about negated axes, revolute/prismatic about the negated axis — and
/// placed kBeforeOffset, so with the same values the figure has the same shape. The old root's
/// articulation (a floating root's 6 channels, a free joint) moves to the new root, whose offset
/// becomes its rest placement in the world. Other trees are unchanged.
/// Fails with kInvalidArgument when `new_root` is unknown or a site, and with kUnsupported when a
/// reversed joint is a ball or free joint or mixes translation and rotation channels (their
/// inverse is not an articulation of the same kind).
[[nodiscard]] core::Result<SkeletonDesc> reroot(const SkeletonDesc& desc,
                                                std::string_view new_root);

/// The subtree rooted at `joint` as a skeleton of its own: `joint` becomes a root whose offset is
/// its rest placement relative to the old world (rest pose of the removed ancestors). Fails with
/// kInvalidArgument when the joint is unknown or the description does not build.
[[nodiscard]] core::Result<SkeletonDesc> extract_subtree(const SkeletonDesc& desc,
                                                         std::string_view joint);

}  // namespace kinema::skeleton
