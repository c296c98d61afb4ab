#pragma once
// Minimum-cost assignment on a small dense square matrix (the per-component solve of tracking and
// the template match of labelling). Private to mocap/track.
#include <cstddef>
#include <span>
#include <vector>

namespace kinema::mocap::detail {

/// Buffers of solve_assignment, reused between calls (no allocation once grown).
struct AssignmentBuffers {
  std::vector<double> u, v, min_slack;
  std::vector<std::size_t> row_of_column, way;
  std::vector<char> used;
};

/// Solves min Σ cost[i·n + col[i]] over permutations (Kuhn–Munkres with potentials and shortest
/// augmenting paths, O(n³)). `cost` is row-major n × n with finite entries (use a large constant
/// for forbidden pairs); writes the column of each row to `column_of_row` (size n).
void solve_assignment(std::span<const double> cost, std::size_t n,
                      std::span<std::size_t> column_of_row, AssignmentBuffers& buffers);

}  // namespace kinema::mocap::detail
