cmake_minimum_required(VERSION 3.25)
project(kinema VERSION 0.1.0 DESCRIPTION "Computer animation and optical motion capture toolkit"
        LANGUAGES CXX)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(KINEMA_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(KINEMA_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(KINEMA_BUILD_EXAMPLES "Build the examples (each also runs as a test)" ${PROJECT_IS_TOP_LEVEL})
option(KINEMA_BUILD_FUZZERS "Build the fuzz targets with libFuzzer (needs clang)" OFF)
option(KINEMA_PEERS "Build the tests that use a peer library as their oracle (CGAL)" ON)
option(KINEMA_WERROR "Treat warnings as errors (CI and scripts/test.sh only)" OFF)
option(KINEMA_NATIVE "Compile for the build machine's CPU (-march=native) instead of x86-64-v2" OFF)
set(KINEMA_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. 'address,undefined'")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ccache, when installed. Paths inside the source tree are hashed relative to it (base_dir) and the
# build directory is not hashed (hash_dir), so a clone in another folder hits the cache of this one.
find_program(KINEMA_CCACHE ccache)
if(KINEMA_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CMAKE_COMMAND};-E;env;CCACHE_BASEDIR=${PROJECT_SOURCE_DIR};CCACHE_NOHASHDIR=1;${KINEMA_CCACHE}")
endif()

include(GNUInstallDirs)
include(KinemaModule)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)

add_subdirectory(src)
add_subdirectory(apps/kinema)

# The source and build folders, for tests and benchmarks that read the examples: one generated
# object holds them (tests/support/kinema_test/paths.hpp), so every other object is path-free.
if(KINEMA_BUILD_TESTS OR KINEMA_BUILD_BENCHMARKS)
  configure_file(tests/support/paths.cpp.in ${PROJECT_BINARY_DIR}/test_support/paths.cpp @ONLY)
  add_library(kinema_test_paths STATIC ${PROJECT_BINARY_DIR}/test_support/paths.cpp)
  target_include_directories(kinema_test_paths PUBLIC ${PROJECT_SOURCE_DIR}/tests/support)
  kinema_apply_flags(kinema_test_paths)
endif()

if(KINEMA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KINEMA_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(KINEMA_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)

include(KinemaPackage)
