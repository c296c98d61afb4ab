#include "kinema/math/rotation_average.hpp"

#include <fmt/format.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "kinema/math/quaternion.hpp"

namespace kinema::math {

core::Result<Quat> average_rotations(std::span<const Quat> rotations,
                                     std::span<const double> weights) {
  if (rotations.empty()) {
    return core::invalid_argument("cannot average zero rotations");
  }
  if (!weights.empty() && weights.size() != rotations.size()) {
    return core::invalid_argument(
        fmt::format("{} weights for {} rotations", weights.size(), rotations.size()));
  }
  Mat4 m = Mat4::Zero();
  double total = 0.0;
  for (std::size_t i = 0; i < rotations.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!(w >= 0.0) || !std::isfinite(w)) {
      return core::invalid_argument(
          fmt::format("weight {} is {}; weights must be finite and >= 0", i, w));
    }
    const double n = rotations[i].coeffs().norm();
    if (!(n > 0.0) || !std::isfinite(n)) {
      return core::invalid_argument(
          fmt::format("rotation {} is not a valid quaternion (norm {})", i, n));
    }
    const Vec4 q = rotations[i].coeffs() / n;
    m.noalias() += w * q * q.transpose();
    total += w;
  }
  if (!(total > 0.0)) {
    return core::invalid_argument("all weights are zero");
  }
  const Eigen::SelfAdjointEigenSolver<Mat4> solver(m);
  const Vec4 v = solver.eigenvectors().col(3);  // eigenvalues ascend
  return canonical(Quat(v.normalized()));
}

}  // namespace kinema::math
