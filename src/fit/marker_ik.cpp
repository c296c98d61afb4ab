#include "kinema/fit/marker_ik.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string_view>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "kinema/core/assert.hpp"
#include "kinema/core/error.hpp"
#include "kinema/fit/marker_data.hpp"
#include "kinema/skeleton/osim_function.hpp"

namespace kinema::fit {

namespace detail {

// Everything one frame's solve touches, sized once from the model and the options.
struct MarkerIkBuffers {
  std::size_t coordinates = 0;
  std::size_t markers = 0;
  std::size_t bodies = 0;
  std::vector<int> free_of_coordinate{};        // per coordinate: its column in z, or -1
  std::vector<std::size_t> free_coordinates{};  // z's coordinates
  std::vector<double> weights{};                // per model marker
  std::vector<math::RigidTransform> ground_from_body{};
  std::vector<skeleton::OsimCoordinateMotion> motions{};
  std::vector<math::Vec3> model_markers{};
  std::vector<double> q_trial{};
  std::vector<double> q_start{};
  Eigen::Matrix<double, 3, Eigen::Dynamic> point_jacobian{};
  Eigen::RowVectorXd normal_jacobian{};    // nᵀ ∂p/∂q of a contact
  Eigen::MatrixXd coordinate_from_free{};  // E = ∂q/∂z (coordinates × free)
  Eigen::MatrixXd hessian_full{};          // Σ w JᵀJ (+ coordinate tasks), lower triangle
  bool identity_map = false;               // every coordinate free: E = I
  // Per marker m, the coordinates on its path to the ground:
  // path_coordinates[path_begin[m] .. path_begin[m + 1]).
  std::vector<std::size_t> path_coordinates{};
  std::vector<std::size_t> path_begin{};
  Eigen::VectorXd gradient_full{};  // Σ w Jᵀ r
  Eigen::MatrixXd jte{};            // scratch: Hn E
  Eigen::MatrixXd gauss_newton{};   // Eᵀ Hn E, free²
  Eigen::VectorXd gradient{};       // Eᵀ gn
  Eigen::MatrixXd hessian{};        // damped
  Eigen::LLT<Eigen::MatrixXd> llt{};
  // Constraint rows a·δ ≥ b (bounds of clamped coordinates, floor contacts).
  Eigen::MatrixXd rows{};  // max rows × free
  Eigen::VectorXd rhs{};
  std::vector<std::uint8_t> row_is_floor{};
  std::size_t row_count = 0;
  // Active set.
  Eigen::VectorXd delta{};
  Eigen::VectorXd delta0{};
  Eigen::MatrixXd hinv_at{};  // H⁻¹ a_jᵀ per working row (free × free)
  Eigen::MatrixXd schur{};    // working × working
  Eigen::VectorXd multipliers{};
  Eigen::VectorXd schur_rhs{};
  std::vector<std::size_t> working{};
  std::vector<std::uint8_t> in_working{};
  std::vector<std::uint8_t> skipped{};
  double max_multiplier = 0.0;
};

}  // namespace detail

namespace {

using detail::MarkerIkBuffers;

bool is_foot_body(std::string_view name) {
  std::string lower(name);
  for (char& c : lower) {
    if (c >= 'A' && c <= 'Z') {
      c = static_cast<char>(c - 'A' + 'a');
    }
  }
  return lower.starts_with("calcn") || lower.starts_with("toes") || lower.starts_with("foot");
}

// Cholesky of the leading n × n block of `m` in place (lower triangle); false when not positive.
bool cholesky_in_place(Eigen::MatrixXd& m, Eigen::Index n) {
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = m(j, j);
    for (Eigen::Index p = 0; p < j; ++p) d -= m(j, p) * m(j, p);
    if (!(d > 1e-14 * std::max(1.0, std::abs(m(j, j))))) return false;
    d = std::sqrt(d);
    m(j, j) = d;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double s = m(i, j);
      for (Eigen::Index p = 0; p < j; ++p) s -= m(i, p) * m(j, p);
      m(i, j) = s / d;
    }
  }
  return true;
}

void cholesky_solve(const Eigen::MatrixXd& l, Eigen::Index n, Eigen::VectorXd& x) {
  for (Eigen::Index i = 0; i < n; ++i) {
    double s = x(i);
    for (Eigen::Index p = 0; p < i; ++p) s -= l(i, p) * x(p);
    x(i) = s / l(i, i);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double s = x(i);
    for (Eigen::Index p = i + 1; p < n; ++p) s -= l(p, i) * x(p);
    x(i) = s / l(i, i);
  }
}

// The model's markers, bodies and coupled coordinates at q (q's couplers applied first).
void forward(const skeleton::OsimModel& model, std::span<double> q, MarkerIkBuffers& b) {
  skeleton::apply_osim_couplers(model, q);
  skeleton::osim_forward_kinematics(model, q, b.ground_from_body);
  skeleton::osim_marker_positions(model, b.ground_from_body, b.model_markers);
}

struct Evaluation {
  double objective = 0.0;
  double violation = 0.0;  // Σ depth below the floor (m)
  double max_violation = 0.0;
};

