find_package(GTest REQUIRED)
include(GoogleTest)

# kinema_add_test(<module> SOURCES ... [LIBS ...]): one GoogleTest executable per module.
function(kinema_add_test module)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(target kinema_${module}_tests)
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} kinema_test_support GTest::gtest GTest::gtest_main
                                          GTest::gmock)
  kinema_apply_flags(${target})
  gtest_discover_tests(${target} DISCOVERY_MODE PRE_TEST TEST_PREFIX "${module}."
                       PROPERTIES LABELS ${module})
endfunction()

add_library(kinema_test_support INTERFACE)
target_include_directories(kinema_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(kinema_test_support INTERFACE kinema::math kinema_test_paths GTest::gtest)

find_package(nlohmann_json REQUIRED)
find_package(TinyGLTF REQUIRED)
kinema_add_test(core SOURCES core/result_test.cpp core/strong_id_test.cpp core/assert_test.cpp core/parallel_test.cpp
                LIBS kinema::core)
kinema_add_test(math
  SOURCES math/quaternion_test.cpp math/euler_test.cpp math/axis_angle_test.cpp
          math/rotation_matrix_test.cpp math/interpolation_test.cpp math/rotation_spline_test.cpp
          math/rotation_tools_test.cpp math/rigid_transform_test.cpp math/fast_math_test.cpp
          math/lecture_claims_test.cpp
  LIBS kinema::math)
kinema_add_test(curve
  SOURCES curve/easing_test.cpp curve/fcurve_test.cpp curve/smoothing_test.cpp curve/hermite_test.cpp curve/track_test.cpp
          curve/clip_test.cpp curve/reduction_test.cpp
  LIBS kinema::curve)
kinema_add_test(path SOURCES path/curve_test.cpp path/arc_length_test.cpp path/frames_test.cpp path/camera_test.cpp path/surface_path_test.cpp
                LIBS kinema::path)
# CGAL's exact surface shortest paths as the geodesic oracle (scripts/deps-debian.txt installs it).
if(KINEMA_PEERS)
  find_package(CGAL QUIET)
endif()
if(NOT KINEMA_PEERS)
  message(STATUS "kinema: KINEMA_PEERS is off; the geodesic-vs-CGAL test is built in the Release suite only")
elseif(CGAL_FOUND)
  kinema_add_test(path_cgal SOURCES path/cgal_geodesic_test.cpp LIBS kinema::path CGAL::CGAL)
else()
  message(STATUS "kinema: CGAL not found; the geodesic-vs-CGAL test is not built (apt install libcgal-dev)")
endif()
kinema_add_test(skeleton SOURCES skeleton/skeleton_test.cpp skeleton/kinematics_test.cpp skeleton/humanoid_test.cpp
                skeleton/osim_model_test.cpp
                skeleton/osim_from_skeleton_test.cpp
                LIBS kinema::skeleton kinema::io fmt::fmt)
kinema_add_test(ik SOURCES ik/analytic_test.cpp ik/solve_test.cpp
                LIBS kinema::ik kinema::io)
kinema_add_test(mocap_camera SOURCES mocap/camera_test.cpp mocap/observation_test.cpp
                LIBS kinema::mocap_camera nlohmann_json::nlohmann_json)
kinema_add_test(mocap_triangulate SOURCES mocap/triangulate_test.cpp mocap/correspondence_test.cpp mocap/robust_threshold_test.cpp LIBS kinema::mocap_triangulate)
kinema_add_test(mocap_calibrate SOURCES mocap/calibrate_test.cpp mocap/wand_test.cpp
                LIBS kinema::mocap_calibrate nlohmann_json::nlohmann_json yaml-cpp)
kinema_add_test(mocap_detect SOURCES mocap/detect_test.cpp LIBS kinema::mocap_detect kinema::mocap_studio)
kinema_add_test(mocap_studio SOURCES mocap/studio_test.cpp mocap/studio_roles_test.cpp LIBS kinema::mocap_studio kinema::mocap_detect kinema::io)
kinema_add_test(mocap_track SOURCES mocap/track_runs_test.cpp
                mocap/marker_set_labelling_test.cpp
                mocap/track_test.cpp mocap/track_real_data_test.cpp
                mocap/track_studio_test.cpp
                mocap/track_clusters_test.cpp
                LIBS kinema::mocap_track
                kinema::io fmt::fmt kinema::mocap_studio
                kinema::mocap_pipeline)
# Gap filling and filtering (synthetic and on real captures from ../shared/data).
kinema_add_test(mocap_track_fill SOURCES mocap/track_fill_test.cpp mocap/track_filter_test.cpp mocap/track_fill_real_test.cpp
                LIBS kinema::mocap_track kinema::io fmt::fmt)
kinema_add_test(fit SOURCES fit/marker_data_test.cpp
                fit/functional_joint_test.cpp
                fit/skeleton_calibration_test.cpp
                fit/scale_test.cpp
                fit/marker_ik_test.cpp
                fit/marker_ik_opensim_test.cpp
                fit/marker_placer_test.cpp
                LIBS kinema::fit kinema::io kinema::mocap_studio)
kinema_add_test(mocap_pipeline SOURCES mocap/pipeline_test.cpp mocap/robust_take_test.cpp
                mocap/solve_take_test.cpp
                LIBS kinema::mocap_pipeline kinema::io)
kinema_add_test(io SOURCES io/clip_json_test.cpp io/path_json_test.cpp io/mesh_test.cpp io/bvh_test.cpp io/gltf_test.cpp io/urdf_test.cpp io/trc_test.cpp io/rig_test.cpp io/image_test.cpp io/observations_test.cpp io/keypoint_models_test.cpp io/deeplabcut_test.cpp io/take_test.cpp io/marker_set_test.cpp io/c3d_test.cpp io/humanoid_roles_test.cpp
                io/c3d_mapped_test.cpp
                io/osim_test.cpp
                io/osim_setup_test.cpp
                io/osim_write_test.cpp
                LIBS kinema::io fmt::fmt nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF)
kinema_add_test(cli SOURCES cli/rotation_text_test.cpp cli/app_test.cpp cli/anim_commands_test.cpp cli/bvh_commands_test.cpp cli/ik_commands_test.cpp cli/mocap_commands_test.cpp cli/triangulate_command_test.cpp cli/studio_commands_test.cpp cli/trc_commands_test.cpp cli/c3d_commands_test.cpp cli/roles_command_test.cpp
                cli/solve_command_test.cpp
                cli/fit_ik_skeleton_test.cpp
                cli/fill_filter_commands_test.cpp
                cli/osim_command_test.cpp
                cli/fit_ik_command_test.cpp
                cli/track_command_test.cpp
                cli/fit_scale_command_test.cpp
                LIBS kinema::cli kinema::io nlohmann_json::nlohmann_json fmt::fmt)

# Debian's Python, where the oracles' packages live (not whichever python3 is first on PATH).
find_program(KINEMA_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
# External oracles (scipy, DART, OpenCV, Blender, the glTF validator, JSON schemas): in builds
# without sanitizers only (tests/oracles.cmake, docs/testing.md).
if(NOT KINEMA_SANITIZE)
  include(oracles.cmake)
endif()

# The README's tour: every command runs and prints what the README shows (once, in Release).
if(KINEMA_SYSTEM_PYTHON AND NOT KINEMA_SANITIZE)
  add_test(NAME docs.readme_tour
           COMMAND ${KINEMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_tour.py ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE:kinema> ${PROJECT_BINARY_DIR}/test-output/readme-tour)
  set_tests_properties(docs.readme_tour PROPERTIES LABELS docs TIMEOUT 600)
endif()

# Layering: no module includes a higher one (docs/architecture.md).
add_test(NAME architecture.layers
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_layers.cmake)
# Every public header compiles on its own (a compile-only check: once, not again under sanitizers).
if(NOT KINEMA_SANITIZE)
  add_subdirectory(headers)
endif()

# The CLI end to end through the real binary (exit codes, stderr).
add_test(NAME cli.binary_smoke
         COMMAND ${CMAKE_COMMAND} -DKINEMA=$<TARGET_FILE:kinema>
                 -DCLIP=${PROJECT_SOURCE_DIR}/examples/clips/bouncing_ball.json
                 -DPATH_FILE=${PROJECT_SOURCE_DIR}/examples/paths/two_circles.json
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/binary_smoke.cmake)

# An outside project consumes the installed package (not under sanitizers: the consumer would
# need the same runtime flags).
if(NOT KINEMA_SANITIZE)
  add_test(NAME package.find_package
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package
                   -DWORK_DIR=${PROJECT_BINARY_DIR}/package-test
                   -DGENERATOR=${CMAKE_GENERATOR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run.cmake)
  set_tests_properties(package.find_package PROPERTIES LABELS package TIMEOUT 600)
endif()
