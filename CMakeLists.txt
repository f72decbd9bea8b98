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

# -Wmissing-field-initializers fires on C++20 designated initializers of structs
# whose members all have defaults (ErrorContext{.key = ...}); that is the idiom we want.
add_compile_options(-Wall -Wextra -Werror -Wno-missing-field-initializers)
if(DIVELAB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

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
add_subdirectory(app)

if(DIVELAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(DIVELAB_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