Evaluation evaluate(const skeleton::OsimModel& model, std::span<const math::Vec3> measured,
                    std::span<const double> q, const MarkerIkOptions& options,
                    const MarkerIkBuffers& b) {
  Evaluation e;
  for (std::size_t m = 0; m < b.markers; ++m) {
    const double w = b.weights[m];
    if (w <= 0.0 || !measured[m].allFinite()) continue;
    e.objective += w * (measured[m] - b.model_markers[m]).squaredNorm();
  }
  for (const IkCoordinateTask& t : options.coordinate_tasks) {
    const double d = q[t.coordinate.index()] - t.target;
    e.objective += t.weight * d * d;
  }
  if (options.floor) {
    const FloorPlane& f = *options.floor;
    for (const FloorContact& c : f.contacts) {
      const math::Vec3 p = b.ground_from_body[c.body.index()].apply(c.point_in_body);
      const double depth = f.height - f.normal.dot(p);
      if (depth > 0.0) {
        e.violation += depth;
        e.max_violation = std::max(e.max_violation, depth);
      }
    }
  }
  // A clamped coordinate that a coupler drives leaves its range between linearisations (free ones
  // are clamped exactly): it counts in the merit like a contact below the floor.
  const auto coordinates = model.coordinates();
  for (std::size_t c = 0; c < coordinates.size(); ++c) {
    if (!coordinates[c].clamped || coordinates[c].locked || b.free_of_coordinate[c] >= 0) continue;
    e.violation +=
        std::max({coordinates[c].range.lower - q[c], q[c] - coordinates[c].range.upper, 0.0});
  }
  return e;
}

// E = ∂q/∂z at q: unit rows for free coordinates, the chain rule through each enforced coupler.
void coordinate_from_free(const skeleton::OsimModel& model, std::span<const double> q,
                          MarkerIkBuffers& b) {
  b.coordinate_from_free.setZero();
  for (std::size_t i = 0; i < b.free_coordinates.size(); ++i) {
    b.coordinate_from_free(static_cast<Eigen::Index>(b.free_coordinates[i]),
                           static_cast<Eigen::Index>(i)) = 1.0;
  }
  for (const skeleton::OsimCoupler& c : model.couplers()) {
    if (!c.enforced) continue;
    const auto dep = static_cast<Eigen::Index>(c.dependent.index());
    const auto ind = static_cast<Eigen::Index>(c.independent.index());
    const double slope =
        c.scale_factor * skeleton::derivative(c.function, q[c.independent.index()]);
    b.coordinate_from_free.row(dep) = slope * b.coordinate_from_free.row(ind);
  }
}

// Linearises the objective and the constraints at q (bodies and markers already at q).
void linearise(const skeleton::OsimModel& model, std::span<const math::Vec3> measured,
               std::span<const double> q, const MarkerIkOptions& options, MarkerIkBuffers& b) {
  skeleton::osim_coordinate_motions(model, q, b.ground_from_body, b.motions);
  coordinate_from_free(model, q, b);
  b.hessian_full.setZero();
  b.gradient_full.setZero();
  for (std::size_t m = 0; m < b.markers; ++m) {
    const double w = b.weights[m];
    if (w <= 0.0 || !measured[m].allFinite()) continue;
    skeleton::osim_marker_jacobian(model, b.ground_from_body, b.motions, m, b.point_jacobian);
    const math::Vec3 r = measured[m] - b.model_markers[m];
    // Only the coordinates on the marker's path to the ground have non-zero columns.
    const std::size_t begin = b.path_begin[m];
    const std::size_t end = b.path_begin[m + 1];
    for (std::size_t i = begin; i < end; ++i) {
      const auto ci = static_cast<Eigen::Index>(b.path_coordinates[i]);
      const math::Vec3 ji = b.point_jacobian.col(ci);
      b.gradient_full(ci) += w * ji.dot(r);
      for (std::size_t j = begin; j <= i; ++j) {
        const auto cj = static_cast<Eigen::Index>(b.path_coordinates[j]);
        b.hessian_full(std::max(ci, cj), std::min(ci, cj)) += w * ji.dot(b.point_jacobian.col(cj));
      }
    }
  }
  for (const IkCoordinateTask& t : options.coordinate_tasks) {
    const auto c = static_cast<Eigen::Index>(t.coordinate.index());
    b.hessian_full(c, c) += t.weight;
    b.gradient_full(c) += t.weight * (t.target - q[t.coordinate.index()]);
  }
  if (b.identity_map) {
    b.gauss_newton = b.hessian_full;  // lower triangle (all LLT reads)
    b.gradient = b.gradient_full;
  } else {
    b.hessian_full.triangularView<Eigen::StrictlyUpper>() = b.hessian_full.transpose();
    b.jte.noalias() = b.hessian_full * b.coordinate_from_free;
    b.gauss_newton.noalias() = b.coordinate_from_free.transpose() * b.jte;
    b.gradient.noalias() = b.coordinate_from_free.transpose() * b.gradient_full;
  }

  // Constraint rows: clamped coordinates (free or coupled) within range, contacts on the floor.
  b.row_count = 0;
  const auto coordinates = model.coordinates();
  for (std::size_t c = 0; c < coordinates.size(); ++c) {
    const skeleton::OsimCoordinate& coord = coordinates[c];
    if (!coord.clamped || coord.locked) continue;
    const auto row = b.coordinate_from_free.row(static_cast<Eigen::Index>(c));
    if (row.squaredNorm() == 0.0) continue;
    b.rows.row(static_cast<Eigen::Index>(b.row_count)) = row;
    b.rhs(static_cast<Eigen::Index>(b.row_count)) = coord.range.lower - q[c];
    b.row_is_floor[b.row_count++] = 0;
    b.rows.row(static_cast<Eigen::Index>(b.row_count)) = -row;
    b.rhs(static_cast<Eigen::Index>(b.row_count)) = q[c] - coord.range.upper;
    b.row_is_floor[b.row_count++] = 0;
  }
  if (options.floor) {
    const FloorPlane& f = *options.floor;
    for (const FloorContact& contact : f.contacts) {
      const math::Vec3 p = b.ground_from_body[contact.body.index()].apply(contact.point_in_body);
      skeleton::osim_point_jacobian(model, b.ground_from_body, b.motions, contact.body,
                                    contact.point_in_body, b.point_jacobian);
      const auto r = static_cast<Eigen::Index>(b.row_count);
      b.normal_jacobian.noalias() = f.normal.transpose() * b.point_jacobian;
      if (b.identity_map) {
        b.rows.row(r) = b.normal_jacobian;
      } else {
        b.rows.row(r).noalias() = b.normal_jacobian * b.coordinate_from_free;
      }
      b.rhs(r) = f.height - f.normal.dot(p);
      b.row_is_floor[b.row_count++] = 1;
    }
  }
}

