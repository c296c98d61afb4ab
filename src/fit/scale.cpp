#include "kinema/fit/scale.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

#include "kinema/fit/marker_data.hpp"
#include "kinema/math/rigid_transform.hpp"

namespace kinema::fit {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool positive_finite(const math::Vec3& v) { return v.allFinite() && v.minCoeff() > 0.0; }

// SimTK's isNumericallyEqual at its default tolerance (SignificantReal, relative above 1).
bool numerically_equal(double a, double b) {
  constexpr double kSignificant = 1.8189894035458565e-14;  // Eps^(7/8)
  return std::abs(a - b) <= kSignificant * std::max({1.0, std::abs(a), std::abs(b)});
}

// A body's inertia about its mass centre after its size changes by f (OpenSim's rule: exact for
// uniform factors, a cylinder model otherwise). `new_mass` is the mass after the size change
// (the unscaled one when the mass is kept).
math::Mat3 scale_inertia(const math::Mat3& inertia, double unscaled_mass, double new_mass,
                         const math::Vec3& f, bool mass_scaled) {
  const double mass_ratio = std::abs(f.x() * f.y() * f.z());
  if (new_mass <= std::numeric_limits<double>::epsilon()) {
    return math::Mat3::Zero();
  }
  math::Mat3 out = inertia;
  if (numerically_equal(f.x(), f.y()) && numerically_equal(f.y(), f.z())) {
    if (mass_scaled) {
      out *= mass_ratio;
    }
    out *= f.x() * f.x();
    return out;
  }
  // The cylinder's axis: the smallest principal moment (first one on ties, in OpenSim's order).
  int axis = 2;
  if (out(0, 0) <= out(1, 1)) {
    axis = out(0, 0) <= out(2, 2) ? 0 : 2;
  } else if (out(1, 1) <= out(2, 2)) {
    axis = 1;
  }
  const double r_term = 2.0 * out(axis, axis) / unscaled_mass;
  const double radius = r_term < 0.0 ? 0.0 : std::sqrt(r_term);
  const int other = axis == 0 ? 1 : 0;
  const double l_term =
      12.0 * (out(other, other) - 0.25 * unscaled_mass * radius * radius) / unscaled_mass;
  double length = l_term < 0.0 ? 0.0 : std::sqrt(l_term);
  length *= f[axis];
  const int a1 = axis == 0 ? 1 : 0;
  const int a2 = axis == 2 ? 1 : 2;
  const double rad_sqr = radius * f[a1] * radius * f[a2];
  const double side = new_mass * (length * length / 12.0 + 0.25 * rad_sqr);
  for (int i = 0; i < 3; ++i) {
    out(i, i) = i == axis ? 0.5 * new_mass * rad_sqr : side;
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i != j) {
        out(i, j) *= f[i] * f[j] * (mass_scaled ? mass_ratio : 1.0);
      }
    }
  }
  return out;
}

// A translation function of a CustomJoint that is a degree of freedom (OpenSim leaves it).
bool is_identity_linear(const skeleton::OsimFunction& function) {
  if (function.multiplier) {
    return false;
  }
  const auto* linear = std::get_if<skeleton::OsimLinear>(&function.shape);
  return linear != nullptr && linear->slope == 1.0 && linear->intercept == 0.0 &&
         function.scale == 1.0;
}

}  // namespace

core::Result<skeleton::OsimModel> update_marker_set(const skeleton::OsimModel& model,
                                                    std::span<const skeleton::OsimMarker> markers) {
  skeleton::OsimModelDesc desc = model.description();
  std::erase_if(desc.markers, [&](const skeleton::OsimMarker& old) {
    return std::any_of(markers.begin(), markers.end(),
                       [&](const skeleton::OsimMarker& m) { return m.name == old.name; });
  });
  desc.markers.insert(desc.markers.end(), markers.begin(), markers.end());
  return skeleton::OsimModel::build(std::move(desc));
}

core::Result<std::pair<std::size_t, std::size_t>> opensim_frame_range(std::span<const double> times,
                                                                      double start, double end) {
  if (times.empty()) {
    return core::invalid_argument("the static trial has no frames");
  }
  if (!(start <= end)) {
    return core::invalid_argument(
        fmt::format("the time range [{}, {}] s starts after it ends", start, end));
  }
  std::size_t first = 0;
  for (std::size_t i = times.size(); i-- > 0;) {
    if (times[i] <= start) {
      first = i;
      break;
    }
  }
  std::size_t last = times.size() - 1;
  for (std::size_t i = first; i < times.size(); ++i) {
    if (times[i] >= end) {
      last = i;
      break;
    }
  }
  return std::pair{first, last};
}

