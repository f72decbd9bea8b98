add_library(divelab_advise
  answers.cc
  consultation.cc
  knowledge_base.cc
  lint.cc
  observations.cc
  observations_board.cc
  observations_entry.cc
  observations_flight.cc
  observations_history.cc
  observations_hurdle.cc
  observations_takeoff.cc
  options.cc
  render.cc
  terminal.cc
)
target_link_libraries(divelab_advise PUBLIC divelab_kinematics divelab_core nlohmann_json::nlohmann_json)
