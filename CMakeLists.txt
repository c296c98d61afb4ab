cmake_minimum_required(VERSION 3.25)
project(kinema VERSION 0.1.0 DESCRIPTION "Computer animation and optical motion capture toolkit"
        LANGUAGES CXX)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(KINEMA_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(KINEMA_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(KINEMA_BUILD_EXAMPLES "Build the examples (each also runs as a test)" ${PROJECT_IS_TOP_LEVEL})
option(KINEMA_BUILD_FUZZERS "Build the fuzz targets with libFuzzer (needs clang)" OFF)
option(KINEMA_WERROR "Treat warnings as errors (CI and scripts/test.sh only)" OFF)
option(KINEMA_NATIVE "Compile for the build machine's CPU (-march=native) instead of x86-64-v2" OFF)
set(KINEMA_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. 'address,undefined'")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(KINEMA_CCACHE ccache)
if(KINEMA_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${KINEMA_CCACHE}")
endif()

include(GNUInstallDirs)
include(KinemaModule)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)

add_subdirectory(src)
add_subdirectory(apps/kinema)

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
