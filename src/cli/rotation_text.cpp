#include "kinema/cli/rotation_text.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/rotation_matrix.hpp"

namespace kinema::cli {
namespace {

using core::ErrorCode;
using core::make_error;

constexpr std::size_t kMaxNumbers = 9;

bool is_space(char c) noexcept {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

// Splits the line into at most kMaxNumbers finite doubles.
core::Result<std::size_t> parse_numbers(std::string_view line, std::array<double, kMaxNumbers>& out,
                                        std::size_t expected) {
  std::size_t count = 0;
  std::size_t i = 0;
  while (true) {
    while (i < line.size() && is_space(line[i])) ++i;
    if (i >= line.size()) break;
    std::size_t j = i;
    while (j < line.size() && !is_space(line[j])) ++j;
    const std::string_view token = line.substr(i, j - i);
    if (count >= expected) {
      return make_error(
          ErrorCode::kParse,
          fmt::format("expected {} numbers, found more (column {})", expected, i + 1));
    }
    const char* first = token.data();
    const char* last = token.data() + token.size();
    if (*first == '+') ++first;  // from_chars rejects a leading '+', people write it
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec == std::errc::result_out_of_range) {
      return make_error(ErrorCode::kParse, fmt::format("number {} '{}' is out of the range of a "
                                                       "double (column {})",
                                                       count + 1, token, i + 1));
    }
    if (ec != std::errc() || ptr != last || first == last) {
      return make_error(ErrorCode::kParse, fmt::format("field {} '{}' is not a number (column {})",
                                                       count + 1, token, i + 1));
    }
    if (!std::isfinite(value)) {
      return make_error(ErrorCode::kParse, fmt::format("field {} '{}' is not a finite number "
                                                       "(column {})",
                                                       count + 1, token, i + 1));
    }
    out[count++] = value;
    i = j;
  }
  if (count != expected) {
    return make_error(ErrorCode::kParse,
                      fmt::format("expected {} numbers, found {}", expected, count));
  }
  return count;
}

}  // namespace

std::size_t RotationFormat::count() const noexcept {
  switch (kind) {
    case RotationKind::kQuat:
      return 4;
    case RotationKind::kMatrix:
      return 9;
    case RotationKind::kAxisAngle:
      return 4;
    case RotationKind::kRotvec:
      return 3;
    case RotationKind::kEuler:
      return 3;
  }
  return 0;
}

core::Result<RotationFormat> parse_rotation_format(std::string_view name) {
  RotationFormat f;
  if (name == "quat") {
    f.kind = RotationKind::kQuat;
  } else if (name == "matrix") {
    f.kind = RotationKind::kMatrix;
  } else if (name == "axis-angle") {
    f.kind = RotationKind::kAxisAngle;
  } else if (name == "rotvec") {
    f.kind = RotationKind::kRotvec;
  } else if (name.starts_with("euler:")) {
    auto convention = math::parse_euler_convention(name.substr(6));
    if (!convention) return convention.error();
    f.kind = RotationKind::kEuler;
    f.euler = convention.value();
  } else {
    return make_error(ErrorCode::kParse,
                      fmt::format("unknown rotation format '{}'; use quat, matrix, axis-angle, "
                                  "rotvec or euler:SEQ (e.g. euler:zyx, euler:ZXZ)",
                                  name));
  }
  return f;
}

core::Result<math::Quat> parse_rotation(std::string_view line, const RotationFormat& format,
                                        bool degrees) {
  std::array<double, kMaxNumbers> v{};
  auto parsed = parse_numbers(line, v, format.count());
  if (!parsed) return parsed.error();
  const double angle_unit = degrees ? math::radians(1.0) : 1.0;
  switch (format.kind) {
    case RotationKind::kQuat: {
      const math::Quat q(v[0], v[1], v[2], v[3]);
      const double n = q.coeffs().stableNorm();
      if (!(n > 0.0) || !std::isfinite(n)) {
        return make_error(ErrorCode::kInvalidArgument, "the quaternion is zero and is no rotation");
      }
      return math::Quat(q.coeffs() / n);
    }
    case RotationKind::kMatrix: {
      math::Mat3 m;
      m << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
      const double err = (m.transpose() * m - math::Mat3::Identity()).cwiseAbs().maxCoeff();
      const double det = m.determinant();
      if (!(err <= 1e-6) || !(det > 0.0)) {
        return make_error(ErrorCode::kInvalidArgument,
                          fmt::format("the 9 numbers are not a rotation matrix (max |RᵀR − I| = "
                                      "{:.3g}, det = {:.6g})",
                                      err, det));
      }
      return math::quat_from_matrix(math::orthonormalize(m));
    }
    case RotationKind::kAxisAngle: {
      const math::Vec3 axis(v[0], v[1], v[2]);
      const double n = axis.norm();
      if (!(n > 0.0) || !std::isfinite(n)) {
        if (v[3] == 0.0) return math::Quat::Identity();
        return make_error(ErrorCode::kInvalidArgument, "the rotation axis is the zero vector");
      }
      return math::quat_from_axis_angle({axis / n, v[3] * angle_unit});
    }
    case RotationKind::kRotvec: {
      const math::Vec3 r = math::Vec3(v[0], v[1], v[2]) * angle_unit;
      if (!std::isfinite(r.norm())) {
        return make_error(ErrorCode::kInvalidArgument, "the rotation vector overflows");
      }
      return math::quat_from_rotvec(r);
    }
    case RotationKind::kEuler: {
      return math::quat_from_euler(math::Vec3(v[0], v[1], v[2]) * angle_unit, format.euler);
    }
  }
  return make_error(ErrorCode::kInvalidArgument, "unknown rotation format");
}

std::string format_numbers(std::span<const double> values) {
  std::string out;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out.push_back(' ');
    const double v = values[i] == 0.0 ? 0.0 : values[i];  // print -0 as 0
    fmt::format_to(std::back_inserter(out), "{:.17g}", v);
  }
  return out;
}

std::string format_rotation(const math::Quat& q_in, const RotationFormat& format, bool degrees) {
  const math::Quat q = math::canonical(q_in.normalized());
  const double to_unit = degrees ? math::degrees(1.0) : 1.0;
  switch (format.kind) {
    case RotationKind::kQuat: {
      const std::array<double, 4> v{q.w(), q.x(), q.y(), q.z()};
      return format_numbers(v);
    }
    case RotationKind::kMatrix: {
      const math::Mat3 m = math::matrix_from_quat(q);
      const std::array<double, 9> v{m(0, 0), m(0, 1), m(0, 2), m(1, 0), m(1, 1),
                                    m(1, 2), m(2, 0), m(2, 1), m(2, 2)};
      return format_numbers(v);
    }
    case RotationKind::kAxisAngle: {
      const math::AxisAngle aa = math::axis_angle_from_quat(q);
      const std::array<double, 4> v{aa.axis.x(), aa.axis.y(), aa.axis.z(), aa.angle * to_unit};
      return format_numbers(v);
    }
    case RotationKind::kRotvec: {
      const math::Vec3 r = math::rotvec_from_quat(q) * to_unit;
      const std::array<double, 3> v{r.x(), r.y(), r.z()};
      return format_numbers(v);
    }
    case RotationKind::kEuler: {
      const math::Vec3 a = math::euler_from_quat(q, format.euler).angles * to_unit;
      const std::array<double, 3> v{a.x(), a.y(), a.z()};
      return format_numbers(v);
    }
  }
  return {};
}

}  // namespace kinema::cli
