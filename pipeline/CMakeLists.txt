add_library(divelab_pipeline
  analyze.cc
  athlete_store.cc
  batch.cc
  gravity_scale.cc
  options.cc
  practice.cc
  stage.cc
  stage_folder.cc
  stages.cc
)
target_link_libraries(divelab_pipeline PUBLIC divelab_advise divelab_simulate divelab_kinematics
                      divelab_digitize divelab_capture divelab_core nlohmann_json::nlohmann_json)
