# Tests against external oracles: established tools (scipy, DART, OpenCV's Python, Blender 3.4,
# the Khronos glTF validator, python3-jsonschema) write reference data or check kinema's output.
# Included by tests/CMakeLists.txt in builds without sanitizers only: a sanitizer build does not
# change what these tools compute, and the kinema code they exercise runs under the sanitizers in the
# unit tests (docs/testing.md).

# The scipy oracle: tests/oracle/scipy_euler.py writes reference data that math.ScipyOracle.* reads.
if(KINEMA_SYSTEM_PYTHON)
  add_test(NAME oracle.scipy_euler_generate
           COMMAND ${KINEMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/oracle/scipy_euler.py
                   ${PROJECT_BINARY_DIR}/oracle)
  set_tests_properties(oracle.scipy_euler_generate PROPERTIES FIXTURES_SETUP scipy_euler
                       SKIP_RETURN_CODE 77)
endif()
# The DART oracle: tests/oracle/dart_fk.py (python3-dartpy) writes URDF link transforms at full
# precision that io.dart_oracle holds kinema's forward kinematics to (1e-12).
if(KINEMA_SYSTEM_PYTHON)
  add_test(NAME oracle.dart_fk_generate
           COMMAND ${KINEMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/oracle/dart_fk.py
                   ${PROJECT_SOURCE_DIR}/../shared/data ${PROJECT_BINARY_DIR}/oracle)
  set_tests_properties(oracle.dart_fk_generate PROPERTIES FIXTURES_SETUP dart_fk SKIP_RETURN_CODE 77 LABELS io)
endif()
# The clip schema oracle: python3-jsonschema checks docs/clip.schema.json against the corpus the
# reader is tested on, and against a clip kinema wrote.
add_test(NAME io.write_clip_sample COMMAND kinema_io_tests --gtest_filter=ClipSchema.WritesASampleForTheSchemaOracle)
set_tests_properties(io.write_clip_sample PROPERTIES FIXTURES_SETUP written_clip LABELS io)
if(KINEMA_SYSTEM_PYTHON)
  add_test(NAME oracle.clip_schema
           COMMAND ${KINEMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/oracle/clip_schema.py ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/oracle)
  set_tests_properties(oracle.clip_schema PROPERTIES FIXTURES_REQUIRED written_clip SKIP_RETURN_CODE 77 LABELS io)
endif()
# The take directory's schema oracle: docs/{take,rig,observations,lframe,joints,visibility,report}
# .schema.json, checked by python3-jsonschema against a take (with images) and a reconstruction of it
# that kinema wrote.
add_test(NAME cli.write_take_sample
         COMMAND kinema mocap simulate --motion ${PROJECT_SOURCE_DIR}/examples/motions/cmu_walk.bvh
                 --frames 100:102 --images --wand-frames 100 --lframe-frames 5
                 -o ${PROJECT_BINARY_DIR}/oracle/take_sample)
set_tests_properties(cli.write_take_sample PROPERTIES FIXTURES_SETUP take_sample LABELS cli)
add_test(NAME cli.write_reconstruction_sample
         COMMAND kinema mocap reconstruct ${PROJECT_BINARY_DIR}/oracle/take_sample
                 -o ${PROJECT_BINARY_DIR}/oracle/take_sample_out)
set_tests_properties(cli.write_reconstruction_sample PROPERTIES FIXTURES_REQUIRED take_sample
                     FIXTURES_SETUP reconstruction_sample LABELS cli)
if(KINEMA_SYSTEM_PYTHON)
  add_test(NAME oracle.take_schema
           COMMAND ${KINEMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/oracle/take_schema.py ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/oracle/take_sample ${PROJECT_BINARY_DIR}/oracle/take_sample_out)
  set_tests_properties(oracle.take_schema PROPERTIES FIXTURES_REQUIRED "take_sample;reconstruction_sample"
                       SKIP_RETURN_CODE 77 LABELS io)
endif()
add_library(kinema_oracle_main STATIC support/oracle_main.cpp)
target_link_libraries(kinema_oracle_main PUBLIC kinema_test_support GTest::gtest)
kinema_apply_flags(kinema_oracle_main)
add_executable(kinema_io_dart_tests io/dart_oracle_test.cpp)
target_link_libraries(kinema_io_dart_tests PRIVATE kinema::io nlohmann_json::nlohmann_json kinema_oracle_main)
kinema_apply_flags(kinema_io_dart_tests)
add_test(NAME io.dart_oracle COMMAND kinema_io_dart_tests ${PROJECT_BINARY_DIR}/oracle)
set_tests_properties(io.dart_oracle PROPERTIES FIXTURES_REQUIRED dart_fk LABELS io)
# The urdfdom oracle: tests/oracle/urdfdom_tree.py runs Debian's check_urdf (liburdfdom-tools) and
# tests/oracle/urdfdom_model.cpp (built against liburdfdom-dev where it is installed) over every
# URDF of ../shared/data and tests/data/urdf; io.urdfdom_oracle holds kinema's trees to theirs.
find_package(urdfdom CONFIG QUIET)
set(KINEMA_URDFDOM_MODEL "")
if(TARGET urdfdom::urdfdom_model)
  add_executable(kinema_urdfdom_model oracle/urdfdom_model.cpp)
  target_link_libraries(kinema_urdfdom_model PRIVATE urdfdom::urdfdom_model nlohmann_json::nlohmann_json)
  set(KINEMA_URDFDOM_MODEL $<TARGET_FILE:kinema_urdfdom_model>)
endif()
if(KINEMA_SYSTEM_PYTHON)
  add_test(NAME oracle.urdfdom_tree_generate
           COMMAND ${KINEMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/oracle/urdfdom_tree.py ${PROJECT_SOURCE_DIR}
                   ${PROJECT_SOURCE_DIR}/../shared/data ${PROJECT_BINARY_DIR}/oracle "${KINEMA_URDFDOM_MODEL}")
  set_tests_properties(oracle.urdfdom_tree_generate PROPERTIES FIXTURES_SETUP urdfdom_tree SKIP_RETURN_CODE 77
                       LABELS io)
endif()
add_executable(kinema_io_urdfdom_tests io/urdfdom_oracle_test.cpp)
target_link_libraries(kinema_io_urdfdom_tests PRIVATE kinema::io nlohmann_json::nlohmann_json kinema_oracle_main)
kinema_apply_flags(kinema_io_urdfdom_tests)
add_test(NAME io.urdfdom_oracle COMMAND kinema_io_urdfdom_tests ${PROJECT_BINARY_DIR}/oracle)
set_tests_properties(io.urdfdom_oracle PROPERTIES FIXTURES_REQUIRED urdfdom_tree LABELS io)
add_executable(kinema_math_scipy_tests math/scipy_oracle_test.cpp)
target_link_libraries(kinema_math_scipy_tests PRIVATE kinema::math kinema_oracle_main)
kinema_apply_flags(kinema_math_scipy_tests)
add_test(NAME math.scipy_oracle COMMAND kinema_math_scipy_tests ${PROJECT_BINARY_DIR}/oracle)
set_tests_properties(math.scipy_oracle PROPERTIES FIXTURES_REQUIRED scipy_euler LABELS math)

# The Blender oracle: tests/oracle/blender_easing.py, run inside Debian's Blender 3.4, writes the
# reference that curve.blender_oracle reads.
find_package(nlohmann_json REQUIRED)
find_package(TinyGLTF REQUIRED)
find_program(KINEMA_BLENDER NAMES blender)
if(KINEMA_BLENDER)
  add_test(NAME oracle.blender_easing_generate
           COMMAND ${KINEMA_BLENDER} -b --factory-startup --python-exit-code 1
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/oracle/blender_easing.py -- ${PROJECT_BINARY_DIR}/oracle)
  set_tests_properties(oracle.blender_easing_generate PROPERTIES FIXTURES_SETUP blender_easing TIMEOUT 300)
  add_test(NAME oracle.blender_fcurve_generate
           COMMAND ${KINEMA_BLENDER} -b --factory-startup --python-exit-code 1
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/oracle/blender_fcurve.py -- ${PROJECT_BINARY_DIR}/oracle)
  set_tests_properties(oracle.blender_fcurve_generate PROPERTIES FIXTURES_SETUP blender_fcurve TIMEOUT 300)
endif()
add_executable(kinema_curve_blender_tests curve/blender_easing_test.cpp curve/blender_fcurve_test.cpp)
target_link_libraries(kinema_curve_blender_tests PRIVATE kinema::curve nlohmann_json::nlohmann_json
                                                        kinema_oracle_main)
kinema_apply_flags(kinema_curve_blender_tests)
add_test(NAME curve.blender_oracle COMMAND kinema_curve_blender_tests ${PROJECT_BINARY_DIR}/oracle)
set_tests_properties(curve.blender_oracle PROPERTIES FIXTURES_REQUIRED "blender_easing;blender_fcurve"
                     LABELS curve)

# glTF oracles: io.write_gltf_samples writes exports; the Khronos validator (npm, scripts/install-npm.sh)
# must report 0 errors and 0 warnings, and Blender's glTF importer must reproduce kinema's joints.
add_test(NAME io.write_gltf_samples COMMAND kinema_io_tests --gtest_filter=GltfOracle.WritesSamples)
set_tests_properties(io.write_gltf_samples PROPERTIES FIXTURES_SETUP gltf_samples LABELS io)
find_program(KINEMA_NODE NAMES node nodejs)
if(KINEMA_NODE)
  add_test(NAME oracle.gltf_validator
           COMMAND ${KINEMA_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/oracle/gltf_validate.mjs ${PROJECT_SOURCE_DIR}/.cache/npm/node_modules
                   ${PROJECT_BINARY_DIR}/oracle/gltf/walk.gltf ${PROJECT_BINARY_DIR}/oracle/gltf/walk_step.glb
                   ${PROJECT_BINARY_DIR}/oracle/gltf/walk_cubic_zup.glb ${PROJECT_BINARY_DIR}/oracle/gltf/walk_flyby_zup.gltf)
  set_tests_properties(oracle.gltf_validator PROPERTIES FIXTURES_REQUIRED gltf_samples SKIP_RETURN_CODE 77 LABELS io)
  # The studio's scene: the filmed figure and the rig's 8 cameras as animated camera nodes.
  add_test(NAME cli.write_studio_scene
           COMMAND kinema mocap simulate --motion ${PROJECT_SOURCE_DIR}/examples/motions/cmu_walk.bvh --frames 1:30
                   --wand-frames 60 --lframe-frames 2 -o ${PROJECT_BINARY_DIR}/oracle/studio_take)
  set_tests_properties(cli.write_studio_scene PROPERTIES FIXTURES_SETUP studio_scene LABELS cli)
  add_test(NAME oracle.gltf_validator_studio
           COMMAND ${KINEMA_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/oracle/gltf_validate.mjs ${PROJECT_SOURCE_DIR}/.cache/npm/node_modules
                   ${PROJECT_BINARY_DIR}/oracle/studio_take/scene.glb)
  set_tests_properties(oracle.gltf_validator_studio PROPERTIES FIXTURES_REQUIRED studio_scene SKIP_RETURN_CODE 77 LABELS io)
endif()
add_test(NAME io.write_bvh_reference COMMAND kinema_io_tests --gtest_filter=BvhOracle.WritesReferenceForBlender)
set_tests_properties(io.write_bvh_reference PROPERTIES FIXTURES_SETUP bvh_reference LABELS io)
if(KINEMA_BLENDER)
  add_test(NAME oracle.blender_bvh_import
           COMMAND ${KINEMA_BLENDER} -b --factory-startup --python-exit-code 1
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/oracle/blender_bvh.py -- ${PROJECT_BINARY_DIR}/oracle)
  set_tests_properties(oracle.blender_bvh_import PROPERTIES FIXTURES_REQUIRED bvh_reference TIMEOUT 300 LABELS io)
  add_test(NAME oracle.blender_gltf_import
           COMMAND ${KINEMA_BLENDER} -b --factory-startup --python-exit-code 1
                   --python ${CMAKE_CURRENT_SOURCE_DIR}/oracle/blender_gltf.py -- ${PROJECT_BINARY_DIR}/oracle/gltf)
  set_tests_properties(oracle.blender_gltf_import PROPERTIES FIXTURES_REQUIRED gltf_samples TIMEOUT 300 LABELS io)
endif()

# The OpenCV oracle: tests/oracle/opencv_capture.py (python3-opencv) writes projections, a planar
# calibration and two-view triangulations that mocap.opencv_oracle compares with kinema's.
if(KINEMA_SYSTEM_PYTHON)
  add_test(NAME oracle.opencv_capture_generate
           COMMAND ${KINEMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/oracle/opencv_capture.py
                   ${PROJECT_BINARY_DIR}/oracle)
  set_tests_properties(oracle.opencv_capture_generate PROPERTIES FIXTURES_SETUP opencv_capture SKIP_RETURN_CODE 77
                       LABELS mocap)
endif()
add_executable(kinema_mocap_opencv_tests mocap/opencv_oracle_test.cpp)
target_link_libraries(kinema_mocap_opencv_tests PRIVATE kinema::mocap_calibrate kinema::mocap_triangulate
                                                       nlohmann_json::nlohmann_json kinema_oracle_main)
kinema_apply_flags(kinema_mocap_opencv_tests)
add_test(NAME mocap.opencv_oracle COMMAND kinema_mocap_opencv_tests ${PROJECT_BINARY_DIR}/oracle)
set_tests_properties(mocap.opencv_oracle PROPERTIES FIXTURES_REQUIRED opencv_capture LABELS mocap)

# The scipy filter oracle: tests/oracle/scipy_filter.py writes filtfilt(butter(...)) over several
# orders, cut-offs, rates and run lengths (padlen edge cases included) and make_smoothing_spline
# fits (given λ and GCV) that mocap_track.scipy_filter_oracle holds kinema's filters to.
if(KINEMA_SYSTEM_PYTHON)
  add_test(NAME oracle.scipy_filter_generate
           COMMAND ${KINEMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/oracle/scipy_filter.py
                   ${PROJECT_BINARY_DIR}/oracle)
  set_tests_properties(oracle.scipy_filter_generate PROPERTIES FIXTURES_SETUP scipy_filter
                       SKIP_RETURN_CODE 77 LABELS mocap_track)
endif()
add_executable(kinema_mocap_track_scipy_tests mocap/track_filter_scipy_test.cpp)
target_link_libraries(kinema_mocap_track_scipy_tests PRIVATE kinema::mocap_track
                                                            nlohmann_json::nlohmann_json kinema_oracle_main)
kinema_apply_flags(kinema_mocap_track_scipy_tests)
add_test(NAME mocap_track.scipy_filter_oracle COMMAND kinema_mocap_track_scipy_tests ${PROJECT_BINARY_DIR}/oracle)
set_tests_properties(mocap_track.scipy_filter_oracle PROPERTIES FIXTURES_REQUIRED scipy_filter
                     LABELS mocap_track)
