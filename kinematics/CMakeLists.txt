add_library(divelab_kinematics
  angles.cc
  estimation.cc
  flight.cc
  kinematics.cc
  landmark_quality.cc
  options.cc
  outputs.cc
  rotation.cc
  phases.cc
  segment_model.cc
  smoothing.cc
)
target_link_libraries(divelab_kinematics PUBLIC divelab_core nlohmann_json::nlohmann_json)
