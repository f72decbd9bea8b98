add_executable(smoothing_bench smoothing_bench.cc)
target_link_libraries(smoothing_bench PRIVATE divelab_kinematics benchmark::benchmark)
add_executable(simulate_bench simulate_bench.cc)
target_link_libraries(simulate_bench PRIVATE divelab_synth divelab_simulate divelab_kinematics
                      benchmark::benchmark)
add_executable(capture_bench capture_bench.cc)
target_link_libraries(capture_bench PRIVATE divelab_synth divelab_capture benchmark::benchmark)
