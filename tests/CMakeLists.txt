include(GoogleTest)
if(DIVELAB_TSAN)
  # The tests that run code on several threads: the optimisation grid's
  # worker pool, the pose backend's frame pairs and the body model's folds
  # and refits side by side, the session server's bounded pool
  # (scripts/test selects them by name; the rest of these files repeat
  # single-threaded code).
  add_executable(divelab_thread_tests digitize/pose_test.cc simulate/optimise_test.cc
                                      kinematics/body_model_fit_test.cc app/session_server_test.cc)
  target_link_libraries(divelab_thread_tests PRIVATE divelab_server divelab_report divelab_digitize divelab_capture divelab_synth
                        divelab_simulate divelab_kinematics divelab_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(divelab_thread_tests PRIVATE DIVELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(divelab_thread_tests DISCOVERY_TIMEOUT 60)
  return()
endif()
add_executable(divelab_tests
  capture/board_line_test.cc
  capture/board_tag_follower_test.cc
  capture/calibration_test.cc
  capture/camera_registration_test.cc
  capture/video_source_test.cc
  core/config_test.cc
  core/dive_summary_test.cc
  digitize/import_test.cc
  digitize/markers_test.cc
  digitize/person_detector_test.cc
  digitize/pose_test.cc
  digitize/silhouette_test.cc
  digitize/somersault_test.cc
  digitize/tflite/tflite_model_test.cc
  digitize/tracking_test.cc
  core/csv_test.cc
  kinematics/smoothing_test.cc
  kinematics/segment_model_test.cc
  kinematics/landmark_track_test.cc
  kinematics/phases_test.cc
  kinematics/floor_jump_test.cc
  kinematics/flight_test.cc
  kinematics/estimation_test.cc
  kinematics/angles_test.cc
  kinematics/recognition_test.cc
  kinematics/clock_test.cc
  kinematics/body_model_fit_test.cc
  kinematics/misread_test.cc
  kinematics/proportions_test.cc
  simulate/board_test.cc
  simulate/diver_board_test.cc
  simulate/optimise_test.cc
  synth/landmark_dive_test.cc
  synth/scene_test.cc
  advise/appendix_j_test.cc
  advise/consultation_test.cc
  advise/coverage_test.cc
  advise/knowledge_base_test.cc
  advise/own_words_test.cc
  advise/observations_test.cc
  report/report_test.cc
  pipeline/athlete_store_test.cc
  pipeline/stage_folder_test.cc
  pipeline/simulation_check_test.cc
  pipeline/gravity_scale_test.cc
  pipeline/practice_test.cc
  e2e/advise_cli_test.cc
  e2e/capture_cli_test.cc
  e2e/digitize_cli_test.cc
  e2e/kinematics_cli_test.cc
  e2e/simulate_cli_test.cc
  e2e/hostile_input_test.cc
  e2e/output_and_mapping_errors_test.cc
  app/session_server_test.cc
)
target_link_libraries(divelab_tests PRIVATE divelab_server divelab_report divelab_pipeline divelab_advise divelab_digitize divelab_capture divelab_synth divelab_simulate divelab_kinematics divelab_core
                      nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(divelab_tests PRIVATE
  DIVELAB_BINARY="$<TARGET_FILE:divelab>"
  DIVELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(divelab_tests divelab)
gtest_discover_tests(divelab_tests DISCOVERY_TIMEOUT 60)

# End-to-end analyses of rendered dives (slow: rendering and the pose model).
# The scenes are rendered once, by a fixture, and shared by every test.
option(DIVELAB_BUILD_E2E "Build the end-to-end analysis tests on rendered dives" ON)
if(DIVELAB_BUILD_E2E)
  set(DIVELAB_TEST_SCENES "${CMAKE_BINARY_DIR}/test-scenes")
  add_test(NAME render_scenes
           COMMAND ${CMAKE_COMMAND} -DDIVELAB=$<TARGET_FILE:divelab> -DSOURCE=${CMAKE_SOURCE_DIR}
                   -DSCENES=${DIVELAB_TEST_SCENES} -P ${CMAKE_CURRENT_SOURCE_DIR}/e2e/render_scenes.cmake)
  set_tests_properties(render_scenes PROPERTIES FIXTURES_SETUP scenes LABELS e2e TIMEOUT 900)
  add_executable(divelab_e2e_tests e2e/analyze_test.cc e2e/markerless_test.cc e2e/practice_test.cc
                 e2e/dry_land_test.cc e2e/silhouette_test.cc)
  target_link_libraries(divelab_e2e_tests PRIVATE divelab_report divelab_pipeline divelab_digitize divelab_kinematics divelab_core
                        nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main)
  target_compile_definitions(divelab_e2e_tests PRIVATE
    DIVELAB_BINARY="$<TARGET_FILE:divelab>"
    DIVELAB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    DIVELAB_TEST_SCENES="${DIVELAB_TEST_SCENES}")
  add_dependencies(divelab_e2e_tests divelab)
  gtest_discover_tests(divelab_e2e_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES FIXTURES_REQUIRED scenes LABELS e2e TIMEOUT 900)
endif()