// min ½ δᵀHδ − gᵀδ subject to rows·δ ≥ rhs, H positive definite (factored in b.llt): an active
// set that starts from the unconstrained minimum, adds the most violated row and drops the most
// negative multiplier (a small, dense problem: at most a few dozen rows). Returns false when it
// ran out of iterations (δ then satisfies the working set only).
bool solve_qp(MarkerIkBuffers& b) {
  const auto k = static_cast<Eigen::Index>(b.free_coordinates.size());
  b.delta0 = b.gradient;
  b.llt.solveInPlace(b.delta0);
  b.working.clear();
  std::fill(b.in_working.begin(), b.in_working.end(), std::uint8_t{0});
  std::fill(b.skipped.begin(), b.skipped.end(), std::uint8_t{0});
  b.delta = b.delta0;
  b.max_multiplier = 0.0;
  const int max_steps = 4 * static_cast<int>(b.row_count) + 10;
  for (int step = 0; step < max_steps; ++step) {
    const auto w = static_cast<Eigen::Index>(b.working.size());
    // Solve the equality problem on the working set: δ = δ₀ + H⁻¹Aᵀμ, (A H⁻¹ Aᵀ) μ = b − A δ₀.
    bool factored = true;
    if (w > 0) {
      for (Eigen::Index i = 0; i < w; ++i) {
        const auto ri = static_cast<Eigen::Index>(b.working[static_cast<std::size_t>(i)]);
        for (Eigen::Index j = 0; j <= i; ++j) {
          b.schur(i, j) = b.rows.row(ri).dot(b.hinv_at.col(j));
        }
        b.schur_rhs(i) = b.rhs(ri) - b.rows.row(ri).dot(b.delta0);
      }
      factored = cholesky_in_place(b.schur, w);
      if (factored) {
        b.multipliers.head(w) = b.schur_rhs.head(w);
        cholesky_solve(b.schur, w, b.multipliers);
        b.delta = b.delta0;
        for (Eigen::Index j = 0; j < w; ++j) b.delta += b.multipliers(j) * b.hinv_at.col(j);
      }
    } else {
      b.delta = b.delta0;
    }
    if (!factored) {
      // The last row added depends on the others: leave it out of this QP.
      const std::size_t last = b.working.back();
      b.working.pop_back();
      b.in_working[last] = 0;
      b.skipped[last] = 1;
      continue;
    }
    // Drop the most negative multiplier.
    Eigen::Index most_negative = -1;
    double lowest = -1e-14;
    for (Eigen::Index j = 0; j < w; ++j) {
      if (b.multipliers(j) < lowest) {
        lowest = b.multipliers(j);
        most_negative = j;
      }
    }
    if (most_negative >= 0) {
      const auto j = static_cast<std::size_t>(most_negative);
      b.in_working[b.working[j]] = 0;
      b.working.erase(b.working.begin() + static_cast<std::ptrdiff_t>(j));
      // Keep hinv_at's columns in working order: recompute them (cheap, k² per row).
      for (std::size_t i = 0; i < b.working.size(); ++i) {
        auto col = b.hinv_at.col(static_cast<Eigen::Index>(i));
        col = b.rows.row(static_cast<Eigen::Index>(b.working[i])).transpose();
        b.llt.solveInPlace(col);
      }
      continue;
    }
    // Add the most violated row.
    std::size_t worst = b.row_count;
    double worst_violation = 1e-12;
    for (std::size_t r = 0; r < b.row_count; ++r) {
      if (b.in_working[r] != 0 || b.skipped[r] != 0) continue;
      const auto ri = static_cast<Eigen::Index>(r);
      const double scale = std::max(1.0, b.rows.row(ri).lpNorm<Eigen::Infinity>());
      const double violation = (b.rhs(ri) - b.rows.row(ri).dot(b.delta)) / scale;
      if (violation > worst_violation) {
        worst_violation = violation;
        worst = r;
      }
    }
    if (worst == b.row_count) {
      for (Eigen::Index j = 0; j < w; ++j) {
        if (b.row_is_floor[b.working[static_cast<std::size_t>(j)]] != 0) {
          b.max_multiplier = std::max(b.max_multiplier, b.multipliers(j));
        }
      }
      return true;
    }
    if (w == k) return false;
    b.working.push_back(worst);
    b.in_working[worst] = 1;
    auto col = b.hinv_at.col(w);
    col = b.rows.row(static_cast<Eigen::Index>(worst)).transpose();
    b.llt.solveInPlace(col);
  }
  return false;
}

}  // namespace

