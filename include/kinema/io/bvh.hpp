#pragma once
/// @file
/// BVH (Biovision Hierarchy) motion files: read into a `skeleton::Motion`, write back.
///
/// Reading: HIERARCHY with one or more ROOT blocks (JOINT, End Site, OFFSET, CHANNELS of any count
/// in any order, translation channels allowed on any joint) and MOTION (Frames, Frame Time, one
/// line of values per frame). CRLF, tabs, blank lines, scientific notation, a UTF-8 byte-order mark
/// and joint names with spaces or colons are accepted; structural faults (a missing brace, an
/// unknown keyword or channel, a frame line with the wrong number of values, a non-number, a file
/// that ends early or carries more frame lines than Frames says) fail with kParse at
/// file:line:column.
///
/// Mapping: each ROOT/JOINT becomes a `ChannelJoint` with its OFFSET as rest translation and its
/// channels in file order (rotation values degrees in the file, radians inside); each End Site
/// becomes a site joint named `<Parent>_End` (`<Parent>_End2`, … should that name be taken).
/// BVH has no length unit; lengths stay in file units times `length_scale`.
#include <filesystem>
#include <string>
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/skeleton/motion.hpp"

namespace kinema::io {

/// What position channels on a joint mean; BVH does not say, and the tools disagree.
enum class BvhPositionChannels : std::uint8_t {
  /// Local translation = OFFSET + channel values (three.js' BVHLoader). The default.
  kAddToOffset,
  /// The channel values replace the OFFSET along their axes (Blender's importer,
  /// MotionBuilder-style
  /// exports with six channels on every joint). The joint's OFFSET components along its position
  /// channels read as zero, so writing such a motion back stores OFFSET 0 there.
  kReplaceOffset,
};

/// "add", "replace" (the names `kinema bvh … --positions` takes).
[[nodiscard]] std::string_view to_string(BvhPositionChannels mode) noexcept;
/// The inverse of to_string(BvhPositionChannels); fails with kParse listing the names.
[[nodiscard]] core::Result<BvhPositionChannels> parse_bvh_position_channels(std::string_view name);

/// Options for reading BVH.
struct BvhReadOptions {
  /// Multiplies every offset and translation channel value (e.g. 0.01 for a file in centimetres,
  /// to get metres). Must be finite and positive.
  double length_scale = 1.0;
  BvhPositionChannels position_channels = BvhPositionChannels::kAddToOffset;

  /// Checks a finite, positive length_scale; fails with kInvalidArgument (what parse_bvh returns).
  [[nodiscard]] core::Result<void> validate() const;
};

/// Parses BVH text. `name` labels error locations. Cost: linear; the MOTION section is parsed at
/// several hundred MB/s (fast_float).
[[nodiscard]] core::Result<skeleton::Motion> parse_bvh(std::string_view text,
                                                       std::string_view name = "<bvh>",
                                                       const BvhReadOptions& options = {});
/// Reads and parses a BVH file.
[[nodiscard]] core::Result<skeleton::Motion> read_bvh(const std::filesystem::path& file,
                                                      const BvhReadOptions& options = {});

/// Options for writing BVH.
struct BvhWriteOptions {
  /// Digits after the decimal point for offsets and values, in [0, 17].
  int decimals = 6;
  /// Write every number in the shortest form that reads back to exactly the same double (degrees
  /// chosen so that the reader's degree → radian conversion restores the stored radians): a
  /// write → read round trip is then lossless. Overrides `decimals`.
  bool lossless = false;

  /// Checks decimals in [0, 17]; fails with kInvalidArgument (what format_bvh returns).
  [[nodiscard]] core::Result<void> validate() const;
};

/// BVH text for a motion. Every joint must be representable: channel joints whose axes are
/// coordinate axes (a negative axis is written as the positive one with negated values),
/// revolute/prismatic joints about a coordinate axis (one channel), fixed joints (CHANNELS 0) and
/// sites (End Site), all with identity offset rotation and the articulation after the offset.
/// Fails with kUnsupported naming the first joint that is not.
[[nodiscard]] core::Result<std::string> format_bvh(const skeleton::Motion& motion,
                                                   const BvhWriteOptions& options = {});
/// format_bvh written atomically to `file` (a failure leaves no file behind).
[[nodiscard]] core::Result<void> write_bvh(const std::filesystem::path& file,
                                           const skeleton::Motion& motion,
                                           const BvhWriteOptions& options = {});

}  // namespace kinema::io
