// The face corridors that seed the geodesic (geodesic.cpp straightens a path through them).
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <vector>

#include "surface_detail.hpp"

namespace kinema::path::detail {

using math::Vec3;

// A face corridor from a Dijkstra search over Steiner points: the vertices and `k` evenly spaced
// points inside every edge, joined by straight segments across each face. Its paths are within
// about one edge length / (k + 1) of the geodesic's length, so the corridor lies in the right
// region of the mesh (round the right side of bumps and holes) far more often than the face graph.
// Empty if there is no connection.
std::vector<int> steiner_corridor(const SurfaceMesh& mesh, const ClosestPoint& a,
                                  const ClosestPoint& b, int k) {
  const int nf = mesh.face_count(), nv = mesh.vertex_count();
  // Edge ids: each undirected edge once, from the face with the lower index (or the only face).
  std::vector<std::array<int, 3>> edge_of(at(nf));
  int edges = 0;
  for (int f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const int g = mesh.neighbour(f, e);
      if (g < 0 || f < g) {
        edge_of[at(f)][at(e)] = edges++;
      } else {
        edge_of[at(f)][at(e)] = edge_of[at(g)][at(mesh.shared_edge(g, f))];
      }
    }
  // Node ids: vertices, then k per edge (ordered from the edge's lower-id face's corner e to e+1),
  // then the start (source) and end (target) points.
  const int source = nv + edges * k, target = source + 1;
  const auto nodes = at(target + 1);
  std::vector<Vec3> where(nodes);
  for (int v = 0; v < nv; ++v) where[at(v)] = mesh.vertices()[at(v)];
  for (int f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const int g = mesh.neighbour(f, e);
      if (!(g < 0 || f < g)) continue;
      for (int j = 0; j < k; ++j) {
        const double t = (j + 1.0) / (k + 1.0);
        where[at(nv + edge_of[at(f)][at(e)] * k + j)] =
            (1 - t) * mesh.corner(f, e) + t * mesh.corner(f, (e + 1) % 3);
      }
    }
  where[at(source)] = a.position;
  where[at(target)] = b.position;
  // The nodes on face f's boundary (and the start or end point inside it).
  std::vector<int> on_face;
  auto face_nodes = [&](int f) {
    on_face.clear();
    for (int e = 0; e < 3; ++e) {
      on_face.push_back(mesh.triangles()[at(f)][at(e)]);
      for (int j = 0; j < k; ++j) on_face.push_back(nv + edge_of[at(f)][at(e)] * k + j);
    }
    if (f == a.point.face) on_face.push_back(source);
    if (f == b.point.face) on_face.push_back(target);
  };
  // Faces touching a node: a vertex's fan, an edge point's one or two faces, the start's or end's
  // face.
  std::vector<int> edge_face(at(edges), -1), edge_face2(at(edges), -1);
  for (int f = 0; f < nf; ++f)
    for (int e = 0; e < 3; ++e) {
      const int id = edge_of[at(f)][at(e)];
      (edge_face[at(id)] < 0 ? edge_face[at(id)] : edge_face2[at(id)]) = f;
    }
  std::vector<int> touching;
  auto faces_of = [&](int n) {
    touching.clear();
    if (n < nv) {
      for (int f : mesh.vertex_faces(n)) touching.push_back(f);
    } else if (n < source) {
      const int id = (n - nv) / k;
      touching.push_back(edge_face[at(id)]);
      if (edge_face2[at(id)] >= 0) touching.push_back(edge_face2[at(id)]);
    } else {
      touching.push_back(n == source ? a.point.face : b.point.face);
    }
  };
  std::vector<double> best(nodes, std::numeric_limits<double>::infinity());
  std::vector<int> previous(nodes, -1), via(nodes, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  best[at(source)] = 0.0;
  queue.emplace(0.0, source);
  while (!queue.empty()) {
    const auto [d, n] = queue.top();
    queue.pop();
    if (d > best[at(n)]) continue;
    if (n == target) break;
    faces_of(n);
    const std::vector<int> faces = touching;
    for (int f : faces) {
      face_nodes(f);
      for (int m : on_face) {
        if (m == n) continue;
        const double nd = d + (where[at(m)] - where[at(n)]).norm();
        if (nd < best[at(m)]) {
          best[at(m)] = nd;
          previous[at(m)] = n;
          via[at(m)] = f;
          queue.emplace(nd, m);
        }
      }
    }
  }
  if (!std::isfinite(best[at(target)])) return {};
  // The faces crossed, in order; where two consecutive faces meet only at a vertex, the fan between
  // them (the shorter way round) is inserted so that neighbours share an edge.
  std::vector<int> faces{b.point.face};
  for (int n = target; previous[at(n)] >= 0; n = previous[at(n)]) faces.push_back(via[at(n)]);
  faces.push_back(a.point.face);
  std::reverse(faces.begin(), faces.end());
  std::vector<int> corridor;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const int f = faces[i];
    if (!corridor.empty() && corridor.back() == f) continue;
    if (!corridor.empty() && mesh.shared_edge(corridor.back(), f) < 0) {
      // Find the vertex they share and walk its fan from corridor.back() to f, the shorter way.
      int v = -1;
      for (int c : mesh.triangles()[at(f)])
        if (has_vertex_of(mesh, corridor.back(), c)) v = c;
      if (v < 0) return {};
      const auto fan = mesh.vertex_faces(v);
      const auto n_fan = static_cast<int>(fan.size());
      const int i0 =
          static_cast<int>(std::find(fan.begin(), fan.end(), corridor.back()) - fan.begin());
      const int i1 = static_cast<int>(std::find(fan.begin(), fan.end(), f) - fan.begin());
      if (i0 >= n_fan || i1 >= n_fan) return {};
      const int forward = (i1 - i0 + n_fan) % n_fan;
      const bool open = !mesh.closed_fan(v);
      const int step = open ? (i1 > i0 ? 1 : -1) : (forward <= n_fan - forward ? 1 : -1);
      for (int j = (i0 + step + n_fan) % n_fan; j != i1; j = (j + step + n_fan) % n_fan)
        corridor.push_back(fan[at(j)]);
    }
    corridor.push_back(f);
  }
  for (std::size_t i = 0; i + 1 < corridor.size(); ++i)
    if (mesh.shared_edge(corridor[i], corridor[i + 1]) < 0) return {};
  return corridor;
}

// Shortest face corridor from fa to fb through shared edges (edge-midpoint distances); empty if
// none.
std::vector<int> face_corridor(const SurfaceMesh& mesh, int fa, int fb, const Vec3& pa,
                               const Vec3& pb) {
  const auto nf = at(mesh.face_count());
  std::vector<double> best(nf, std::numeric_limits<double>::infinity());
  std::vector<int> previous(nf, -1);
  std::vector<Vec3> reached_at(nf);  // the midpoint by which each face was reached
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  best[at(fa)] = 0.0;
  reached_at[at(fa)] = pa;
  queue.emplace(0.0, fa);
  while (!queue.empty()) {
    const auto [d, f] = queue.top();
    queue.pop();
    if (d > best[at(f)]) continue;
    if (f == fb) break;
    for (int k = 0; k < 3; ++k) {
      const int g = mesh.neighbour(f, k);
      if (g < 0) continue;
      const Vec3 mid = 0.5 * (mesh.corner(f, k) + mesh.corner(f, (k + 1) % 3));
      double nd = d + (mid - reached_at[at(f)]).norm();
      if (g == fb) nd += (pb - mid).norm();
      if (nd < best[at(g)]) {
        best[at(g)] = nd;
        previous[at(g)] = f;
        reached_at[at(g)] = mid;
        queue.emplace(nd, g);
      }
    }
  }
  if (!std::isfinite(best[at(fb)])) return {};
  std::vector<int> corridor;
  for (int f = fb; f >= 0; f = previous[at(f)]) corridor.push_back(f);
  std::reverse(corridor.begin(), corridor.end());
  return corridor;
}

}  // namespace kinema::path::detail
