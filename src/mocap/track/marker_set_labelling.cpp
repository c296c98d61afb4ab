#include "kinema/mocap/track/marker_set_labelling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <variant>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "assignment.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/core/parallel.hpp"
#include "kinema/math/axis_angle.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/mocap/track/runs.hpp"
#include "kinema/mocap/track/track.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/generic_humanoid.hpp"
#include "kinema/skeleton/jacobian.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::mocap {
namespace {

using math::Quat;
using math::RigidTransform;
using math::Vec3;
using skeleton::JointId;

// A cost that no assignment takes while a finite alternative exists (gates are under a metre).
constexpr double kForbidden = 1e6;
// Assignment / pose-fit rounds of a restart with the head turned (at the final gate).
constexpr int kHeadRounds = 4;

// Minimum-cost assignment of each of `rows` rows to a distinct column of a row-major rows × cols
// cost matrix (rows ≤ cols, finite entries): Kuhn–Munkres with potentials and shortest augmenting
// paths over the rectangular matrix itself, O(rows² · cols) — the tracker's square solver
// (assignment.hpp) on the matrix padded with zero rows gives the same optimum (the same
// assignment but for exact ties) at O(cols³), five times the work for a frame's 43 markers and
// ~50 points. Writes each row's column to `col_of_row`.
struct RectangularAssignment {
  std::vector<double> u, v, min_slack;
  std::vector<int> row_of_column, way;
  std::vector<char> used;

  void solve(std::span<const double> cost, int rows, int cols, std::span<int> col_of_row) {
    KINEMA_ASSERT(rows <= cols, "solve_assignment: more rows than columns");
    constexpr double kInf = std::numeric_limits<double>::max();
    const auto nc = static_cast<std::size_t>(cols) + 1;
    // 1-based: column 0 is the virtual column each augmenting path starts from.
    u.assign(static_cast<std::size_t>(rows) + 1, 0.0);
    v.assign(nc, 0.0);
    row_of_column.assign(nc, 0);
    way.assign(nc, 0);
    min_slack.resize(nc);
    used.resize(nc);
    for (int i = 1; i <= rows; ++i) {
      row_of_column[0] = i;
      std::size_t j0 = 0;
      std::fill(min_slack.begin(), min_slack.end(), kInf);
      std::fill(used.begin(), used.end(), 0);
      do {
        used[j0] = 1;
        const auto i0 = static_cast<std::size_t>(row_of_column[j0]);
        const double* row = &cost[(i0 - 1) * static_cast<std::size_t>(cols)];
        double delta = kInf;
        std::size_t j1 = 0;
        for (std::size_t j = 1; j < nc; ++j) {
          if (used[j]) continue;
          const double slack = row[j - 1] - u[i0] - v[j];
          if (slack < min_slack[j]) {
            min_slack[j] = slack;
            way[j] = static_cast<int>(j0);
          }
          if (min_slack[j] < delta) {
            delta = min_slack[j];
            j1 = j;
          }
        }
        for (std::size_t j = 0; j < nc; ++j) {
          if (used[j]) {
            u[static_cast<std::size_t>(row_of_column[j])] += delta;
            v[j] -= delta;
          } else {
            min_slack[j] -= delta;
          }
        }
        j0 = j1;
      } while (row_of_column[j0] != 0);
      do {
        const auto j1 = static_cast<std::size_t>(way[j0]);
        row_of_column[j0] = row_of_column[j1];
        j0 = j1;
      } while (j0 != 0);
    }
    std::fill(col_of_row.begin(), col_of_row.end(), -1);
    for (std::size_t j = 1; j < nc; ++j)
      if (row_of_column[j] > 0)
        col_of_row[static_cast<std::size_t>(row_of_column[j] - 1)] = static_cast<int>(j - 1);
  }
};

// Markers → points with an outlier cost: each marker takes a point within `gate` at its squared
// distance or stays missing at gate²; a point left over is a ghost (free).
struct Assignment {
  std::vector<int> point_of_marker;  // into `points`, −1: missing
  double cost = 0.0;
  std::size_t assigned = 0;
};

// Squared distance with the component along `axis` (unit, or zero: none) weighted by
// kAlongWeight: a marker placed part of the way along a bone may sit anywhere along it.
constexpr double kAlongWeight = 0.25;
double weighted_d2(const Vec3& r, const Vec3& axis) {
  const double along = r.dot(axis);
  return r.squaredNorm() - (1.0 - kAlongWeight * kAlongWeight) * along * along;
}

// Reused by every assignment of a fit (no allocation once grown).
struct AssignScratch {
  std::vector<double> cost;
  std::vector<int> col;
  RectangularAssignment solver;
};

Assignment assign(std::span<const Vec3> predicted, std::span<const Vec3> axes,
                  std::span<const Vec3> points, double gate, AssignScratch& scratch) {
  const int n = static_cast<int>(predicted.size());
  const int m = static_cast<int>(points.size());
  const int cols = m + n;
  const double gate2 = gate * gate;
  std::vector<double>& cost = scratch.cost;
  cost.assign(static_cast<std::size_t>(n) * static_cast<std::size_t>(cols), kForbidden);
  for (int i = 0; i < n; ++i) {
    double* row = &cost[static_cast<std::size_t>(i) * static_cast<std::size_t>(cols)];
    for (int j = 0; j < m; ++j) {
      const double d2 =
          weighted_d2(predicted[static_cast<std::size_t>(i)] - points[static_cast<std::size_t>(j)],
                      axes[static_cast<std::size_t>(i)]);
      if (d2 < gate2) row[j] = d2;
    }
    row[m + i] = gate2;
  }
  scratch.col.resize(static_cast<std::size_t>(n));
  scratch.solver.solve(cost, n, cols, scratch.col);
  const std::vector<int>& col = scratch.col;
  Assignment out;
  out.point_of_marker.assign(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    const int j = col[static_cast<std::size_t>(i)];
    if (j >= 0 && j < m) {
      out.point_of_marker[static_cast<std::size_t>(i)] = j;
      out.cost +=
          weighted_d2(predicted[static_cast<std::size_t>(i)] - points[static_cast<std::size_t>(j)],
                      axes[static_cast<std::size_t>(i)]);
      ++out.assigned;
    } else {
      out.cost += gate2;
    }
  }
  return out;
}

// The model's body frame (columns right, forward, up) at a pose: right = left hip → right hip,
// up = pelvis → head.
math::Mat3 body_frame(const skeleton::HumanoidMap& roles, std::span<const RigidTransform> world) {
  using skeleton::HumanoidRole;
  const auto at = [&](HumanoidRole r) { return world[roles[r].index()].translation; };
  Vec3 up = at(HumanoidRole::kHead) - at(HumanoidRole::kPelvis);
  Vec3 right = at(HumanoidRole::kRightHip) - at(HumanoidRole::kLeftHip);
  up.normalize();
  right = (right - right.dot(up) * up).normalized();
  math::Mat3 frame;
  frame.col(0) = right;
  frame.col(1) = up.cross(right);
  frame.col(2) = up;
  return frame;
}

// What a fit moves: the pose vector and the uniform scale about the root joint's origin.
struct State {
  std::vector<double> q;
  double scale = 1.0;
};

// Everything a fit of one model reuses.
class Fitter {
 public:
  Fitter(const MarkerSetModel& model, const MarkerSetLabellingOptions& options)
      : model_(model),
        options_(options),
        sk_(model.skeleton),
        world_(sk_.joint_count()),
        predicted_(model.markers.markers.size()),
        axes_(model.markers.markers.size(), Vec3::Zero()),
        jacobian_(6, static_cast<Eigen::Index>(sk_.dof_count())),
        root_jacobian_(6, static_cast<Eigen::Index>(sk_.dof_count())),
        jm_(3, static_cast<Eigen::Index>(sk_.dof_count()) + (model.scalable ? 1 : 0)) {
    root_ = model.roles[skeleton::HumanoidRole::kPelvis];
    while (sk_.parent(root_).valid()) root_ = sk_.parent(root_);
    // Per marker, the DOFs that move it (its joint's and its ancestors', ascending): the other
    // columns of its Jacobian are zero, so the normal equations skip them.
    marker_dofs_.resize(model.markers.markers.size());
    for (std::size_t i = 0; i < marker_dofs_.size(); ++i) {
      std::vector<int>& dofs = marker_dofs_[i];
      for (JointId j = model.markers.markers[i].ride; j.valid(); j = sk_.parent(j))
        for (int d = 0; d < sk_.dof_count(j); ++d) dofs.push_back(sk_.dof_begin(j) + d);
      std::sort(dofs.begin(), dofs.end());
    }
    // The prior: each rotational DOF of a non-root joint toward the standing pose.
    prior_.assign(sk_.dof_count(), 0);
    for (std::size_t j = 0; j < sk_.joint_count(); ++j) {
      const JointId id(static_cast<JointId::rep_type>(j));
      if (!sk_.parent(id).valid()) continue;
      const auto& art = sk_.joint(id).articulation;
      const int begin = sk_.dof_begin(id);
      if (std::holds_alternative<skeleton::BallJoint>(art) ||
          std::holds_alternative<skeleton::RevoluteJoint>(art)) {
        for (int d = 0; d < sk_.dof_count(id); ++d) prior_[static_cast<std::size_t>(begin + d)] = 1;
      } else if (const auto* channels = std::get_if<skeleton::ChannelJoint>(&art)) {
        for (std::size_t c = 0; c < channels->channels.size(); ++c)
          if (channels->channels[c].kind == skeleton::ChannelKind::kRotation)
            prior_[static_cast<std::size_t>(begin) + c] = 1;
      }
    }
  }

