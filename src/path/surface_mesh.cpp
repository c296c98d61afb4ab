#include "kinema/path/surface_mesh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace kinema::path {
namespace {

using math::Vec3;

std::size_t at(int i) { return static_cast<std::size_t>(i); }

double corner_angle(const Vec3& at_corner, const Vec3& a, const Vec3& b) {
  const Vec3 u = a - at_corner, w = b - at_corner;
  return std::atan2(u.cross(w).norm(), u.dot(w));
}

// Closest point of triangle (a, b, c) to p, as barycentric weights (Ericson, Real-Time Collision
// Detection, 5.1.5: Voronoi regions of vertices, edges and face).
Vec3 closest_barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

}  // namespace

core::Result<SurfaceMesh> SurfaceMesh::build(TriangleMeshDesc desc) {
  SurfaceMesh m;
  m.vertices_ = std::move(desc.vertices);
  m.triangles_ = std::move(desc.triangles);
  const int nv = m.vertex_count();
  const int nf = m.face_count();
  if (nf == 0) return core::invalid_argument("the mesh has no triangles");
  Eigen::AlignedBox3d box;
  for (int v = 0; v < nv; ++v) {
    if (!m.vertices_[at(v)].allFinite())
      return core::invalid_argument(fmt::format("vertex {} has a non-finite coordinate", v));
    if (!(m.vertices_[at(v)].cwiseAbs().maxCoeff() <= kMaxSurfaceCoordinate))
      return core::invalid_argument(fmt::format(
          "vertex {} lies {:g} m from the origin, beyond the {:g} m a surface mesh may span", v,
          m.vertices_[at(v)].cwiseAbs().maxCoeff(), kMaxSurfaceCoordinate));
    box.extend(m.vertices_[at(v)]);
  }
  const double min_area = 1e-14 * box.diagonal().squaredNorm();
  m.face_normals_.resize(at(nf));
  m.face_areas_.resize(at(nf));
  for (int f = 0; f < nf; ++f) {
    const auto& t = m.triangles_[at(f)];
    for (int k = 0; k < 3; ++k) {
      if (t[at(k)] < 0 || t[at(k)] >= nv)
        return core::invalid_argument(fmt::format(
            "triangle {} uses vertex {}, but the mesh has {} vertices", f, t[at(k)], nv));
    }
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      return core::invalid_argument(
          fmt::format("triangle {} repeats a vertex ({}, {}, {})", f, t[0], t[1], t[2]));
    const Vec3 n = (m.corner(f, 1) - m.corner(f, 0)).cross(m.corner(f, 2) - m.corner(f, 0));
    const double area = 0.5 * n.norm();
    if (!(area > min_area))
      return core::invalid_argument(
          fmt::format("triangle {} has zero area (its corners are collinear)", f));
    m.face_areas_[at(f)] = area;
    m.face_normals_[at(f)] = n / (2.0 * area);
  }

  // Edges sorted by their undirected key: each key must appear once (boundary) or twice, in
  // opposite directions.
  struct HalfEdge {
    std::uint64_t key;
    int face, k;
  };
  std::vector<HalfEdge> half_edges;
  half_edges.reserve(at(3 * nf));
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint64_t>(m.triangles_[at(f)][at(k)]);
      const auto b = static_cast<std::uint64_t>(m.triangles_[at(f)][at((k + 1) % 3)]);
      half_edges.push_back({std::min(a, b) << 32 | std::max(a, b), f, k});
    }
  }
  std::sort(half_edges.begin(), half_edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.key != y.key ? x.key < y.key : x.face < y.face;
  });
  m.neighbours_.assign(at(nf), {-1, -1, -1});
  double edge_length_sum = 0.0;
  std::size_t edge_count = 0;
  for (std::size_t i = 0; i < half_edges.size();) {
    std::size_t j = i;
    while (j < half_edges.size() && half_edges[j].key == half_edges[i].key) ++j;
    const auto a = static_cast<int>(half_edges[i].key >> 32);
    const auto b = static_cast<int>(half_edges[i].key & 0xffffffffu);
    if (j - i > 2)
      return core::invalid_argument(
          fmt::format("edge ({}, {}) is shared by {} triangles (a mesh edge may have at most two)",
                      a, b, j - i));
    if (j - i == 2) {
      const HalfEdge& x = half_edges[i];
      const HalfEdge& y = half_edges[i + 1];
      if (m.triangles_[at(x.face)][at(x.k)] == m.triangles_[at(y.face)][at(y.k)])
        return core::invalid_argument(
            fmt::format("triangles {} and {} traverse edge ({}, {}) in the same direction "
                        "(inconsistent orientation)",
                        x.face, y.face, a, b));
      m.neighbours_[at(x.face)][at(x.k)] = y.face;
      m.neighbours_[at(y.face)][at(y.k)] = x.face;
    }
    edge_length_sum += (m.vertices_[at(a)] - m.vertices_[at(b)]).norm();
    ++edge_count;
    i = j;
  }
  m.mean_edge_length_ = edge_length_sum / static_cast<double>(edge_count);

  // Vertex normals (angle-weighted) and fans.
  m.vertex_normals_.assign(at(nv), Vec3::Zero());
  std::vector<std::vector<int>> incident(at(nv));
  for (int f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int v = m.triangles_[at(f)][at(k)];
      const double angle =
          corner_angle(m.corner(f, k), m.corner(f, (k + 1) % 3), m.corner(f, (k + 2) % 3));
      m.vertex_normals_[at(v)] += angle * m.face_normals_[at(f)];
      incident[at(v)].push_back(f);
    }
  }
  m.fan_offsets_.assign(at(nv) + 1, 0);
  m.closed_fan_.assign(at(nv), 0);
  for (int v = 0; v < nv; ++v) {
    Vec3& n = m.vertex_normals_[at(v)];
    const double len = n.norm();
    n = len > 0.0 ? Vec3(n / len) : Vec3::UnitZ();  // an unused vertex gets +z
    // Order the fan counter-clockwise seen from the normal side: face f with v at corner k spans
    // from edge k (v → next corner) to edge k + 2 (previous corner → v), so the next face is across
    // edge k + 2; an open fan starts at the face whose edge k is a boundary.
    const auto& faces = incident[at(v)];
    m.fan_offsets_[at(v) + 1] = m.fan_offsets_[at(v)] + static_cast<int>(faces.size());
    if (faces.empty()) continue;
    auto corner_of = [&](int f) {
      for (int k = 0; k < 3; ++k)
        if (m.triangles_[at(f)][at(k)] == v) return k;
      return 0;
    };
    int start = faces.front();
    for (int f : faces) {
      if (m.neighbours_[at(f)][at(corner_of(f))] < 0) {
        start = f;
        break;
      }
    }
    std::vector<int> fan{start};
    bool closed = false;
    for (int f = start;;) {
      const int next = m.neighbours_[at(f)][at((corner_of(f) + 2) % 3)];
      if (next < 0) break;
      if (next == start) {
        closed = true;
        break;
      }
      if (fan.size() >= faces.size()) break;  // a non-manifold vertex (two fans touching): stop
      fan.push_back(next);
      f = next;
    }
    m.closed_fan_[at(v)] = closed && fan.size() == faces.size() ? 1 : 0;
    for (int f : faces) {
      if (std::find(fan.begin(), fan.end(), f) == fan.end())
        fan.push_back(f);  // other fans of a pinched vertex
    }
    m.fan_faces_.insert(m.fan_faces_.end(), fan.begin(), fan.end());
  }
  return m;
}

