add_library(divelab_synth camera.cc landmark_dive.cc scene.cc)
target_link_libraries(divelab_synth PUBLIC divelab_capture divelab_kinematics divelab_core)