core::Result<void> MarkerIkOptions::validate(const skeleton::OsimModel& model) const {
  if (!marker_weights.empty() && marker_weights.size() != model.markers().size()) {
    return core::invalid_argument(
        fmt::format("marker IK: marker_weights has {} entries but the model {} markers",
                    marker_weights.size(), model.markers().size()));
  }
  for (std::size_t m = 0; m < marker_weights.size(); ++m) {
    if (!std::isfinite(marker_weights[m]) || marker_weights[m] < 0.0) {
      return core::invalid_argument(fmt::format(
          "marker IK: marker_weights[{}] ({}) is not a finite weight ≥ 0", m, marker_weights[m]));
    }
  }
  for (const IkCoordinateTask& t : coordinate_tasks) {
    if (!t.coordinate.valid() || t.coordinate.index() >= model.coordinates().size()) {
      return core::invalid_argument("marker IK: a coordinate task names no model coordinate");
    }
    if (!std::isfinite(t.weight) || t.weight < 0.0 || !std::isfinite(t.target)) {
      return core::invalid_argument(
          fmt::format("marker IK: the coordinate task of {} has weight {} and target {}: both must "
                      "be finite, the weight ≥ 0",
                      model.coordinates()[t.coordinate.index()].name, t.weight, t.target));
    }
  }
  if (floor) {
    if (!floor->normal.allFinite() || std::abs(floor->normal.norm() - 1.0) > 1e-6) {
      return core::invalid_argument("marker IK: floor.normal is not a unit vector");
    }
    if (!std::isfinite(floor->height)) {
      return core::invalid_argument("marker IK: floor.height is not finite");
    }
    for (const FloorContact& c : floor->contacts) {
      if (!c.body.valid() || c.body.index() >= model.bodies().size()) {
        return core::invalid_argument("marker IK: a floor contact is on no model body");
      }
      if (!c.point_in_body.allFinite()) {
        return core::invalid_argument("marker IK: a floor contact's point is not finite");
      }
    }
  }
  if (max_iterations <= 0) {
    return core::invalid_argument("marker IK: max_iterations must be positive");
  }
  if (!std::isfinite(step_tolerance) || step_tolerance <= 0.0) {
    return core::invalid_argument("marker IK: step_tolerance must be finite and positive");
  }
  if (!std::isfinite(objective_tolerance) || objective_tolerance <= 0.0) {
    return core::invalid_argument("marker IK: objective_tolerance must be finite and positive");
  }
  if (!std::isfinite(restart_ratio) || restart_ratio < 1.0 || !std::isfinite(restart_floor) ||
      restart_floor < 0.0) {
    return core::invalid_argument(
        "marker IK: restart_ratio must be finite and ≥ 1, restart_floor finite and ≥ 0");
  }
  if (restart_window < 1) {
    return core::invalid_argument("marker IK: restart_window must be at least 1 frame");
  }
  if (!std::isfinite(acceleration_weight) || acceleration_weight < 0.0) {
    return core::invalid_argument("marker IK: acceleration_weight must be finite and ≥ 0");
  }
  return core::ok();
}

MarkerIkScratch::MarkerIkScratch(std::unique_ptr<detail::MarkerIkBuffers> buffers) noexcept
    : buffers_(std::move(buffers)) {}
MarkerIkScratch::MarkerIkScratch(MarkerIkScratch&&) noexcept = default;
MarkerIkScratch& MarkerIkScratch::operator=(MarkerIkScratch&&) noexcept = default;
MarkerIkScratch::~MarkerIkScratch() = default;

