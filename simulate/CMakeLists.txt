add_library(divelab_simulate
  board.cc
  cvode.cc
  diver_board.cc
  optimise.cc
  options.cc
  experiment.cc
  outputs.cc
  performance.cc
)
target_link_libraries(divelab_simulate PUBLIC divelab_kinematics divelab_core)
find_package(SUNDIALS REQUIRED)
target_link_libraries(divelab_simulate PUBLIC SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
                      SUNDIALS::sunnonlinsolfixedpoint_shared)
find_package(Threads REQUIRED)
target_link_libraries(divelab_simulate PUBLIC Threads::Threads)
# The simulator's private state holds types of the file's anonymous
# namespace; GCC refuses that in a file included into a unity batch.
set_source_files_properties(diver_board.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
