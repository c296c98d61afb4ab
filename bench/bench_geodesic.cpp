// Geodesics on a terrain mesh: kinema's geodesic_path next to CGAL's exact surface shortest paths
// (Surface_mesh_shortest_path, Mitchell–Mount–Papadimitriou), same mesh, same two points, same
// flags. The argument is the grid size: 224 gives 100,352 triangles (the 100k), 64 a quick
// 7,938 for the smoke run. kinema's time includes snapping both points (two O(F) closest-point
// scans); CGAL's includes its whole propagation from the source, with both points located once
// before the loop.
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_shortest_path.h>
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>

#include "kinema/path/surface_path.hpp"

namespace {

using kinema::math::Vec3;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<K::Point_3>;
using Traits = CGAL::Surface_mesh_shortest_path_traits<K, CgalMesh>;
using ShortestPath = CGAL::Surface_mesh_shortest_path<Traits>;
using Primitive = CGAL::AABB_face_graph_triangle_primitive<CgalMesh>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

const kinema::path::SurfaceMesh& terrain(int n) {
  static std::map<int, kinema::path::SurfaceMesh> meshes;
  auto it = meshes.find(n);
  if (it == meshes.end()) {
    kinema::path::HeightField field{
        .columns = n + 1, .rows = n + 1, .origin = {0, 0}, .spacing = {4.5 / n, 4.5 / n}};
    for (int r = 0; r <= n; ++r)
      for (int c = 0; c <= n; ++c) {
        const double x = 4.5 * c / n, y = 4.5 * r / n;
        field.heights.push_back(0.2 * std::sin(0.9 * x) * std::cos(1.3 * y) +
                                0.05 * std::sin(7.0 * x + 3.0 * y));
      }
    it = meshes.emplace(n, kinema::path::height_field_mesh(field).value()).first;
  }
  return it->second;
}

const Vec3 kFrom(0.1, 0.2, 0), kTo(4.3, 4.1, 0);

void geodesic_kinema(benchmark::State& state) {
  const auto& mesh = terrain(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const double length = kinema::path::geodesic_path(mesh, kFrom, kTo)->length;
    benchmark::DoNotOptimize(length);
    state.counters["length_mm"] = 1000.0 * length;
  }
  state.counters["triangles"] = mesh.face_count();
}
BENCHMARK(geodesic_kinema)->Arg(64)->Arg(224)->Unit(benchmark::kMillisecond);

void geodesic_cgal(benchmark::State& state) {
  const auto& mesh = terrain(static_cast<int>(state.range(0)));
  CgalMesh cgal;
  std::vector<CgalMesh::Vertex_index> v;
  for (const Vec3& p : mesh.vertices())
    v.push_back(cgal.add_vertex(K::Point_3(p.x(), p.y(), p.z())));
  for (const auto& t : mesh.triangles())
    cgal.add_face(v[static_cast<std::size_t>(t[0])], v[static_cast<std::size_t>(t[1])],
                  v[static_cast<std::size_t>(t[2])]);
  ShortestPath shortest(cgal);
  Tree tree;
  shortest.build_aabb_tree(tree);
  const Vec3 a = kinema::path::closest_point(mesh, kFrom).position,
             b = kinema::path::closest_point(mesh, kTo).position;
  const auto source = shortest.locate(K::Point_3(a.x(), a.y(), a.z()), tree);
  const auto target = shortest.locate(K::Point_3(b.x(), b.y(), b.z()), tree);
  for (auto _ : state) {
    shortest.clear();
    shortest.add_source_point(source);
    const double length =
        shortest.shortest_distance_to_source_points(target.first, target.second).first;
    benchmark::DoNotOptimize(length);
    state.counters["length_mm"] = 1000.0 * length;
  }
  state.counters["triangles"] = mesh.face_count();
}
BENCHMARK(geodesic_cgal)->Arg(64)->Arg(224)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