MarkerIkScratch make_marker_ik_scratch(const skeleton::OsimModel& model,
                                       const MarkerIkOptions& options) {
  auto b = std::make_unique<detail::MarkerIkBuffers>();
  const std::size_t n = model.coordinates().size();
  b->coordinates = n;
  b->markers = model.markers().size();
  b->bodies = model.bodies().size();
  // Free: neither locked nor driven by an enforced coupler.
  std::vector<std::uint8_t> dependent(n, 0);
  for (const skeleton::OsimCoupler& c : model.couplers()) {
    if (c.enforced) dependent[c.dependent.index()] = 1;
  }
  b->free_of_coordinate.assign(n, -1);
  for (std::size_t c = 0; c < n; ++c) {
    if (model.coordinates()[c].locked || dependent[c] != 0) continue;
    b->free_of_coordinate[c] = static_cast<int>(b->free_coordinates.size());
    b->free_coordinates.push_back(c);
  }
  b->identity_map = b->free_coordinates.size() == n;
  b->path_begin.push_back(0);
  for (const skeleton::OsimMarker& marker : model.markers()) {
    std::vector<std::uint8_t> on_path(n, 0);
    skeleton::OsimBodyId body = model.frames()[marker.frame.index()].body;
    for (std::size_t j = model.parent_joint(body); j < model.joints().size();
         j = model.parent_joint(body)) {
      const skeleton::OsimJoint& joint = model.joints()[j];
      for (const skeleton::OsimCoordinateId c : joint.coordinates) on_path[c.index()] = 1;
      for (const skeleton::OsimTransformAxis& a : joint.transform) {
        if (a.coordinate.valid()) on_path[a.coordinate.index()] = 1;
      }
      body = model.frames()[joint.parent_frame.index()].body;
    }
    for (std::size_t c = 0; c < n; ++c) {
      if (on_path[c] != 0) b->path_coordinates.push_back(c);
    }
    b->path_begin.push_back(b->path_coordinates.size());
  }
  b->weights = options.marker_weights.empty() ? std::vector<double>(b->markers, 1.0)
                                              : options.marker_weights;
  b->ground_from_body.resize(b->bodies);
  b->motions.resize(n);
  b->model_markers.resize(b->markers);
  b->q_trial.resize(n);
  b->q_start.resize(n);
  const auto ni = static_cast<Eigen::Index>(n);
  const auto k = static_cast<Eigen::Index>(b->free_coordinates.size());
  b->point_jacobian.setZero(3, ni);
  b->normal_jacobian.setZero(ni);
  b->coordinate_from_free.setZero(ni, k);
  b->hessian_full.setZero(ni, ni);
  b->gradient_full.setZero(ni);
  b->jte.setZero(ni, k);
  b->gauss_newton.setZero(k, k);
  b->gradient.setZero(k);
  b->hessian.setZero(k, k);
  b->llt = Eigen::LLT<Eigen::MatrixXd>(k);
  const std::size_t max_rows = 2 * n + (options.floor ? options.floor->contacts.size() : 0);
  b->rows.setZero(static_cast<Eigen::Index>(max_rows), k);
  b->rhs.setZero(static_cast<Eigen::Index>(max_rows));
  b->row_is_floor.assign(max_rows, 0);
  b->delta.setZero(k);
  b->delta0.setZero(k);
  b->hinv_at.setZero(k, std::max<Eigen::Index>(k, 1));
  b->schur.setZero(std::max<Eigen::Index>(k, 1), std::max<Eigen::Index>(k, 1));
  b->multipliers.setZero(std::max<Eigen::Index>(k, 1));
  b->schur_rhs.setZero(std::max<Eigen::Index>(k, 1));
  b->working.reserve(static_cast<std::size_t>(k) + 1);
  b->in_working.assign(max_rows, 0);
  b->skipped.assign(max_rows, 0);
  return MarkerIkScratch(std::move(b));
}

