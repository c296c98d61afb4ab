// FABRIK attempts of solve_ik (Aristidou & Lasenby 2011): on the chain of joints from the root
// (or tree root) to each effector's point, backward and forward passes on positions with a bend
// cone at ball joints, then each joint turned so its bone points where the passes put the next
// point, and the effector turned to its orientation.
#include <algorithm>
#include <cmath>

#include "pose_edit.hpp"
#include "solver.hpp"

#include "kinema/math/swing_twist.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/jacobian.hpp"

namespace kinema::ik::detail {

using math::Quat;
using math::Vec3;
using skeleton::JointId;

std::size_t Solver::fabrik_chain(const IkTarget& t) {
  std::vector<JointId>& chain = w_.chain;
  chain.clear();
  for (JointId j = t.effector; j.valid(); j = s_.parent(j)) {
    chain.push_back(j);
    if (o_.root.valid() && j == o_.root) break;
  }
  std::reverse(chain.begin(), chain.end());
  for (std::size_t i = chain.size(); i-- > 0;) {
    if (s_.dof_count(chain[i]) > 0) return i;
  }
  return chain.size();
}

// The passes keep the distances between the points; the forward pass bends at most by a joint's
// cone (Aristidou & Lasenby's orientational constraint, as a cone about the incoming bone).
void Solver::fabrik_passes(const Vec3& goal) {
  std::vector<Vec3>& points = w_.points;
  std::vector<double>& lengths = w_.lengths;
  const std::vector<JointId>& chain = w_.chain;
  lengths.assign(points.size() - 1, 0.0);
  for (std::size_t i = 0; i + 1 < points.size(); ++i)
    lengths[i] = (points[i + 1] - points[i]).norm();
  const Vec3 base = points.front();
  points.back() = goal;
  for (std::size_t i = points.size() - 1; i-- > 0;) {
    const Vec3 d = points[i] - points[i + 1];
    if (d.norm() > 0.0) points[i] = points[i + 1] + lengths[i] * d.normalized();
  }
  points.front() = base;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    Vec3 d = points[i + 1] - points[i];
    if (d.norm() <= 0.0) continue;
    d.normalize();
    const auto& cone = s_.joint(chain[i]).cone;
    if (cone && i > 0 && (points[i] - points[i - 1]).norm() > 0.0) {
      const Vec3 incoming = (points[i] - points[i - 1]).normalized();
      const double angle = std::acos(std::clamp(incoming.dot(d), -1.0, 1.0));
      const Vec3 axis = incoming.cross(d);
      if (angle > cone->max_swing && axis.norm() > 1e-12) {
        d = Quat(Eigen::AngleAxisd(cone->max_swing, axis.normalized())) * incoming;
      }
    }
    points[i + 1] = points[i] + lengths[i] * d;
  }
}

// Root first: a ball or Euler-triple joint turns so its bone points at the next point; a joint
// with fewer rotational DOFs (a hinge) turns each DOF by its exact 1-D optimum towards it (the
// passes' direction projected on what the joint can do).
void Solver::fabrik_map_onto_joints(const IkTarget& t) {
  const std::vector<Vec3>& points = w_.points;
  const std::vector<JointId>& chain = w_.chain;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const JointId j = chain[i];
    if (s_.dof_count(j) == 0) continue;
    const JointId next_joint = i + 1 < chain.size() ? chain[i + 1] : t.effector;
    const Vec3 next_point = i + 1 < chain.size() ? Vec3::Zero() : t.point_in_effector;
    if (turns_freely(j)) {
      const Vec3 origin = w_.world[j.index()].translation;
      const Vec3 current = w_.world[next_joint.index()].apply(next_point) - origin;
      const Vec3 wanted = points[i + 1] - origin;
      if (current.norm() < 1e-12 || wanted.norm() < 1e-12) continue;
      if (rotate_joint_in_world(s_, w_.q, w_.world, j, math::rotation_between(current, wanted))) {
        clamp_box(w_.q);
        skeleton::forward_kinematics(s_, w_.q, w_.world);
      }
      continue;
    }
    for (int d = s_.dof_begin(j); d < s_.dof_begin(j) + s_.dof_count(j); ++d) {
      Eigen::Matrix<double, 6, 1> column;
      skeleton::jacobian(s_, w_.q, w_.world, next_joint, next_point, std::span<const int>(&d, 1),
                         Eigen::Ref<skeleton::Jacobian>(column));
      const Vec3 linear = column.head<3>();
      const Vec3 axis = column.tail<3>();
      const Vec3 e = points[i + 1] - w_.world[next_joint.index()].apply(next_point);
      double amount = 0.0;
      if (axis.squaredNorm() > 0.25) {
        const Harmonic h = point_harmonic(linear, axis, e);
        if (h.a != 0.0 || h.b != 0.0) amount = std::atan2(h.b, h.a);
      } else if (linear.squaredNorm() > 0.0) {
        amount = linear.dot(e) / linear.squaredNorm();
      }
      if (amount == 0.0 || !std::isfinite(amount)) continue;
      step_one_dof(d, amount);
    }
  }
}

Stop Solver::attempt_fabrik(TargetError& worst, double& energy) {
  energy = evaluate(w_.q, w_.error, worst);
  Window window;
  for (int local = 0;; ++local) {
    if (const auto stop = begin_iteration(local, worst)) return *stop;
    const double sweep_start = energy;
    for (const IkTarget& t : targets_) {
      const std::size_t hand = fabrik_chain(t);
      const std::vector<JointId>& chain = w_.chain;
      if (hand == chain.size()) continue;
      // With an orientation target the last movable joint ("hand") takes the orientation and its
      // origin becomes the position goal: world_from_hand* = target · (world_from_point⁻¹ ·
      // world_from_hand).
      const math::RigidTransform point_frame{
          w_.world[t.effector.index()].rotation,
          w_.world[t.effector.index()].apply(t.point_in_effector)};
      const math::RigidTransform point_from_hand =
          point_frame.inverse() * w_.world[chain[hand].index()];
      std::optional<math::RigidTransform> hand_goal;
      if (t.orientation) {
        const math::RigidTransform goal{*t.orientation,
                                        t.position ? *t.position : point_frame.translation};
        hand_goal = goal * point_from_hand;
      }
      if (t.position) {
        // Points: the chain joints' origins (up to the hand with an orientation target, else all
        // and the controlled point).
        std::vector<Vec3>& points = w_.points;
        points.clear();
        const std::size_t last = hand_goal ? hand : chain.size() - 1;
        for (std::size_t i = 0; i <= last; ++i)
          points.push_back(w_.world[chain[i].index()].translation);
        if (!hand_goal) points.push_back(point_frame.translation);
        fabrik_passes(hand_goal ? hand_goal->translation : *t.position);
        fabrik_map_onto_joints(t);
      }
      if (hand_goal) {
        const JointId h = chain[hand];
        const Quat turn =
            (hand_goal->rotation * w_.world[h.index()].rotation.conjugate()).normalized();
        if (rotate_joint_in_world(s_, w_.q, w_.world, h, turn)) {
          clamp_box(w_.q);
          skeleton::forward_kinematics(s_, w_.q, w_.world);
        }
      }
    }
    clamp_box(w_.q);
    energy = evaluate(w_.q, w_.error, worst);
    // A pass that no longer improves: the caller keeps the best pose seen.
    if (!(energy < sweep_start * (1.0 - 1e-12)))
      return within_tolerance(worst) ? Stop::kConverged : Stop::kStationary;
    if (const auto stop = window_check(window, energy, stationarity(), 0.999)) return *stop;
  }
}

}  // namespace kinema::ik::detail
