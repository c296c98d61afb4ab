# One module per folder, lowest layer first. Layer table: docs/architecture.md.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in
               ${PROJECT_BINARY_DIR}/include/kinema/core/version.hpp @ONLY)

find_package(Threads REQUIRED)
kinema_add_module(NAME core
  SOURCES core/error.cpp core/assert.cpp core/file.cpp
  DEPENDS Threads::Threads
  PRIVATE_DEPENDS fmt::fmt)

kinema_add_module(NAME math
  SOURCES math/quaternion.cpp math/euler.cpp math/axis_angle.cpp math/rotation_matrix.cpp
          math/interpolation.cpp math/slerp_batch.cpp math/rotation_spline.cpp math/rotation_average.cpp
          math/random_rotation.cpp math/swing_twist.cpp math/rigid_transform.cpp
          math/dual_quaternion.cpp
  DEPENDS core Eigen3::Eigen
  PRIVATE_DEPENDS fmt::fmt)

kinema_add_module(NAME curve
  SOURCES curve/easing.cpp curve/fcurve.cpp curve/smoothing.cpp curve/hermite.cpp curve/track.cpp curve/track_build.cpp
          curve/clip.cpp curve/bake.cpp curve/key_reduction.cpp
  DEPENDS math
  PRIVATE_DEPENDS fmt::fmt)

kinema_add_module(NAME path
  SOURCES path/curve.cpp path/arc_length.cpp path/speed.cpp path/frames.cpp path/camera.cpp path/surface_mesh.cpp path/surface_path.cpp
          path/surface_detail.cpp path/plane_slice.cpp path/surface_walk.cpp path/geodesic_corridor.cpp
          path/geodesic.cpp
  DEPENDS curve
  PRIVATE_DEPENDS fmt::fmt)

kinema_add_module(NAME skeleton
  SOURCES skeleton/skeleton.cpp skeleton/pose.cpp skeleton/forward_kinematics.cpp skeleton/jacobian.cpp
          skeleton/edit.cpp skeleton/motion.cpp skeleton/humanoid.cpp skeleton/humanoid_names.cpp
          skeleton/humanoid_structure.cpp
          skeleton/marker_set.cpp skeleton/generic_humanoid.cpp
          skeleton/osim_function.cpp skeleton/osim_model.cpp
          skeleton/osim_from_skeleton.cpp
  DEPENDS math
  PRIVATE_DEPENDS fmt::fmt)

kinema_add_module(NAME ik
  SOURCES ik/two_link.cpp ik/two_bone.cpp ik/pose_edit.cpp ik/solve.cpp ik/jacobian_steps.cpp ik/ccd.cpp
          ik/fabrik.cpp ik/workspace.cpp ik/random_pose.cpp
  DEPENDS skeleton
  PRIVATE_DEPENDS fmt::fmt)
# The two-bone solve is a per-limb, per-frame kernel of square roots: without errno, sqrt is one
# instruction instead of a libm call (results are identical; nothing here reads errno).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(ik/two_bone.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
endif()

# Optical capture (mocap/…): the camera model first.
kinema_add_module(NAME mocap_camera
  SOURCES mocap/camera/camera.cpp mocap/camera/observation.cpp mocap/camera/ransac.cpp mocap/camera/rig.cpp
          mocap/camera/marker_trajectories.cpp
  DEPENDS math
  PRIVATE_DEPENDS fmt::fmt)

kinema_add_module(NAME mocap_triangulate
  SOURCES mocap/triangulate/triangulate.cpp mocap/triangulate/correspondence.cpp mocap/triangulate/robust_threshold.cpp
  DEPENDS mocap_camera
  PRIVATE_DEPENDS fmt::fmt)

find_package(Ceres 2.1 REQUIRED)
kinema_add_module(NAME mocap_calibrate
  SOURCES mocap/calibrate/calibrate.cpp mocap/calibrate/planar.cpp mocap/calibrate/refinement.cpp
          mocap/calibrate/wand.cpp mocap/calibrate/wand_detect.cpp mocap/calibrate/wand_initialise.cpp
          mocap/calibrate/wand_adjust.cpp mocap/calibrate/lframe.cpp
  DEPENDS mocap_camera mocap_triangulate
  PRIVATE_DEPENDS fmt::fmt Ceres::ceres)

kinema_add_module(NAME mocap_detect
  SOURCES mocap/detect/background.cpp mocap/detect/detect.cpp mocap/detect/detect_reference.cpp
  DEPENDS mocap_camera
  PRIVATE_DEPENDS fmt::fmt Threads::Threads)

kinema_add_module(NAME mocap_studio
  SOURCES mocap/studio/render.cpp mocap/studio/rig_layout.cpp mocap/studio/simulate.cpp
  DEPENDS skeleton mocap_camera
  PRIVATE_DEPENDS fmt::fmt)