  [[nodiscard]] const skeleton::Skeleton& skeleton() const { return sk_; }
  [[nodiscard]] JointId root() const { return root_; }

  // Marker positions of a state into predicted_ (and world_), and each sliding marker's bone
  // direction into axes_.
  std::span<const Vec3> predict(const State& s) {
    skeleton::forward_kinematics(sk_, s.q, world_);
    const Vec3 t = world_[root_.index()].translation;
    for (std::size_t i = 0; i < predicted_.size(); ++i) {
      const skeleton::PlacedMarker& pm = model_.markers.markers[i];
      predicted_[i] = t + s.scale * (world_[pm.ride.index()].apply(pm.offset_in_joint) - t);
      axes_[i].setZero();
      if (i < model_.slides.size() && model_.slides[i].from.valid() &&
          model_.slides[i].to.valid()) {
        const Vec3 d = world_[model_.slides[i].to.index()].translation -
                       world_[model_.slides[i].from.index()].translation;
        if (d.norm() > 1e-9) axes_[i] = d.normalized();
      }
    }
    return predicted_;
  }
  [[nodiscard]] std::span<const Vec3> axes() const { return axes_; }
  [[nodiscard]] std::span<const RigidTransform> world() const { return world_; }

  // The prior's residual of a state: per prior DOF, its angle from the standing pose.
  void prior_residual(const State& s, Eigen::VectorXd& phi) const {
    phi.setZero(static_cast<Eigen::Index>(sk_.dof_count()));
    for (std::size_t j = 0; j < sk_.joint_count(); ++j) {
      const JointId id(static_cast<JointId::rep_type>(j));
      if (!sk_.parent(id).valid()) continue;
      const int pb = sk_.position_begin(id);
      const int db = sk_.dof_begin(id);
      const auto& art = sk_.joint(id).articulation;
      if (std::holds_alternative<skeleton::BallJoint>(art)) {
        const auto v = [&](const std::vector<double>& q, int k) {
          return q[static_cast<std::size_t>(pb + k)];
        };
        const Quat now(v(s.q, 0), v(s.q, 1), v(s.q, 2), v(s.q, 3));
        const Quat rest(v(model_.standing_pose, 0), v(model_.standing_pose, 1),
                        v(model_.standing_pose, 2), v(model_.standing_pose, 3));
        const Vec3 r = math::rotvec_from_quat(rest.normalized().conjugate() * now.normalized());
        phi.segment<3>(db) = r;
      } else {
        for (int d = 0; d < sk_.dof_count(id); ++d)
          if (prior_[static_cast<std::size_t>(db + d)])
            phi[db + d] = s.q[static_cast<std::size_t>(pb + d)] -
                          model_.standing_pose[static_cast<std::size_t>(pb + d)];
      }
    }
  }

  // Σ ‖predicted − point‖² over assigned markers plus the prior.
  double objective(const State& s, std::span<const int> point_of_marker,
                   std::span<const Vec3> points) {
    predict(s);
    double e = 0.0;
    for (std::size_t i = 0; i < predicted_.size(); ++i)
      if (point_of_marker[i] >= 0)
        e += weighted_d2(predicted_[i] - points[static_cast<std::size_t>(point_of_marker[i])],
                         axes_[i]);
    Eigen::VectorXd phi;
    prior_residual(s, phi);
    const double w = options_.pose_prior_m_per_rad;
    for (Eigen::Index k = 0; k < phi.size(); ++k)
      if (prior_[static_cast<std::size_t>(k)]) e += w * w * phi[k] * phi[k];
    return e;
  }

  // Levenberg–Marquardt steps on the assigned markers.
  void fit_pose(State& s, std::span<const int> point_of_marker, std::span<const Vec3> points,
                int iterations) {
    const auto dofs = static_cast<Eigen::Index>(sk_.dof_count());
    const Eigen::Index unknowns = dofs + (model_.scalable ? 1 : 0);
    const double w2 = options_.pose_prior_m_per_rad * options_.pose_prior_m_per_rad;
    double energy = objective(s, point_of_marker, points);
    for (int it = 0; it < iterations; ++it) {
      predict(s);
      const Vec3 t = world_[root_.index()].translation;
      skeleton::jacobian(sk_, s.q, world_, root_, Vec3::Zero(), root_jacobian_);
      Eigen::MatrixXd jtj = Eigen::MatrixXd::Zero(unknowns, unknowns);
      Eigen::VectorXd jtr = Eigen::VectorXd::Zero(unknowns);
      Eigen::MatrixXd& jm = jm_;
      for (std::size_t i = 0; i < predicted_.size(); ++i) {
        if (point_of_marker[i] < 0) continue;
        const skeleton::PlacedMarker& pm = model_.markers.markers[i];
        skeleton::jacobian(sk_, s.q, world_, pm.ride, pm.offset_in_joint, jacobian_);
        jm.leftCols(dofs) =
            s.scale * jacobian_.topRows<3>() + (1.0 - s.scale) * root_jacobian_.topRows<3>();
        if (model_.scalable) jm.col(dofs) = world_[pm.ride.index()].apply(pm.offset_in_joint) - t;
        Vec3 r = predicted_[i] - points[static_cast<std::size_t>(point_of_marker[i])];
        // The weighted residual P r, P = I − (1 − w) a aᵀ (the bone direction held fixed).
        const Vec3& a = axes_[i];
        if (a.squaredNorm() > 0.0) {
          const Eigen::RowVectorXd along = a.transpose() * jm;
          jm -= (1.0 - kAlongWeight) * a * along;
          r -= (1.0 - kAlongWeight) * a.dot(r) * a;
        }
        // jᵀj over the marker's own DOFs (and the scale): its other columns are zero. The sum
        // runs over the three rows in order, as the dense product does, so the fit is the same
        // to the last bit.
        const std::vector<int>& mine = marker_dofs_[i];
        const std::size_t k = mine.size() + (model_.scalable ? 1 : 0);
        const auto column = [&](std::size_t c) {
          return c < mine.size() ? static_cast<Eigen::Index>(mine[c]) : dofs;
        };
        for (std::size_t c = 0; c < k; ++c) {
          const Eigen::Index cc = column(c);
          for (std::size_t d = 0; d < k; ++d) {
            const Eigen::Index dd = column(d);
            double acc = jm(0, cc) * jm(0, dd);
            acc += jm(1, cc) * jm(1, dd);
            acc += jm(2, cc) * jm(2, dd);
            jtj(cc, dd) += acc;
          }
        }
        jtr.noalias() += jm.transpose() * r;
      }
      Eigen::VectorXd phi;
      prior_residual(s, phi);
      for (Eigen::Index k = 0; k < dofs; ++k) {
        if (!prior_[static_cast<std::size_t>(k)]) continue;
        jtj(k, k) += w2;
        jtr[k] += w2 * phi[k];
      }
      bool improved = false;
      for (int attempt = 0; attempt < 6 && !improved; ++attempt) {
        Eigen::MatrixXd a = jtj;
        for (Eigen::Index k = 0; k < unknowns; ++k) a(k, k) += lambda_ * a(k, k) + 1e-9;
        const Eigen::VectorXd step = a.ldlt().solve(-jtr);
        if (!step.allFinite()) break;
        State trial{.q = std::vector<double>(s.q.size()), .scale = s.scale};
        skeleton::integrate(sk_, s.q, std::span<const double>(step.data(), sk_.dof_count()), 1.0,
                            trial.q);
        if (model_.scalable) trial.scale = std::clamp(s.scale + step[dofs], 0.5, 2.0);
        const double e = objective(trial, point_of_marker, points);
        if (e < energy) {
          s = std::move(trial);
          energy = e;
          lambda_ = std::max(lambda_ / 3.0, 1e-6);
          improved = true;
        } else {
          lambda_ *= 4.0;
        }
      }
      if (!improved) break;
    }
  }

