// Baking and key reduction, on synthetic curves and on CMU motion capture channels.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>

#include "kinema_test/matchers.hpp"
#include "kinema_test/reduced.hpp"
#include "kinema_test/shared_data.hpp"

#include "kinema/curve/bake.hpp"
#include "kinema/curve/key_reduction.hpp"
#include "kinema/math/types.hpp"

namespace kinema::curve {
namespace {

using math::Quat;
using math::Vec3;

TrackDesc dense(std::string name, TrackType type, double rate, std::size_t frames,
                const std::function<std::vector<double>(double)>& f) {
  TrackDesc d;
  d.name = std::move(name);
  d.type = type;
  for (std::size_t i = 0; i < frames; ++i) {
    TrackKey k;
    k.time = static_cast<double>(i) / rate;
    k.value = f(k.time);
    k.interpolation = Interpolation::kLinear;
    d.keys.push_back(k);
  }
  return d;
}

// The largest distance between two clips' values (per track: Euclidean, or angle for
// rotations), at the given times.
std::vector<double> worst_errors(const Clip& a, const Clip& b, const std::vector<double>& times) {
  std::vector<double> worst(a.tracks().size(), 0.0);
  for (std::size_t i = 0; i < a.tracks().size(); ++i) {
    const Track& ta = a.tracks()[i];
    const Track& tb = b.tracks()[i];
    std::vector<double> va(ta.width()), vb(tb.width());
    for (double t : times) {
      ta.evaluate(t, va);
      tb.evaluate(t, vb);
      double e = 0.0;
      if (ta.type() == TrackType::kQuaternion) {
        e = Quat(va[0], va[1], va[2], va[3]).angularDistance(Quat(vb[0], vb[1], vb[2], vb[3]));
      } else {
        for (std::size_t c = 0; c < va.size(); ++c) e += (va[c] - vb[c]) * (va[c] - vb[c]);
        e = std::sqrt(e);
      }
      worst[i] = std::max(worst[i], e);
    }
  }
  return worst;
}

TEST(Bake, TimesCoverTheRangeOnTheGrid) {
  const auto t = bake_times({.rate = 4.0, .from = 0.0, .to = 1.1}, 0.0, 30.0).value();
  EXPECT_EQ(t, (std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0, 1.1}));
  EXPECT_EQ(bake_times({.rate = 10.0, .from = 0.0, .to = 1.0}, 0.0, 30.0).value().size(), 11u);
  EXPECT_FALSE(bake_times({.rate = -1.0}, 1.0, 30.0));
  EXPECT_FALSE(bake_times({.from = 2.0, .to = 1.0}, 1.0, 30.0));
  EXPECT_FALSE(bake_times({.rate = 1e9, .from = 0.0, .to = 1.0}, 1.0, 30.0));
}

TEST(Bake, ClipsAndStacksKeepTheirValuesOnFrames) {
  ClipDesc d;
  d.frame_rate = 24.0;
  TrackDesc bounce;
  bounce.name = "ball.z";
  for (auto [t, v, ipo] :
       {std::tuple{0.0, 2.0, Interpolation::kBounce}, std::tuple{1.0, 0.0, Interpolation::kBezier},
        std::tuple{2.0, 1.0, Interpolation::kBezier}}) {
    TrackKey k;
    k.time = t, k.value = {v}, k.interpolation = ipo;
    bounce.keys.push_back(k);
  }
  d.tracks.push_back(bounce);
  d.tracks.push_back(dense("ball.rotation", TrackType::kQuaternion, 2.0, 5, [](double t) {
    const Quat q(Eigen::AngleAxisd(t, Vec3(1, 2, 3).normalized()));
    return std::vector<double>{q.w(), q.x(), q.y(), q.z()};
  }));
  const auto clip = std::make_shared<const Clip>(Clip::build(d).value());
  const Clip baked = bake(*clip).value();
  EXPECT_EQ(baked.tracks()[0].times().size(), 49u);
  for (double t : baked.tracks()[0].times()) {
    double a[4], b[4];
    clip->tracks()[0].evaluate(t, a);
    baked.tracks()[0].evaluate(t, b);
    EXPECT_DOUBLE_EQ(a[0], b[0]);
    clip->tracks()[1].evaluate(t, a);
    baked.tracks()[1].evaluate(t, b);
    EXPECT_ROTATION_NEAR(Quat(a[0], a[1], a[2], a[3]), Quat(b[0], b[1], b[2], b[3]), 1e-15);
  }
  const auto stack =
      LayerStack::build({{.clip = clip}, {.clip = clip, .mode = BlendMode::kAdd, .influence = 0.5}})
          .value();
  const Clip flat = bake(stack, {.rate = 10.0}).value();
  LayerScratch scratch = make_layer_scratch(stack);
  for (double t : flat.tracks()[0].times()) {
    std::vector<double> expected(stack.layout().size()), got(stack.layout().size());
    stack.evaluate(t, expected, scratch);
    flat.evaluate(t, got);
    for (std::size_t c = 0; c < got.size(); ++c) EXPECT_NEAR(got[c], expected[c], 1e-15);
  }
}

TEST(KeyReduction, SmoothDenseCurvesShrinkWithinTolerance) {
  ClipDesc d;
  d.frame_rate = 120.0;
  d.tracks.push_back(dense("arm.x", TrackType::kScalar, 120.0, 600, [](double t) {
    return std::vector<double>{std::sin(2.0 * t) + 0.3 * std::cos(5.0 * t)};
  }));
  d.tracks.push_back(dense("arm.position", TrackType::kVec3, 120.0, 600, [](double t) {
    return std::vector<double>{t, std::sin(t), 0.2 * t * t};
  }));
  d.tracks.push_back(dense("arm.rotation", TrackType::kQuaternion, 120.0, 600, [](double t) {
    const Quat q = Quat(Eigen::AngleAxisd(std::sin(t), Vec3::UnitZ())) *
                   Quat(Eigen::AngleAxisd(0.5 * t, Vec3::UnitX()));
    return std::vector<double>{q.w(), q.x(), q.y(), q.z()};
  }));
  const Clip clip = Clip::build(d).value();
  const double tolerance = 1e-4;
  const auto result = reduce_keys(clip, {.tolerance = tolerance}).value();
  // Checked independently: both clips at every original frame and half-way between frames is
  // not required (the originals are linear between frames); the frames are the dense samples.
  const auto errors = worst_errors(
      clip, result.clip,
      std::vector<double>(clip.tracks()[0].times().begin(), clip.tracks()[0].times().end()));
  for (std::size_t i = 0; i < errors.size(); ++i) {
    EXPECT_LE(errors[i], tolerance) << clip.tracks()[i].name();
    EXPECT_NEAR(result.tracks[i].max_error, errors[i], 1e-12);
    EXPECT_LT(result.tracks[i].keys_after, 60u) << clip.tracks()[i].name();
  }
  EXPECT_GT(result.ratio(), 10.0);
  EXPECT_FALSE(reduce_keys(clip, {.tolerance = 0.0}));
}

TEST(KeyReduction, StraightLinesNeedTwoKeys) {
  ClipDesc d;
  d.tracks.push_back(dense("x", TrackType::kVec2, 30.0, 90, [](double t) {
    return std::vector<double>{3 * t, -t};
  }));
  const auto result = reduce_keys(Clip::build(d).value(), {.tolerance = 1e-9}).value();
  EXPECT_EQ(result.tracks[0].keys_after, 2u);
}

// The MOTION section of a BVH file: frame time and the rows of channel values (a few lines of
// test code, not a BVH reader — the skeleton issue brings that).
struct Motion {
  double frame_time = 0.0;
  std::vector<std::vector<double>> frames;
};

Motion read_motion(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  Motion m;
  while (std::getline(in, line) && line.rfind("MOTION", 0) != 0) {
  }
  std::getline(in, line);  // Frames:
  std::getline(in, line);  // Frame Time:
  m.frame_time = std::stod(line.substr(line.find(':') + 1));
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::vector<double> v;
    double x;
    while (row >> x) v.push_back(x);
    if (!v.empty()) m.frames.push_back(std::move(v));
  }
  return m;
}

