include(GoogleTest)
add_executable(divelab_tests
  capture/calibration_test.cc
  capture/video_source_test.cc
  core/config_test.cc
  digitize/import_test.cc
  digitize/markers_test.cc
  digitize/pose_test.cc
  digitize/tflite_model_test.cc
  digitize/tracking_test.cc
  core/csv_test.cc
  kinematics/smoothing_test.cc
  kinematics/segment_model_test.cc
  kinematics/landmark_track_test.cc
  kinematics/phases_test.cc
  kinematics/flight_test.cc
  kinematics/estimation_test.cc
  kinematics/angles_test.cc
  simulate/board_test.cc
  simulate/diver_board_test.cc
  simulate/optimise_test.cc
  synth/landmark_dive_test.cc
  synth/scene_test.cc
  advise/appendix_j_test.cc
  advise/consultation_test.cc
  advise/coverage_test.cc
  advise/knowledge_base_test.cc
  e2e/advise_cli_test.cc
  e2e/capture_cli_test.cc
  e2e/digitize_cli_test.cc
  e2e/kinematics_cli_test.cc
  e2e/simulate_cli_test.cc
)
target_link_libraries(divelab_tests PRIVATE divelab_pipeline divelab_advise divelab_digitize divelab_capture divelab_synth divelab_simulate divelab_kinematics divelab_core
                      nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(divelab_tests PRIVATE
  DIVELAB_BINARY="$<TARGET_FILE:divelab>"
  DIVELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(divelab_tests divelab)
gtest_discover_tests(divelab_tests DISCOVERY_TIMEOUT 60)