# Tracking, labelling, gap filling and filtering of marker trajectories.
kinema_add_module(NAME mocap_track
  SOURCES mocap/track/runs.cpp mocap/track/label_template.cpp
          mocap/track/marker_set_labelling.cpp
          mocap/track/clusters.cpp
          mocap/track/fill.cpp mocap/track/filter.cpp
          mocap/track/assignment.cpp mocap/track/pieces.cpp mocap/track/track.cpp mocap/track/label.cpp
  DEPENDS skeleton mocap_camera
  PRIVATE_DEPENDS fmt::fmt)

# Fitting a skeleton to markers (subject calibration, marker inverse kinematics with the floor).
kinema_add_module(NAME fit
  SOURCES fit/marker_data.cpp
          fit/functional_joint.cpp
          fit/skeleton_calibration.cpp
          fit/scale.cpp
          fit/marker_ik.cpp
          fit/marker_placer.cpp
  DEPENDS skeleton ik mocap_camera
  PRIVATE_DEPENDS fmt::fmt)

# The capture pipeline as a library: detection over frame sources, reconstruction, evaluation,
# take triangulation and the simulated capture session (fit joins it later).

kinema_add_module(NAME mocap_pipeline
  SOURCES mocap/pipeline/detect_frames.cpp mocap/pipeline/reconstruct.cpp mocap/pipeline/evaluate.cpp
          mocap/pipeline/triangulate_take.cpp mocap/pipeline/simulate_capture.cpp
          mocap/pipeline/track_take.cpp
          mocap/pipeline/solve_take.cpp
  DEPENDS mocap_camera mocap_triangulate mocap_calibrate mocap_detect mocap_studio mocap_track fit
  PRIVATE_DEPENDS fmt::fmt Threads::Threads)

# File formats (io sees data types only).
find_package(nlohmann_json 3.10 REQUIRED)
find_package(FastFloat REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(toml11 3.7 REQUIRED)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(PNG REQUIRED)
kinema_add_module(NAME io
  SOURCES io/json_location.cpp io/clip_json.cpp io/path_json.cpp io/mesh.cpp io/bvh_read.cpp io/bvh_write.cpp io/gltf.cpp io/urdf.cpp io/trc.cpp
          io/rig.cpp io/rig_json.cpp io/rig_toml.cpp io/rig_yaml.cpp io/rig_text.cpp io/observations.cpp io/openpose.cpp io/deeplabcut.cpp io/calibration_input.cpp io/image.cpp io/take.cpp io/take_files.cpp io/take_directory.cpp io/frame_sources.cpp io/marker_set_json.cpp io/humanoid_roles_json.cpp
          io/c3d_read.cpp io/c3d_data.cpp io/c3d_write.cpp
          io/c3d_mapped.cpp
          io/osim.cpp io/sto.cpp
          io/osim_setup.cpp
          io/osim_write.cpp
  DEPENDS curve path skeleton mocap_camera mocap_studio mocap_pipeline
  PRIVATE_DEPENDS fmt::fmt nlohmann_json::nlohmann_json FastFloat::fast_float TinyGLTF::TinyGLTF tinyxml2::tinyxml2
                  Threads::Threads
                  toml11::toml11 yaml-cpp PNG::PNG)

# Umbrella target: every library module an outside project may use.
add_library(kinema_kinema INTERFACE)
add_library(kinema::kinema ALIAS kinema_kinema)
set_target_properties(kinema_kinema PROPERTIES EXPORT_NAME kinema)
target_link_libraries(kinema_kinema INTERFACE kinema::core kinema::math kinema::curve kinema::path kinema::skeleton kinema::ik kinema::mocap_camera kinema::mocap_triangulate kinema::mocap_calibrate kinema::mocap_detect kinema::mocap_studio kinema::mocap_track kinema::fit kinema::mocap_pipeline kinema::io)

# The command-line commands, as a tested library (not installed: the kinema program is).
find_package(CLI11 REQUIRED)
kinema_add_module(NAME cli
  SOURCES cli/app.cpp cli/rotation_text.cpp cli/rot_commands.cpp cli/anim_commands.cpp cli/path_commands.cpp cli/bvh_commands.cpp cli/ik_commands.cpp cli/command_support.cpp cli/mocap_commands.cpp cli/calibrate_commands.cpp cli/c3d_commands.cpp
          cli/simulate_command.cpp cli/capture_commands.cpp cli/demo_command.cpp cli/trc_commands.cpp cli/roles_command.cpp
          cli/fill_filter_commands.cpp
          cli/track_command.cpp
          cli/marker_file.cpp
          cli/osim_command.cpp
          cli/fit_scale_command.cpp
          cli/fit_commands.cpp
  DEPENDS math curve path skeleton ik mocap_triangulate mocap_calibrate mocap_detect mocap_studio
          mocap_track fit mocap_pipeline io
  PRIVATE_DEPENDS fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json)
