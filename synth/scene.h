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
#include <nlohmann/json.hpp>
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
  /// A dry-land jump (dive.surface: floor): a gym floor at y = 0 instead of
  /// the board and the water; the people walk on the floor.
  bool floor = false;
  /// The camera turning and zooming while it films (scene.camera_path): a
  /// pan about its vertical axis at this rate (deg/s, + to the right) and
  /// the focal length growing by this fraction a second (+ zooms in), from
  /// the first frame. A camera that turns about its centre: each frame is
  /// the still camera's picture through a homography (no parallax).
  double pan_deg_per_s = 0, zoom_per_s = 0;
  bool MovesTheCamera() const { return pan_deg_per_s != 0 || zoom_per_s != 0; }
  void Check() const;
};

/// Reads section `scene` (and dive.surface).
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
  /// With scene.camera_path, per frame: the first frame's (undistorted)
  /// pixels -> this frame's.
  std::vector<cv::Matx33d> camera_motion;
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

/// A practice filmed by one camera: dives with idle time between them, and
/// what a scan must not take for a dive (config section `practice` of a
/// synth config; `divelab synth` renders it into recording.mp4).
struct PracticeScript {
  double duration_s = 180;
  double rate_hz = 60;
  /// A dive: its motion (read from its own synth config, sampled at rate_hz)
  /// and when its first sample, the hurdle's start or the standing press's,
  /// is on the recording's clock. The diver appears there, as in every
  /// rendered dive, and after the entry sinks out of sight under the water.
  struct Dive {
    std::string name;
    LandmarkDiveOptions motion;
    double start_s = 0;
  };
  /// Someone who walks out to the tip, stands, and walks back off the board.
  struct Balk {
    double start_s = 0, stand_s = 3;
  };
  /// Someone who climbs out of the water onto the deck at x_m (beside the
  /// board's tip, along the plane) and walks away along it.
  struct ClimbOut {
    double start_s = 0, x_m = 3.4;
  };
  /// Someone walking along the deck behind the board.
  struct Walk {
    double start_s = 0, from_x_m = 4.8, speed_m_per_s = -1.3;
  };
  /// A dry-land practice (dive.surface: floor): jumps from the floor, each
  /// jumper walking onto the mark from the left and on off to the right
  /// after landing; a balk walks onto the first jump's mark, stands and walks
  /// on; no climbs out of the water.
  bool floor = false;
  std::vector<Dive> dives;
  std::vector<Balk> balks;
  std::vector<ClimbOut> climb_outs;
  std::vector<Walk> walks;
  /// Throws divelab::ConfigError naming the key (events overlapping, or
  /// outside the recording).
  void Check() const;
};

/// Reads section `practice`; each dive's `config` is a synth config file
/// (its motion, athlete and board; relative to `config_dir`).
PracticeScript ReadPracticeScript(const ConfigSection& root,
                                  const std::filesystem::path& config_dir);

/// Renders the practice into `video_path` (streaming, one frame at a time)
/// and returns its truth: per dive the recording's times of its start,
/// touchdown (or press start), take-off and entry, and its numbers; the
/// times of the balks, climbs and walks.
nlohmann::ordered_json RenderPractice(const SceneOptions& options, const PracticeScript& script,
                                      const std::filesystem::path& video_path);

/// Writes truth.json (RenderPractice's), calibration.yaml and run.yaml.
void WritePracticeTruth(const std::filesystem::path& dir, const SceneOptions& scene,
                        const nlohmann::ordered_json& truth,
                        const std::string& effective_config_yaml);

}  // namespace divelab::synth