  void reset_damping() { lambda_ = 1e-3; }
  AssignScratch& scratch() { return scratch_; }

 private:
  const MarkerSetModel& model_;
  const MarkerSetLabellingOptions& options_;
  const skeleton::Skeleton& sk_;
  JointId root_{};
  std::vector<RigidTransform> world_;
  std::vector<Vec3> predicted_;
  std::vector<Vec3> axes_;
  skeleton::Jacobian jacobian_;
  skeleton::Jacobian root_jacobian_;
  Eigen::MatrixXd jm_;
  std::vector<std::vector<int>> marker_dofs_;
  AssignScratch scratch_;
  std::vector<char> prior_;
  double lambda_ = 1e-3;
};

// The state with the whole body moved by `world_new_from_old` (about the world origin).
State moved(const skeleton::Skeleton& sk, JointId root, const State& s,
            const RigidTransform& world_new_from_old) {
  State out = s;
  const int pb = sk.position_begin(root);
  const int pc = sk.position_count(root);
  std::span<const double> values(s.q.data() + pb, static_cast<std::size_t>(pc));
  const RigidTransform local = skeleton::local_transform(sk, root, values);
  std::span<double> target(out.q.data() + pb, static_cast<std::size_t>(pc));
  if (auto ok = skeleton::joint_values_from_local_transform(sk, root, world_new_from_old * local,
                                                            target, values);
      !ok)
    return s;
  return out;
}

// Turns joint j by the world rotation `turn` (its children follow): its local rotation becomes
// parent⁻¹ · turn · world rotation, written into `out` from the values `q` holds (kAfterOffset:
// local = offset · A; the offset's translation stays where it is). `world`: FK of `q`. A joint
// whose values cannot express the turn is left as it is.
void turn_in_world(const skeleton::Skeleton& sk, JointId j, std::span<const RigidTransform> world,
                   const Quat& turn, std::span<const double> q, std::span<double> out) {
  const int pb = sk.position_begin(j);
  const int pc = sk.position_count(j);
  const std::span<const double> values =
      q.subspan(static_cast<std::size_t>(pb), static_cast<std::size_t>(pc));
  RigidTransform local = skeleton::local_transform(sk, j, values);
  const Quat parent_rotation = world[sk.parent(j).index()].rotation;
  local.rotation = (parent_rotation.conjugate() * turn * world[j.index()].rotation).normalized();
  std::vector<double> fresh(static_cast<std::size_t>(pc));
  if (skeleton::joint_values_from_local_transform(sk, j, local, fresh, values))
    std::copy(fresh.begin(), fresh.end(), out.begin() + pb);
}

// The state with each upper arm swung `angle` radians down toward −up (about the shoulder).
State arms_lowered(const skeleton::Skeleton& sk, const skeleton::HumanoidMap& roles, const State& s,
                   const Vec3& up, double angle) {
  using skeleton::HumanoidRole;
  State out = s;
  std::vector<RigidTransform> world(sk.joint_count());
  for (const auto& [shoulder, elbow] :
       {std::pair{HumanoidRole::kLeftShoulder, HumanoidRole::kLeftElbow},
        std::pair{HumanoidRole::kRightShoulder, HumanoidRole::kRightElbow}}) {
    skeleton::forward_kinematics(sk, out.q, world);
    const JointId j = roles[shoulder];
    const JointId e = roles[elbow];
    if (!j.valid() || !e.valid() || !sk.parent(j).valid()) continue;
    const Vec3 d = (world[e.index()].translation - world[j.index()].translation).normalized();
    Vec3 horizontal = d - d.dot(up) * up;
    if (horizontal.norm() < 1e-6) continue;
    horizontal.normalize();
    const double current = std::asin(std::clamp(d.dot(up), -1.0, 1.0));
    const double target = current - angle;
    const Vec3 to = std::cos(target) * horizontal + std::sin(target) * up;
    const Quat turn = Quat::FromTwoVectors(d, to);
    turn_in_world(sk, j, world, turn, s.q, out.q);
  }
  return out;
}

// The state with the legs in a stride: the left hip flexed by `angle` radians about the body's
// right axis `right` (world), the right hip extended as much.
State striding(const skeleton::Skeleton& sk, const skeleton::HumanoidMap& roles, const State& s,
               const Vec3& right, double angle) {
  using skeleton::HumanoidRole;
  State out = s;
  std::vector<RigidTransform> world(sk.joint_count());
  for (const auto& [hip, sign] :
       {std::pair{HumanoidRole::kLeftHip, 1.0}, std::pair{HumanoidRole::kRightHip, -1.0}}) {
    const JointId j = roles[hip];
    if (!j.valid() || !sk.parent(j).valid()) continue;
    skeleton::forward_kinematics(sk, out.q, world);
    const Quat turn(Eigen::AngleAxisd(sign * angle, right));
    turn_in_world(sk, j, world, turn, out.q, out.q);
  }
  return out;
}

struct RigidCandidate {
  RigidTransform world_from_model{};
  double score = 0.0;
};

// Trimmed ICP of the standing model's markers (`model_points`, already scaled) onto the points
// from one starting transform; nearest neighbours, Kabsch on the pairs inside a shrinking gate.
RigidCandidate rigid_icp(std::span<const Vec3> model_points, std::span<const Vec3> points,
                         RigidTransform start) {
  std::vector<Vec3> a;
  std::vector<Vec3> b;
  RigidTransform t = start;
  const auto nearest = [&](const Vec3& p, double& d2) {
    int best = -1;
    d2 = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < points.size(); ++j) {
      const double e = (points[j] - p).squaredNorm();
      if (e < d2) {
        d2 = e;
        best = static_cast<int>(j);
      }
    }
    return best;
  };
  constexpr int kIterations = 10;
  for (int it = 0; it < kIterations; ++it) {
    const double gate = 0.35 * std::pow(0.12 / 0.35, it / double(kIterations - 1));
    a.clear();
    b.clear();
    for (const Vec3& m : model_points) {
      double d2 = 0.0;
      const Vec3 p = t.apply(m);
      const int j = nearest(p, d2);
      if (j >= 0 && d2 < gate * gate) {
        a.push_back(m);
        b.push_back(points[static_cast<std::size_t>(j)]);
      }
    }
    if (a.size() < 3) break;
    t = math::fit_rigid_transform(a, b).b_from_a;
  }
  RigidCandidate out{.world_from_model = t, .score = 0.0};
  constexpr double kTrim = 0.1;
  for (const Vec3& m : model_points) {
    double d2 = 0.0;
    nearest(t.apply(m), d2);
    out.score += std::min(d2, kTrim * kTrim);
  }
  return out;
}

