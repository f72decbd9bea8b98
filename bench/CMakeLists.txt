add_executable(smoothing_bench smoothing_bench.cc)
target_link_libraries(smoothing_bench PRIVATE divelab_kinematics benchmark::benchmark)
add_executable(simulate_bench simulate_bench.cc)
target_link_libraries(simulate_bench PRIVATE divelab_synth divelab_simulate divelab_kinematics
                      benchmark::benchmark)
add_executable(capture_bench capture_bench.cc)
target_link_libraries(capture_bench PRIVATE divelab_synth divelab_digitize divelab_capture
                      benchmark::benchmark)
add_executable(pose_bench pose_bench.cc)
target_link_libraries(pose_bench PRIVATE divelab_digitize benchmark::benchmark)
target_compile_definitions(pose_bench PRIVATE DIVELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(analyze_bench analyze_bench.cc)
target_link_libraries(analyze_bench PRIVATE divelab_report divelab_pipeline divelab_synth benchmark::benchmark)
target_compile_definitions(analyze_bench PRIVATE DIVELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           DIVELAB_BINARY="$<TARGET_FILE:divelab>")
add_dependencies(analyze_bench divelab)
add_executable(body_model_bench body_model_bench.cc)
target_link_libraries(body_model_bench PRIVATE divelab_synth divelab_kinematics benchmark::benchmark)
add_executable(kinematics_bench kinematics_bench.cc)
target_link_libraries(kinematics_bench PRIVATE divelab_synth divelab_kinematics benchmark::benchmark)
add_executable(config_bench config_bench.cc)
target_link_libraries(config_bench PRIVATE divelab_core benchmark::benchmark)
target_compile_definitions(config_bench PRIVATE DIVELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# divelab's convolution kernels against XNNPACK's (libxnnpack-dev and
# libpthreadpool-dev, which scripts/setup installs when it can): built when
# they are found; the product does not use them.
find_library(XNNPACK_LIBRARY NAMES XNNPACK)
find_library(PTHREADPOOL_LIBRARY NAMES pthreadpool)
find_path(XNNPACK_INCLUDE_DIR xnnpack.h)
if(XNNPACK_LIBRARY AND PTHREADPOOL_LIBRARY AND XNNPACK_INCLUDE_DIR)
  add_executable(convolution_bench convolution_bench.cc)
  target_include_directories(convolution_bench PRIVATE ${XNNPACK_INCLUDE_DIR})
  target_link_libraries(convolution_bench PRIVATE divelab_digitize benchmark::benchmark
                        ${XNNPACK_LIBRARY} ${PTHREADPOOL_LIBRARY})
else()
  message(STATUS "XNNPACK not found: bench/convolution_bench is not built")
endif()
add_executable(practice_bench practice_bench.cc)
target_link_libraries(practice_bench PRIVATE divelab_pipeline divelab_synth benchmark::benchmark)
target_compile_definitions(practice_bench PRIVATE DIVELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(practice_live_bench practice_live_bench.cc)
target_link_libraries(practice_live_bench PRIVATE benchmark::benchmark fmt::fmt
                      nlohmann_json::nlohmann_json)
target_compile_definitions(practice_live_bench PRIVATE DIVELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           DIVELAB_BINARY="$<TARGET_FILE:divelab>"
                           DIVELAB_TEST_SCENES="${CMAKE_BINARY_DIR}/test-scenes")
add_dependencies(practice_live_bench divelab)
