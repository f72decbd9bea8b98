add_library(divelab_simulate
  board.cc
)
target_link_libraries(divelab_simulate PUBLIC divelab_kinematics divelab_core)
