// Clips, time remapping and layering.
#include "kinema/curve/clip.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "kinema_test/allocations.hpp"
#include "kinema_test/matchers.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/math/interpolation.hpp"

KINEMA_TEST_COUNT_MALLOC()

namespace kinema::curve {
namespace {

using math::Quat;
using math::Vec3;

TrackDesc linear_track(std::string name, TrackType type,
                       std::vector<std::pair<double, std::vector<double>>> keys) {
  TrackDesc d;
  d.name = std::move(name);
  d.type = type;
  for (auto& [t, v] : keys) {
    TrackKey k;
    k.time = t;
    k.value = v;
    k.interpolation = Interpolation::kLinear;
    d.keys.push_back(k);
  }
  return d;
}

std::vector<double> quat_values(const Quat& q) { return {q.w(), q.x(), q.y(), q.z()}; }

std::shared_ptr<const Clip> make_clip(std::vector<TrackDesc> tracks, double duration = 0.0) {
  ClipDesc d;
  d.tracks = std::move(tracks);
  d.duration = duration;
  auto clip = Clip::build(d);
  EXPECT_TRUE(clip) << (clip ? "" : clip.error().to_string());
  return std::make_shared<const Clip>(std::move(clip).value());
}

TEST(Clip, EvaluatesEveryTrackIntoItsSlot) {
  const auto clip = make_clip(
      {linear_track("camera.focal_length", TrackType::kScalar, {{0, {0.035}}, {2, {0.050}}}),
       linear_track(
           "LeftArm.rotation", TrackType::kQuaternion,
           {{0, {1, 0, 0, 0}}, {4, quat_values(Quat(Eigen::AngleAxisd(1.0, Vec3::UnitZ())))}})});
  EXPECT_DOUBLE_EQ(clip->duration(), 4.0);
  ASSERT_EQ(clip->layout().size(), 5u);
  const PropertySlot* arm = clip->layout().find("LeftArm.rotation");
  ASSERT_NE(arm, nullptr);
  EXPECT_EQ(arm->offset, 1u);
  EXPECT_EQ(clip->layout().find("LeftArm"), nullptr);
  std::vector<double> v(clip->layout().size());
  ClipScratch scratch = make_clip_scratch(*clip);
  clip->evaluate(1.0, v, scratch);
  EXPECT_NEAR(v[0], 0.0425, 1e-15);
  EXPECT_ROTATION_NEAR(Quat(v[1], v[2], v[3], v[4]), Quat(Eigen::AngleAxisd(0.25, Vec3::UnitZ())),
                       1e-14);
}

TEST(Clip, RejectsDuplicateTargetsAndBadTiming) {
  ClipDesc d;
  d.name = "walk";
  d.tracks = {linear_track("x", TrackType::kScalar, {{0, {0}}}),
              linear_track("x", TrackType::kScalar, {{0, {1}}})};
  auto c = Clip::build(d);
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().message, "clip 'walk': tracks 0 and 1 both drive 'x'");
  d.tracks.pop_back();
  d.frame_rate = 0;
  EXPECT_FALSE(Clip::build(d));
  d.frame_rate = 30;
  d.duration = -1;
  EXPECT_FALSE(Clip::build(d));
  d.duration = 0;
  d.tracks[0].name.clear();
  EXPECT_FALSE(Clip::build(d));
}

TEST(TimeRemap, ModesMapPlayingTimeToClipTime) {
  const double d = 2.0;
  EXPECT_DOUBLE_EQ(remap_time({.start = 1.0, .offset = 0.5, .speed = 2.0}, 2.0, d),
                   2.5);  // once: no wrap
  EXPECT_DOUBLE_EQ(remap_time({.mode = PlaybackMode::kHold}, 5.0, d), 2.0);
  EXPECT_DOUBLE_EQ(remap_time({.mode = PlaybackMode::kHold}, -1.0, d), 0.0);
  EXPECT_DOUBLE_EQ(remap_time({.mode = PlaybackMode::kLoop}, 5.5, d), 1.5);
  EXPECT_DOUBLE_EQ(remap_time({.mode = PlaybackMode::kLoop}, -0.5, d), 1.5);
  EXPECT_DOUBLE_EQ(remap_time({.mode = PlaybackMode::kPingPong}, 2.5, d), 1.5);
  EXPECT_DOUBLE_EQ(remap_time({.mode = PlaybackMode::kPingPong}, 4.25, d), 0.25);
  EXPECT_DOUBLE_EQ(remap_time({.speed = -1.0, .mode = PlaybackMode::kLoop}, 0.5, d),
                   1.5);  // backwards
  EXPECT_DOUBLE_EQ(remap_time({.mode = PlaybackMode::kLoop}, 3.0, 0.0), 0.0);
}

TEST(LayerStack, BlendModesFollowBlendersFormulas) {
  const auto base = make_clip({linear_track("x", TrackType::kScalar, {{0, {2}}})});
  const auto top = make_clip({linear_track("x", TrackType::kScalar, {{0, {6}}})});
  const std::vector<std::pair<BlendMode, double>> expected{
      {BlendMode::kReplace, 2 + 0.25 * (6 - 2)},
      {BlendMode::kAdd, 2 + 0.25 * 6},
      {BlendMode::kMultiply, 2 * (0.75 + 0.25 * 6)},
      {BlendMode::kCombine, 2 + 0.25 * 6}};
  for (auto [mode, value] : expected) {
    const auto stack =
        LayerStack::build({{.clip = base}, {.clip = top, .mode = mode, .influence = 0.25}}).value();
    LayerScratch scratch = make_layer_scratch(stack);
    double v = 0;
    stack.evaluate(0.0, {&v, 1}, scratch);
    EXPECT_DOUBLE_EQ(v, value) << to_string(mode);
  }
}

TEST(LayerStack, RotationsSlerpOnReplaceAndComposeOnCombine) {
  const Quat a(Eigen::AngleAxisd(0.8, Vec3::UnitX()));
  const Quat b(Eigen::AngleAxisd(1.2, Vec3::UnitY()));
  const auto lower =
      make_clip({linear_track("arm.rotation", TrackType::kQuaternion, {{0, quat_values(a)}})});
  const auto upper =
      make_clip({linear_track("arm.rotation", TrackType::kQuaternion, {{0, quat_values(b)}})});
  for (BlendMode mode : {BlendMode::kReplace, BlendMode::kCombine}) {
    const auto stack =
        LayerStack::build({{.clip = lower}, {.clip = upper, .mode = mode, .influence = 0.4}})
            .value();
    LayerScratch scratch = make_layer_scratch(stack);
    double q[4];
    stack.evaluate(0.0, q, scratch);
    const Quat expected = mode == BlendMode::kReplace
                              ? math::slerp(a, b, 0.4)
                              : a * Quat(Eigen::AngleAxisd(0.48, Vec3::UnitY()));
    EXPECT_ROTATION_NEAR(Quat(q[0], q[1], q[2], q[3]), expected, 1e-14);
  }
}

TEST(LayerStack, FadesMasksAndTimeRemapping) {
  const auto walk = make_clip({linear_track("hip.x", TrackType::kScalar, {{0, {0}}, {1, {1}}}),
                               linear_track("arm.y", TrackType::kScalar, {{0, {5}}, {1, {5}}})});
  const auto wave =
      make_clip({linear_track("arm.y", TrackType::kScalar, {{0, {10}}, {1, {10}}}),
                 linear_track("hip.x", TrackType::kScalar, {{0, {-100}}, {1, {-100}}})});
  Layer base{.clip = walk, .time = {.mode = PlaybackMode::kLoop}};
  Layer top{.clip = wave,
            .time = {.start = 2.0},
            .length = 4.0,
            .blend_in = 1.0,
            .blend_out = 2.0,
            .mask = {"arm"}};
  const auto stack = LayerStack::build({base, top}).value();
  LayerScratch scratch = make_layer_scratch(stack);
  const auto at = [&](double t) {
    std::vector<double> v(stack.layout().size());
    stack.evaluate(t, v, scratch);
    return v;
  };
  EXPECT_EQ(stack.layout().slots()[0].target, "hip.x");
  EXPECT_NEAR(at(2.25)[0], 0.25, 1e-15);  // looped walk; the mask keeps the wave off the hip
  EXPECT_NEAR(at(1.0)[1], 5.0, 1e-15);    // before the top layer starts
  EXPECT_NEAR(at(2.5)[1], 5.0 + 0.5 * 5.0, 1e-12);  // halfway through the blend in
  EXPECT_NEAR(at(3.5)[1], 10.0, 1e-12);
  EXPECT_NEAR(at(5.0)[1], 5.0 + 0.5 * 5.0, 1e-12);  // halfway through the blend out
  EXPECT_NEAR(at(6.5)[1], 5.0, 1e-12);              // after its end
  EXPECT_DOUBLE_EQ(stack.weight(1, 4.0), 1.0);
}

TEST(LayerStack, RejectsConflictsAndBadLayers) {
  const auto scalar = make_clip({linear_track("x", TrackType::kScalar, {{0, {0}}})});
  const auto vector = make_clip({linear_track("x", TrackType::kVec3, {{0, {0, 0, 0}}})});
  auto s = LayerStack::build({{.clip = scalar}, {.clip = vector}});
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("target 'x'"), std::string::npos);
  EXPECT_FALSE(LayerStack::build({{.clip = scalar, .influence = 1.5}}));
  EXPECT_FALSE(LayerStack::build({{.clip = nullptr}}));
  EXPECT_FALSE(LayerStack::build({{.clip = scalar, .blend_in = -1}}));
}