TEST(KeyReduction, CmuChannelsStayWithinTolerance) {
  KINEMA_REQUIRE_SHARED_DATA(data);
  const Motion motion = read_motion(data / "bvh/cmu_bvh11/131_01.bvh");
  ASSERT_EQ(motion.frames.size(), 994u);
  const double rate = 1.0 / motion.frame_time;
  ClipDesc d;
  d.frame_rate = rate;
  const std::size_t channels = motion.frames[0].size();
  ASSERT_EQ(channels, 96u);  // 31 joints: 6 root channels + 30 × 3
  const auto column = [&](std::size_t c, double scale) {
    return [&, c, scale](double t) {
      return std::vector<double>{scale *
                                 motion.frames[static_cast<std::size_t>(std::lround(t * rate))][c]};
    };
  };
  // Root position (CMU units) and every rotation channel (degrees → radians) as scalar curves
  // (every fourth under the sanitizers: the same claims on a quarter of the channels).
  const std::size_t stride = kinema::test::test_size<std::size_t>(1, 4);
  for (std::size_t c = 0; c < channels; c += stride) {
    d.tracks.push_back(dense("channel" + std::to_string(c), TrackType::kScalar, rate,
                             motion.frames.size(), column(c, c < 3 ? 1.0 : math::radians(1.0))));
  }
  // Joint rotations as quaternions (CHANNELS Zrotation Yrotation Xrotation: R = Rz Ry Rx).
  for (std::size_t joint = 1; joint < 32; joint += 5) {
    const std::size_t c = 3 + 3 * (joint - 1);
    d.tracks.push_back(dense("joint" + std::to_string(joint) + ".rotation", TrackType::kQuaternion,
                             rate, motion.frames.size(), [&, c](double t) {
                               const auto& f =
                                   motion.frames[static_cast<std::size_t>(std::lround(t * rate))];
                               const Quat q =
                                   Quat(Eigen::AngleAxisd(math::radians(f[c]), Vec3::UnitZ())) *
                                   Quat(Eigen::AngleAxisd(math::radians(f[c + 1]), Vec3::UnitY())) *
                                   Quat(Eigen::AngleAxisd(math::radians(f[c + 2]), Vec3::UnitX()));
                               return std::vector<double>{q.w(), q.x(), q.y(), q.z()};
                             }));
  }
  const Clip clip = Clip::build(d).value();
  const double tolerance = math::radians(0.1);  // 0.1° (and 0.1 CMU units for the root position)
  const auto result = reduce_keys(clip, {.tolerance = tolerance}).value();
  const std::vector<double> frames(clip.tracks()[0].times().begin(),
                                   clip.tracks()[0].times().end());
  const auto errors = worst_errors(clip, result.clip, frames);
  for (std::size_t i = 0; i < errors.size(); ++i)
    EXPECT_LE(errors[i], tolerance * (1 + 1e-9)) << clip.tracks()[i].name();
  const double ratio = result.ratio();
  std::cout << "CMU 131_01: " << clip.tracks().size() << " curves, reduction ratio " << ratio
            << " at 0.1°\n";
  EXPECT_GT(ratio, 4.0);
}

}  // namespace
}  // namespace kinema::curve
