# One fuzz target per reader of untrusted input. With KINEMA_BUILD_FUZZERS (clang) they link
# libFuzzer; otherwise they link a small driver that replays the files given on the command line,
# and ctest replays the seed corpus (tests/data/fuzz/<target>/) under every build, sanitizers included.
set(targets fuzz_rotation_line fuzz_clip_json fuzz_path_json fuzz_mesh_obj fuzz_mesh_ply fuzz_bvh fuzz_urdf fuzz_trc
    fuzz_rig_json fuzz_rig_toml fuzz_rig_yaml fuzz_observations fuzz_calibration_input fuzz_image fuzz_take fuzz_take_files fuzz_marker_set)
foreach(target IN LISTS targets)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE kinema::cli kinema::io)
  kinema_apply_flags(${target})
  if(KINEMA_BUILD_FUZZERS)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(${target} PRIVATE replay_main.cpp)
    if(KINEMA_BUILD_TESTS)
      add_test(NAME fuzz.${target}.replay
               COMMAND ${target} ${PROJECT_SOURCE_DIR}/tests/data/fuzz/${target})
      set_tests_properties(fuzz.${target}.replay PROPERTIES LABELS fuzz)
    endif()
  endif()
endforeach()