TEST(LayerStack, UntouchedTargetsKeepRestValues) {
  const auto rot =
      make_clip({linear_track("a.rotation", TrackType::kQuaternion, {{0, {0, 1, 0, 0}}}),
                 linear_track("a.normal", TrackType::kNormal, {{0, {1, 0, 0}}})});
  const auto stack = LayerStack::build({{.clip = rot, .influence = 0.0}}).value();
  LayerScratch scratch = make_layer_scratch(stack);
  std::vector<double> v(stack.layout().size());
  stack.evaluate(0.0, v, scratch);
  EXPECT_EQ(v, (std::vector<double>{1, 0, 0, 0, 0, 0, 1}));
}

// The scratches of make_clip_scratch and make_layer_scratch: the same values as the searches
// without one, no allocation while sampling, and a scratch of another model refused.
TEST(Scratch, ClipAndLayerScratchesSampleWithoutAllocatingAndRefuseAnotherModel) {
  const auto walk = make_clip(
      {linear_track("hip.x", TrackType::kScalar, {{0, {0}}, {1, {1}}, {2, {0}}, {3, {2}}}),
       linear_track("arm.rotation", TrackType::kQuaternion,
                    {{0, {1, 0, 0, 0}},
                     {1.5, quat_values(Quat(Eigen::AngleAxisd(1.0, Vec3::UnitZ())))},
                     {3, {1, 0, 0, 0}}})});
  const auto stack = LayerStack::build({{.clip = walk, .time = {.mode = PlaybackMode::kLoop}},
                                        {.clip = walk, .mode = BlendMode::kAdd, .influence = 0.5}})
                         .value();
  ClipScratch clip_scratch = make_clip_scratch(*walk);
  LayerScratch layer_scratch = make_layer_scratch(stack);
  std::vector<double> with(walk->layout().size()), without(walk->layout().size());
  std::vector<double> blended(stack.layout().size());
  std::size_t mallocs = 0;
  for (int frame = 0; frame < 200; ++frame) {
    const double t = frame / 60.0;
    mallocs += kinema::test::count_mallocs([&] {
      walk->evaluate(t, with, clip_scratch);
      stack.evaluate(t, blended, layer_scratch);
    });
    walk->evaluate(t, without);
    EXPECT_EQ(with, without) << t;
  }
  EXPECT_EQ(mallocs, 0u);

  // A scratch of another model trips the contract (here a recording handler: nothing written).
  const auto other = make_clip({linear_track("x", TrackType::kScalar, {{0, {0}}})});
  const auto other_stack = LayerStack::build({{.clip = other}}).value();
  ClipScratch wrong_clip = make_clip_scratch(*other);
  LayerScratch wrong_stack = make_layer_scratch(other_stack);
  static int assertions = 0;
  assertions = 0;
  const auto previous = core::set_assertion_handler(
      [](const core::AssertionSite&, std::string_view) { ++assertions; });
  std::fill(with.begin(), with.end(), -7.0);
  walk->evaluate(0.5, with, wrong_clip);
  stack.evaluate(0.5, blended, wrong_stack);
  core::set_assertion_handler(previous);
  EXPECT_EQ(assertions, 2);
  EXPECT_EQ(with, std::vector<double>(with.size(), -7.0));
}