// The coordinate-wise median of points.
Vec3 median_point(std::span<const Vec3> points) {
  Vec3 out = Vec3::Zero();
  std::vector<double> v(points.size());
  for (int axis = 0; axis < 3; ++axis) {
    for (std::size_t i = 0; i < points.size(); ++i) v[i] = points[i][axis];
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    out[axis] = v[v.size() / 2];
  }
  return out;
}

// Extent of points along a direction, from the 5th to the 95th percentile.
double extent_along(std::span<const Vec3> points, const Vec3& direction, double* low = nullptr) {
  std::vector<double> h;
  h.reserve(points.size());
  for (const Vec3& p : points) h.push_back(p.dot(direction));
  std::sort(h.begin(), h.end());
  const auto pick = [&](double f) {
    return h[static_cast<std::size_t>(std::lround(f * static_cast<double>(h.size() - 1)))];
  };
  if (low != nullptr) *low = pick(0.0);
  return pick(0.95) - pick(0.05);
}

}  // namespace

core::Result<void> MarkerSetLabellingOptions::validate() const {
  if (!up.allFinite() || std::abs(up.norm() - 1.0) > 1e-6)
    return core::invalid_argument("marker-set labelling: `up` must be a unit vector");
  if (heading_steps < 1 || refined_headings < 1 || alternations < 1 || pose_iterations < 1)
    return core::invalid_argument(
        "marker-set labelling: heading_steps, refined_headings, alternations and "
        "pose_iterations must be at least 1");
  if (!(std::isfinite(initial_gate_m) && initial_gate_m > 0.0))
    return core::invalid_argument(
        "marker-set labelling: initial_gate_m must be positive and finite");
  if (!(std::isfinite(max_distance_m) && max_distance_m > 0.0))
    return core::invalid_argument(
        "marker-set labelling: max_distance_m must be positive and finite");
  if (max_distance_m > initial_gate_m)
    return core::invalid_argument(
        "marker-set labelling: max_distance_m must not exceed initial_gate_m");
  if (!(std::isfinite(pose_prior_m_per_rad) && pose_prior_m_per_rad >= 0.0))
    return core::invalid_argument(
        "marker-set labelling: pose_prior_m_per_rad must be finite and not negative");
  if (facing && !facing->allFinite())
    return core::invalid_argument("marker-set labelling: `facing` must be finite");
  return core::ok();
}

core::Result<void> TakeLabellingOptions::validate() const {
  KINEMA_TRY(frame.validate());
  if (candidates == 0)
    return core::invalid_argument("take labelling: candidates must be at least 1");
  if (!(std::isfinite(smoothness_m) && smoothness_m >= 0.0))
    return core::invalid_argument("take labelling: smoothness_m must be finite and not negative");
  return core::ok();
}

namespace {

// Per marker of `set`, the bone it is placed along (anchor → toward), when it is.
std::vector<MarkerSlide> slides_of(const skeleton::MarkerSet& set,
                                   const skeleton::Skeleton& skeleton,
                                   const skeleton::HumanoidMap& roles) {
  const auto joint = [&](const std::string& word) {
    if (const auto role = skeleton::parse_humanoid_role(word)) return roles[*role];
    return skeleton.find(word);
  };
  std::vector<MarkerSlide> out;
  for (const skeleton::MarkerDef& def : set.markers) {
    MarkerSlide slide;
    if (!def.toward.empty() && def.along > 0.0) {
      slide.from = joint(def.anchor);
      slide.to = joint(def.toward);
    }
    out.push_back(slide);
  }
  return out;
}

}  // namespace

core::Result<MarkerSetModel> make_marker_set_model(const skeleton::MarkerSet& set,
                                                   double height_m) {
  auto body = skeleton::generic_humanoid(height_m);
  if (!body) return body.error();
  std::vector<double> pose = skeleton::rest_pose(body->skeleton);
  auto placed = skeleton::place_markers(set, body->skeleton, body->roles, pose);
  if (!placed) return placed.error();
  std::vector<MarkerSlide> slides = slides_of(set, body->skeleton, body->roles);
  return MarkerSetModel{.skeleton = std::move(body->skeleton),
                        .roles = body->roles,
                        .standing_pose = std::move(pose),
                        .markers = std::move(*placed),
                        .slides = std::move(slides),
                        .scalable = true};
}

core::Result<MarkerSetModel> make_marker_set_model(const skeleton::MarkerSet& set,
                                                   const skeleton::Skeleton& skeleton,
                                                   const skeleton::HumanoidMap& roles,
                                                   std::span<const double> pose) {
  auto placed = skeleton::place_markers(set, skeleton, roles, pose);
  if (!placed) return placed.error();
  return MarkerSetModel{.skeleton = skeleton,
                        .roles = roles,
                        .standing_pose = std::vector<double>(pose.begin(), pose.end()),
                        .markers = std::move(*placed),
                        .slides = slides_of(set, skeleton, roles),
                        .scalable = false};
}

