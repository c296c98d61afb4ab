// The helpers the surface path methods share (surface_detail.hpp).
#include "surface_detail.hpp"

#include <fmt/format.h>

namespace kinema::path::detail {

using math::Vec3;

std::string describe(const Vec3& x) {
  return fmt::format("({:.6g}, {:.6g}, {:.6g})", x.x(), x.y(), x.z());
}

std::optional<core::Error> check_ends(const Vec3& from, const Vec3& to) {
  for (const Vec3* x : {&from, &to}) {
    if (!x->allFinite() || !(x->cwiseAbs().maxCoeff() <= kMaxSurfaceCoordinate))
      return core::invalid_argument(
          fmt::format("the {} point {} is not finite or lies beyond {:g} m from the origin",
                      x == &from ? "start" : "end", describe(*x), kMaxSurfaceCoordinate));
  }
  return std::nullopt;
}

SurfacePathPoint make_point(const SurfaceMesh& mesh, const SurfacePoint& p) {
  return {position(mesh, p), smooth_normal(mesh, p), p.face, 0.0};
}

SurfacePath finish(std::vector<SurfacePathPoint> points, const ClosestPoint& a,
                   const ClosestPoint& b) {
  SurfacePath path;
  path.points = std::move(points);
  for (std::size_t i = 1; i < path.points.size(); ++i) {
    path.points[i].s =
        path.points[i - 1].s + (path.points[i].position - path.points[i - 1].position).norm();
  }
  path.length = path.points.empty() ? 0.0 : path.points.back().s;
  path.from_snap = a.distance;
  path.to_snap = b.distance;
  return path;
}

core::Result<SurfacePath> checked(SurfacePath path) {
  if (!std::isfinite(path.length))
    return core::numerical_error(
        "the path's length is not finite (the mesh has degenerate triangles along it)");
  return path;
}

Vec3 barycentric_rate(const SurfaceMesh& mesh, int f, const Vec3& d) {
  const Vec3 e1 = mesh.corner(f, 1) - mesh.corner(f, 0), e2 = mesh.corner(f, 2) - mesh.corner(f, 0);
  const Vec3 n = e1.cross(e2);
  const double n2 = n.squaredNorm();
  const double v = d.cross(e2).dot(n) / n2;
  const double w = e1.cross(d).dot(n) / n2;
  return {-v - w, v, w};
}

Vec3 transfer_to(const SurfaceMesh& mesh, int f, int k, const Vec3& weights, int g) {
  const auto& tf = mesh.triangles()[at(f)];
  const auto& tg = mesh.triangles()[at(g)];
  Vec3 out = Vec3::Zero();
  for (int c = 0; c < 3; ++c) {
    if (tg[at(c)] == tf[at(k)]) out[c] = weights[k];
    if (tg[at(c)] == tf[at((k + 1) % 3)]) out[c] = weights[(k + 1) % 3];
  }
  const double sum = out.sum();
  return sum > 0.0 ? Vec3(out / sum) : out;
}

}  // namespace kinema::path::detail
