// The silhouette fallback on a rendered person: flight frames whose pose is
// taken away get their CG from the diver's silhouette, within the sd the
// kinematics stage states for it, and the flight's fit keeps its samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "capture/calibration.h"
#include "core/csv.h"
#include "core/landmark_track.h"
#include "digitize/silhouette.h"
#include "kinematics/kinematics.h"
#include "pipeline/options.h"

namespace divelab {
namespace silhouette_test {
namespace {

namespace fs = std::filesystem;

fs::path SceneDir(const std::string& scene) { return fs::path(DIVELAB_TEST_SCENES) / scene; }

struct SceneCg {
  std::vector<double> x_m, y_m;
  std::vector<std::string> phase;
};

SceneCg ReadSceneCg(const std::string& scene) {
  const CsvTable t = ReadCsv(SceneDir(scene) / "segments.csv");
  SceneCg cg;
  const size_t x = *t.Column("cg_x_m"), y = *t.Column("cg_y_m"), phase = *t.Column("phase");
  for (const auto& row : t.rows) {
    cg.x_m.push_back(std::stod(row[x]));
    cg.y_m.push_back(std::stod(row[y]));
    cg.phase.push_back(row[phase]);
  }
  return cg;
}

// Takes the pose away in `count` flight frames from the flight's middle.
std::vector<long> LosePose(LandmarkTrack& track, const SceneCg& truth, size_t count) {
  std::vector<size_t> flight;
  for (size_t k = 0; k < track.size(); ++k)
    if (static_cast<size_t>(track.frame[k]) < truth.phase.size() &&
        truth.phase[static_cast<size_t>(track.frame[k])] == "flight")
      flight.push_back(k);
  EXPECT_GT(flight.size(), 3 * count);
  std::vector<long> lost;
  if (track.pose.empty()) track.pose.assign(track.size(), PoseStatus::kSeen);
  for (size_t i = 0; i < count; ++i) {
    const size_t k = flight[flight.size() / 2 - count / 2 + i];
    track.pose[k] = PoseStatus::kLost;
    for (int l = 0; l < kLandmarkCount; ++l) {
      track.x_m[l][k] = track.y_m[l][k] = NAN;
      track.confidence[l][k] = 0;
      if (!track.x_px[l].empty()) track.x_px[l][k] = track.y_px[l][k] = NAN;
    }
    lost.push_back(track.frame[k]);
  }
  return lost;
}

TEST(Silhouette, FlightFramesWithoutAPoseGetTheirCgFromTheSilhouetteWithinItsSd) {
  const std::string scene = "human_forward_dive_pike";
  const fs::path analysis = SceneDir(scene) / "analysis-blazepose";
  std::unique_ptr<Config> config;
  const auto options =
      pipeline::LoadPipelineOptions((SceneDir(scene) / "analyze-blazepose.yaml").string(), &config);
  const auto calibration =
      capture::LoadCalibrationJson(analysis / "calibration" / "calibration.json");
  const SceneCg truth = ReadSceneCg(scene);
  LandmarkTrack track = ReadLandmarkCsv(analysis / "landmarks" / "landmarks.csv");
  ASSERT_FALSE(track.has_silhouette()) << "the shared analysis lost no frame";
  const kinematics::Kinematics seen = kinematics::ComputeKinematics(options.kinematics, track);

  // Eight frames (0.13 s at 60 fps) round the apex, the pike's tightest.
  const std::vector<long> lost = LosePose(track, truth, 8);
  LandmarkTrack without = track;
  const digitize::SilhouetteReport report =
      digitize::MeasureSilhouettes(SceneDir(scene) / "video.mp4", options.video,
                                   options.digitize.silhouette, calibration, track);
  EXPECT_EQ(report.lost_frames, lost);
  EXPECT_TRUE(report.missed_frames.empty());
  // The seen frames within 0.3 s either side.
  EXPECT_GE(report.reference_frames.size(), 30u);

  const kinematics::Kinematics k = kinematics::ComputeKinematics(options.kinematics, track);
  EXPECT_EQ(k.silhouette_frames, lost);
  // Useful: centimetres (measured 3.8-4.9 cm, about twice the errors: the
  // offset's turn across the gap is allowed for in full).
  EXPECT_GT(k.silhouette_cg_sd_m, 0.003);
  EXPECT_LT(k.silhouette_cg_sd_m, 0.06);
  EXPECT_GT(k.silhouette_pose_sd_m, 0);
  double square = 0;
  for (size_t i = 0; i < k.frame.size(); ++i) {
    if (!k.cg_from_silhouette[i]) continue;
    const auto f = static_cast<size_t>(k.frame[i]);
    const double sd = k.silhouette_sd_m[i];
    EXPECT_GE(sd, k.silhouette_pose_sd_m);
    EXPECT_LE(sd, k.silhouette_cg_sd_m);
    // Against the CG the pose gave in that frame before it was taken away:
    // what the silhouette stands in for.
    const double zx = (k.raw_cg_x_m[i] - seen.raw_cg_x_m[i]) / sd,
                 zy = (k.raw_cg_y_m[i] - seen.raw_cg_y_m[i]) / sd;
    // And against the truth, as close as the pose's own CG is to it here
    // (about 2 cm).
    EXPECT_NEAR(k.raw_cg_x_m[i], truth.x_m[f], 0.03) << "frame " << f;
    EXPECT_NEAR(k.raw_cg_y_m[i], truth.y_m[f], 0.03) << "frame " << f;
    // Each within three sd, and together as scattered as the sd says: the
    // mean square of 16 normal errors in sd is below 2.0 at the 99th
    // percentile (chi-square, 16 degrees of freedom).
    EXPECT_LT(std::abs(zx), 3) << "frame " << f;
    EXPECT_LT(std::abs(zy), 3) << "frame " << f;
    square += zx * zx + zy * zy;
  }
  EXPECT_LT(square / 16, 2.0);

  // The flight's fit: the frames come back as samples (none rejected as
  // outliers), and the take-off
  // velocity stays within its sd of the fully seen track's.
  const kinematics::Kinematics none = kinematics::ComputeKinematics(options.kinematics, without);
  EXPECT_EQ(k.flight.samples, none.flight.samples + 8);
  EXPECT_EQ(k.flight.samples, seen.flight.samples);
  EXPECT_EQ(k.flight.rejected_samples, seen.flight.rejected_samples);
  EXPECT_NEAR(k.flight.vy0_m_per_s, seen.flight.vy0_m_per_s, k.flight.vy0_sd_m_per_s);
  EXPECT_NEAR(k.flight.apex_height_m, seen.flight.apex_height_m, k.flight.apex_height_sd_m);
}

}  // namespace
}  // namespace silhouette_test
}  // namespace divelab