core::Result<FrameLabelling> label_frame(const MarkerSetModel& model,
                                         std::span<const Vec3> input_points,
                                         const MarkerSetLabellingOptions& options) {
  KINEMA_TRY(options.validate());
  const std::size_t n = model.markers.markers.size();
  FrameLabelling out;
  out.labels.labels.reserve(n);
  for (const auto& m : model.markers.markers) out.labels.labels.push_back(m.name);
  out.labels.positions.assign(n, Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  out.marker_of_point.assign(input_points.size(), -1);
  out.point_of_marker.assign(n, -1);

  std::vector<Vec3> points;
  std::vector<std::size_t> input_of;
  for (std::size_t j = 0; j < input_points.size(); ++j)
    if (input_points[j].allFinite()) {
      points.push_back(input_points[j]);
      input_of.push_back(j);
    }
  if (points.size() < 3 || n == 0) return out;

  Fitter fitter(model, options);
  const skeleton::Skeleton& sk = fitter.skeleton();
  const JointId root = fitter.root();
  State best;
  Assignment best_assignment;
  double best_cost = std::numeric_limits<double>::infinity();
  const double final_gate = options.max_distance_m;
  // Alternations of assignment and pose fit from `s`, the gate shrinking to the final one; the
  // final gate's assignment in `a`.
  const auto alternate = [&](State& s, Assignment& a) {
    fitter.reset_damping();
    for (int round = 0; round < options.alternations; ++round) {
      const double f =
          options.alternations > 1 ? static_cast<double>(round) / (options.alternations - 1) : 1.0;
      const double gate = options.initial_gate_m * std::pow(final_gate / options.initial_gate_m, f);
      {
        const std::span<const Vec3> predicted_now = fitter.predict(s);
        a = assign(predicted_now, fitter.axes(), points, gate, fitter.scratch());
      }
      if (a.assigned < 3) break;
      fitter.fit_pose(s, a.point_of_marker, points, options.pose_iterations);
    }
    const std::span<const Vec3> predicted_now = fitter.predict(s);
    a = assign(predicted_now, fitter.axes(), points, final_gate, fitter.scratch());
  };
  State standing{.q = model.standing_pose, .scale = 1.0};
  (void)fitter.predict(standing);
  const math::Mat3 model_frame = body_frame(model.roles, fitter.world());

  // The body's points: those within 1.2 m across the ground of the points' median, so that a
  // far calibration object or a reflection on the floor sets neither the height nor the start.
  const Vec3 data_centre = median_point(points);
  std::vector<Vec3> body_points;
  for (const Vec3& p : points) {
    Vec3 d = p - data_centre;
    d -= d.dot(options.up) * options.up;
    if (d.norm() < 1.2) body_points.push_back(p);
  }
  if (body_points.size() < 3) body_points = points;
  // Height: the points' extent along up against the standing model's markers' extent; the
  // search tries it and ±10 % (ghosts and a bent figure shift the extent), the fit refines it.
  const std::span<const Vec3> standing_markers = fitter.predict(standing);
  const std::vector<Vec3> unscaled(standing_markers.begin(), standing_markers.end());
  const Vec3 model_up = model_frame.col(2);
  const double data_extent = extent_along(body_points, options.up);
  const double model_extent = extent_along(unscaled, model_up);
  double nominal = model.scale;
  if (model.scalable && model_extent > 1e-3 && data_extent > 1e-3)
    nominal = std::clamp(data_extent / model_extent, 0.5, 2.0);
  std::vector<double> scales = {nominal};
  if (model.scalable) scales = {0.9 * nominal, nominal, 1.1 * nominal};
  const Vec3 root_at = fitter.world()[root.index()].translation;

  // Ground axes of the data.
  const Vec3 e1 = options.up.unitOrthogonal();
  const Vec3 e2 = options.up.cross(e1);
  const auto start_at = [&](double heading, const Vec3& model_centre) {
    const Vec3 forward = std::cos(heading) * e1 + std::sin(heading) * e2;
    math::Mat3 data_frame;
    data_frame.col(0) = forward.cross(options.up);
    data_frame.col(1) = forward;
    data_frame.col(2) = options.up;
    RigidTransform t;
    t.rotation = Quat(data_frame * model_frame.transpose()).normalized();
    t.translation = data_centre - t.rotation * model_centre;
    return t;
  };
  // The arms-down start only matters when the set has markers on the arms.
  bool arm_markers = false;
  for (const auto role :
       {skeleton::HumanoidRole::kLeftShoulder, skeleton::HumanoidRole::kRightShoulder}) {
    const JointId shoulder = model.roles[role];
    if (!shoulder.valid()) continue;
    for (const auto& m : model.markers.markers) arm_markers |= sk.is_ancestor(shoulder, m.ride);
  }
  std::vector<double> arm_angles = {0.0};
  if (arm_markers) arm_angles.push_back(1.2);
  // Likewise the strides, for markers on the legs.
  bool leg_markers = false;
  for (const auto role : {skeleton::HumanoidRole::kLeftHip, skeleton::HumanoidRole::kRightHip}) {
    const JointId hip = model.roles[role];
    if (!hip.valid()) continue;
    for (const auto& m : model.markers.markers) leg_markers |= sk.is_ancestor(hip, m.ride);
  }
  std::vector<double> strides = {0.0};
  if (leg_markers) strides = {0.0, 0.35, -0.35};

  struct Start {
    RigidCandidate rigid;
    double scale = 1.0;
    double arm_angle = 0.0;
  };
  std::vector<Start> rigid;
  std::vector<std::vector<Vec3>> scaled_points;
  for (const double arm_angle : arm_angles) {
    State posed = arm_angle > 0.0
                      ? arms_lowered(sk, model.roles, standing, model_frame.col(2), arm_angle)
                      : standing;
    const std::span<const Vec3> posed_markers = fitter.predict(posed);
    const std::vector<Vec3> unscaled_posed(posed_markers.begin(), posed_markers.end());
    for (const double scale : scales) {
      std::vector<Vec3> model_points = unscaled_posed;
      for (Vec3& p : model_points) p = root_at + scale * (p - root_at);
      const Vec3 model_centre = median_point(model_points);
      for (int k = 0; k < options.heading_steps; ++k)
        rigid.push_back({.rigid = rigid_icp(
                             model_points, body_points,
                             start_at(2.0 * math::kPi * k / options.heading_steps, model_centre)),
                         .scale = scale,
                         .arm_angle = arm_angle});
      if (options.facing && scale == nominal) {
        const Vec3 f = *options.facing - options.facing->dot(options.up) * options.up;
        if (f.norm() > 1e-9) {
          Start hinted{.rigid = rigid_icp(model_points, body_points,
                                          start_at(std::atan2(f.dot(e2), f.dot(e1)), model_centre)),
                       .scale = scale,
                       .arm_angle = arm_angle};
          hinted.rigid.score = -1.0;  // always fitted
          rigid.push_back(hinted);
        }
      }
    }
  }
  std::sort(rigid.begin(), rigid.end(),
            [](const Start& a, const Start& b) { return a.rigid.score < b.rigid.score; });
  const auto heading_of = [&](const RigidTransform& t) {
    const Vec3 f = t.rotation * model_frame.col(1);
    return std::atan2(f.dot(e2), f.dot(e1));
  };
  std::vector<Start> chosen;
  for (const Start& c : rigid) {
    if (static_cast<int>(chosen.size()) >= options.refined_headings + (options.facing ? 1 : 0))
      break;
    bool distinct = true;
    for (const Start& o : chosen) {
      double d =
          std::abs(heading_of(c.rigid.world_from_model) - heading_of(o.rigid.world_from_model));
      d = std::min(d, 2.0 * math::kPi - d);
      distinct &= d > 0.35;
    }
    if (distinct) chosen.push_back(c);
  }
  // Full fits from each rigid start, arms out and arms down.
  for (const Start& c : chosen) {
    for (const double arm_angle : arm_angles) {
      for (const double stride : strides) {
        State start = standing;
        start.scale = c.scale;
        if (arm_angle > 0.0)
          start = arms_lowered(sk, model.roles, start, model_frame.col(2), arm_angle);
        if (stride != 0.0) start = striding(sk, model.roles, start, model_frame.col(0), stride);
        State s = moved(sk, root, start, c.rigid.world_from_model);
        Assignment a;
        alternate(s, a);
        if (a.cost < best_cost) {
          best_cost = a.cost;
          best = s;
          best_assignment = a;
        }
      }
    }
  }
  if (best.q.empty()) return out;

  // The head turned: a subject may look far to one side (60° and more) for a whole take, and a
  // fit started with the head straight falls into a labelling of the head markers turned by a
  // quarter (each named after its neighbour, about as close). The best fit is restarted with its
  // head turned about the body's up by ±35° and ±70°; the lower cost wins.
  if (const JointId head = model.roles[skeleton::HumanoidRole::kHead];
      head.valid() && sk.parent(head).valid()) {
    std::size_t head_markers = 0;
    for (const auto& m : model.markers.markers)
      head_markers += m.ride == head || sk.is_ancestor(head, m.ride) ? 1 : 0;
    if (head_markers >= 3) {
      const State straight = best;
      for (const double angle : {-1.2, -0.6, 0.6, 1.2}) {
        (void)fitter.predict(straight);
        const Vec3 body_up = body_frame(model.roles, fitter.world()).col(2);
        State s = straight;
        turn_in_world(sk, head, fitter.world(), Quat(Eigen::AngleAxisd(angle, body_up)), straight.q,
                      s.q);
        fitter.reset_damping();
        Assignment a;
        for (int round = 0; round < kHeadRounds; ++round) {
          a = assign(fitter.predict(s), fitter.axes(), points, final_gate, fitter.scratch());
          if (a.assigned < 3) break;
          fitter.fit_pose(s, a.point_of_marker, points, options.pose_iterations);
        }
        a = assign(fitter.predict(s), fitter.axes(), points, final_gate, fitter.scratch());
        if (a.cost < best_cost) {
          best_cost = a.cost;
          best = s;
          best_assignment = a;
        }
      }
    }
  }

  const std::span<const Vec3> predicted = fitter.predict(best);
  double sum2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const int j = best_assignment.point_of_marker[i];
    if (j < 0) continue;
    out.point_of_marker[i] = static_cast<int>(input_of[static_cast<std::size_t>(j)]);
    out.marker_of_point[input_of[static_cast<std::size_t>(j)]] = static_cast<int>(i);
    out.labels.positions[i] = points[static_cast<std::size_t>(j)];
    sum2 += weighted_d2(predicted[i] - points[static_cast<std::size_t>(j)], fitter.axes()[i]);
  }
  out.model_markers_in_world.assign(predicted.begin(), predicted.end());
  out.assigned = best_assignment.assigned;
  out.rms_m = out.assigned > 0 ? std::sqrt(sum2 / static_cast<double>(out.assigned)) : 0.0;
  out.scale = best.scale;
  out.pose = best.q;
  out.cost = best_cost;
  const Vec3 t = fitter.world()[root.index()].translation;
  out.joints_in_world.reserve(sk.joint_count());
  for (const RigidTransform& w : fitter.world())
    out.joints_in_world.push_back(t + best.scale * (w.translation - t));
  return out;
}

