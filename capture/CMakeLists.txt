find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc videoio calib3d)
find_package(apriltag REQUIRED)
find_package(Threads REQUIRED)
add_library(divelab_capture
  apriltag.cc
  board_tag_follower.cc
  calibration.cc
  frame_prefetcher.cc
  live_recording.cc
  video_source.cc
)
target_link_libraries(divelab_capture PUBLIC divelab_core ${OpenCV_LIBS} apriltag::apriltag apriltag::apriltag-utils
                      nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(divelab_capture SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
