#include "assignment.hpp"

#include <limits>

#include "kinema/core/assert.hpp"

namespace kinema::mocap::detail {

void solve_assignment(std::span<const double> cost, std::size_t n,
                      std::span<std::size_t> column_of_row, AssignmentBuffers& b) {
  KINEMA_ASSERT(cost.size() >= n * n && column_of_row.size() >= n, "assignment sizes");
  constexpr double kInf = std::numeric_limits<double>::max();
  // 1-based potentials: index 0 is the virtual column that starts each augmenting path.
  b.u.assign(n + 1, 0.0);
  b.v.assign(n + 1, 0.0);
  b.row_of_column.assign(n + 1, 0);
  b.way.assign(n + 1, 0);
  b.min_slack.resize(n + 1);
  b.used.resize(n + 1);
  for (std::size_t i = 1; i <= n; ++i) {
    b.row_of_column[0] = i;
    std::size_t j0 = 0;
    std::fill(b.min_slack.begin(), b.min_slack.end(), kInf);
    std::fill(b.used.begin(), b.used.end(), 0);
    do {
      b.used[j0] = 1;
      const std::size_t i0 = b.row_of_column[j0];
      double delta = kInf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= n; ++j) {
        if (b.used[j]) continue;
        const double slack = cost[(i0 - 1) * n + (j - 1)] - b.u[i0] - b.v[j];
        if (slack < b.min_slack[j]) {
          b.min_slack[j] = slack;
          b.way[j] = j0;
        }
        if (b.min_slack[j] < delta) {
          delta = b.min_slack[j];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= n; ++j) {
        if (b.used[j]) {
          b.u[b.row_of_column[j]] += delta;
          b.v[j] -= delta;
        } else {
          b.min_slack[j] -= delta;
        }
      }
      j0 = j1;
    } while (b.row_of_column[j0] != 0);
    do {
      const std::size_t j1 = b.way[j0];
      b.row_of_column[j0] = b.row_of_column[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (std::size_t j = 1; j <= n; ++j) column_of_row[b.row_of_column[j] - 1] = j - 1;
}

}  // namespace kinema::mocap::detail
