cmake_minimum_required(VERSION 3.25)
project(divelab VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(DIVELAB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DIVELAB_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DIVELAB_BUILD_BENCH "Build the Google Benchmark programs" ON)
# libFuzzer harnesses of the parsers (fuzz/); needs clang. Instruments every
# library for coverage, so it is meant for a sanitizer build of its own.
option(DIVELAB_FUZZ "Build the libFuzzer harnesses (clang)" OFF)

# -Wmissing-field-initializers fires on C++20 designated initializers of structs
# whose members all have defaults (ErrorContext{.key = ...}); that is the idiom we want.
# -Werror in development and CI (scripts/test turns it on); off by default so a
# user's newer compiler with new warnings still builds every build type.
option(DIVELAB_WERROR "Treat warnings as errors" OFF)
add_compile_options(-Wall -Wextra -Wno-missing-field-initializers)
if(DIVELAB_WERROR)
  add_compile_options(-Werror)
  # GCC 12 at -O3 (Release) reports libstdc++'s own string copies, inlined,
  # as overflowing (GCC bugs 105329 and 105651); there these stay warnings.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options($<$<CONFIG:Release>:-Wno-error=stringop-overflow>
                        $<$<CONFIG:Release>:-Wno-error=array-bounds>
                        $<$<CONFIG:Release>:-Wno-error=stringop-overread>
                        $<$<CONFIG:Release>:-Wno-error=restrict>)
  endif()
endif()
if(DIVELAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# ThreadSanitizer: a variant of its own (it cannot share a build with
# AddressSanitizer) that builds only the tests of code run on several threads
# (tests/CMakeLists.txt) and the libraries they need.
option(DIVELAB_TSAN "Build the threaded code and its tests with ThreadSanitizer" OFF)
if(DIVELAB_TSAN)
  if(DIVELAB_SANITIZE)
    message(FATAL_ERROR "DIVELAB_TSAN and DIVELAB_SANITIZE cannot be combined: use two builds")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

if(DIVELAB_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DIVELAB_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Unity build: the files of a library are compiled in batches of eight, so
# the heavy third-party templates (Eigen, fmt, nlohmann-json, OpenCV) are
# instantiated once per batch, not once per file: a clean build takes about
# 60 % of the time (CI builds three variants from scratch on two cores).
# A file whose private types cannot share a batch is marked
# SKIP_UNITY_BUILD_INCLUSION in its library. -DDIVELAB_UNITY=OFF compiles
# each file alone (faster to rebuild one file while editing it).
option(DIVELAB_UNITY "Compile each library's files in batches (unity build)" ON)
set(CMAKE_UNITY_BUILD ${DIVELAB_UNITY})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)

# All dependencies are Debian 12 packages installed by scripts/setup.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)

# Data tables (anthropometrics, ...) are read from the source tree at run time;
# the location is compiled in and can be overridden with DIVELAB_DATA_DIR.
set(DIVELAB_SOURCE_DATA_ROOT "${CMAKE_SOURCE_DIR}")

include_directories(${CMAKE_SOURCE_DIR})

add_subdirectory(core)
add_subdirectory(capture)
add_subdirectory(digitize)
add_subdirectory(kinematics)
add_subdirectory(simulate)
add_subdirectory(synth)
add_subdirectory(advise)
add_subdirectory(pipeline)
add_subdirectory(report)
add_subdirectory(app)
if(DIVELAB_FUZZ)
  add_subdirectory(fuzz)
endif()

if(DIVELAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(DIVELAB_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Precompiled third-party headers: OpenCV, Eigen, nlohmann-json, yaml-cpp and
# fmt take about 7 s to parse in every file that includes them, most of a
# clean build's time (CI builds twice from scratch on two cores).
# With the unity build they still pay (GCC: a clean build 7 m 43 s with
# them, 8 m 32 s without, on two cores); scripts/test turns them off for the
# clang builds, measured without them.
option(DIVELAB_PCH "Precompile the heavy third-party headers" ON)
if(DIVELAB_PCH)
  set(divelab_pch_base <algorithm> <filesystem> <functional> <map> <memory> <optional> <string>
                       <vector> <Eigen/Dense> <fmt/format.h> <nlohmann/json.hpp> <yaml-cpp/yaml.h>)
  set(divelab_pch_opencv ${divelab_pch_base} <opencv2/core.hpp> <opencv2/imgproc.hpp>)
  foreach(t divelab_core divelab_kinematics divelab_simulate divelab_advise)
    target_precompile_headers(${t} PRIVATE ${divelab_pch_base})
  endforeach()
  foreach(t divelab_capture divelab_digitize divelab_synth divelab_pipeline divelab_report divelab)
    target_precompile_headers(${t} PRIVATE ${divelab_pch_opencv})
  endforeach()
  if(DIVELAB_BUILD_TESTS AND NOT DIVELAB_TSAN)
    target_precompile_headers(divelab_tests PRIVATE ${divelab_pch_opencv} <gtest/gtest.h>)
    # GCC 12 reports libstdc++'s own string copies (-Warray-bounds,
    # -Wstringop-overflow) in two test files once the headers come from the
    # PCH (a known false positive of GCC 12 at -O2); the product's libraries
    # keep both warnings.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(divelab_tests PRIVATE -Wno-array-bounds -Wno-stringop-overflow)
    endif()
  endif()
endif()
