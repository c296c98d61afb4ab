#include "kinema/fit/marker_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>
#include <unordered_map>

namespace kinema::fit {
namespace {

// The name a data column is matched by when the exact pass fails: after the last ':' (a subject
// prefix), lower case.
std::string loose_name(std::string_view name) {
  if (const auto colon = name.rfind(':'); colon != std::string_view::npos) {
    name.remove_prefix(colon + 1);
  }
  std::string out(name);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') {
      c = static_cast<char>(c - 'A' + 'a');
    }
  }
  return out;
}

}  // namespace

std::size_t MarkerCorrespondence::matched() const noexcept {
  std::size_t n = 0;
  for (const int c : column_of_model) {
    n += c >= 0 ? 1 : 0;
  }
  return n;
}

MarkerCorrespondence match_markers(std::span<const std::string> model_markers,
                                   std::span<const std::string> data_columns) {
  MarkerCorrespondence out;
  out.column_of_model.assign(model_markers.size(), -1);
  out.model_of_column.assign(data_columns.size(), -1);
  std::unordered_map<std::string_view, int> exact;
  for (std::size_t c = 0; c < data_columns.size(); ++c) {
    exact.try_emplace(data_columns[c], static_cast<int>(c));
  }
  for (std::size_t m = 0; m < model_markers.size(); ++m) {
    const auto it = exact.find(model_markers[m]);
    if (it != exact.end() && out.model_of_column[static_cast<std::size_t>(it->second)] < 0) {
      out.column_of_model[m] = it->second;
      out.model_of_column[static_cast<std::size_t>(it->second)] = static_cast<int>(m);
    }
  }
  // Loose pass over what is left: a loose name counts only when exactly one unmatched entry on
  // each side carries it (-2 marks a repeated name).
  std::unordered_map<std::string, int> loose_columns;
  for (std::size_t c = 0; c < data_columns.size(); ++c) {
    if (out.model_of_column[c] < 0) {
      auto [it, fresh] =
          loose_columns.try_emplace(loose_name(data_columns[c]), static_cast<int>(c));
      if (!fresh) {
        it->second = -2;
      }
    }
  }
  std::unordered_map<std::string, int> loose_models;
  for (std::size_t m = 0; m < model_markers.size(); ++m) {
    if (out.column_of_model[m] < 0) {
      auto [it, fresh] =
          loose_models.try_emplace(loose_name(model_markers[m]), static_cast<int>(m));
      if (!fresh) {
        it->second = -2;
      }
    }
  }
  for (const auto& [name, m] : loose_models) {
    const auto it = loose_columns.find(name);
    if (m >= 0 && it != loose_columns.end() && it->second >= 0) {
      out.column_of_model[static_cast<std::size_t>(m)] = it->second;
      out.model_of_column[static_cast<std::size_t>(it->second)] = m;
    }
  }
  for (std::size_t m = 0; m < model_markers.size(); ++m) {
    if (out.column_of_model[m] < 0) {
      out.model_only.push_back(model_markers[m]);
    }
  }
  for (std::size_t c = 0; c < data_columns.size(); ++c) {
    if (out.model_of_column[c] < 0) {
      out.data_only.push_back(data_columns[c]);
    }
  }
  return out;
}

core::Result<MeanMarkers> mean_marker_positions(
    const mocap::MarkerTrajectories& trajectories,
    std::optional<std::pair<double, double>> time_range) {
  if (auto valid = trajectories.validate(); !valid) {
    return valid.error();
  }
  MeanMarkers out;
  out.end_frame = trajectories.frame_count();
  if (time_range) {
    const auto [t0, t1] = *time_range;
    if (!std::isfinite(t0) || !std::isfinite(t1) || t1 < t0) {
      return core::invalid_argument(
          fmt::format("time range [{}, {}] is not two finite, increasing times (seconds)", t0, t1));
    }
    // Half a frame of slack: times written with few decimals still include their end frames.
    const double slack = 0.5 / trajectories.frame_rate;
    out.first_frame = out.end_frame;
    std::size_t last = 0;
    for (std::size_t f = 0; f < trajectories.frame_count(); ++f) {
      const double t = trajectories.times[f];
      if (t >= t0 - slack && t <= t1 + slack) {
        out.first_frame = std::min(out.first_frame, f);
        last = f + 1;
      }
    }
    out.end_frame = last;
  }
  if (out.first_frame >= out.end_frame) {
    return core::invalid_argument(
        time_range ? fmt::format("no frame lies in the time range [{}, {}] s (the take spans "
                                 "{} frames)",
                                 time_range->first, time_range->second, trajectories.frame_count())
                   : std::string("the trajectories have no frame"));
  }
  const std::size_t markers = trajectories.markers.size();
  out.positions.assign(markers, math::Vec3::Zero());
  out.samples.assign(markers, 0);
  for (std::size_t f = out.first_frame; f < out.end_frame; ++f) {
    for (std::size_t m = 0; m < markers; ++m) {
      const math::Vec3& p = trajectories.at(f, m);
      if (p.allFinite()) {
        out.positions[m] += p;
        ++out.samples[m];
      }
    }
  }
  for (std::size_t m = 0; m < markers; ++m) {
    if (out.samples[m] > 0) {
      out.positions[m] /= static_cast<double>(out.samples[m]);
    } else {
      out.positions[m] = math::Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    }
  }
  return out;
}

}  // namespace kinema::fit
