// Surface paths: the method names and dispatch, rotations along a path and the path as a curve.
// The methods live in plane_slice.cpp, surface_walk.cpp and geodesic.cpp (see surface_detail.hpp).
#include "kinema/path/surface_path.hpp"

#include <fmt/format.h>

#include <vector>

#include "surface_detail.hpp"

namespace kinema::path {

using detail::in_plane;
using math::Vec3;

std::string_view to_string(SurfaceMethod method) noexcept {
  switch (method) {
    case SurfaceMethod::kPlane:
      return "plane";
    case SurfaceMethod::kValley:
      return "valley";
    case SurfaceMethod::kGeodesic:
      return "geodesic";
  }
  return "?";
}

core::Result<SurfaceMethod> parse_surface_method(std::string_view name) {
  for (const SurfaceMethod m :
       {SurfaceMethod::kPlane, SurfaceMethod::kValley, SurfaceMethod::kGeodesic}) {
    if (to_string(m) == name) return m;
  }
  return core::parse_error(
      fmt::format("unknown surface path method '{}'; use one of plane, valley, geodesic", name));
}

core::Result<SurfacePath> surface_path(const SurfaceMesh& mesh, const math::Vec3& from,
                                       const math::Vec3& to, SurfaceMethod method) {
  switch (method) {
    case SurfaceMethod::kPlane:
      return plane_slice_path(mesh, from, to);
    case SurfaceMethod::kValley:
      return valley_path(mesh, from, to);
    case SurfaceMethod::kGeodesic:
      return geodesic_path(mesh, from, to);
  }
  return core::invalid_argument("unknown surface path method");
}

std::vector<math::Quat> surface_path_rotations(const SurfacePath& path) {
  std::vector<math::Quat> out;
  out.reserve(path.points.size());
  Vec3 travel = Vec3::Zero();
  for (std::size_t i = 0; i < path.points.size(); ++i) {
    const Vec3& n = path.points[i].normal;
    if (i + 1 < path.points.size()) {
      const Vec3 next = path.points[i + 1].position - path.points[i].position;
      if (next.norm() > 0.0) travel = next;
    }
    Vec3 z = in_plane(travel, n);
    if (!(z.norm() > 1e-12)) {  // no travel yet, or travel along the normal: any tangent direction
      z = n.unitOrthogonal();
    }
    z.normalize();
    const Vec3 x = n.cross(z);
    math::Mat3 r;
    r.col(0) = x;
    r.col(1) = n;
    r.col(2) = z;
    out.emplace_back(r);
    out.back().normalize();
  }
  return out;
}

core::Result<Curve> to_curve(const SurfacePath& path) {
  std::vector<Vec3> points;
  for (const SurfacePathPoint& p : path.points) {
    if (points.empty() || (p.position - points.back()).norm() > 1e-12 * (1.0 + p.position.norm()))
      points.push_back(p.position);
  }
  if (points.size() < 2)
    return core::invalid_argument("a surface path of one point is not a curve");
  return Curve::polyline(std::move(points));
}

}  // namespace kinema::path
