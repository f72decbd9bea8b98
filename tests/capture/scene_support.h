// Rendering small synthetic scenes for the capture tests.
#pragma once

#include <filesystem>
#include <string>

#include "capture/calibration.h"
#include "core/config.h"
#include "synth/camera.h"
#include "synth/landmark_dive.h"
#include "synth/scene.h"

namespace divelab::testing_support {

/// A short rendered dive (25 fps, 960x540, large tags) in `dir`.
struct RenderedScene {
  synth::LandmarkDiveOptions motion;
  synth::SceneOptions scene;
  synth::LandmarkDive dive;
  synth::SceneTruth truth;
  std::filesystem::path video;
};

inline const char* kSmallScene = R"(
motion: {flight_s: 0.7, flight_position: tuck, entry: head, kickout_s: 0.45,
         takeoff_angular_momentum_kg_m2_per_s: 25}
camera: {sample_rate_hz: 25}
scene:
  width: 960
  height: 540
  focal_px: 1100
  distance_m: 10
  aim_x_m: 0.0
  aim_y_m: 1.0
  tags:
    pole_x_m: 1.8
    ids: [0, 1, 2, 3]
    heights_m: [-0.5, 0.2, 0.9, 1.6]
    size_m: 0.3
    extra: [[5, 0.3, -3.4, 0.6]]
    board_tag_size_m: 0.2
)";

inline RenderedScene Render(const std::filesystem::path& dir, const std::string& yaml = kSmallScene,
                            const std::string& extra = "") {
  auto config = Config::FromString(yaml + extra, "scene.yaml");
  RenderedScene r;
  ReadOptions(*config, [&](const ConfigSection& root) {
    r.motion = synth::ReadLandmarkDiveOptions(root);
    r.scene = synth::ReadSceneOptions(root);
    return 0;
  });
  r.dive = synth::MakeLandmarkDive(r.motion);
  std::filesystem::create_directories(dir);
  r.video = dir / (r.scene.codec == "h264" ? "video.mp4" : "video.avi");
  r.truth = synth::RenderScene(r.scene, r.dive, r.motion, r.video);
  return r;
}

/// The calibration options matching a scene's tags.
inline capture::CalibrationOptions CalibrationFor(const RenderedScene& s,
                                                  bool with_intrinsics = true) {
  capture::CalibrationOptions o;
  for (const auto& t : s.scene.tags) o.tags.push_back({t.id, t.size_m, {t.x_m, t.y_m}, 0.0});
  if (s.scene.board_tag) {
    o.board_tags.push_back({s.scene.board_tag_id,
                            s.scene.board_tag_size_m,
                            {-s.scene.board_tag_x_m, s.scene.board_tag_drop_m}});
  }
  if (with_intrinsics) o.intrinsics = synth::CameraModel(s.scene.camera).Lens();
  return o;
}

}  // namespace divelab::testing_support
