// Cyclic coordinate descent attempts of solve_ik (Wang & Chen 1991): each DOF in turn set to the
// exact 1-D optimum of the weighted position and orientation error.
#include <cmath>

#include "random_pose.hpp"
#include "solver.hpp"

#include "kinema/skeleton/jacobian.hpp"

namespace kinema::ik::detail {

using math::Vec3;

// A rotation: the maximum of A cos θ + B sin θ; a translation: the weighted projection.
double Solver::ccd_amount(int dof) {
  Eigen::Matrix<double, 6, 1> column;
  const bool rotational = is_rotational_dof(s_, dof);
  double a_sum = 0.0;
  double b_sum = 0.0;
  double along = 0.0;
  double norm = 0.0;
  for (const IkTarget& t : targets_) {
    const double scale = std::pow(1e-3, t.priority);
    const math::RigidTransform& x = w_.world[t.effector.index()];
    skeleton::jacobian(s_, w_.q, w_.world, t.effector, t.point_in_effector,
                       std::span<const int>(&dof, 1), Eigen::Ref<skeleton::Jacobian>(column));
    const Vec3 linear = column.head<3>();
    const Vec3 axis = column.tail<3>();
    if (rotational) {
      if (axis.squaredNorm() < 0.25) continue;  // this DOF does not move this target
      if (t.position) {
        const Harmonic h = point_harmonic(linear, axis, *t.position - x.apply(t.point_in_effector));
        a_sum += t.position_weight * scale * h.a;
        b_sum += t.position_weight * scale * h.b;
      }
      if (t.orientation) {
        const math::Mat3 current = x.rotation.toRotationMatrix();
        const math::Mat3 wanted = t.orientation->toRotationMatrix();
        for (int i = 0; i < 3; ++i) {
          const Vec3 d = current.col(i);
          const Vec3 goal = wanted.col(i);
          a_sum += t.orientation_weight * scale * goal.dot(d - axis.dot(d) * axis);
          b_sum += t.orientation_weight * scale * goal.dot(axis.cross(d));
        }
      }
    } else if (t.position) {
      const Vec3 e = *t.position - x.apply(t.point_in_effector);
      along += t.position_weight * scale * linear.dot(e);
      norm += t.position_weight * scale * linear.squaredNorm();
    }
  }
  double amount = 0.0;
  if (rotational && (a_sum != 0.0 || b_sum != 0.0)) amount = std::atan2(b_sum, a_sum);
  if (!rotational && norm > 0.0) amount = along / norm;
  return amount;
}

// DOFs from the effectors towards the root, each set to its optimum, then clamped.
Stop Solver::attempt_ccd(TargetError& worst, double& energy) {
  energy = evaluate(w_.q, w_.error, worst);
  Window window;
  for (int local = 0;; ++local) {
    if (const auto stop = begin_iteration(local, worst)) return *stop;
    const double sweep_start = energy;
    for (auto it = w_.dofs.rbegin(); it != w_.dofs.rend(); ++it) {
      const double amount = ccd_amount(*it);
      if (amount == 0.0 || !std::isfinite(amount)) continue;
      step_one_dof(*it, amount);
    }
    energy = evaluate(w_.q, w_.error, worst);
    if (!(energy < sweep_start * (1.0 - 1e-12)))
      return within_tolerance(worst) ? Stop::kConverged : Stop::kStationary;
    if (const auto stop = window_check(window, energy, stationarity(), 0.999)) return *stop;
  }
}

}  // namespace kinema::ik::detail
