#include "kinema/curve/clip.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "names.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/swing_twist.hpp"

namespace kinema::curve {
namespace {

using math::Quat;
using math::Vec3;

constexpr std::array<std::string_view, 4> kPlaybackNames{"once", "hold", "loop", "ping_pong"};
constexpr std::array<std::string_view, 4> kBlendNames{"replace", "add", "multiply", "combine"};

Quat quat_of(std::span<const double> v) { return {v[0], v[1], v[2], v[3]}; }
void store(const Quat& q, std::span<double> v) {
  v[0] = q.w(), v[1] = q.x(), v[2] = q.y(), v[3] = q.z();
}

// q^w on the shortest arc (q and −q are one rotation).
Quat scaled_rotation(Quat q, double w) {
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  if (w == 1.0) return q;
  return math::slerp(Quat::Identity(), q, w);
}

void blend_rotation(BlendMode mode, double w, std::span<const double> layer,
                    std::span<double> lower) {
  const Quat l = quat_of(lower);
  const Quat s = quat_of(layer);
  const Quat out = mode == BlendMode::kReplace ? math::slerp(l, s, w) : l * scaled_rotation(s, w);
  store(out.normalized(), lower);
}

void blend_normal(BlendMode mode, double w, std::span<const double> layer,
                  std::span<double> lower) {
  const Vec3 l(lower[0], lower[1], lower[2]);
  const Vec3 s(layer[0], layer[1], layer[2]);
  Vec3 out = l;
  switch (mode) {
    case BlendMode::kReplace: {
      const double angle = std::atan2(l.cross(s).norm(), l.dot(s));
      const Quat turn = math::rotation_between(l, s);
      out = angle < math::kPi ? scaled_rotation(turn, w) * l : l;
      break;
    }
    case BlendMode::kAdd:
      out = l + w * s;
      break;
    case BlendMode::kMultiply:
      out = l.cwiseProduct(Vec3::Constant(1.0 - w) + w * s);
      break;
    case BlendMode::kCombine:
      out = scaled_rotation(math::rotation_between(Vec3::UnitZ(), s), w) * l;
      break;
  }
  const double norm = out.norm();
  if (!(norm > 1e-300) || !std::isfinite(norm)) return;  // degenerate: keep the lower value
  out /= norm;
  lower[0] = out.x(), lower[1] = out.y(), lower[2] = out.z();
}

}  // namespace

PropertyLayout::PropertyLayout(std::vector<PropertySlot> slots) : slots_(std::move(slots)) {
  size_ = 0;
  for (PropertySlot& s : slots_) {
    s.offset = size_;
    size_ += s.width;
  }
  by_name_.resize(slots_.size());
  for (std::size_t i = 0; i < slots_.size(); ++i) by_name_[i] = i;
  std::sort(by_name_.begin(), by_name_.end(),
            [&](std::size_t a, std::size_t b) { return slots_[a].target < slots_[b].target; });
}

const PropertySlot* PropertyLayout::find(std::string_view target) const noexcept {
  const auto it =
      std::lower_bound(by_name_.begin(), by_name_.end(), target,
                       [&](std::size_t i, std::string_view t) { return slots_[i].target < t; });
  if (it == by_name_.end() || slots_[*it].target != target) return nullptr;
  return &slots_[*it];
}

void PropertyLayout::write_rest(std::span<double> values) const noexcept {
  std::fill(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(size_), 0.0);
  for (const PropertySlot& s : slots_) {
    if (s.type == TrackType::kNormal) values[s.offset + 2] = 1.0;
    if (s.type == TrackType::kQuaternion) values[s.offset] = 1.0;
    if (s.type == TrackType::kTransform) values[s.offset + 3] = 1.0;
  }
}

core::Result<Clip> Clip::build(ClipDesc desc) {
  const auto clip_error = [&](const std::string& what) {
    return core::invalid_argument(
        desc.name.empty() ? what : fmt::format("clip '{}': {}", desc.name, what));
  };
  if (!std::isfinite(desc.duration) || desc.duration < 0.0) {
    return clip_error(
        fmt::format("duration {} must be a finite number of seconds ≥ 0", desc.duration));
  }
  if (!std::isfinite(desc.frame_rate) || !(desc.frame_rate > 0.0)) {
    return clip_error(fmt::format("frame rate {} must be positive", desc.frame_rate));
  }
  Clip clip;
  clip.name_ = desc.name;
  clip.frame_rate_ = desc.frame_rate;
  std::vector<PropertySlot> slots;
  double latest = 0.0;
  for (std::size_t i = 0; i < desc.tracks.size(); ++i) {
    const std::string& name = desc.tracks[i].name;
    if (name.empty()) return clip_error(fmt::format("track {} has no target path (name)", i));
    for (std::size_t j = 0; j < i; ++j) {
      if (desc.tracks[j].name == name)
        return clip_error(fmt::format("tracks {} and {} both drive '{}'", j, i, name));
    }
  }
  for (TrackDesc& t : desc.tracks) {
    auto track = Track::build(std::move(t));
    if (!track) {
      core::Error e = track.error();
      if (!desc.name.empty()) e.message = fmt::format("clip '{}': {}", desc.name, e.message);
      return e;
    }
    latest = std::max(latest, track->back_time());
    slots.push_back({track->name(), track->type(), 0, track->width()});
    clip.tracks_.push_back(std::move(*track));
  }
  clip.duration_ = desc.duration > 0.0 ? desc.duration : latest;
  clip.layout_ = PropertyLayout(std::move(slots));
  return clip;
}

ClipDesc Clip::desc() const {
  ClipDesc d;
  d.name = name_;
  d.duration = duration_;
  d.frame_rate = frame_rate_;
  for (const Track& t : tracks_) d.tracks.push_back(t.desc());
  return d;
}

ClipScratch make_clip_scratch(const Clip& clip) {
  ClipScratch scratch;
  scratch.cursors_.resize(clip.tracks().size());
  return scratch;
}

void Clip::evaluate(double t, std::span<double> values, ClipScratch& scratch) const noexcept {
  const bool fits = scratch.cursors_.size() == tracks_.size();
  KINEMA_ASSERT(fits, "Clip::evaluate: the scratch was made for another clip");
  if (!fits) return;  // under a handler that returns: nothing is written
  const auto slots = layout_.slots();
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    tracks_[i].evaluate(t, values.subspan(slots[i].offset, slots[i].width), scratch.cursors_[i]);
  }
}

