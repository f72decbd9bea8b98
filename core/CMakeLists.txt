add_library(divelab_core
  atomic_file.cc
  body.cc
  config.cc
  csv.cc
  data_path.cc
  error.cc
  file_lock.cc
  hash.cc
  input_file.cc
  dive_code.cc
  dive_summary.cc
  run_yaml.cc
  subprocess.cc
  landmark_track.cc
)
target_compile_definitions(divelab_core PRIVATE DIVELAB_SOURCE_DATA_ROOT="${DIVELAB_SOURCE_DATA_ROOT}")
target_link_libraries(divelab_core PUBLIC yaml-cpp fmt::fmt Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE OpenSSL::Crypto)
