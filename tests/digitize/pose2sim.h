// Shared by the tests of the BlazePose backend on Pose2Sim's real footage:
// the reference keypoints, the landmarks both sets have, and small helpers.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/body.h"
#include "digitize/pose.h"

namespace divelab::digitize::pose2sim {

inline const std::filesystem::path kData =
    std::filesystem::path(DIVELAB_SOURCE_DIR) / "tests/data/pose2sim_balancing";

// reference[frame][keypoint] = pixel position
using Reference = std::map<int, std::map<std::string, cv::Point2d>>;

inline Reference ReadReference(const std::string& camera) {
  std::ifstream in(kData / "reference_keypoints_2d.csv");
  EXPECT_TRUE(in.good());
  std::string line;
  std::getline(in, line);
  Reference ref;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string cam, frame, time, keypoint, x, y, in_image;
    std::getline(s, cam, ','), std::getline(s, frame, ','), std::getline(s, time, ',');
    std::getline(s, keypoint, ','), std::getline(s, x, ','), std::getline(s, y, ','),
        std::getline(s, in_image, ',');
    if (cam != camera || in_image != "1") continue;
    ref[std::stoi(frame)][keypoint] = {std::stod(x), std::stod(y)};
  }
  return ref;
}

inline double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? NAN : v[v.size() / 2];
}

inline PoseOptions FullModel() {
  PoseOptions o;
  o.model = "full";
  // The reference names the body's own sides; these people face the camera
  // as often as they turn away, so neither side is the near one.
  o.near_side = "right";
  return o;
}

// The landmarks both sets have (the reference has no ear or fingertip).
inline const std::map<std::string, Landmark> kShared = {
    {"RShoulder", Landmark::kShoulderR}, {"RElbow", Landmark::kElbowR},
    {"RWrist", Landmark::kWristR},       {"LShoulder", Landmark::kShoulderL},
    {"LElbow", Landmark::kElbowL},       {"LWrist", Landmark::kWristL},
    {"RHip", Landmark::kHipR},           {"RKnee", Landmark::kKneeR},
    {"RAnkle", Landmark::kAnkleR},       {"RBigToe", Landmark::kToeR},
    {"LKnee", Landmark::kKneeL},         {"LAnkle", Landmark::kAnkleL},
    {"LBigToe", Landmark::kToeL}};

inline std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("divelab_pose_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Writes frames through `make` to an MJPG video (lossless enough, deterministic).
inline std::filesystem::path WriteVideo(const std::filesystem::path& path, int frames,
                                        cv::Size size, const std::function<cv::Mat(int)>& make) {
  cv::VideoWriter writer(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, size);
  EXPECT_TRUE(writer.isOpened());
  for (int i = 0; i < frames; ++i) writer.write(make(i));
  return path;
}

}  // namespace divelab::digitize::pose2sim
