# kinema_add_module(NAME <name> [SOURCES ...] [DEPENDS <module|target>...] [PRIVATE_DEPENDS ...])
#
# Adds the library target kinema_<name> with the alias kinema::<name>. DEPENDS names lower kinema
# modules (by short name) or imported targets; the layer rule (a module links only lower layers) is
# documented in docs/architecture.md and checked by tests/architecture.
include_guard(GLOBAL)

set(KINEMA_MODULES "" CACHE INTERNAL "kinema library modules, lowest layer first")

function(kinema_apply_flags target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                             -Wno-sign-conversion)
    if(KINEMA_WERROR)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
    if(KINEMA_NATIVE)
      target_compile_options(${target} PRIVATE -march=native)
    elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
      target_compile_options(${target} PRIVATE -march=x86-64-v2)
    endif()
  endif()
  # Fuzz builds instrument every kinema target for coverage, not only the fuzz targets: otherwise
  # libFuzzer sees no edges inside the readers and mutates blindly.
  if(KINEMA_BUILD_FUZZERS)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
  if(KINEMA_SANITIZE)
    target_compile_options(${target} PUBLIC -fsanitize=${KINEMA_SANITIZE} -fno-omit-frame-pointer
                                            -fno-sanitize-recover=all)
    target_link_options(${target} PUBLIC -fsanitize=${KINEMA_SANITIZE})
    # Under AddressSanitizer Eigen switches to its own aligned allocator, while the Debian
    # libraries built on Eigen (Ceres, KDL) use plain malloc: the same inline Eigen functions
    # instantiated both ways free each other's blocks. ASan's malloc is 16-byte aligned on
    # x86-64 and AArch64, as glibc's is, so tell Eigen so and keep one allocator.
    if(KINEMA_SANITIZE MATCHES "address")
      target_compile_definitions(${target} PUBLIC EIGEN_MALLOC_ALREADY_ALIGNED=1)
    endif()
  endif()
endfunction()

function(kinema_add_module)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  set(target kinema_${ARG_NAME})
  add_library(${target} ${ARG_SOURCES})
  add_library(kinema::${ARG_NAME} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${ARG_NAME} OUTPUT_NAME kinema_${ARG_NAME})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  kinema_apply_flags(${target})
  set(deps "")
  foreach(dep IN LISTS ARG_DEPENDS)
    if(TARGET kinema_${dep})
      list(APPEND deps kinema::${dep})
    else()
      list(APPEND deps ${dep})
    endif()
  endforeach()
  target_link_libraries(${target} PUBLIC ${deps})
  if(ARG_PRIVATE_DEPENDS)
    target_link_libraries(${target} PRIVATE ${ARG_PRIVATE_DEPENDS})
  endif()
  set(KINEMA_MODULES ${KINEMA_MODULES} ${ARG_NAME} CACHE INTERNAL "")
endfunction()
