add_library(divelab_digitize import.cc markers.cc tracking.cc)
target_link_libraries(divelab_digitize PUBLIC divelab_capture divelab_core Eigen3::Eigen)