TEST(BlendValue, NormalsStayUnitAndTransformsCompose) {
  double n[3] = {1, 0, 0};
  const double s[3] = {0, 1, 0};
  blend_value(TrackType::kNormal, BlendMode::kReplace, 0.5, s, n);
  EXPECT_VECTOR_NEAR(Vec3(n[0], n[1], n[2]), Vec3(1, 1, 0).normalized(), 1e-14);
  const Quat r(Eigen::AngleAxisd(math::kHalfPi, Vec3::UnitZ()));
  double lower[7] = {1, 0, 0, r.w(), r.x(), r.y(), r.z()};
  const double layer[7] = {1, 0, 0, 1, 0, 0, 0};
  blend_value(TrackType::kTransform, BlendMode::kMultiply, 1.0, layer, lower);
  EXPECT_NEAR(lower[0], 1.0, 1e-15);
  EXPECT_NEAR(lower[1], 1.0, 1e-15);  // the strip's x step turned by the lower rotation
}

TEST(Clip, EnumNamesRoundTrip) {
  for (PlaybackMode m :
       {PlaybackMode::kOnce, PlaybackMode::kHold, PlaybackMode::kLoop, PlaybackMode::kPingPong}) {
    EXPECT_EQ(parse_playback_mode(to_string(m)).value(), m);
  }
  for (BlendMode m :
       {BlendMode::kReplace, BlendMode::kAdd, BlendMode::kMultiply, BlendMode::kCombine}) {
    EXPECT_EQ(parse_blend_mode(to_string(m)).value(), m);
  }
  EXPECT_FALSE(parse_blend_mode("overlay"));
}

}  // namespace
}  // namespace kinema::curve
