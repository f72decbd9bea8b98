// The rendered scenes: their motion obeys its own physics, the same config
// gives the same scene, and the shipped scenes calibrate.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "../capture/scene_support.h"
#include "capture/calibration.h"
#include "core/config.h"
#include "core/error.h"
#include "synth/landmark_dive.h"
#include "synth/scene.h"

namespace divelab::synth {
namespace {

constexpr double kG = 9.81;

LandmarkDiveOptions FromFile(const std::string& name, double rate_hz = 0) {
  auto config = Config::Load(std::string(DIVELAB_SOURCE_DIR) + "/configs/synth/" + name);
  LandmarkDiveOptions o;
  ReadOptions(*config, [&](const ConfigSection& root) {
    o = ReadLandmarkDiveOptions(root);
    if (root.Has("scene")) ReadSceneOptions(root);
    return 0;
  });
  if (rate_hz > 0) o.sample_rate_hz = rate_hz;
  return o;
}

using Points = std::array<Eigen::Vector2d, kLandmarkCount>;
Points At(const LandmarkDive& d, std::size_t i) {
  Points p;
  for (int l = 0; l < kLandmarkCount; ++l) p[l] = {d.track.x_m[l][i], d.track.y_m[l][i]};
  return p;
}

class SceneMotion : public ::testing::TestWithParam<std::string> {};

TEST_P(SceneMotion, FallsFreelyAndKeepsItsAngularMomentumInFlight) {
  // Sampled at 1 kHz so that finite differences are accurate to ~1e-4.
  const auto o = FromFile(GetParam(), 1000);
  const auto dive = MakeLandmarkDive(o);
  const auto model = TrueSegmentModel(o);
  const double dt = 1.0 / o.sample_rate_hz;
  double max_ay_error = 0, h_min = 1e9, h_max = -1e9;
  int flight = 0;
  for (std::size_t i = 1; i + 1 < dive.track.size(); ++i) {
    if (dive.truth.phase[i - 1] != "flight") continue;
    ++flight;
    auto cg = [&](std::size_t k) {
      Eigen::Vector2d c(0, 0);
      const Points p = At(dive, k);
      for (int l = 0; l < kLandmarkCount; ++l) c += model.cg_weights()(l) * p[l];
      return c;
    };
    const Eigen::Vector2d a = (cg(i + 1) - 2 * cg(i) + cg(i - 1)) / (dt * dt);
    max_ay_error = std::max({max_ay_error, std::abs(a.y() + kG), std::abs(a.x())});
    const Points p = At(dive, i), pm = At(dive, i - 1), pp = At(dive, i + 1);
    Points v;
    for (int l = 0; l < kLandmarkCount; ++l) v[l] = (pp[l] - pm[l]) / (2 * dt);
    const double h = AngularMomentum(model, p, v);
    h_min = std::min(h_min, h);
    h_max = std::max(h_max, h);
  }
  ASSERT_GT(flight, 500);
  EXPECT_LT(max_ay_error, 1e-3) << "CG acceleration in flight differs from (0, -g)";
  const double h0 = o.takeoff_angular_momentum_kg_m2_per_s;
  // Central differences of the landmarks at 1 kHz: a few 1e-3 of H.
  EXPECT_NEAR(h_min, h0, 0.01 * std::max(1.0, std::abs(h0)));
  EXPECT_NEAR(h_max, h0, 0.01 * std::max(1.0, std::abs(h0)));
}

TEST_P(SceneMotion, RidesTheBoardDuringContact) {
  const auto o = FromFile(GetParam());
  const auto dive = MakeLandmarkDive(o);
  const double m = o.body_mass_kg, k = o.board_stiffness_n_per_m, mb = o.board_mass_kg;
  int contact = 0;
  for (std::size_t i = 0; i < dive.track.size(); ++i) {
    if (dive.truth.phase[i] != "contact") continue;
    // The touchdown instant itself is the impact (the board takes up the
    // toes' velocity); the equation holds after it.
    if (dive.track.time_s[i] <= dive.truth.touchdown_s + 1e-9) continue;
    ++contact;
    // The toes are on the board tip.
    EXPECT_NEAR(dive.track.y_m[Index(Landmark::kToeR)][i], dive.truth.board_y_m[i], 1e-9);
    // The board obeys (M + m_b) y'' = -k y - M (o'' + g) with o the CG above
    // the toes: equivalently m_b y'' = -k y - F, the diver pressing down with
    // F = M (cg'' + g) >= 0.
    const double force = m * (dive.truth.cg_ay_m_per_s2[i] + kG);
    EXPECT_NEAR(mb * dive.truth.board_ay_m_per_s2[i], -k * dive.truth.board_y_m[i] - force,
                1e-6 * k);
    EXPECT_GE(force, -1e-6);
  }
  EXPECT_GT(contact, 30);
}

TEST_P(SceneMotion, TurnsAsMuchAsTheDiveNeeds) {
  const auto o = FromFile(GetParam());
  const auto dive = MakeLandmarkDive(o);
  const auto& a = dive.truth.trunk_angle_deg;
  double turned = 0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    if (dive.truth.phase[i] != "flight") continue;
    double d = a[i] - a[i - 1];
    d -= 360 * std::round(d / 360);
    turned += d;
  }
  if (o.takeoff_angular_momentum_kg_m2_per_s == 0) {
    EXPECT_LT(std::abs(turned), 20) << "a jump should not somersault";
  } else {
    // A forward dive: from about upright to head first, about half a turn.
    EXPECT_GT(turned, 130);
    EXPECT_LT(turned, 230);
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedScenes, SceneMotion,
                         ::testing::Values("forward_layout_jump.yaml", "forward_dive_pike.yaml",
                                           "forward_dive_tuck.yaml", "hard_pike_low_light.yaml"),
                         [](const auto& info) {
                           std::string n = info.param;
                           return n.substr(0, n.find('.'));
                         });

TEST(SceneRendering, TheSameConfigGivesTheSameScene) {
  const auto root =
      std::filesystem::temp_directory_path() / ("divelab_det_" + std::to_string(::getpid()));
  const std::string mjpg = std::string(testing_support::kSmallScene) + "  codec: mjpg\n";
  const auto a = testing_support::Render(root / "a", mjpg);
  const auto b = testing_support::Render(root / "b", mjpg);
  EXPECT_EQ(kinematics::LandmarkCsvText(a.dive.track), kinematics::LandmarkCsvText(b.dive.track));
  cv::VideoCapture va(a.video.string(), cv::CAP_FFMPEG), vb(b.video.string(), cv::CAP_FFMPEG);
  cv::Mat fa, fb;
  int frames = 0;
  while (va.read(fa)) {
    ASSERT_TRUE(vb.read(fb));
    ASSERT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0) << "frame " << frames;
    ++frames;
  }
  EXPECT_EQ(frames, static_cast<int>(a.dive.track.size()));
  std::filesystem::remove_all(root);
}

TEST(SceneRendering, LandmarkPixelsAreTheCameraProjection) {
  const auto root =
      std::filesystem::temp_directory_path() / ("divelab_px_" + std::to_string(::getpid()));
  const auto s = testing_support::Render(root);
  const CameraModel camera(s.scene.camera);
  const auto& t = s.dive.track;
  for (std::size_t i = 0; i < t.size(); i += 7) {
    for (int l = 0; l < kLandmarkCount; ++l) {
      const auto back = camera.Unproject({{t.x_px[l][i], t.y_px[l][i]}}).front();
      EXPECT_NEAR(back.x, t.x_m[l][i], 1e-9);
      EXPECT_NEAR(back.y, t.y_m[l][i], 1e-9);
    }
  }
  std::filesystem::remove_all(root);
}

TEST(SceneRendering, TheHardSceneStillCalibrates) {
  // Low light, blur, a distorting tilted lens, an occluded tag and a bystander.
  const auto root =
      std::filesystem::temp_directory_path() / ("divelab_hard_" + std::to_string(::getpid()));
  const std::string hard =
      std::string(testing_support::kSmallScene) +
      "  distortion: [-0.08, 0.02, 0.0, 0.0]\n  tilt_deg: 2\n  brightness: 0.4\n"
      "  sensor_noise_sd: 6\n  exposure_s: 0.008\n  blur_samples: 4\n"
      "  occluder: true\n  bystander: true\n";
  const auto s = testing_support::Render(root, hard);
  const auto r = capture::CalibrateVideo(s.video, {}, testing_support::CalibrationFor(s));
  EXPECT_NEAR(r.scale_m_per_px / s.truth.scale_m_per_px - 1, 0.0, 0.003);
  EXPECT_LT(r.rms_error_px, 0.5);
  std::filesystem::remove_all(root);
}

// A dry-land practice (dive.surface: floor) takes jumps from the floor
// only, has no water to climb out of, and keeps each jumper's walk onto the
// mark and off it inside the recording; each error names its key.
TEST(PracticeScript, ADryLandPracticeTakesOnlyJumpsFromTheFloor) {
  const auto key_of = [](const std::string& body) {
    auto config = Config::FromString(
        "dive:\n  surface: floor\npractice:\n  duration_s: 30\n" + body, "practice.yaml");
    try {
      ReadPracticeScript(config->Root(), DIVELAB_SOURCE_DIR "/configs/synth");
    } catch (const Error& e) {
      return e.context().key;
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(key_of("  dives:\n    - {config: floor_squat_jump.yaml, start_s: 5}\n"), "(accepted)");
  EXPECT_EQ(key_of("  dives:\n    - {config: forward_dive_pike.yaml, start_s: 5}\n"),
            "practice.dives.0.config");
  EXPECT_EQ(key_of("  dives:\n    - {config: floor_squat_jump.yaml, start_s: 5}\n"
                   "  climb_outs:\n    - {start_s: 20}\n"),
            "practice.climb_outs");
  // The walk onto the mark takes 3 s; the jump, its landing and the walk off
  // about 8 s.
  EXPECT_EQ(key_of("  dives:\n    - {config: floor_squat_jump.yaml, start_s: 2}\n"),
            "practice.dives.0.start_s");
  EXPECT_EQ(key_of("  dives:\n    - {config: floor_squat_jump.yaml, start_s: 24}\n"),
            "practice.dives.0.start_s");
  EXPECT_EQ(key_of("  dives:\n    - {config: floor_squat_jump.yaml, start_s: 5, stand_s: -1}\n"),
            "practice.dives.0.stand_s");
  EXPECT_EQ(key_of("  dives:\n    - {config: floor_squat_jump.yaml, start_s: 5}\n"
                   "    - {config: floor_squat_jump.yaml, start_s: 10}\n"),
            "practice");
}

}  // namespace
}  // namespace divelab::synth