std::span<const int> SurfaceMesh::vertex_faces(int v) const noexcept {
  const auto begin = at(fan_offsets_[at(v)]);
  const auto end = at(fan_offsets_[at(v) + 1]);
  return std::span<const int>(fan_faces_).subspan(begin, end - begin);
}

int SurfaceMesh::shared_edge(int g, int f) const noexcept {
  for (int k = 0; k < 3; ++k)
    if (neighbours_[at(g)][at(k)] == f) return k;
  return -1;
}

math::Vec3 position(const SurfaceMesh& mesh, const SurfacePoint& p) noexcept {
  return p.barycentric[0] * mesh.corner(p.face, 0) + p.barycentric[1] * mesh.corner(p.face, 1) +
         p.barycentric[2] * mesh.corner(p.face, 2);
}

math::Vec3 smooth_normal(const SurfaceMesh& mesh, const SurfacePoint& p) noexcept {
  const auto& t = mesh.triangles()[at(p.face)];
  const Vec3 n = p.barycentric[0] * mesh.vertex_normal(t[0]) +
                 p.barycentric[1] * mesh.vertex_normal(t[1]) +
                 p.barycentric[2] * mesh.vertex_normal(t[2]);
  const double len = n.norm();
  return len > 1e-12 ? Vec3(n / len) : mesh.face_normal(p.face);
}

