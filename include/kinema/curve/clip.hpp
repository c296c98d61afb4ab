#pragma once
/// @file
/// Clips (sets of tracks addressed by target path), time remapping, and layering as in Blender's
/// NLA and ozz-animation's blending.
///
/// A target path names what a track drives: "<object>.<property>", e.g. "LeftArm.rotation",
/// "camera.focal_length", "material.base_color". Evaluation writes every track's value into a
/// flat array of doubles laid out by a `PropertyLayout` (one slot per target, its width from the
/// track type, values as in track.hpp).

#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/curve/track.hpp"

namespace kinema::curve {

/// Where each target's value lives in a flat value array.
struct PropertySlot {
  std::string target;  ///< Target path.
  TrackType type = TrackType::kScalar;
  std::size_t offset = 0;  ///< First double in the array.
  std::size_t width = 1;   ///< Number of doubles.
};

/// The slots of a clip or a layer stack, in order.
class PropertyLayout {
 public:
  PropertyLayout() = default;
  explicit PropertyLayout(std::vector<PropertySlot> slots);
  [[nodiscard]] std::span<const PropertySlot> slots() const noexcept { return slots_; }
  /// Total number of doubles.
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  /// The slot of a target path, if present. O(log targets).
  [[nodiscard]] const PropertySlot* find(std::string_view target) const noexcept;
  /// Each slot's rest value (0 for scalars, vectors, colours and points; (0, 0, 1) for normals;
  /// the identity for quaternions and transforms) written into `values` (size() doubles).
  void write_rest(std::span<double> values) const noexcept;

 private:
  std::vector<PropertySlot> slots_;
  std::vector<std::size_t> by_name_;  // slot indices sorted by target
  std::size_t size_ = 0;
};

/// Editable description of a clip.
struct ClipDesc {
  std::string name{};
  /// Length in seconds; 0 takes the latest key time of any track (and then must be > 0 unless
  /// every track has one key).
  double duration = 0.0;
  double frame_rate = 30.0;  ///< Frames per second of the clip's authoring grid (baking default).
  std::vector<TrackDesc> tracks{};
};

class Clip;

/// Per-caller memory of Clip::evaluate: one segment cursor per track, so that sampling at
/// increasing times costs O(1) per track (the scratch convention of docs/architecture.md, "API
/// shape": opaque, sized from the model by make_clip_scratch). Reuse it every frame; one per
/// thread.
class ClipScratch {
 private:
  friend class Clip;
  friend ClipScratch make_clip_scratch(const Clip& clip);
  ClipScratch() = default;
  std::vector<SegmentCursor> cursors_;
};

/// A validated, immutable clip.
class Clip {
 public:
  /// Builds every track; fails (kInvalidArgument, naming the track) when a track fails, two tracks
  /// share a target path, a target path is empty, the duration is negative or not finite, or the
  /// frame rate is not positive and finite.
  [[nodiscard]] static core::Result<Clip> build(ClipDesc desc);

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] double duration() const noexcept { return duration_; }
  [[nodiscard]] double frame_rate() const noexcept { return frame_rate_; }
  [[nodiscard]] std::span<const Track> tracks() const noexcept { return tracks_; }
  [[nodiscard]] const PropertyLayout& layout() const noexcept { return layout_; }
  /// The description it was built from (what write_clip_json writes).
  [[nodiscard]] ClipDesc desc() const;

  /// Every track at clip time t (seconds) into `values` (layout().size() doubles; precondition),
  /// resuming each track's key search where `scratch` left it. Precondition (KINEMA_ASSERT):
  /// `scratch` made by make_clip_scratch for this clip (or one with as many tracks). No
  /// allocation.
  void evaluate(double t, std::span<double> values, ClipScratch& scratch) const noexcept;
  /// The same without a scratch (binary search per track).
  void evaluate(double t, std::span<double> values) const noexcept;

 private:
  Clip() = default;
  std::string name_;
  double duration_ = 0.0;
  double frame_rate_ = 30.0;
  std::vector<Track> tracks_;
  PropertyLayout layout_;
};

/// How a clip's local time follows the time it is played at.
enum class PlaybackMode {
  kOnce,      ///< No wrapping: outside [0, duration] the tracks extrapolate.
  kHold,      ///< Clamp to [0, duration] (hold the first and last poses).
  kLoop,      ///< Repeat: wrap into [0, duration).
  kPingPong,  ///< Forwards then backwards, period 2 × duration.
};

/// Maps a playing time to clip time: clip_t = offset + speed × (t − start), then the mode.
struct TimeRemap {
  double start = 0.0;   ///< Playing time at which the clip starts (seconds).
  double offset = 0.0;  ///< Clip time at `start` (seconds).
  double speed = 1.0;   ///< Clip seconds per playing second; negative plays backwards.
  PlaybackMode mode = PlaybackMode::kOnce;
};

/// Clip time for playing time t under `remap`, for a clip of `duration` seconds (a zero duration
/// maps every time to 0 except in kOnce mode).
[[nodiscard]] double remap_time(const TimeRemap& remap, double t, double duration) noexcept;

