find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc videoio calib3d features2d)
find_package(apriltag REQUIRED)
find_package(Threads REQUIRED)
find_package(Ceres REQUIRED)
add_library(divelab_capture
  apriltag.cc
  board_line.cc
  board_tag_follower.cc
  camera_registration.cc
  calibration.cc
  frame_prefetcher.cc
  live_recording.cc
  video_source.cc
)
target_link_libraries(divelab_capture PUBLIC divelab_core ${OpenCV_LIBS} apriltag::apriltag apriltag::apriltag-utils
                      nlohmann_json::nlohmann_json Threads::Threads)
target_link_libraries(divelab_capture PRIVATE Ceres::ceres)
target_include_directories(divelab_capture SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
