// The geodesic against CGAL's exact shortest paths on surface meshes (Surface_mesh_shortest_path,
// the Mitchell–Mount–Papadimitriou algorithm; Debian libcgal-dev), on meshes with flat, convex,
// saddle and boundary vertices, between seeded random surface points.
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_shortest_path.h>
#include <gtest/gtest.h>

#include <cmath>

#include "kinema/math/random_rotation.hpp"
#include "kinema/path/surface_path.hpp"

namespace kinema::path {
namespace {

using math::Vec3;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<K::Point_3>;
using Traits = CGAL::Surface_mesh_shortest_path_traits<K, CgalMesh>;
using ShortestPath = CGAL::Surface_mesh_shortest_path<Traits>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<CgalMesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

CgalMesh to_cgal(const SurfaceMesh& mesh) {
  CgalMesh out;
  std::vector<CgalMesh::Vertex_index> v;
  for (const Vec3& p : mesh.vertices())
    v.push_back(out.add_vertex(K::Point_3(p.x(), p.y(), p.z())));
  for (const auto& t : mesh.triangles())
    out.add_face(v[static_cast<std::size_t>(t[0])], v[static_cast<std::size_t>(t[1])],
                 v[static_cast<std::size_t>(t[2])]);
  return out;
}

SurfaceMesh torus(int around, int tube, double big, double small) {
  TriangleMeshDesc d;
  for (int j = 0; j < tube; ++j)
    for (int i = 0; i < around; ++i) {
      const double u = 2 * math::kPi * i / around, w = 2 * math::kPi * j / tube;
      d.vertices.emplace_back((big + small * std::cos(w)) * std::cos(u),
                              (big + small * std::cos(w)) * std::sin(u), small * std::sin(w));
    }
  for (int j = 0; j < tube; ++j)
    for (int i = 0; i < around; ++i) {
      const int a = j * around + i, b = j * around + (i + 1) % around;
      const int c = ((j + 1) % tube) * around + (i + 1) % around, e = ((j + 1) % tube) * around + i;
      d.triangles.push_back({a, b, c});
      d.triangles.push_back({a, c, e});
    }
  return SurfaceMesh::build(std::move(d)).value();
}

SurfaceMesh bumpy_terrain(int n) {
  HeightField field{
      .columns = n, .rows = n, .origin = {0, 0}, .spacing = {3.0 / (n - 1), 3.0 / (n - 1)}};
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double x = 3.0 * c / (n - 1), y = 3.0 * r / (n - 1);
      field.heights.push_back(0.25 * std::sin(2.7 * x) * std::cos(3.1 * y) +
                              0.06 * std::sin(11.0 * x + 5.0 * y));
    }
  return height_field_mesh(field).value();
}

// Seeded random points on the mesh: a random face (area-blind) and random barycentric weights.
Vec3 random_surface_point(const SurfaceMesh& mesh, math::SplitMix64& rng) {
  const int f = static_cast<int>(rng.uniform() * mesh.face_count()) % mesh.face_count();
  double u = rng.uniform(), v = rng.uniform();
  if (u + v > 1) {
    u = 1 - u;
    v = 1 - v;
  }
  return position(mesh, {f, Vec3(1 - u - v, u, v)});
}

// kinema's geodesic is exactly locally shortest; where several locally shortest paths compete
// (round either side of a bump or a saddle vertex) it may settle in a neighbouring one. So: never
// shorter than CGAL's exact global distance (it is a real path on the surface), never more than
// 1e-3 relatively longer, and equal to 1e-9 on at least `min_exact` of the pairs.
void compare_with_cgal(const SurfaceMesh& mesh, int pairs, std::uint64_t seed, double min_exact) {
  CgalMesh cgal = to_cgal(mesh);
  ShortestPath shortest(cgal);
  Tree tree;
  shortest.build_aabb_tree(tree);
  math::SplitMix64 rng(seed);
  double worst = 0.0;
  int exact_count = 0;
  for (int i = 0; i < pairs; ++i) {
    const Vec3 a = random_surface_point(mesh, rng), b = random_surface_point(mesh, rng);
    const auto ours = geodesic_path(mesh, a, b);
    ASSERT_TRUE(ours.has_value()) << ours.error().message;
    shortest.clear();
    shortest.add_source_point(shortest.locate(K::Point_3(a.x(), a.y(), a.z()), tree));
    const auto target = shortest.locate(K::Point_3(b.x(), b.y(), b.z()), tree);
    const double exact =
        shortest.shortest_distance_to_source_points(target.first, target.second).first;
    const double excess = ours->length - exact;
    EXPECT_GE(excess, -1e-9) << "pair " << i << ": shorter than the exact shortest path";
    EXPECT_LE(excess, 1e-3 * exact) << "pair " << i;
    if (std::abs(excess) <= 1e-9) ++exact_count;
    worst = std::max(worst, excess);
  }
  EXPECT_GE(exact_count, min_exact * pairs);
  std::printf(
      "[ cgal     ] %d pairs on %d triangles: %d equal to CGAL's exact length within 1e-9 m, the "
      "rest "
      "longer by at most %.3g m\n",
      pairs, mesh.face_count(), exact_count, worst);
}

TEST(GeodesicAgainstCgal, BumpyTerrain) { compare_with_cgal(bumpy_terrain(41), 40, 7, 0.85); }
TEST(GeodesicAgainstCgal, TorusWithSaddles) {
  compare_with_cgal(torus(48, 16, 1.0, 0.35), 40, 8, 0.9);
}

}  // namespace
}  // namespace kinema::path