math::Vec3 barycentric(const SurfaceMesh& mesh, int f, const math::Vec3& x) noexcept {
  // Signed sub-triangle areas over the face's (twice) area vector: no Gram-determinant
  // cancellation, so slivers keep their accuracy.
  const Vec3& a = mesh.corner(f, 0);
  const Vec3 e1 = mesh.corner(f, 1) - a, e2 = mesh.corner(f, 2) - a, r = x - a;
  const Vec3 n = e1.cross(e2);
  const double n2 = n.squaredNorm();
  const double v = r.cross(e2).dot(n) / n2;
  const double w = e1.cross(r).dot(n) / n2;
  return {1.0 - v - w, v, w};
}

ClosestPoint closest_point(const SurfaceMesh& mesh, const math::Vec3& x) noexcept {
  ClosestPoint best;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int f = 0; f < mesh.face_count(); ++f) {
    const Vec3 b = closest_barycentric(x, mesh.corner(f, 0), mesh.corner(f, 1), mesh.corner(f, 2));
    const SurfacePoint p{f, b};
    const Vec3 q = position(mesh, p);
    const double d2 = (q - x).squaredNorm();
    if (d2 < best_d2 || best.point.face < 0) {
      best_d2 = d2;
      best = {p, q, 0.0};
    }
  }
  best.distance = std::sqrt(best_d2);
  return best;
}

core::Result<SurfaceMesh> height_field_mesh(const HeightField& field) {
  if (field.columns < 2 || field.rows < 2)
    return core::invalid_argument(fmt::format(
        "a height field needs at least 2 × 2 samples, got {} × {}", field.columns, field.rows));
  const auto count = static_cast<std::size_t>(field.columns) * static_cast<std::size_t>(field.rows);
  if (field.heights.size() != count)
    return core::invalid_argument(fmt::format("a {} × {} height field needs {} heights, got {}",
                                              field.columns, field.rows, count,
                                              field.heights.size()));
  if (!(field.spacing.x() > 0.0 && field.spacing.y() > 0.0 && field.spacing.allFinite() &&
        field.origin.allFinite()))
    return core::invalid_argument("height field spacing must be positive and finite");
  TriangleMeshDesc desc;
  desc.vertices.reserve(count);
  for (int r = 0; r < field.rows; ++r) {
    for (int c = 0; c < field.columns; ++c) {
      const double z = field.heights[at(r) * at(field.columns) + at(c)];
      if (!std::isfinite(z))
        return core::invalid_argument(
            fmt::format("height at row {}, column {} is not finite", r, c));
      desc.vertices.emplace_back(field.origin.x() + c * field.spacing.x(),
                                 field.origin.y() + r * field.spacing.y(), z);
    }
  }
  for (int r = 0; r + 1 < field.rows; ++r) {
    for (int c = 0; c + 1 < field.columns; ++c) {
      const int v00 = r * field.columns + c, v10 = v00 + 1, v01 = v00 + field.columns,
                v11 = v01 + 1;
      desc.triangles.push_back({v00, v10, v11});
      desc.triangles.push_back({v00, v11, v01});
    }
  }
  return SurfaceMesh::build(std::move(desc));
}

}  // namespace kinema::path
