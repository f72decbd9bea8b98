add_library(divelab_kinematics
  angles.cc
  body_model_fit.cc
  estimation.cc
  flight.cc
  kinematics.cc
  landmark_quality.cc
  options.cc
  outputs.cc
  rotation.cc
  phases.cc
  recognition.cc
  segment_model.cc
  smoothing.cc
)
find_package(Ceres REQUIRED)
target_link_libraries(divelab_kinematics PUBLIC divelab_core nlohmann_json::nlohmann_json
  PRIVATE Ceres::ceres)