void Clip::evaluate(double t, std::span<double> values) const noexcept {
  const auto slots = layout_.slots();
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    tracks_[i].evaluate(t, values.subspan(slots[i].offset, slots[i].width));
  }
}

double remap_time(const TimeRemap& remap, double t, double duration) noexcept {
  const double local = remap.offset + remap.speed * (t - remap.start);
  if (remap.mode == PlaybackMode::kOnce) return local;
  if (!(duration > 0.0) || !std::isfinite(local))
    return remap.mode == PlaybackMode::kOnce ? local : 0.0;
  switch (remap.mode) {
    case PlaybackMode::kHold:
      return std::clamp(local, 0.0, duration);
    case PlaybackMode::kLoop: {
      const double x = local - duration * std::floor(local / duration);
      return x < duration ? x : 0.0;
    }
    case PlaybackMode::kPingPong: {
      const double period = 2.0 * duration;
      const double x = local - period * std::floor(local / period);
      return x <= duration ? x : period - x;
    }
    case PlaybackMode::kOnce:
      break;
  }
  return local;
}

void blend_value(TrackType type, BlendMode mode, double w, std::span<const double> layer,
                 std::span<double> lower) noexcept {
  switch (type) {
    case TrackType::kQuaternion:
      blend_rotation(mode, w, layer, lower);
      return;
    case TrackType::kNormal:
      blend_normal(mode, w, layer, lower);
      return;
    case TrackType::kTransform: {
      const Quat l = quat_of(lower.subspan(3));
      if (mode == BlendMode::kReplace) {
        for (std::size_t c = 0; c < 3; ++c) lower[c] += w * (layer[c] - lower[c]);
      } else if (mode == BlendMode::kMultiply) {
        const Vec3 t = l * Vec3(layer[0], layer[1], layer[2]);
        for (std::size_t c = 0; c < 3; ++c) lower[c] += w * t[static_cast<Eigen::Index>(c)];
      } else {
        for (std::size_t c = 0; c < 3; ++c) lower[c] += w * layer[c];
      }
      blend_rotation(mode, w, layer.subspan(3), lower.subspan(3));
      return;
    }
    default:
      break;
  }
  const std::size_t n = lower.size();
  switch (mode) {
    case BlendMode::kReplace:
      for (std::size_t c = 0; c < n; ++c) lower[c] += w * (layer[c] - lower[c]);
      return;
    case BlendMode::kAdd:
    case BlendMode::kCombine:
      for (std::size_t c = 0; c < n; ++c) lower[c] += w * layer[c];
      return;
    case BlendMode::kMultiply:
      for (std::size_t c = 0; c < n; ++c) lower[c] *= 1.0 - w + w * layer[c];
      return;
  }
}

