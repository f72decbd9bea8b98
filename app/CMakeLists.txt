add_executable(divelab main.cc batch.cc progress.cc)
target_link_libraries(divelab PRIVATE divelab_report divelab_pipeline divelab_advise divelab_digitize divelab_capture divelab_synth divelab_simulate divelab_kinematics divelab_core CLI11::CLI11
                      spdlog::spdlog)
