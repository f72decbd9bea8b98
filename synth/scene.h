// Rendered synthetic scenes: a springboard dive filmed from the side, with
// known ground truth, for the tests and the demo.
//
// The motion comes from MakeLandmarkDive (free fall in the air, the lumped
// board during contact, angular momentum conserved in flight). The scene
// draws the 16 landmarks as a body (limbs of plausible widths, head, suit),
// the board deflecting with the board model, a pool deck, AprilTag targets at
// known plane positions (bit patterns from libapriltag's family), and films
// it through a pinhole camera with pose and lens distortion, sensor noise,
// motion blur and H.264 compression.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/config.h"
#include "synth/camera.h"
#include "synth/landmark_dive.h"

namespace divelab::synth {

/// A calibration tag drawn in the scene.
struct SceneTag {
  int id = 0;
  double size_m = 0.15;  // edge of the black square
  double x_m = 0, y_m = 0;
};

/// Everything about the picture (config section `scene`).
struct SceneOptions {
  CameraOptions camera;
  std::string codec = "h264";    // h264 | mjpg
  double sensor_noise_sd = 2.0;  // grey levels
  double exposure_s = 0.0;       // motion blur: the shutter stays open this long
  int blur_samples = 1;          // sub-frames averaged over the exposure
  double brightness = 1.0;       // < 1: low light
  bool markers = false;          // coloured markers on the landmarks
  bool bystander = false;        // a person walking along the deck behind
  double bystander_from_s = 0;   // s after the start the walker comes into the picture
  bool deck_person = false;      // a second person standing still on the deck
  double deck_person_x_m = 1.2;  // where they stand, along the plane
  bool occluder = false;         // a towel hanging over part of one pole tag
  /// How the diver is drawn: "capsule" (limbs as capsules, a round head) or
  /// "human" (a face, hair, hands, feet, shaped limbs and trunk, a
  /// swimsuit), on the same landmarks.
  std::string figure = "capsule";
  std::string family = "tag36h11";
  std::vector<SceneTag> tags;
  bool board_tag = true;  // a tag on a plate under the board tip
  int board_tag_id = 20;
  double board_tag_size_m = 0.10;
  double board_tag_x_m = -0.20;    // its centre relative to the tip, along the board
  double board_tag_drop_m = 0.12;  // ... and below the board's top surface
  uint64_t seed = 7;
  void Check() const;
};

/// Reads section `scene`.
SceneOptions ReadSceneOptions(const ConfigSection& root);

/// Where a tag's corners are in each frame (recorded pixels), for tests.
struct TagTruth {
  int id;
  std::vector<std::array<cv::Point2d, 4>> corners_px;  // per frame, libapriltag corner order
};

struct SceneTruth {
  std::vector<TagTruth> tags;  // pole tags then the board tag
  double scale_m_per_px = 0;
  cv::Matx33d plane_to_pixel;
  std::vector<cv::Point2d> board_tag_centre_m;  // per frame
};

/// Renders `dive` into `video_path` and fills `dive.track`'s px columns.
/// Streams: one frame in memory at a time.
SceneTruth RenderScene(const SceneOptions& options, LandmarkDive& dive,
                       const LandmarkDiveOptions& motion, const std::filesystem::path& video_path);

/// Writes landmarks.csv (m and px), truth.json, segments.csv (the five model
/// segments and the CG, m and px), calibration.yaml (a calibration section
/// for the drawn tags) and run.yaml; the video is written by RenderScene.
void WriteSceneTruth(const std::filesystem::path& dir, const LandmarkDive& dive,
                     const LandmarkDiveOptions& motion, const SceneOptions& scene,
                     const SceneTruth& truth, const std::string& effective_config_yaml);

}  // namespace divelab::synth