MarkerIkFrame solve_marker_ik_frame(const skeleton::OsimModel& model,
                                    std::span<const math::Vec3> markers_in_ground,
                                    std::span<double> q, const MarkerIkOptions& options,
                                    MarkerIkScratch& scratch) {
  MarkerIkBuffers& b = scratch.buffers();
  KINEMA_ASSERT(b.coordinates == model.coordinates().size() &&
                    b.markers == model.markers().size() && b.bodies == model.bodies().size(),
                "solve_marker_ik_frame: the scratch was made for another model");
  KINEMA_ASSERT(q.size() == b.coordinates && markers_in_ground.size() == b.markers,
                "solve_marker_ik_frame: q or the markers are not sized to the model");
  KINEMA_ASSERT(b.rows.rows() >=
                    static_cast<Eigen::Index>(2 * b.coordinates +
                                              (options.floor ? options.floor->contacts.size() : 0)),
                "solve_marker_ik_frame: the scratch was made for fewer floor contacts");
  const auto coordinates = model.coordinates();
  const std::size_t k = b.free_coordinates.size();
  // Start inside the bounds.
  for (const std::size_t c : b.free_coordinates) {
    if (coordinates[c].clamped) {
      q[c] = std::clamp(q[c], coordinates[c].range.lower, coordinates[c].range.upper);
    }
  }
  forward(model, q, b);
  Evaluation current = evaluate(model, markers_in_ground, q, options, b);
  double sum_weights = 0.0;
  for (const double w : b.weights) sum_weights += w;
  for (const IkCoordinateTask& t : options.coordinate_tasks) sum_weights += t.weight;
  double penalty = std::max(1.0, sum_weights);
  double lambda = 1e-6;
  MarkerIkFrame report;
  for (int iteration = 0; iteration < options.max_iterations && k > 0; ++iteration) {
    report.iterations = iteration + 1;
    linearise(model, markers_in_ground, q, options, b);
    bool accepted = false;
    double step = 0.0;
    double decrease = 0.0;
    double merit_before = 0.0;
    while (!accepted) {
      b.hessian = b.gauss_newton;
      for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(k); ++i) {
        b.hessian(i, i) += lambda * b.gauss_newton(i, i) + 1e-12;
      }
      b.llt.compute(b.hessian);
      if (b.llt.info() != Eigen::Success) {
        lambda *= 10.0;
        if (lambda > 1e12) break;
        continue;
      }
      solve_qp(b);
      penalty = std::max(penalty, 4.0 * b.max_multiplier);
      std::copy(q.begin(), q.end(), b.q_trial.begin());
      step = 0.0;
      for (std::size_t i = 0; i < k; ++i) {
        const std::size_t c = b.free_coordinates[i];
        const double d = b.delta(static_cast<Eigen::Index>(i));
        b.q_trial[c] += d;
        if (coordinates[c].clamped) {
          b.q_trial[c] =
              std::clamp(b.q_trial[c], coordinates[c].range.lower, coordinates[c].range.upper);
        }
        step = std::max(step, std::abs(d));
      }
      forward(model, b.q_trial, b);
      const Evaluation trial = evaluate(model, markers_in_ground, b.q_trial, options, b);
      const double merit_trial = trial.objective + penalty * trial.violation;
      const double merit = current.objective + penalty * current.violation;
      if (merit_trial <= merit * (1.0 + 1e-15) || step < options.step_tolerance) {
        accepted = true;
        decrease = merit - merit_trial;
        merit_before = merit;
        std::copy(b.q_trial.begin(), b.q_trial.end(), q.begin());
        current = trial;
        lambda = std::max(lambda / 3.0, 1e-9);
      } else {
        lambda *= 4.0;
        if (lambda > 1e12) break;
      }
    }
    if (!accepted) {
      // No damped step lowers the merit: q is a minimum to the precision of the arithmetic.
      report.converged = true;
      break;
    }
    if (step < options.step_tolerance ||
        (decrease >= 0.0 && decrease <= options.objective_tolerance * merit_before &&
         current.violation == 0.0)) {
      report.converged = true;
      break;
    }
  }
  if (k == 0) report.converged = true;
  // The solution's state (the last forward pass may have been a rejected trial).
  forward(model, q, b);
  current = evaluate(model, markers_in_ground, q, options, b);
  report.objective = current.objective;
  report.floor_violation = current.max_violation;
  for (std::size_t m = 0; m < b.markers; ++m) {
    if (b.weights[m] <= 0.0 || !markers_in_ground[m].allFinite()) continue;
    const double d2 = (markers_in_ground[m] - b.model_markers[m]).squaredNorm();
    report.total_squared_error += d2;
    report.max_error = std::max(report.max_error, std::sqrt(d2));
    ++report.markers_used;
  }
  if (report.markers_used > 0) {
    report.rms_error =
        std::sqrt(report.total_squared_error / static_cast<double>(report.markers_used));
  }
  if (options.floor) {
    const FloorPlane& f = *options.floor;
    for (const FloorContact& c : f.contacts) {
      const math::Vec3 p = b.ground_from_body[c.body.index()].apply(c.point_in_body);
      if (f.normal.dot(p) - f.height < 1e-6) ++report.floor_active;
    }
  }
  return report;
}

math::Vec3 model_up(const skeleton::OsimModel& model) noexcept {
  const math::Vec3 g = model.description().gravity;
  if (!(g.norm() > 0.0) || !g.allFinite()) return math::Vec3::UnitY();
  return -g.normalized();
}

std::vector<FloorContact> default_floor_contacts(const skeleton::OsimModel& model) {
  std::vector<FloorContact> contacts;
  for (const skeleton::OsimMarker& m : model.markers()) {
    const skeleton::OsimFrame& frame = model.frames()[m.frame.index()];
    if (!is_foot_body(model.bodies()[frame.body.index()].name)) continue;
    contacts.push_back(
        {.body = frame.body, .point_in_body = frame.body_from_frame.apply(m.location)});
  }
  return contacts;
}

