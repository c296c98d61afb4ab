find_package(benchmark REQUIRED)
find_package(glm REQUIRED)
add_executable(bench_rotation bench_rotation.cpp)
target_link_libraries(bench_rotation PRIVATE kinema::math benchmark::benchmark glm::glm)
kinema_apply_flags(bench_rotation)
target_compile_definitions(bench_rotation PRIVATE GLM_FORCE_SILENT_WARNINGS)

add_executable(bench_curve bench_curve.cpp)
target_link_libraries(bench_curve PRIVATE kinema::curve benchmark::benchmark)
kinema_apply_flags(bench_curve)

add_executable(bench_path bench_path.cpp)
target_link_libraries(bench_path PRIVATE kinema::path benchmark::benchmark)
kinema_apply_flags(bench_path)

# Geodesics against CGAL's exact surface shortest paths (when CGAL is installed; deps-debian.txt has it).
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(bench_geodesic bench_geodesic.cpp)
  target_link_libraries(bench_geodesic PRIVATE kinema::path benchmark::benchmark CGAL::CGAL)
  kinema_apply_flags(bench_geodesic)
endif()

# Forward kinematics and Jacobians against KDL (liborocos-kdl-dev), and BVH parsing.
find_package(orocos_kdl REQUIRED)
add_executable(bench_skeleton bench_skeleton.cpp)
target_link_libraries(bench_skeleton PRIVATE kinema::skeleton kinema::io benchmark::benchmark ${orocos_kdl_LIBRARIES})
target_include_directories(bench_skeleton SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(bench_skeleton PRIVATE kinema_test_paths)
kinema_apply_flags(bench_skeleton)

# Inverse kinematics against KDL's NR_JL and LMA solvers on the UR5 and Panda URDFs.
add_executable(bench_ik bench_ik.cpp)
target_link_libraries(bench_ik PRIVATE kinema::ik kinema::io benchmark::benchmark ${orocos_kdl_LIBRARIES})
target_include_directories(bench_ik SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(bench_ik PRIVATE kinema_test_paths)
kinema_apply_flags(bench_ik)

# C3D reading against a memcpy of the same bytes.
add_executable(bench_c3d bench_c3d.cpp)
target_link_libraries(bench_c3d PRIVATE kinema::io benchmark::benchmark fmt::fmt)
kinema_apply_flags(bench_c3d)

# Trajectory filters and gap fills beside a copy of the same trajectories.
add_executable(bench_fill bench_fill.cpp)
target_link_libraries(bench_fill PRIVATE kinema::mocap_track benchmark::benchmark fmt::fmt)
kinema_apply_flags(bench_fill)
# Marker tracking (50 markers + 5 ghosts per frame) beside a naive nearest-neighbour tracker.
add_executable(bench_track bench_track.cpp)
target_link_libraries(bench_track PRIVATE kinema::mocap_track benchmark::benchmark fmt::fmt)
kinema_apply_flags(bench_track)

add_executable(bench_slerp_accuracy accuracy/slerp_accuracy.cpp)
target_link_libraries(bench_slerp_accuracy PRIVATE kinema::math glm::glm)
kinema_apply_flags(bench_slerp_accuracy)

if(KINEMA_BUILD_TESTS)
  # Smoke runs: the benchmarks build and run (timings are never asserted).
  add_test(NAME bench.rotation_smoke COMMAND bench_rotation --benchmark_min_time=0.001)
  add_test(NAME bench.curve_smoke COMMAND bench_curve --benchmark_min_time=0.001)
  add_test(NAME bench.path_smoke COMMAND bench_path --benchmark_min_time=0.001)
  add_test(NAME bench.c3d_smoke COMMAND bench_c3d --benchmark_min_time=0.001 --benchmark_filter=/8$)
  set_tests_properties(bench.c3d_smoke PROPERTIES LABELS bench)
  add_test(NAME bench.track_smoke COMMAND bench_track --benchmark_min_time=0.001 --benchmark_filter=/1200$)
  set_tests_properties(bench.track_smoke PROPERTIES LABELS bench)
  add_test(NAME bench.slerp_accuracy COMMAND bench_slerp_accuracy 20000)
  add_test(NAME bench.fill_smoke COMMAND bench_fill --benchmark_min_time=0.001 --benchmark_filter=Copy|Lowpass/2|Fill/spline)
  set_tests_properties(bench.fill_smoke PROPERTIES LABELS bench)
  add_test(NAME bench.skeleton_smoke COMMAND bench_skeleton --benchmark_min_time=0.001 --benchmark_filter=-BM_BvhParse)
  set_tests_properties(bench.skeleton_smoke PROPERTIES LABELS bench)
  add_test(NAME bench.ik_smoke COMMAND bench_ik --benchmark_filter=BM_TwoBone --benchmark_min_time=0.001)
  set_tests_properties(bench.ik_smoke PROPERTIES LABELS bench)
  set_tests_properties(bench.rotation_smoke bench.curve_smoke bench.path_smoke bench.slerp_accuracy PROPERTIES LABELS bench)
  if(CGAL_FOUND)
    add_test(NAME bench.geodesic_smoke COMMAND bench_geodesic --benchmark_min_time=0.001 --benchmark_filter=/64)
    set_tests_properties(bench.geodesic_smoke PROPERTIES LABELS bench)
  endif()
endif()

# Triangulation and calibration against OpenCV (libopencv-dev: triangulatePoints, calibrateCamera).
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
add_executable(bench_triangulate bench_triangulate.cpp)
target_link_libraries(bench_triangulate PRIVATE kinema::mocap_triangulate kinema::mocap_calibrate benchmark::benchmark
                                                opencv_core opencv_calib3d)
target_include_directories(bench_triangulate SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
kinema_apply_flags(bench_triangulate)
if(KINEMA_BUILD_TESTS)
  add_test(NAME bench.triangulate_smoke COMMAND bench_triangulate --benchmark_min_time=0.001
                                                --benchmark_filter=BM_Kinema_Linear|BM_OpenCV_Tri)
  set_tests_properties(bench.triangulate_smoke PROPERTIES LABELS bench)
endif()

# Marker detection against OpenCV (threshold + connectedComponentsWithStats, SimpleBlobDetector).
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d)
add_executable(bench_detect bench_detect.cpp)
target_link_libraries(bench_detect PRIVATE kinema::mocap_detect kinema::mocap_studio benchmark::benchmark
                                           opencv_core opencv_imgproc opencv_features2d)
target_include_directories(bench_detect SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
kinema_apply_flags(bench_detect)
if(KINEMA_BUILD_TESTS)
  add_test(NAME bench.detect_smoke COMMAND bench_detect --benchmark_min_time=0.001)
  set_tests_properties(bench.detect_smoke PROPERTIES LABELS bench)
endif()

# The virtual studio and the reconstruction, frames per second.
add_executable(bench_studio bench_studio.cpp)
target_link_libraries(bench_studio PRIVATE kinema::mocap_studio kinema::mocap_triangulate kinema::io benchmark::benchmark)
target_link_libraries(bench_studio PRIVATE kinema_test_paths)
kinema_apply_flags(bench_studio)
if(KINEMA_BUILD_TESTS)
  add_test(NAME bench.studio_smoke COMMAND bench_studio --benchmark_min_time=0.001)
  set_tests_properties(bench.studio_smoke PROPERTIES LABELS bench)
endif()

# OpenSim models: FK with markers, analytic marker Jacobians against central differences.
add_executable(bench_osim bench_osim.cpp)
target_link_libraries(bench_osim PRIVATE kinema::skeleton kinema::io benchmark::benchmark)
target_link_libraries(bench_osim PRIVATE kinema_test_paths)
kinema_apply_flags(bench_osim)

# Marker IK per frame on OpenSim's walk, warm-started, beside Ceres on the same residuals.
find_package(Ceres 2.1 REQUIRED)
add_executable(bench_fit_ik bench_fit_ik.cpp)
target_link_libraries(bench_fit_ik PRIVATE kinema::fit kinema::io benchmark::benchmark Ceres::ceres)
target_link_libraries(bench_fit_ik PRIVATE kinema_test_paths)
kinema_apply_flags(bench_fit_ik)
if(KINEMA_BUILD_TESTS)
  add_test(NAME bench.osim_smoke COMMAND bench_osim --benchmark_min_time=0.001)
  set_tests_properties(bench.osim_smoke PROPERTIES LABELS bench)
endif()

# Subject scaling (OpenSim's ModelScaler) and the .osim writer, next to parsing the same model.
add_executable(bench_fit_scale bench_fit_scale.cpp)
target_link_libraries(bench_fit_scale PRIVATE kinema::fit kinema::io benchmark::benchmark)
target_link_libraries(bench_fit_scale PRIVATE kinema_test_paths)
kinema_apply_flags(bench_fit_scale)
if(KINEMA_BUILD_TESTS)
  add_test(NAME bench.fit_scale_smoke COMMAND bench_fit_scale --benchmark_min_time=0.001)
  set_tests_properties(bench.fit_scale_smoke PROPERTIES LABELS bench)
endif()
if(KINEMA_BUILD_TESTS)
  add_test(NAME bench.fit_ik_smoke COMMAND bench_fit_ik --benchmark_min_time=0.001)
  set_tests_properties(bench.fit_ik_smoke PROPERTIES LABELS bench)
endif()