/// How a layer combines with the layers below it (Blender's NLA blend modes). For influence w,
/// lower value L and layer value S:
/// - kReplace: L + w (S − L) — slerp for normals, quaternions and the rotation of transforms;
/// - kAdd: L + w S (normals renormalised);
/// - kMultiply: L (1 − w + w S) per component (normals renormalised);
/// - kCombine: like kAdd for values with rest value 0 (Blender's combine for location-like
///   properties); for rotations L ⊗ S^w — rotations compose, and kAdd and kMultiply compose them
///   the same way (a per-component sum or product of quaternions is not a rotation); for
///   normals L rotated by the turn taking the rest normal (0, 0, 1) to S, scaled by w; transforms
///   add translations and compose rotations (kMultiply: the strip's translation is rotated by L
///   first, a rigid composition).
enum class BlendMode { kReplace, kAdd, kMultiply, kCombine };

/// One layer of a stack: a clip played with a time remap, an influence, fades and a mask.
struct Layer {
  std::shared_ptr<const Clip> clip{};
  BlendMode mode = BlendMode::kReplace;
  double influence = 1.0;  ///< In [0, 1].
  TimeRemap time{};        ///< time.start is also where the layer begins.
  /// Playing seconds the layer lasts from time.start (infinity: forever). Outside, it has no
  /// effect.
  double length = std::numeric_limits<double>::infinity();
  double blend_in = 0.0;   ///< Seconds over which the influence ramps up from time.start.
  double blend_out = 0.0;  ///< Seconds over which it ramps down to the end (finite length only).
  /// Targets this layer may drive: an entry matches the target path itself or any path below it
  /// ("LeftArm" matches "LeftArm.rotation"). Empty: every target.
  std::vector<std::string> mask{};
};

/// The scratch for evaluating `clip` (its tracks' cursors). Cost: one small allocation.
[[nodiscard]] ClipScratch make_clip_scratch(const Clip& clip);

class LayerStack;

/// Per-caller memory of LayerStack::evaluate: one layer value and a cursor per track of every
/// layer (the scratch convention of docs/architecture.md, "API shape"). Made by
/// make_layer_scratch(stack); reuse it every frame; one per thread.
class LayerScratch {
 private:
  friend class LayerStack;
  friend LayerScratch make_layer_scratch(const LayerStack& stack);
  LayerScratch() = default;
  std::vector<double> value_;
  std::vector<SegmentCursor> cursors_;
};

/// A validated stack of layers, bottom first.
class LayerStack {
 public:
  /// Fails (kInvalidArgument) when a layer has no clip, an influence outside [0, 1], a negative or
  /// non-finite fade, speed or length, or a target appears in two clips with different types or
  /// widths.
  [[nodiscard]] static core::Result<LayerStack> build(std::vector<Layer> layers);

  /// Union of every layer's targets, in order of first appearance.
  [[nodiscard]] const PropertyLayout& layout() const noexcept { return layout_; }
  [[nodiscard]] std::span<const Layer> layers() const noexcept { return layers_; }

  /// The blended value of every target at playing time t (seconds) into `values`
  /// (layout().size()), starting from the rest values. Precondition (KINEMA_ASSERT): `scratch`
  /// made by make_layer_scratch for this stack. No allocation.
  void evaluate(double t, std::span<double> values, LayerScratch& scratch) const noexcept;
  /// Influence of layer i at time t (influence × fades; 0 outside the layer).
  [[nodiscard]] double weight(std::size_t layer, double t) const noexcept;

 private:
  friend LayerScratch make_layer_scratch(const LayerStack& stack);
  LayerStack() = default;
  struct Binding {
    std::size_t track;  // index in the layer's clip
    std::size_t slot;   // index in layout_
  };
  std::vector<Layer> layers_;
  std::vector<std::vector<Binding>> bindings_;  // per layer, masked
  std::vector<std::size_t> cursor_base_;        // per layer: first cursor in the scratch
  PropertyLayout layout_;
  std::size_t max_width_ = 0;     // the widest track: the scratch's layer value
  std::size_t cursor_count_ = 0;  // tracks over all layers: the scratch's cursors
};

/// The scratch for evaluating `stack`, sized from it. Cost: two small allocations.
[[nodiscard]] LayerScratch make_layer_scratch(const LayerStack& stack);

/// Blends `layer` into `lower` (both `type`-valued, `lower.size()` doubles) with weight w by
/// `mode` (see BlendMode). The primitive LayerStack uses, public for callers with their own
/// pose buffers.
void blend_value(TrackType type, BlendMode mode, double w, std::span<const double> layer,
                 std::span<double> lower) noexcept;

/// "once", "hold", "loop", "ping_pong".
[[nodiscard]] std::string_view to_string(PlaybackMode mode) noexcept;
[[nodiscard]] core::Result<PlaybackMode> parse_playback_mode(std::string_view name);
/// "replace", "add", "multiply", "combine".
[[nodiscard]] std::string_view to_string(BlendMode mode) noexcept;
[[nodiscard]] core::Result<BlendMode> parse_blend_mode(std::string_view name);

}  // namespace kinema::curve