core::Result<FloorPlane> fit_floor(const skeleton::OsimModel& model,
                                   const mocap::MarkerTrajectories& trajectories,
                                   std::size_t first_frame, std::size_t end_frame,
                                   const math::Vec3& up) {
  if (first_frame >= end_frame || end_frame > trajectories.frame_count()) {
    return core::invalid_argument(
        fmt::format("floor: frames [{}, {}) are not a range of the take's {} frames", first_frame,
                    end_frame, trajectories.frame_count()));
  }
  std::vector<std::string> names;
  for (const skeleton::OsimMarker& m : model.markers()) names.push_back(m.name);
  const MarkerCorrespondence match = match_markers(names, trajectories.markers);
  FloorPlane plane;
  plane.normal = up.normalized();
  double lowest = std::numeric_limits<double>::infinity();
  bool any_foot = false;
  for (std::size_t m = 0; m < model.markers().size(); ++m) {
    const skeleton::OsimFrame& frame = model.frames()[model.markers()[m].frame.index()];
    if (!is_foot_body(model.bodies()[frame.body.index()].name)) continue;
    any_foot = true;
    plane.contacts.push_back(
        {.body = frame.body,
         .point_in_body = frame.body_from_frame.apply(model.markers()[m].location)});
    const int column = match.column_of_model[m];
    if (column < 0) continue;
    for (std::size_t f = first_frame; f < end_frame; ++f) {
      const math::Vec3& p = trajectories.at(f, static_cast<std::size_t>(column));
      if (p.allFinite()) lowest = std::min(lowest, plane.normal.dot(p));
    }
  }
  if (!any_foot) {
    return core::invalid_argument(
        "floor: the model has no marker on a foot body (calcn*, toes*, foot*) to fit a floor to");
  }
  if (!std::isfinite(lowest)) {
    return core::invalid_argument(
        fmt::format("floor: no foot marker is seen in frames [{}, {}) to fit a floor to",
                    first_frame, end_frame));
  }
  plane.height = lowest;
  return plane;
}

namespace {

// The start of a take's first frame: the default pose turned to face the
// markers. The root joint's rotation whose axis is closest to the model's up (the heading, e.g.
// pelvis_rotation) is tried at eight angles; for each, the root joint alone (the model with every
// other coordinate locked at its default) is fitted, and the best root kept. A start facing away
// from the markers otherwise ends in a local minimum (a walk turned by π fits 67× worse).
struct RootStart {
  std::optional<skeleton::OsimModel> root_only{};
  std::size_t heading = 0;  // coordinate index; root_only is empty without one
  std::optional<MarkerIkScratch> scratch{};
  MarkerIkOptions options{};
};

RootStart make_root_start(const skeleton::OsimModel& model, const MarkerIkOptions& options) {
  RootStart r;
  if (model.joints().empty()) return r;
  const skeleton::OsimJoint& root = model.joints()[0];
  if (model.frames()[root.parent_frame.index()].body.index() != 0) return r;
  const math::Vec3 up = model_up(model);
  double best = 0.5;  // within 60° of the vertical
  bool found = false;
  for (std::size_t a = 0; a < 3; ++a) {
    const skeleton::OsimTransformAxis& axis = root.transform[a];
    if (!axis.coordinate.valid()) continue;
    const skeleton::OsimCoordinate& c = model.coordinates()[axis.coordinate.index()];
    if (c.locked || c.motion_type != skeleton::OsimMotionType::kRotational) continue;
    const double alignment = std::abs(axis.axis.dot(up));
    if (alignment > best) {
      best = alignment;
      r.heading = axis.coordinate.index();
      found = true;
    }
  }
  if (!found) return r;
  skeleton::OsimModelDesc desc = model.description();
  std::vector<std::uint8_t> in_root(desc.coordinates.size(), 0);
  for (const skeleton::OsimCoordinateId c : root.coordinates) in_root[c.index()] = 1;
  for (std::size_t c = 0; c < desc.coordinates.size(); ++c) {
    if (in_root[c] == 0) desc.coordinates[c].locked = true;
    desc.coordinates[c].clamped = false;  // the pre-fit is only a start
  }
  auto built = skeleton::OsimModel::build(std::move(desc));
  if (!built) return r;
  r.root_only = std::move(*built);
  r.options = options;
  r.options.floor.reset();
  r.options.coordinate_tasks.clear();
  r.options.max_iterations = 30;
  r.options.objective_tolerance = 1e-6;
  r.scratch = make_marker_ik_scratch(*r.root_only, r.options);
  return r;
}

// Writes the start into q (the default pose, its root fitted); q keeps the defaults without a
// heading coordinate.
void root_start(const skeleton::OsimModel& model, std::span<const math::Vec3> measured,
                RootStart& r, std::span<double> q, std::vector<double>& trial) {
  const std::vector<double> defaults = model.default_coordinates();
  std::copy(defaults.begin(), defaults.end(), q.begin());
  if (!r.root_only) return;
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 8; ++k) {
    std::copy(defaults.begin(), defaults.end(), trial.begin());
    trial[r.heading] += k * std::numbers::pi / 4.0;
    const MarkerIkFrame f =
        solve_marker_ik_frame(*r.root_only, measured, trial, r.options, *r.scratch);
    if (f.objective < best) {
      best = f.objective;
      std::copy(trial.begin(), trial.end(), q.begin());
    }
  }
}

}  // namespace

