#include "kinema/mocap/camera/camera.hpp"

#include <fmt/format.h>

#include <cmath>

#include "kinema/math/axis_angle.hpp"

namespace kinema::mocap {
namespace {

using math::Vec2;
using math::Vec3;

bool finite(double v) noexcept { return std::isfinite(v); }

// A refusal of `camera`, named in the message.
core::Error invalid(const Camera& camera, const std::string& what) {
  return core::invalid_argument(
      fmt::format("camera '{}': {}", camera.name.empty() ? "<unnamed>" : camera.name, what));
}

Vec2 distort_brown(const BrownConrady& d, const Vec2& p, Eigen::Matrix2d* jacobian) noexcept {
  const double x = p.x();
  const double y = p.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const Vec2 out(x * radial + 2.0 * d.p1 * x * y + d.p2 * (r2 + 2.0 * x * x),
                 y * radial + d.p1 * (r2 + 2.0 * y * y) + 2.0 * d.p2 * x * y);
  if (jacobian) {
    const double g = 2.0 * d.k1 + r2 * (4.0 * d.k2 + 6.0 * d.k3 * r2);  // ∂radial/∂x = g x
    (*jacobian)(0, 0) = radial + g * x * x + 2.0 * d.p1 * y + 6.0 * d.p2 * x;
    (*jacobian)(0, 1) = g * x * y + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
    (*jacobian)(1, 0) = g * x * y + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
    (*jacobian)(1, 1) = radial + g * y * y + 6.0 * d.p1 * y + 2.0 * d.p2 * x;
  }
  return out;
}

// θ_d(θ) and its derivative.
double fisheye_theta_d(const Fisheye& d, double theta, double* derivative) noexcept {
  const double t2 = theta * theta;
  const double poly = 1.0 + t2 * (d.k1 + t2 * (d.k2 + t2 * (d.k3 + t2 * d.k4)));
  if (derivative)
    *derivative = 1.0 + t2 * (3.0 * d.k1 + t2 * (5.0 * d.k2 + t2 * (7.0 * d.k3 + t2 * 9.0 * d.k4)));
  return theta * poly;
}

Vec2 distort_fisheye(const Fisheye& d, const Vec2& p, Eigen::Matrix2d* jacobian) noexcept {
  const double r2 = p.squaredNorm();
  const double r = std::sqrt(r2);
  double s = 1.0;          // θ_d / r
  double ds_over_r = 0.0;  // (ds/dr) / r
  if (r < 1e-5) {
    // Series about r = 0: θ = r − r³/3 + …, so s = 1 + (k1 − 1/3) r² + O(r⁴).
    s = 1.0 + (d.k1 - 1.0 / 3.0) * r2;
    ds_over_r = 2.0 * (d.k1 - 1.0 / 3.0);
  } else {
    const double theta = std::atan(r);
    double theta_d_prime = 0.0;
    const double theta_d = fisheye_theta_d(d, theta, &theta_d_prime);
    s = theta_d / r;
    // ds/dr = (θ_d' θ'(r) r − θ_d) / r², θ'(r) = 1 / (1 + r²).
    ds_over_r = (theta_d_prime / (1.0 + r2) * r - theta_d) / (r2 * r);
  }
  if (jacobian) *jacobian = s * Eigen::Matrix2d::Identity() + ds_over_r * p * p.transpose();
  return s * p;
}

}  // namespace

core::Result<void> Camera::validate() const {
  if (width <= 0 || height <= 0)
    return invalid(*this, fmt::format("image size {}x{} is not positive", width, height));
  const Intrinsics& k = intrinsics;
  if (!finite(k.fx) || !finite(k.fy) || k.fx <= 0.0 || k.fy <= 0.0) {
    return invalid(*this, fmt::format("focal lengths fx = {}, fy = {} must be finite and positive",
                                      k.fx, k.fy));
  }
  if (!finite(k.cx) || !finite(k.cy) || !finite(k.skew))
    return invalid(*this, "principal point and skew must be finite");
  const bool coefficients_finite = std::visit(
      [](const auto& d) {
        if constexpr (std::is_same_v<std::decay_t<decltype(d)>, BrownConrady>) {
          return finite(d.k1) && finite(d.k2) && finite(d.p1) && finite(d.p2) && finite(d.k3);
        } else {
          return finite(d.k1) && finite(d.k2) && finite(d.k3) && finite(d.k4);
        }
      },
      distortion);
  if (!coefficients_finite) return invalid(*this, "distortion coefficients must be finite");
  if (!cam_from_world.translation.allFinite() || !cam_from_world.rotation.coeffs().allFinite() ||
      std::abs(cam_from_world.rotation.norm() - 1.0) > 1e-9) {
    return invalid(*this, "cam_from_world must be finite with a unit rotation");
  }
  return core::ok();
}

math::RigidTransform look_at(const Vec3& eye, const Vec3& target, const Vec3& up) noexcept {
  Vec3 z = target - eye;
  z = z.norm() > 1e-300 ? Vec3(z.normalized()) : Vec3(Vec3::UnitZ());
  Vec3 y = -(up - up.dot(z) * z);  // image down is world down
  if (y.norm() < 1e-12) y = (std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(z);
  y.normalize();
  const Vec3 x = y.cross(z);
  math::Mat3 world_from_cam;
  world_from_cam << x, y, z;
  const math::Quat rotation(world_from_cam.transpose());
  return {rotation.normalized(), -(rotation.normalized() * eye)};
}

Vec3 center_in_world(const Camera& camera) noexcept {
  return camera.cam_from_world.inverse().translation;
}

Vec2 distort(const Distortion& distortion, const Vec2& normalized,
             Eigen::Matrix2d* jacobian) noexcept {
  if (const auto* b = std::get_if<BrownConrady>(&distortion))
    return distort_brown(*b, normalized, jacobian);
  return distort_fisheye(std::get<Fisheye>(distortion), normalized, jacobian);
}

Undistorted undistort(const Distortion& distortion, const Vec2& distorted) noexcept {
  Undistorted out;
  if (!distorted.allFinite()) return out;
  if (const auto* f = std::get_if<Fisheye>(&distortion)) {
    // 1-D: θ_d(θ) = r_d, then r = tan θ along the same direction.
    const double r_d = distorted.norm();
    if (r_d < 1e-300) {
      out.normalized = distorted;
      out.converged = true;
      return out;
    }
    double theta = std::min(r_d, 1.5);
    for (int i = 0; i < 50; ++i) {
      double derivative = 0.0;
      const double residual = fisheye_theta_d(*f, theta, &derivative) - r_d;
      if (std::abs(residual) <= 1e-14 * (1.0 + r_d)) {
        out.converged = theta >= 0.0 && theta < math::kPi / 2;
        break;
      }
      if (!(std::abs(derivative) > 1e-300)) break;
      theta -= residual / derivative;
    }
    out.normalized = distorted * (std::tan(theta) / r_d);
    out.converged = out.converged && out.normalized.allFinite();
    return out;
  }
  // Brown–Conrady: Newton on distort(p) = distorted.
  Vec2 p = distorted;
  for (int i = 0; i < 50; ++i) {
    Eigen::Matrix2d jacobian;
    const Vec2 residual = distort(distortion, p, &jacobian) - distorted;
    if (residual.norm() <= 1e-14 * (1.0 + distorted.norm())) {
      out.converged = true;
      break;
    }
    const double det = jacobian.determinant();
    if (!(std::abs(det) > 1e-300) || !std::isfinite(det)) break;
    p -= jacobian.inverse() * residual;
    if (!p.allFinite()) break;
  }
  out.normalized = p;
  out.converged = out.converged && p.allFinite();
  return out;
}

Projection project(const Camera& camera, const Vec3& point_in_world,
                   Eigen::Matrix<double, 2, 3>* d_pixel_d_point,
                   Eigen::Matrix<double, 2, 6>* d_pixel_d_pose) noexcept {
  Projection out;
  const Vec3 p = camera.cam_from_world.apply(point_in_world);
  const Intrinsics& k = camera.intrinsics;
  out.in_front = p.z() > 0.0;
  if (!out.in_front) {
    if (d_pixel_d_point) d_pixel_d_point->setZero();
    if (d_pixel_d_pose) d_pixel_d_pose->setZero();
    const double z = std::abs(p.z()) > 1e-300 ? std::abs(p.z()) : 1.0;  // finite, meaningless
    out.pixel = Vec2(k.fx * p.x() / z + k.cx, k.fy * p.y() / z + k.cy);
    return out;
  }
  const double inv_z = 1.0 / p.z();
  const Vec2 normalized(p.x() * inv_z, p.y() * inv_z);
  Eigen::Matrix2d d_distorted;
  const Vec2 distorted = distort(camera.distortion, normalized, &d_distorted);
  out.pixel =
      Vec2(k.fx * distorted.x() + k.skew * distorted.y() + k.cx, k.fy * distorted.y() + k.cy);
  if (d_pixel_d_point || d_pixel_d_pose) {
    Eigen::Matrix2d d_pixel_d_distorted;
    d_pixel_d_distorted << k.fx, k.skew, 0.0, k.fy;
    Eigen::Matrix<double, 2, 3> d_normalized_d_camera;
    d_normalized_d_camera << inv_z, 0.0, -normalized.x() * inv_z, 0.0, inv_z,
        -normalized.y() * inv_z;
    const Eigen::Matrix<double, 2, 3> d_pixel_d_camera =
        d_pixel_d_distorted * d_distorted * d_normalized_d_camera;
    if (d_pixel_d_point)
      *d_pixel_d_point = d_pixel_d_camera * camera.cam_from_world.rotation.toRotationMatrix();
    if (d_pixel_d_pose) {
      // p ← exp(ω) p + δt: ∂p/∂ω = −[p]×, ∂p/∂δt = I.
      d_pixel_d_pose->leftCols<3>() = -d_pixel_d_camera * math::skew(p);
      d_pixel_d_pose->rightCols<3>() = d_pixel_d_camera;
    }
  }
  return out;
}

Undistorted normalized_from_pixel(const Camera& camera, const Vec2& pixel) noexcept {
  const Intrinsics& k = camera.intrinsics;
  const double yd = (pixel.y() - k.cy) / k.fy;
  const double xd = (pixel.x() - k.cx - k.skew * yd) / k.fx;
  return undistort(camera.distortion, Vec2(xd, yd));
}

Ray unproject(const Camera& camera, const Vec2& pixel) noexcept {
  const Undistorted u = normalized_from_pixel(camera, pixel);
  const math::RigidTransform world_from_cam = camera.cam_from_world.inverse();
  Ray ray;
  ray.origin_in_world = world_from_cam.translation;
  ray.direction_in_world =
      world_from_cam.apply_vector(Vec3(u.normalized.x(), u.normalized.y(), 1.0).normalized());
  ray.converged = u.converged;
  return ray;
}

FieldOfView field_of_view(const Camera& camera) noexcept {
  const Intrinsics& k = camera.intrinsics;
  const double w = camera.width - 0.5;
  const double h = camera.height - 0.5;
  auto angle = [&](const Vec2& a, const Vec2& b) {
    const Vec3 da = unproject(camera, a).direction_in_world;
    const Vec3 db = unproject(camera, b).direction_in_world;
    return std::atan2(da.cross(db).norm(), da.dot(db));
  };
  FieldOfView fov;
  fov.horizontal = angle(Vec2(-0.5, k.cy), Vec2(w, k.cy));
  fov.vertical = angle(Vec2(k.cx, -0.5), Vec2(k.cx, h));
  fov.diagonal = angle(Vec2(-0.5, -0.5), Vec2(w, h));
  return fov;
}

std::array<HalfSpace, 4> frustum(const Camera& camera) noexcept {
  const double w = camera.width - 0.5;
  const double h = camera.height - 0.5;
  // Corners clockwise on screen (v down): top-left, top-right, bottom-right, bottom-left.
  const std::array<Vec2, 4> corners{Vec2(-0.5, -0.5), Vec2(w, -0.5), Vec2(w, h), Vec2(-0.5, h)};
  std::array<Vec3, 4> rays;
  for (std::size_t i = 0; i < 4; ++i) rays[i] = unproject(camera, corners[i]).direction_in_world;
  const Vec3 centre = center_in_world(camera);
  const Vec3 axis = camera.cam_from_world.inverse().apply_vector(Vec3::UnitZ());
  std::array<HalfSpace, 4> planes;
  for (std::size_t i = 0; i < 4; ++i) {
    Vec3 n = rays[i].cross(rays[(i + 1) % 4]).normalized();
    if (n.dot(axis) < 0.0) n = -n;  // inward: the optical axis is inside
    planes[i] = {n, -n.dot(centre)};
  }
  return planes;
}

bool in_frustum(const Camera& camera, const Vec3& point_in_world, double near,
                double far) noexcept {
  const double z = camera.cam_from_world.apply(point_in_world).z();
  if (!(z > 0.0) || z < near || z > far) return false;
  for (const HalfSpace& plane : frustum(camera)) {
    if (plane.normal.dot(point_in_world) + plane.offset < 0.0) return false;
  }
  return true;
}

}  // namespace kinema::mocap