core::Result<ScaleFactors> compute_scale_factors(const skeleton::OsimModel& model,
                                                 const mocap::MarkerTrajectories& static_trial,
                                                 const ScaleOptions& options) {
  ScaleFactors out;
  const auto bodies = model.bodies();
  for (const auto& b : bodies) {
    out.bodies.push_back(b.name);
  }
  out.factors.assign(bodies.size(), math::Vec3::Ones());

  const bool measuring =
      !options.measurements.empty() && std::find(options.order.begin(), options.order.end(),
                                                 ScaleStep::kMeasurements) != options.order.end();

  // The model's marker positions in the default pose, and which data column is which marker.
  std::vector<math::Vec3> model_markers;
  MarkerCorrespondence columns;
  if (measuring) {
    if (auto valid = static_trial.validate(); !valid) {
      return valid.error();
    }
    if (static_trial.frame_count() == 0) {
      return core::invalid_argument("the static trial has no frames, but measurements are used");
    }
    double start = static_trial.times.front();
    double end = static_trial.times.back();
    if (options.time_range) {
      start = options.time_range->first;
      end = options.time_range->second;
      if (!std::isfinite(start) || !std::isfinite(end) || !(start < end)) {
        return core::invalid_argument(fmt::format(
            "the scaling time range [{}, {}] s is not finite and increasing", start, end));
      }
    }
    auto range = opensim_frame_range(static_trial.times, start, end);
    if (!range) {
      return range.error();
    }
    out.first_frame = range->first;
    out.last_frame = range->second;

    std::vector<double> q = model.default_coordinates();
    std::vector<math::RigidTransform> ground_from_body(bodies.size());
    skeleton::osim_forward_kinematics(model, q, ground_from_body);
    model_markers.resize(model.markers().size());
    skeleton::osim_marker_positions(model, ground_from_body, model_markers);
    std::vector<std::string> names;
    for (const auto& m : model.markers()) {
      names.push_back(m.name);
    }
    columns = match_markers(names, static_trial.markers);
  }

  auto body_index = [&](const std::string& name) -> std::size_t {
    const skeleton::OsimBodyId id = model.find_body(name);
    return id.valid() ? id.index() : bodies.size();
  };

  for (const ScaleStep step : options.order) {
    if (step == ScaleStep::kManualScale) {
      for (const ManualScale& manual : options.manual_scales) {
        if (!positive_finite(manual.factors)) {
          return core::invalid_argument(fmt::format(
              "the manual scale of '{}' is not three finite positive factors", manual.body));
        }
        const std::size_t b = body_index(manual.body);
        if (b == bodies.size()) {
          out.warnings.push_back(
              fmt::format("manual scale: the model has no body '{}' (ignored)", manual.body));
          continue;
        }
        out.factors[b] = manual.factors;
      }
      continue;
    }
    for (const ScaleMeasurement& measurement : options.measurements) {
      MeasurementResult result;
      result.name = measurement.name;
      result.factor = kNaN;
      double sum = 0.0;
      for (const auto& [first, second] : measurement.marker_pairs) {
        MeasuredPair pair{.first = first, .second = second};
        const std::size_t m1 = model.find_marker(first);
        const std::size_t m2 = model.find_marker(second);
        if (m1 >= model_markers.size() || m2 >= model_markers.size()) {
          result.reason = fmt::format("the model has no marker '{}'",
                                      m1 >= model_markers.size() ? first : second);
          break;
        }
        const int c1 = columns.column_of_model[m1];
        const int c2 = columns.column_of_model[m2];
        if (c1 < 0 || c2 < 0) {
          result.reason =
              fmt::format("the static trial has no marker '{}'", c1 < 0 ? first : second);
          break;
        }
        pair.model_distance = (model_markers[m1] - model_markers[m2]).norm();
        double length = 0.0;
        for (std::size_t f = out.first_frame; f <= out.last_frame; ++f) {
          const math::Vec3& p1 = static_trial.at(f, static_cast<std::size_t>(c1));
          const math::Vec3& p2 = static_trial.at(f, static_cast<std::size_t>(c2));
          if (p1.allFinite() && p2.allFinite()) {
            length += (p2 - p1).norm();
            ++pair.frames;
          }
        }
        if (pair.frames == 0) {
          result.reason =
              fmt::format("'{}' and '{}' are never both seen in the time range", first, second);
          break;
        }
        pair.experimental_distance = length / static_cast<double>(pair.frames);
        if (!(pair.model_distance > 0.0)) {
          result.reason = fmt::format("the model markers '{}' and '{}' coincide", first, second);
          break;
        }
        sum += pair.experimental_distance / pair.model_distance;
        result.pairs.push_back(std::move(pair));
      }
      if (measurement.marker_pairs.empty()) {
        result.reason = "it has no marker pairs";
      }
      if (result.reason.empty()) {
        result.factor = sum / static_cast<double>(measurement.marker_pairs.size());
        if (!std::isfinite(result.factor) || !(result.factor > 0.0)) {
          return core::invalid_argument(fmt::format("measurement '{}' gives the scale factor {}",
                                                    measurement.name, result.factor));
        }
        result.used = true;
        for (const auto& target : measurement.bodies) {
          const std::size_t b = body_index(target.body);
          if (b == bodies.size()) {
            out.warnings.push_back(
                fmt::format("measurement '{}': the model has no body '{}' "
                            "(ignored)",
                            measurement.name, target.body));
            continue;
          }
          for (int axis = 0; axis < 3; ++axis) {
            if (target.axes[static_cast<std::size_t>(axis)]) {
              out.factors[b][axis] = result.factor;
            }
          }
        }
      } else {
        out.warnings.push_back(
            fmt::format("measurement '{}' not used: {}", measurement.name, result.reason));
      }
      out.measurements.push_back(std::move(result));
    }
  }
  return out;
}

