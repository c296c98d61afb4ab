# One fuzz target per reader of untrusted input. With KINEMA_BUILD_FUZZERS (clang; the asan-ubsan
# preset) they link libFuzzer, against the same coverage-instrumented libraries as the tests;
# otherwise they link a small driver that replays the files given on the command line. Either way
# ctest replays the seed corpus (tests/data/fuzz/<target>/) once; scripts/fuzz.sh then fuzzes.
set(targets fuzz_c3d fuzz_rotation_line fuzz_clip_json fuzz_path_json fuzz_mesh_obj fuzz_mesh_ply fuzz_bvh fuzz_urdf fuzz_trc
    fuzz_rig_json fuzz_rig_toml fuzz_rig_yaml fuzz_observations fuzz_deeplabcut fuzz_calibration_input fuzz_image fuzz_take fuzz_take_files fuzz_marker_set fuzz_roles)
list(APPEND targets fuzz_osim fuzz_sto fuzz_osim_setup)
foreach(target IN LISTS targets)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE kinema::cli kinema::io)
  kinema_apply_flags(${target})
  if(KINEMA_BUILD_FUZZERS)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    # libFuzzer runs each file named on its command line once (-runs=0: no mutation).
    file(GLOB_RECURSE seeds CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/data/fuzz/${target}/*)
    set(replay_command ${target} -runs=0 ${seeds})
  else()
    target_sources(${target} PRIVATE replay_main.cpp)
    set(replay_command ${target} ${PROJECT_SOURCE_DIR}/tests/data/fuzz/${target})
  endif()
  if(KINEMA_BUILD_TESTS)
    add_test(NAME fuzz.${target}.replay COMMAND ${replay_command})
    set_tests_properties(fuzz.${target}.replay PROPERTIES LABELS fuzz)
  endif()
endforeach()
