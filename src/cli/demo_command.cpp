// `kinema demo`: the main job on bundled data. Today: a tour of the orientation chapter and the
// start of the keyframe chapter, every number computed live by the library.
#include <fmt/format.h>

#include <cmath>
#include <ostream>
#include <utility>

#include <CLI/CLI.hpp>

#include "rot_commands.hpp"

#include "kinema/cli/app.hpp"
#include "kinema/core/version.hpp"
#include "kinema/curve/clip.hpp"
#include "kinema/curve/fcurve.hpp"
#include "kinema/curve/key_reduction.hpp"
#include "kinema/curve/track.hpp"
#include "kinema/math/axis_angle.hpp"
#include "kinema/math/euler.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/rotation_average.hpp"
#include "kinema/math/rotation_matrix.hpp"
#include "kinema/math/rotation_spline.hpp"

namespace kinema::cli::detail {
namespace {

using math::Quat;
using math::Vec3;

// Rounds away the sign of values that print as zero ("-0.0000").
double tidy(double v) { return std::abs(v) < 5e-5 ? 0.0 : v; }

std::string q_str(const Quat& q) {
  const Quat c = math::canonical(q);
  return fmt::format("[{:+.4f}, ({:+.4f}, {:+.4f}, {:+.4f})]", tidy(c.w()), tidy(c.x()),
                     tidy(c.y()), tidy(c.z()));
}

// 8. Typed tracks, layering and key reduction.
void demo_clips(std::ostream& out) {
  out << "\n8. Tracks, layers, key reduction\n";
  const auto key = [](double t, std::vector<double> v, curve::Interpolation ipo) {
    curve::TrackKey k;
    k.time = t;
    k.value = std::move(v);
    k.interpolation = ipo;
    return k;
  };
  // Colour: black to white, halfway in linear light versus in sRGB values.
  curve::TrackDesc colour;
  colour.name = "lamp.color";
  colour.type = curve::TrackType::kColor;
  colour.color = {.key_encoding = curve::ColorEncoding::kSrgb,
                  .output_encoding = curve::ColorEncoding::kSrgb};
  colour.keys = {key(0, {0, 0, 0}, curve::Interpolation::kLinear),
                 key(1, {1, 1, 1}, curve::Interpolation::kLinear)};
  const auto light = curve::Track::build(colour);
  colour.color.interpolate_encoded = true;
  const auto naive = curve::Track::build(colour);
  if (light && naive) {
    double a[3], b[3];
    light->evaluate(0.5, a);
    naive->evaluate(0.5, b);
    out << fmt::format(
        "   black → white at t = 0.5: sRGB {:.3f} blending linear light, {:.3f} blending sRGB "
        "values\n",
        a[0], b[0]);
  }
  // Layers: a walk's arm swing with a wave layered on the arm only, fading in over 0.5 s.
  const auto arm = [&](double amplitude, double period) {
    curve::ClipDesc d;
    d.tracks.push_back({.name = "arm.angle",
                        .type = curve::TrackType::kScalar,
                        .extrapolation = curve::Extrapolation::kCyclic,
                        .keys = {key(0, {-amplitude}, curve::Interpolation::kBezier),
                                 key(period / 2, {amplitude}, curve::Interpolation::kBezier),
                                 key(period, {-amplitude}, curve::Interpolation::kBezier)}});
    d.tracks.push_back({.name = "hip.height",
                        .type = curve::TrackType::kScalar,
                        .keys = {key(0, {0.9}, curve::Interpolation::kLinear)}});
    return std::make_shared<const curve::Clip>(curve::Clip::build(d).value());
  };
  auto stack = curve::LayerStack::build({{.clip = arm(0.4, 1.0)},
                                         {.clip = arm(1.2, 0.4),
                                          .mode = curve::BlendMode::kReplace,
                                          .time = {.start = 1.0},
                                          .blend_in = 0.5,
                                          .mask = {"arm"}}});
  if (stack) {
    curve::LayerScratch scratch = curve::make_layer_scratch(*stack);
    std::vector<double> pose(stack->layout().size());
    out << "   t      arm angle (walk, then a wave fading in at 1 s)   hip height\n";
    for (double t : {0.1, 0.5, 1.2, 1.35, 1.5, 2.05}) {
      stack->evaluate(t, pose, scratch);
      out << fmt::format("   {:.2f}   {:8.4f} rad (wave weight {:.2f})                  {:.2f} m\n",
                         t, pose[0], stack->weight(1, t), pose[1]);
    }
  }
  // Key reduction of a dense 120 Hz curve.
  curve::ClipDesc dense;
  dense.frame_rate = 120;
  curve::TrackDesc swing{.name = "arm.angle", .type = curve::TrackType::kScalar};
  for (int i = 0; i <= 480; ++i) {
    const double t = i / 120.0;
    swing.keys.push_back(
        key(t, {0.4 * std::sin(2 * math::kPi * t) + 0.1 * std::sin(6 * math::kPi * t)},
            curve::Interpolation::kLinear));
  }
  dense.tracks.push_back(swing);
  const auto dense_clip = curve::Clip::build(dense);
  const auto reduced = dense_clip
                           ? curve::reduce_keys(*dense_clip, {.tolerance = math::radians(0.1)})
                           : core::Result<curve::ReduceResult>(dense_clip.error());
  if (reduced) {
    out << fmt::format(
        "   a 4 s arm swing sampled at 120 Hz: {} keys → {} Bézier keys within 0.1° (worst "
        "{:.4f}°)\n",
        reduced->tracks[0].keys_before, reduced->tracks[0].keys_after,
        math::degrees(reduced->tracks[0].max_error));
  }
}

// 1. Quaternions and the order of composition.
void demo_quaternions(std::ostream& out) {
  const Quat qx = math::quat_from_axis_angle({Vec3::UnitX(), math::radians(90)});
  const Quat qz = math::quat_from_axis_angle({Vec3::UnitZ(), math::radians(90)});
  const Vec3 v(1, 0, 0);
  out << "1. Quaternions (Hamilton, active rotations of column vectors)\n";
  out << fmt::format("   qx = 90° about x = {}, qz = 90° about z = {}\n", q_str(qx), q_str(qz));
  const Vec3 a = math::rotate(qz, math::rotate(qx, v));
  const Vec3 b = math::rotate(math::multiply(qz, qx), v);
  out << fmt::format(
      "   Rot_qz(Rot_qx(x)) = ({:.3f}, {:.3f}, {:.3f}) = Rot_(qz qx)(x) = ({:.3f}, {:.3f}, "
      "{:.3f})\n",
      a.x(), a.y(), a.z(), b.x(), b.y(), b.z());
  const Quat non_unit(2, 1, -1, 0.5);
  const Quat id = math::multiply(non_unit, math::inverse(non_unit));
  out << fmt::format("   q q⁻¹ for non-unit q = (2, 1, -1, 0.5): {}\n\n", q_str(id));
}

// 2–3. Euler conventions and gimbal lock.
void demo_euler(std::ostream& out) {
  const Vec3 angles(math::radians(30), math::radians(45), math::radians(60));
  out << "2. Fixed angles vs Euler angles: the same three numbers (30°, 45°, 60°)\n";
  for (const char* name : {"xyz", "XYZ", "zyx", "ZXZ"}) {
    const auto c = math::parse_euler_convention(name).value();
    out << fmt::format("   {} -> {}\n", name, q_str(math::quat_from_euler(angles, c)));
  }
  const auto xyz = math::parse_euler_convention("xyz").value();
  const auto ZYX = math::parse_euler_convention("ZYX").value();
  out << fmt::format(
      "   fixed xyz (a, b, c) equals moving ZYX (c, b, a): angle between them {:.1e} rad\n\n",
      math::angular_distance(math::quat_from_euler(angles, xyz),
                             math::quat_from_euler(Vec3(angles[2], angles[1], angles[0]), ZYX)));

  // 3. Gimbal lock.
  out << "3. Gimbal lock: with the middle angle at 90° only a1 - a3 matters (xyz)\n";
  const Quat l1 =
      math::quat_from_euler(Vec3(math::radians(50), math::kHalfPi, math::radians(20)), xyz);
  const Quat l2 =
      math::quat_from_euler(Vec3(math::radians(70), math::kHalfPi, math::radians(40)), xyz);
  const auto e = math::euler_from_quat(l1, xyz);
  out << fmt::format("   (50°, 90°, 20°) and (70°, 90°, 40°) differ by {:.1e} rad as rotations\n",
                     math::angular_distance(l1, l2));
  out << fmt::format("   extraction: ({:.1f}°, {:.1f}°, {:.1f}°), gimbal_lock = {}\n\n",
                     math::degrees(e.angles[0]), math::degrees(e.angles[1]),
                     math::degrees(e.angles[2]), e.gimbal_lock);
}

// 4–5. Interpolating matrices and Euler angles, against slerp.
void demo_interpolation(std::ostream& out) {
  out << "4. Interpolating rotation matrices element by element\n";
  const math::Mat3 r0 = math::Mat3::Identity();
  const math::Mat3 r1 =
      math::matrix_from_quat(math::quat_from_axis_angle({Vec3::UnitZ(), math::radians(120)}));
  const math::Mat3 half = 0.5 * (r0 + r1);
  out << fmt::format(
      "   halfway between 0° and 120° about z: det = {:.3f}, max |RᵀR - I| = {:.3f} (slerp: det = "
      "1)\n\n",
      half.determinant(), (half.transpose() * half - math::Mat3::Identity()).cwiseAbs().maxCoeff());

  // 5. Euler interpolation leaves the great circle; slerp does not.
  out << "5. Interpolating Euler angles vs slerp (x axis tip, 0° -> 90° about the tilted axis "
         "(1,1,1))\n";
  const Quat q0 = Quat::Identity();
  const Quat q1 = math::quat_from_axis_angle({Vec3(1, 1, 1), math::radians(90)});
  const auto c = math::parse_euler_convention("xyz").value();
  const Vec3 e0 = math::euler_from_quat(q0, c).angles;
  const Vec3 e1 = math::euler_from_quat(q1, c).angles;
  const Vec3 axis = Vec3(1, 1, 1).normalized();
  double worst_euler = 0.0, worst_slerp = 0.0;
  for (int i = 0; i <= 20; ++i) {
    const double t = i / 20.0;
    // Off-plane distance: the rotation's deviation from the one-axis motion, as an angle.
    const Quat qe = math::quat_from_euler((1 - t) * e0 + t * e1, c);
    const Quat qs = math::slerp(q0, q1, t);
    const auto off_axis = [&](const Quat& q) {
      const math::AxisAngle aa = math::axis_angle_from_quat(q);
      return aa.angle < 1e-12 ? 0.0 : std::acos(std::min(1.0, std::abs(aa.axis.dot(axis))));
    };
    worst_euler = std::max(worst_euler, off_axis(qe));
    worst_slerp = std::max(worst_slerp, off_axis(qs));
  }
  out << fmt::format(
      "   largest tilt of the rotation axis off (1,1,1): Euler {:.2f}°, slerp {:.1e}°\n\n",
      math::degrees(worst_euler), math::degrees(worst_slerp));
}

// 6. Splines and averaging.
void demo_splines(std::ostream& out) {
  const Quat qx = math::quat_from_axis_angle({Vec3::UnitX(), math::radians(90)});
  const Quat qz = math::quat_from_axis_angle({Vec3::UnitZ(), math::radians(90)});
  out << "6. Smooth curves through keys, and averaging\n";
  const std::vector<double> times{0.0, 1.0, 2.5, 3.0};
  const std::vector<Quat> keys{Quat::Identity(), qx, math::multiply(qz, qx), qz};
  auto spline = math::RotationSpline::build(times, keys);
  if (spline) {
    out << fmt::format(
        "   C² rotation spline through 4 keys: key error {:.1e} rad, q(1.75 s) = {}\n",
        spline->key_error(), q_str(spline->evaluate(1.75)));
  }
  const std::vector<Quat> noisy{math::quat_from_rotvec(Vec3(0.01, 0, 0)),
                                math::quat_from_rotvec(Vec3(-0.01, 0.02, 0)),
                                math::quat_from_rotvec(Vec3(0, -0.02, 0.01))};
  auto mean = math::average_rotations(noisy);
  if (mean)
    out << fmt::format("   Markley average of three noisy identities: {}\n", q_str(mean.value()));
}

// 7. Keyframes: a bouncing value with Blender's handles.
void demo_keyframes(std::ostream& out) {
  out << "\n7. Keyframes: a value keyed at 0, 1, 0 (s = 0, 0.5, 1), as Blender interpolates it\n";
  curve::FCurveDesc desc;
  for (const auto& [key_time, key_value] :
       {std::pair{0.0, 0.0}, std::pair{0.5, 1.0}, std::pair{1.0, 0.0}}) {
    curve::Key key;
    key.time = key_time;
    key.value = key_value;
    desc.keys.push_back(key);
  }
  const auto bezier = curve::FCurve::build(desc);
  for (curve::Key& key : desc.keys) {
    key.interpolation = curve::Interpolation::kBounce;
    key.easing = curve::EasingMode::kOut;
  }
  const auto bounce = curve::FCurve::build(desc);
  if (bezier && bounce) {
    out << "   t      auto-clamped Bézier   bounce (ease out)\n";
    for (double t : {0.1, 0.25, 0.4, 0.6, 0.75, 0.9}) {
      out << fmt::format("   {:.2f}   {:19.4f}   {:17.4f}\n", t, bezier->evaluate(t),
                         bounce->evaluate(t));
    }
  }
}

int run_demo(std::ostream& out) {
  out << fmt::format("kinema {} — tour of the orientation and keyframe chapters\n\n",
                     kVersionString);
  demo_quaternions(out);
  demo_euler(out);
  demo_interpolation(out);
  demo_splines(out);
  demo_keyframes(out);
  demo_clips(out);
  out << "\nTry: echo '30 45 60' | kinema rot convert --from euler:xyz --to quat --degrees\n";
  out << "     kinema anim sample examples/clips/bouncing_ball.json --rate 4\n";
  return kExitOk;
}

}  // namespace

void add_demo_command(CLI::App& app, const CommandContext& context, std::function<int()>& action) {
  CLI::App* demo =
      app.add_subcommand("demo", "Run the tour on bundled data (what scripts/demo.sh runs)");
  demo->callback([context, &action] { action = [context] { return run_demo(context.out); }; });
}

}  // namespace kinema::cli::detail