core::Result<LayerStack> LayerStack::build(std::vector<Layer> layers) {
  LayerStack stack;
  std::vector<PropertySlot> slots;
  const auto find_slot = [&](std::string_view target) -> std::optional<std::size_t> {
    for (std::size_t i = 0; i < slots.size(); ++i) {
      if (slots[i].target == target) return i;
    }
    return std::nullopt;
  };
  // Slots first (union in order of appearance), then the bindings.
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const Layer& layer = layers[l];
    const auto where = [&](const std::string& what) {
      return core::invalid_argument(fmt::format("layer {}: {}", l, what));
    };
    if (!layer.clip) return where("has no clip");
    if (!(layer.influence >= 0.0 && layer.influence <= 1.0)) {
      return where(fmt::format("influence {} is outside [0, 1]", layer.influence));
    }
    for (auto [v, what] :
         {std::pair{layer.blend_in, "blend_in"}, std::pair{layer.blend_out, "blend_out"}}) {
      if (!(v >= 0.0) || !std::isfinite(v))
        return where(fmt::format("{} {} must be ≥ 0 seconds", what, v));
    }
    if (!(layer.length >= 0.0))
      return where(fmt::format("length {} must be ≥ 0 seconds", layer.length));
    if (!std::isfinite(layer.time.speed) || !std::isfinite(layer.time.offset) ||
        !std::isfinite(layer.time.start)) {
      return where("start, offset and speed must be finite");
    }
    for (const Track& track : layer.clip->tracks()) {
      const auto existing = find_slot(track.name());
      if (!existing) {
        slots.push_back({track.name(), track.type(), 0, track.width()});
      } else if (slots[*existing].type != track.type() || slots[*existing].width != track.width()) {
        return where(fmt::format("target '{}' is a {} of {} numbers here but a {} of {} below",
                                 track.name(), to_string(track.type()), track.width(),
                                 to_string(slots[*existing].type), slots[*existing].width));
      }
    }
  }
  std::size_t cursors = 0;
  for (const Layer& layer : layers) {
    std::vector<Binding> bindings;
    const auto tracks = layer.clip->tracks();
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      const std::string& target = tracks[i].name();
      const bool allowed =
          layer.mask.empty() ||
          std::any_of(layer.mask.begin(), layer.mask.end(), [&](const std::string& m) {
            return target == m || (target.size() > m.size() &&
                                   target.compare(0, m.size(), m) == 0 && target[m.size()] == '.');
          });
      if (allowed) bindings.push_back({i, *find_slot(target)});
      stack.max_width_ = std::max(stack.max_width_, tracks[i].width());
    }
    stack.bindings_.push_back(std::move(bindings));
    stack.cursor_base_.push_back(cursors);
    cursors += tracks.size();
  }
  stack.cursor_count_ = cursors;
  stack.layers_ = std::move(layers);
  stack.layout_ = PropertyLayout(std::move(slots));
  return stack;
}

LayerScratch make_layer_scratch(const LayerStack& stack) {
  LayerScratch s;
  s.value_.resize(stack.max_width_);
  s.cursors_.resize(stack.cursor_count_);
  return s;
}

double LayerStack::weight(std::size_t index, double t) const noexcept {
  const Layer& layer = layers_[index];
  const double from_start = t - layer.time.start;
  if (from_start < 0.0 || from_start > layer.length) return 0.0;
  double w = layer.influence;
  if (layer.blend_in > 0.0 && from_start < layer.blend_in) w *= from_start / layer.blend_in;
  const double to_end = layer.length - from_start;
  if (std::isfinite(layer.length) && layer.blend_out > 0.0 && to_end < layer.blend_out) {
    w *= to_end / layer.blend_out;
  }
  return w;
}

void LayerStack::evaluate(double t, std::span<double> values,
                          LayerScratch& scratch) const noexcept {
  const bool fits = scratch.value_.size() == max_width_ && scratch.cursors_.size() == cursor_count_;
  KINEMA_ASSERT(fits, "LayerStack::evaluate: the scratch was made for another stack");
  if (!fits) return;  // under a handler that returns: nothing is written
  layout_.write_rest(values);
  const auto slots = layout_.slots();
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const double w = weight(l, t);
    if (w <= 0.0) continue;
    const Layer& layer = layers_[l];
    const double clip_time = remap_time(layer.time, t, layer.clip->duration());
    const auto tracks = layer.clip->tracks();
    for (const Binding& b : bindings_[l]) {
      const PropertySlot& slot = slots[b.slot];
      const std::span<double> value(scratch.value_.data(), slot.width);
      tracks[b.track].evaluate(clip_time, value, scratch.cursors_[cursor_base_[l] + b.track]);
      blend_value(slot.type, layer.mode, w, value, values.subspan(slot.offset, slot.width));
    }
  }
}

std::string_view to_string(PlaybackMode mode) noexcept {
  return kPlaybackNames[static_cast<std::size_t>(mode)];
}
std::string_view to_string(BlendMode mode) noexcept {
  return kBlendNames[static_cast<std::size_t>(mode)];
}

core::Result<PlaybackMode> parse_playback_mode(std::string_view name) {
  return detail::parse_name<PlaybackMode>(name, kPlaybackNames, "playback mode");
}
core::Result<BlendMode> parse_blend_mode(std::string_view name) {
  return detail::parse_name<BlendMode>(name, kBlendNames, "blend mode");
}

}  // namespace kinema::curve
