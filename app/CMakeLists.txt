# The `divelab` command line: main.cc is the table of subcommands, each in its
# own <name>_command.cc (batch.cc for `divelab batch`). The session server
# is a library of its own so that its tests can run it in their process.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_library(divelab_server session_server.cc)
target_link_libraries(divelab_server PUBLIC divelab_report divelab_core
                      PRIVATE PkgConfig::HTTPLIB OpenSSL::Crypto fmt::fmt)
add_executable(divelab main.cc
  analysis_flags.cc
  analyze_command.cc
  advise_command.cc
  batch.cc
  board_command.cc
  calibrate_command.cc
  cli_support.cc
  digitize_command.cc
  experiment_command.cc
  import_command.cc
  kb_command.cc
  kinematics_command.cc
  optimize_command.cc
  practice_command.cc
  practice_live.cc
  practice_support.cc
  progress.cc
  report_command.cc
  serve_command.cc
  simulate_command.cc
  synth_command.cc
)
target_link_libraries(divelab PRIVATE divelab_server divelab_report divelab_pipeline divelab_advise divelab_digitize divelab_capture divelab_synth divelab_simulate divelab_kinematics divelab_core CLI11::CLI11
                      spdlog::spdlog)
