#pragma once
/// @file
/// A kinema skeleton (BVH, glTF, URDF, a generic humanoid) as an OpenSim-style model, so that one
/// marker fitter (fit/) serves both: every joint becomes a body whose joint to its parent is a
/// six-axis spatial transform (osim_model.hpp), with one coordinate per rotational or
/// translational degree of freedom, and the markers of a placed marker set ride on the bodies.
///
/// The mapping, joint by joint (skeleton joint j is body j + 1; the ground is body 0):
/// - channel joints (BVH): one coordinate per channel, rotations in the channels' order
///   (R = R(c1) R(c2) R(c3), as the skeleton composes them), translations along their axes;
///   at most three of each;
/// - revolute / prismatic: one coordinate;
/// - ball: three coordinates, body-fixed X-Y-Z angles (R = Rx Ry Rz, OpenSim's ball joint);
/// - free: the three angles, then translations along x, y, z of the articulation frame;
/// - fixed joints and sites: welded bodies.
/// The rest offset becomes the joint's parent frame (articulation after the offset) or the child
/// frame (before it). Coordinate ranges come from the joint's DOF limits (clamped where finite).
/// Bodies get no mass (mass properties are not known from a skeleton). Names: the body is the
/// joint's name; a coordinate is `JOINT_rx|ry|rz|tx|ty|tz` after its axis (the channel's axis for
/// BVH, with a suffix `_2`, `_3` when two channels share one), the OpenSim custom.
#include <cstddef>
#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/skeleton/marker_set.hpp"
#include "kinema/skeleton/osim_model.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::skeleton {

/// A skeleton as a model, with the maps between the two coordinate vectors.
struct SkeletonOsimModel {
  OsimModel model;
  /// Per skeleton joint, its body in `model` (joint j → body j + 1).
  std::vector<OsimBodyId> body_of_joint{};
  /// Per skeleton joint, its first coordinate in `model` (its coordinates are consecutive) and
  /// their count (0 for fixed joints and sites).
  std::vector<std::size_t> first_coordinate{};
  std::vector<std::size_t> coordinate_count{};
};

/// The model of `skeleton` with `markers` (placed on it: place_markers) as its marker set, each on
/// its riding joint's body at its offset; `up` (unit, world) gives the model's gravity (−9.80665
/// m/s² along it: Z-up, kinema's world, by default; a BVH still in its file's axes is Y-up). Fails
/// with kUnsupported naming the joint for a channel joint with more than three rotation or three
/// translation channels, or whose rotation axes repeat back to back in a way a spatial transform
/// cannot hold (two collinear among three), and as OsimModel::build does.
[[nodiscard]] core::Result<SkeletonOsimModel> osim_model_of(
    const Skeleton& skeleton, std::span<const PlacedMarker> markers,
    const math::Vec3& up = math::Vec3::UnitZ());

/// The model's coordinate vector for the skeleton pose `pose` (skeleton.position_count() values):
/// channel, revolute and prismatic values copied; ball and free rotations as X-Y-Z angles closest
/// to `previous` (the model's coordinates of a neighbouring frame, so angle tracks stay
/// continuous; empty: the principal angles). Preconditions: sizes match.
void osim_coordinates_of_pose(const SkeletonOsimModel& model, const Skeleton& skeleton,
                              std::span<const double> pose, std::span<const double> previous,
                              std::span<double> coordinates);

/// The skeleton pose of the model's coordinates (the inverse of osim_coordinates_of_pose: the
/// same body transforms). Preconditions: sizes match.
void pose_of_osim_coordinates(const SkeletonOsimModel& model, const Skeleton& skeleton,
                              std::span<const double> coordinates, std::span<double> pose);

}  // namespace kinema::skeleton