core::Result<MarkerIkTake> solve_marker_ik(const skeleton::OsimModel& model,
                                           const mocap::MarkerTrajectories& trajectories,
                                           const MarkerIkOptions& options,
                                           std::optional<std::pair<double, double>> time_range) {
  if (auto v = trajectories.validate(); !v) return v.error();
  if (auto v = options.validate(model); !v) return v.error();
  std::vector<std::string> names;
  for (const skeleton::OsimMarker& m : model.markers()) names.push_back(m.name);
  const MarkerCorrespondence match = match_markers(names, trajectories.markers);
  MarkerIkTake take;
  std::size_t weighted_matched = 0;
  for (std::size_t m = 0; m < names.size(); ++m) {
    const double w = options.marker_weights.empty() ? 1.0 : options.marker_weights[m];
    if (w <= 0.0) continue;
    if (match.column_of_model[m] < 0) {
      take.unmatched_markers.push_back(names[m]);
    } else {
      ++weighted_matched;
    }
  }
  if (weighted_matched == 0) {
    return core::invalid_argument(
        "marker IK: no weighted model marker is named by a column of the marker data");
  }
  const double slack = 0.5 / trajectories.frame_rate;
  for (std::size_t f = 0; f < trajectories.frame_count(); ++f) {
    const double t = trajectories.times[f];
    if (time_range && (t < time_range->first - slack || t > time_range->second + slack)) continue;
    take.frames.push_back(f);
    take.times.push_back(t);
  }
  if (take.frames.empty()) {
    return core::invalid_argument(
        fmt::format("marker IK: no frame of the take lies in the time range [{}, {}] s",
                    time_range->first, time_range->second));
  }
  const std::size_t n = model.coordinates().size();
  const std::size_t markers = names.size();
  // The smoothing terms are coordinate tasks whose targets follow the take (2 q_{t−1} − q_{t−2}).
  MarkerIkOptions frame_options = options;
  const std::size_t own_tasks = options.coordinate_tasks.size();
  if (options.acceleration_weight > 0.0) {
    std::vector<std::uint8_t> dependent(n, 0);
    for (const skeleton::OsimCoupler& c : model.couplers()) {
      if (c.enforced) dependent[c.dependent.index()] = 1;
    }
    for (std::size_t c = 0; c < n; ++c) {
      if (model.coordinates()[c].locked || dependent[c] != 0) continue;
      frame_options.coordinate_tasks.push_back(
          {.coordinate = skeleton::OsimCoordinateId(static_cast<int>(c)), .weight = 0.0});
    }
  }
  MarkerIkScratch scratch = make_marker_ik_scratch(model, frame_options);
  std::vector<math::Vec3> measured(markers);
  const std::vector<double> defaults = model.default_coordinates();
  std::vector<double> q = defaults;
  std::vector<double> q_restart(n);
  std::vector<double> q_trial(n);
  RootStart start = make_root_start(model, frame_options);
  take.q.resize(take.frames.size() * n);
  take.model_markers.resize(take.frames.size() * markers);
  take.reports.resize(take.frames.size());
  std::vector<math::RigidTransform> bodies(model.bodies().size());
  // The restart guard's reference: the lowest objective of the last restart_window frames (a
  // jump, or a slow drift into a worse basin, both raise the objective above it).
  std::vector<double> recent(static_cast<std::size_t>(options.restart_window), -1.0);
  for (std::size_t i = 0; i < take.frames.size(); ++i) {
    for (std::size_t m = 0; m < markers; ++m) {
      const int column = match.column_of_model[m];
      measured[m] = column < 0 ? math::Vec3::Constant(std::numeric_limits<double>::quiet_NaN())
                               : trajectories.at(take.frames[i], static_cast<std::size_t>(column));
    }
    if (i >= 2) {
      for (std::size_t t = own_tasks; t < frame_options.coordinate_tasks.size(); ++t) {
        IkCoordinateTask& task = frame_options.coordinate_tasks[t];
        const std::size_t c = task.coordinate.index();
        task.weight = options.acceleration_weight;
        task.target = 2.0 * take.q[(i - 1) * n + c] - take.q[(i - 2) * n + c];
      }
    }
    if (i == 0) root_start(model, measured, start, q, q_trial);
    MarkerIkFrame report = solve_marker_ik_frame(model, measured, q, frame_options, scratch);
    double reference = -1.0;
    for (const double r : recent) {
      if (r >= 0.0 && (reference < 0.0 || r < reference)) reference = r;
    }
    if (reference >= 0.0 && report.objective > options.restart_floor &&
        report.objective > options.restart_ratio * reference) {
      // The limbs from the default pose, the root joint where the previous frame had it (the
      // heading search is for the first frame: a take does not turn around between frames).
      q_restart = defaults;
      if (!model.joints().empty()) {
        for (const skeleton::OsimCoordinateId c : model.joints()[0].coordinates) {
          q_restart[c.index()] = take.q[(i - 1) * n + c.index()];
        }
      }
      MarkerIkFrame again =
          solve_marker_ik_frame(model, measured, q_restart, frame_options, scratch);
      if (again.objective + again.floor_violation * 1e3 <
          report.objective + report.floor_violation * 1e3) {
        report = again;
        q = q_restart;
      }
      report.restarted = true;
      ++take.restarts;
    }
    recent[i % recent.size()] = report.objective;
    take.reports[i] = report;
    std::copy(q.begin(), q.end(), take.q.begin() + static_cast<std::ptrdiff_t>(i * n));
    skeleton::osim_forward_kinematics(model, q, bodies);
    skeleton::osim_marker_positions(
        model, bodies, std::span<math::Vec3>(take.model_markers.data() + i * markers, markers));
  }
  return take;
}

}  // namespace kinema::fit