MarkerSetModel calibrate_model(const MarkerSetModel& model, const FrameLabelling& labelling) {
  MarkerSetModel out = model;
  const skeleton::Skeleton& sk = model.skeleton;
  if (labelling.pose.size() != sk.position_count() ||
      labelling.labels.positions.size() != model.markers.markers.size())
    return out;
  std::vector<RigidTransform> world(sk.joint_count());
  skeleton::forward_kinematics(sk, labelling.pose, world);
  JointId root = model.roles[skeleton::HumanoidRole::kPelvis];
  while (sk.parent(root).valid()) root = sk.parent(root);
  const Vec3 t = world[root.index()].translation;
  const double s = labelling.scale;
  for (std::size_t i = 0; i < out.markers.markers.size(); ++i) {
    const Vec3& p = labelling.labels.positions[i];
    if (!p.allFinite()) continue;
    skeleton::PlacedMarker& m = out.markers.markers[i];
    // p = t + s (W o − t)  ⇒  o = W⁻¹ ((p − t) / s + t).
    m.offset_in_joint = world[m.ride.index()].inverse().apply((p - t) / s + t);
  }
  out.scale = s;
  out.scalable = false;
  out.slides.clear();  // the offsets are now the subject's own: no sliding along bones
  return out;
}

namespace {

// label_frame of `model` on each cloud of `jobs` (cloud, options), `threads` at a time: the
// fits are independent, so the results do not depend on the thread count. Fails as label_frame
// does (the first failing job's error).
core::Result<std::vector<FrameLabelling>> label_frames(
    const MarkerSetModel& model,
    std::span<const std::pair<const std::vector<Vec3>*, const MarkerSetLabellingOptions*>> jobs,
    int threads) {
  std::vector<std::optional<core::Result<FrameLabelling>>> results(jobs.size());
  core::parallel_for(jobs.size(), threads, [&](std::size_t i) {
    results[i] = label_frame(model, *jobs[i].first, *jobs[i].second);
  });
  std::vector<FrameLabelling> out;
  out.reserve(jobs.size());
  for (auto& r : results) {
    if (!*r) return r->error();
    out.push_back(std::move(**r));
  }
  return out;
}

// label_take on `points`, the vote over `tracked` (track_markers' trajectories of them) or, when
// null, over its own tracking of them.
core::Result<TakeLabelling> label_take_impl(const MarkerSetModel& model,
                                            const MarkerTrajectories& points,
                                            const MarkerTrajectories* tracked_points,
                                            const TakeLabellingOptions& options) {
  KINEMA_TRY(options.validate());
  KINEMA_TRY(points.validate());
  if (tracked_points != nullptr) {
    KINEMA_TRY(tracked_points->validate());
    if (tracked_points->frame_count() != points.frame_count())
      return core::invalid_argument(fmt::format(
          "take labelling: the tracked trajectories have {} frames, the points {}: they must be "
          "track_markers' result on these points",
          tracked_points->frame_count(), points.frame_count()));
  }
  const std::size_t frames = points.frame_count();
  const std::size_t columns = points.markers.size();
  const std::size_t n = model.markers.markers.size();
  std::vector<std::size_t> count(frames, 0);
  std::size_t most = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t c = 0; c < columns; ++c) count[f] += is_valid_sample(points.at(f, c)) ? 1 : 0;
    most = std::max(most, count[f]);
  }
  if (most < 3)
    return core::invalid_argument(fmt::format(
        "no frame of the take holds 3 points (the most is {}): nothing to label", most));
  const std::size_t wanted = std::min(most, n);
  std::vector<std::size_t> eligible;
  for (std::size_t f = 0; f < frames; ++f)
    if (count[f] >= wanted && (options.smoothness_m <= 0.0 || (f > 0 && f + 1 < frames)))
      eligible.push_back(f);
  if (eligible.empty())
    for (std::size_t f = 0; f < frames; ++f)
      if (count[f] >= wanted) eligible.push_back(f);

  TakeLabelling out;
  const std::size_t k = std::min(options.candidates, eligible.size());
  for (std::size_t i = 0; i < k; ++i) {
    const std::size_t pick =
        k == 1 ? eligible.size() / 2
               : static_cast<std::size_t>(
                     std::lround(static_cast<double>(i) * static_cast<double>(eligible.size() - 1) /
                                 static_cast<double>(k - 1)));
    if (out.candidate_frames.empty() || out.candidate_frames.back() != eligible[pick])
      out.candidate_frames.push_back(eligible[pick]);
  }

  const auto centroid = [&](std::size_t f, Vec3& c) {
    c.setZero();
    std::size_t seen = 0;
    for (std::size_t m = 0; m < columns; ++m)
      if (is_valid_sample(points.at(f, m))) {
        c += points.at(f, m);
        ++seen;
      }
    if (seen > 0) c /= static_cast<double>(seen);
    return seen > 0;
  };

  std::vector<FrameLabelling> labelled;
  std::vector<std::vector<Vec3>> clouds;
  std::vector<MarkerSetLabellingOptions> frame_options_of;
  // A point that does not continue smoothly through the neighbouring frames (some point of f − 1
  // and some of f + 1 whose midpoint is within `smoothness_m` of it) is a transient ghost.
  const auto smooth = [&](std::size_t f, const Vec3& p) {
    if (options.smoothness_m <= 0.0 || f == 0 || f + 1 >= frames) return true;
    constexpr double kReach = 0.2;  // metres a marker may move in one frame
    for (std::size_t a = 0; a < columns; ++a) {
      const Vec3& before = points.at(f - 1, a);
      if (!is_valid_sample(before) || (before - p).norm() > kReach) continue;
      for (std::size_t b = 0; b < columns; ++b) {
        const Vec3& after = points.at(f + 1, b);
        if (is_valid_sample(after) && (0.5 * (before + after) - p).norm() < options.smoothness_m)
          return true;
      }
    }
    return false;
  };
  // A frame's cloud (transient points removed) and its options (the facing hint).
  const auto prepare = [&](std::size_t f) {
    std::vector<Vec3> cloud;
    for (std::size_t m = 0; m < columns; ++m) {
      const Vec3& p = points.at(f, m);
      cloud.push_back(is_valid_sample(p) && smooth(f, p)
                          ? p
                          : Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
    }
    MarkerSetLabellingOptions frame_options = options.frame;
    if (options.motion_frames > 0 && !frame_options.facing) {
      const std::size_t a = f >= options.motion_frames ? f - options.motion_frames : 0;
      const std::size_t b = std::min(frames - 1, f + options.motion_frames);
      Vec3 ca;
      Vec3 cb;
      if (b > a && centroid(a, ca) && centroid(b, cb)) {
        Vec3 v = (cb - ca) * points.frame_rate / static_cast<double>(b - a);
        v -= v.dot(frame_options.up) * frame_options.up;
        if (v.norm() > 0.2) frame_options.facing = v;
      }
    }
    return std::pair{std::move(cloud), frame_options};
  };
  using Job = std::pair<const std::vector<Vec3>*, const MarkerSetLabellingOptions*>;
  for (const std::size_t f : out.candidate_frames) {
    auto [cloud, frame_options] = prepare(f);
    clouds.push_back(std::move(cloud));
    frame_options_of.push_back(frame_options);
  }
  {
    std::vector<Job> jobs;
    for (std::size_t k2 = 0; k2 < clouds.size(); ++k2)
      jobs.emplace_back(&clouds[k2], &frame_options_of[k2]);
    auto fitted = label_frames(model, jobs, options.threads);
    if (!fitted) return fitted.error();
    labelled = std::move(*fitted);
  }

  // Consistency: distances between markers riding one joint, against the candidates' median.
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (model.markers.markers[i].ride == model.markers.markers[j].ride) pairs.emplace_back(i, j);
  const std::size_t c = labelled.size();
  std::vector<double> sum2(c, 0.0);
  std::vector<std::size_t> used(c, 0);
  for (const auto& [i, j] : pairs) {
    std::vector<double> d(c, std::numeric_limits<double>::quiet_NaN());
    std::vector<double> seen;
    for (std::size_t k2 = 0; k2 < c; ++k2) {
      const Vec3& a = labelled[k2].labels.positions[i];
      const Vec3& b = labelled[k2].labels.positions[j];
      if (a.allFinite() && b.allFinite()) {
        d[k2] = (a - b).norm();
        seen.push_back(d[k2]);
      }
    }
    if (seen.size() < 2) continue;
    std::nth_element(seen.begin(), seen.begin() + static_cast<std::ptrdiff_t>(seen.size() / 2),
                     seen.end());
    const double median = seen[seen.size() / 2];
    for (std::size_t k2 = 0; k2 < c; ++k2)
      if (std::isfinite(d[k2])) {
        sum2[k2] += (d[k2] - median) * (d[k2] - median);
        ++used[k2];
      }
  }
  out.inconsistency_m.resize(c);
  std::size_t best_assigned = 0;
  for (std::size_t k2 = 0; k2 < c; ++k2) {
    out.inconsistency_m[k2] =
        used[k2] > 0 ? std::sqrt(sum2[k2] / static_cast<double>(used[k2])) : 0.0;
    best_assigned = std::max(best_assigned, labelled[k2].assigned);
  }
  // The candidates by that score, among those with the most markers assigned.
  std::vector<std::size_t> order;
  for (std::size_t k2 = 0; k2 < c; ++k2)
    if (labelled[k2].assigned == best_assigned) order.push_back(k2);
  const auto score = [&](std::size_t k2) { return out.inconsistency_m[k2] + labelled[k2].rms_m; };
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return score(a) < score(b); });
  // Cross-validation: the subject's own marker offsets from each of the best candidates, then
  // the other candidates labelled with that calibrated body; the calibration that explains the
  // others best (lowest median cost) is right, and its best-explained other frame seeds the take.
  std::size_t best = order.front();
  FrameLabelling best_labelling = labelled[best];
  MarkerSetModel best_model = calibrate_model(model, best_labelling);
  // Per candidate, its fit by the winning calibration (the vote reuses them).
  std::vector<std::optional<FrameLabelling>> best_fits(c);
  if (c > 1 && options.calibration_candidates > 0) {
    double best_explained = std::numeric_limits<double>::infinity();
    for (std::size_t r = 0; r < std::min(order.size(), options.calibration_candidates); ++r) {
      const MarkerSetModel calibrated = calibrate_model(model, labelled[order[r]]);
      std::vector<double> costs;
      std::vector<std::optional<FrameLabelling>> fits(c);
      std::size_t seed = order[r];
      double seed_cost = std::numeric_limits<double>::infinity();
      // The median of the c − 1 costs is the ((c − 1) / 2 + 1)-th smallest: once more than
      // (c − 1) / 2 of them reach the best median so far, this calibration cannot win and its
      // other fits are skipped (the winner's are all made, the vote reuses them).
      // Fitted a batch of `threads` frames at a time, taken in frame order.
      const std::size_t lose_at = (c - 1) - (c - 1) / 2;
      std::size_t not_better = 0;
      bool lost = false;
      std::vector<std::size_t> others;
      for (std::size_t k2 = 0; k2 < c; ++k2)
        if (k2 != order[r]) others.push_back(k2);
      const auto batch = static_cast<std::size_t>(core::thread_count(options.threads));
      for (std::size_t b = 0; b < others.size() && !lost; b += batch) {
        std::vector<Job> jobs;
        for (std::size_t i = b; i < std::min(others.size(), b + batch); ++i)
          jobs.emplace_back(&clouds[others[i]], &frame_options_of[others[i]]);
        auto fitted = label_frames(calibrated, jobs, options.threads);
        if (!fitted) return fitted.error();
        for (std::size_t i = 0; i < jobs.size() && !lost; ++i) {
          const std::size_t k2 = others[b + i];
          FrameLabelling& again = (*fitted)[i];
          costs.push_back(again.cost);
          not_better += again.cost >= best_explained ? 1 : 0;
          lost = not_better >= lose_at;
          if (again.assigned >= best_assigned && again.cost < seed_cost) {
            seed_cost = again.cost;
            seed = k2;
          }
          fits[k2] = std::move(again);
        }
      }
      if (lost) continue;
      std::nth_element(costs.begin(), costs.begin() + static_cast<std::ptrdiff_t>(costs.size() / 2),
                       costs.end());
      const double explained = costs[costs.size() / 2];
      if (explained < best_explained) {
        best_explained = explained;
        best = seed;
        best_labelling = seed == order[r] ? labelled[order[r]] : *fits[seed];
        best_model = calibrated;
        best_fits = std::move(fits);
      }
    }
  }
  out.frame = out.candidate_frames[best];
  out.labelling = std::move(best_labelling);
  if (options.vote_frames == 0) return out;

  // The vote: the take tracked, many frames labelled by the winning calibration, and each
  // trajectory's name the one most of its labelled frames give it (one name per trajectory at
  // the frame returned: a global assignment over that frame's trajectories).
  std::optional<TrackResult> own_tracking;
  if (tracked_points == nullptr) {
    TrackOptions track_options;
    track_options.min_trajectory = track_options.min_length;
    auto tracked = track_markers(points, track_options);
    if (!tracked) return out;  // the single frame's labels stand
    own_tracking = std::move(*tracked);
    tracked_points = &own_tracking->trajectories;
  }
  const MarkerTrajectories& traj = *tracked_points;
  const std::size_t tracks = traj.markers.size();
  if (tracks == 0) return out;
  // The trajectories that vote: those of vote_min_samples samples or more (shorter fragments,
  // reported when the caller tracked with a small min_trajectory, are ghost flicker).
  std::vector<char> voting(tracks, 0);
  for (std::size_t t = 0; t < tracks; ++t) {
    std::size_t samples = 0;
    for (std::size_t f = 0; f < frames; ++f) samples += is_valid_sample(traj.at(f, t)) ? 1 : 0;
    voting[t] = samples >= options.vote_min_samples ? 1 : 0;
  }
  // Per frame and input column: its trajectory (positions are the input's, unchanged), or −1.
  const auto trajectory_of_columns = [&](std::size_t f) {
    std::vector<int> of(columns, -1);
    for (std::size_t t = 0; t < tracks; ++t) {
      const Vec3& p = traj.at(f, t);
      if (!voting[t] || !is_valid_sample(p)) continue;
      for (std::size_t col = 0; col < columns; ++col)
        if (of[col] < 0 && points.at(f, col) == p) {
          of[col] = static_cast<int>(t);
          break;
        }
    }
    return of;
  };
  // The voting frames: 10 per second of the take around the cross-validated frame, so that
  // most trajectories span many of them (spread over a long take, a trajectory broken by
  // occlusions would be seen by one or two).
  std::vector<std::size_t> voters;
  {
    const double rate = points.frame_rate > 0.0 ? points.frame_rate : 100.0;
    const auto step = static_cast<std::size_t>(std::max(1.0, std::round(rate / 10.0)));
    const std::size_t span = options.vote_frames * step;
    std::size_t lo = out.frame > span / 2 ? out.frame - span / 2 : 0;
    const std::size_t hi = std::min(frames - 1, lo + span);
    lo = hi > span ? std::min(lo, hi - span) : 0;
    std::vector<std::size_t> usable;
    for (std::size_t f = std::max<std::size_t>(lo, 1); f + 1 < frames && f <= hi; ++f)
      if (count[f] >= std::max<std::size_t>(3, (3 * wanted) / 4)) usable.push_back(f);
    const std::size_t v = std::min(options.vote_frames, usable.size());
    for (std::size_t i = 0; i < v; ++i) {
      const std::size_t pick =
          v == 1 ? usable.size() / 2
                 : static_cast<std::size_t>(
                       std::lround(static_cast<double>(i) * static_cast<double>(usable.size() - 1) /
                                   static_cast<double>(v - 1)));
      if (voters.empty() || voters.back() != usable[pick]) voters.push_back(usable[pick]);
    }
  }
  if (voters.empty()) return out;
  std::vector<double> votes(tracks * n, 0.0);
  std::vector<double> seen(tracks, 0.0);
  // Each voting frame labelled by the winning calibration: its fit from the cross-validation
  // when it was a candidate (the same fit: the same model, cloud and options), else fitted now.
  std::vector<FrameLabelling> voter_labels(voters.size());
  {
    std::vector<std::size_t> to_fit;
    std::vector<std::vector<Vec3>> voter_clouds;
    std::vector<MarkerSetLabellingOptions> voter_options;
    for (std::size_t k2 = 0; k2 < voters.size(); ++k2) {
      const std::size_t f = voters[k2];
      const auto candidate = std::find(out.candidate_frames.begin(), out.candidate_frames.end(), f);
      if (candidate != out.candidate_frames.end()) {
        const auto at = static_cast<std::size_t>(candidate - out.candidate_frames.begin());
        if (best_fits[at]) {
          voter_labels[k2] = *best_fits[at];
          continue;
        }
      }
      auto [cloud, frame_options] = prepare(f);
      to_fit.push_back(k2);
      voter_clouds.push_back(std::move(cloud));
      voter_options.push_back(frame_options);
    }
    std::vector<Job> jobs;
    for (std::size_t i = 0; i < to_fit.size(); ++i)
      jobs.emplace_back(&voter_clouds[i], &voter_options[i]);
    auto fitted = label_frames(best_model, jobs, options.threads);
    if (!fitted) return fitted.error();
    for (std::size_t i = 0; i < to_fit.size(); ++i)
      voter_labels[to_fit[i]] = std::move((*fitted)[i]);
  }
  std::vector<std::vector<int>> voter_tracks;
  for (std::size_t k2 = 0; k2 < voters.size(); ++k2) {
    const FrameLabelling& r = voter_labels[k2];
    std::vector<int> of = trajectory_of_columns(voters[k2]);
    for (std::size_t col = 0; col < columns; ++col) {
      if (of[col] < 0) continue;
      const auto t = static_cast<std::size_t>(of[col]);
      seen[t] += 1.0;
      if (r.marker_of_point[col] >= 0)
        votes[t * n + static_cast<std::size_t>(r.marker_of_point[col])] += 1.0;
    }
    voter_tracks.push_back(std::move(of));
  }
  // Per voter frame, the names its trajectories win; the frame whose names are the most
  // certain (most markers named, then the least doubt) is returned.
  constexpr double kUnnamed = 0.0;
  detail::AssignmentBuffers buffers;
  double best_certainty = -std::numeric_limits<double>::infinity();
  for (std::size_t k2 = 0; k2 < voters.size(); ++k2) {
    const std::size_t f = voters[k2];
    const std::vector<int>& of = voter_tracks[k2];
    std::vector<std::size_t> rows;  // input columns in a trajectory
    for (std::size_t col = 0; col < columns; ++col)
      if (of[col] >= 0) rows.push_back(col);
    const std::size_t size = rows.size() + n;
    std::vector<double> cost(size * size, kUnnamed);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const auto t = static_cast<std::size_t>(of[rows[r]]);
      for (std::size_t m = 0; m < n; ++m) {
        const double share = votes[t * n + m] / std::max(1.0, seen[t]);
        cost[r * size + m] =
            share > 0.2 && votes[t * n + m] >= 2.0 ? -votes[t * n + m] : kForbidden;
      }
    }
    std::vector<std::size_t> column_of_row(size);
    detail::solve_assignment(cost, size, column_of_row, buffers);
    FrameLabelling l = voter_labels[k2];
    l.marker_of_point.assign(columns, -1);
    l.point_of_marker.assign(n, -1);
    l.labels.positions.assign(n, Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
    l.assigned = 0;
    double certainty = 0.0;
    std::size_t doubtful = 0;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const auto t = static_cast<std::size_t>(of[rows[r]]);
      const std::size_t m = column_of_row[r];
      if (m >= n || cost[r * size + m] >= 0.0) {
        // A trajectory left unnamed that had votes is a doubt.
        doubtful += seen[t] >= 3.0 ? 1 : 0;
        continue;
      }
      l.marker_of_point[rows[r]] = static_cast<int>(m);
      l.point_of_marker[m] = static_cast<int>(rows[r]);
      l.labels.positions[m] = points.at(f, rows[r]);
      ++l.assigned;
      certainty += votes[t * n + m] / std::max(1.0, seen[t]);
    }
    const double rank = static_cast<double>(l.assigned) +
                        certainty / (static_cast<double>(n) + 1.0) - static_cast<double>(doubtful);
    if (rank > best_certainty) {
      best_certainty = rank;
      out.frame = f;
      out.labelling = std::move(l);
    }
  }
  return out;
}

}  // namespace

core::Result<TakeLabelling> label_take(const MarkerSetModel& model,
                                       const MarkerTrajectories& points,
                                       const TakeLabellingOptions& options) {
  return label_take_impl(model, points, nullptr, options);
}

core::Result<TakeLabelling> label_take(const MarkerSetModel& model,
                                       const MarkerTrajectories& points,
                                       const MarkerTrajectories& tracked,
                                       const TakeLabellingOptions& options) {
  return label_take_impl(model, points, &tracked, options);
}

}  // namespace kinema::mocap