core::Result<skeleton::OsimModel> scale_model(const skeleton::OsimModel& model,
                                              std::span<const math::Vec3> factors,
                                              const ScaleOptions& options) {
  if (factors.size() != model.bodies().size()) {
    return core::invalid_argument(fmt::format("{} scale factors for a model of {} bodies",
                                              factors.size(), model.bodies().size()));
  }
  for (std::size_t b = 0; b < factors.size(); ++b) {
    if (!positive_finite(factors[b])) {
      return core::invalid_argument(fmt::format(
          "the scale factors of body '{}' are not finite and positive", model.bodies()[b].name));
    }
  }
  skeleton::OsimModelDesc desc = model.description();

  for (auto& frame : desc.frames) {
    frame.body_from_frame.translation =
        frame.body_from_frame.translation.cwiseProduct(factors[frame.body.index()]);
  }
  for (auto& marker : desc.markers) {
    const std::size_t b = desc.frames[marker.frame.index()].body.index();
    marker.location = marker.location.cwiseProduct(factors[b]);
  }
  for (auto& joint : desc.joints) {
    if (joint.type != skeleton::OsimJointType::kCustom) {
      continue;
    }
    const math::Vec3& f = factors[desc.frames[joint.parent_frame.index()].body.index()];
    for (std::size_t i = 3; i < 6; ++i) {
      skeleton::OsimTransformAxis& axis = joint.transform[i];
      if (is_identity_linear(axis.function)) {
        continue;
      }
      axis.function.scale *= axis.axis.cwiseAbs().dot(f);
      axis.function.multiplier = true;
    }
  }
  const bool scale_mass = !options.preserve_mass_distribution;
  const bool update_inertia = scale_mass || options.preserved_inertia_follows_size;
  for (std::size_t b = 1; b < desc.bodies.size(); ++b) {
    skeleton::OsimBody& body = desc.bodies[b];
    const math::Vec3& f = factors[b];
    body.mass_center = body.mass_center.cwiseProduct(f);
    if (!update_inertia) {
      continue;
    }
    const double unscaled = body.mass;
    if (scale_mass) {
      body.mass *= std::abs(f.x() * f.y() * f.z());
    }
    body.inertia = scale_inertia(body.inertia, unscaled, body.mass, f, scale_mass);
  }
  if (options.subject_mass > 0.0) {
    double total = 0.0;
    for (const auto& body : desc.bodies) {
      total += body.mass;
    }
    if (!(total > 0.0)) {
      return core::invalid_argument(
          "the subject mass is given but the model's bodies have no mass to scale");
    }
    const double ratio = options.subject_mass / total;
    for (auto& body : desc.bodies) {
      body.mass *= ratio;
      body.inertia *= ratio;
    }
  }
  return skeleton::OsimModel::build(std::move(desc));
}

}  // namespace kinema::fit
