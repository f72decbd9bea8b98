// The markerless backend through tight somersaults on rendered dives (one
// and a half in tuck, two and a half in pike, at 1280x720 and at 640x360),
// and never on the wrong person: the pike's scene has someone standing on
// the deck beside the entry and someone walking across after it.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/landmark_track.h"
#include "digitize/person_detector.h"
#include "digitize/pose.h"

namespace divelab {
namespace {

namespace fs = std::filesystem;

fs::path SceneDir(const std::string& scene) { return fs::path(DIVELAB_TEST_SCENES) / scene; }

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The scene's truth: pixel positions per frame and the phase of each frame.
struct Truth {
  LandmarkTrack track;
  std::vector<std::string> phase;  // hurdle | contact | flight | water (entered)
  double body_height_px = 0;
};

Truth ReadTruth(const std::string& scene) {
  Truth t;
  t.track = ReadLandmarkCsv(SceneDir(scene) / "landmarks.csv");
  std::ifstream segments(SceneDir(scene) / "segments.csv");
  std::string line;
  std::getline(segments, line);
  while (std::getline(segments, line)) {
    const auto a = line.find(','), b = line.find(',', a + 1), c = line.find(',', b + 1);
    t.phase.push_back(line.substr(b + 1, c - b - 1));
  }
  const auto truth = nlohmann::json::parse(std::ifstream(SceneDir(scene) / "truth.json"));
  const double entry_s = truth["entry"]["time_s"];
  for (std::size_t k = 0; k < t.phase.size(); ++k)
    if (t.track.time_s[k] > entry_s) t.phase[k] = "water";
  // 1.75 m (the athlete) in pixels, from the scale between the metre and pixel columns.
  const int ear = Index(Landmark::kEarR), ankle = Index(Landmark::kAnkleR);
  const double m = std::hypot(t.track.x_m[ear][0] - t.track.x_m[ankle][0],
                              t.track.y_m[ear][0] - t.track.y_m[ankle][0]);
  const double px = std::hypot(t.track.x_px[ear][0] - t.track.x_px[ankle][0],
                               t.track.y_px[ear][0] - t.track.y_px[ankle][0]);
  t.body_height_px = 1.75 * px / m;
  return t;
}

// The video at half size (as a 640x360 camera would film it), MJPG at high quality.
fs::path HalfSize(const std::string& scene) {
  // The process id in the name: two test runs on one machine must not share it.
  const fs::path out =
      fs::temp_directory_path() / fmt::format("divelab_half_{}_{}.avi", scene, ::getpid());
  cv::VideoCapture in((SceneDir(scene) / "video.mp4").string());
  const double rate = in.get(cv::CAP_PROP_FPS);
  cv::VideoWriter writer(out.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), rate,
                         {640, 360});
  writer.set(cv::VIDEOWRITER_PROP_QUALITY, 95);
  cv::Mat frame, half;
  while (in.read(frame)) {
    cv::resize(frame, half, {640, 360}, 0, 0, cv::INTER_AREA);
    writer.write(half);
  }
  return out;
}

// The near side's landmarks: the far side is hidden behind the body much of
// the time, in the truth as in the picture.
const Landmark kNearSide[] = {Landmark::kEarR,   Landmark::kShoulderR, Landmark::kElbowR,
                              Landmark::kWristR, Landmark::kHipR,      Landmark::kKneeR,
                              Landmark::kAnkleR, Landmark::kToeR};

// A left/right swap of the limbs is mended downstream (digitize.tracking),
// so a near-side landmark is compared with the nearer of the body's two
// sides in the truth.
double SideAgnosticError(const LandmarkTrack& track, const Truth& truth, Landmark l, std::size_t k,
                         double scale) {
  static const std::map<Landmark, Landmark> kFar = {
      {Landmark::kShoulderR, Landmark::kShoulderL}, {Landmark::kElbowR, Landmark::kElbowL},
      {Landmark::kWristR, Landmark::kWristL},       {Landmark::kKneeR, Landmark::kKneeL},
      {Landmark::kAnkleR, Landmark::kAnkleL},       {Landmark::kToeR, Landmark::kToeL}};
  const int i = Index(l);
  auto error = [&](Landmark truth_landmark) {
    const int j = Index(truth_landmark);
    const double e = std::hypot(track.x_px[i][k] - scale * truth.track.x_px[j][k],
                                track.y_px[i][k] - scale * truth.track.y_px[j][k]);
    return std::isfinite(e) ? e : 1e9;
  };
  const auto far = kFar.find(l);
  return far == kFar.end() ? error(l) : std::min(error(l), error(far->second));
}

// How far a point is from the diver's body in the truth: the nearest of the
// skeleton's segments (head to toe, shoulder to fingertip, both sides).
double DistanceFromTheDiver(const Truth& truth, std::size_t k, cv::Point2d p, double scale) {
  using L = Landmark;
  static const std::pair<L, L> kBones[] = {
      {L::kEarR, L::kShoulderR}, {L::kShoulderR, L::kHipR},    {L::kHipR, L::kKneeR},
      {L::kKneeR, L::kAnkleR},   {L::kAnkleR, L::kToeR},       {L::kShoulderR, L::kElbowR},
      {L::kElbowR, L::kWristR},  {L::kWristR, L::kFingertipR}, {L::kShoulderL, L::kElbowL},
      {L::kElbowL, L::kWristL},  {L::kWristL, L::kFingertipL}, {L::kHipR, L::kKneeL},
      {L::kKneeL, L::kAnkleL},   {L::kAnkleL, L::kToeL}};
  double best = INFINITY;
  for (const auto& [a, b] : kBones) {
    const cv::Point2d pa(scale * truth.track.x_px[Index(a)][k],
                         scale * truth.track.y_px[Index(a)][k]);
    const cv::Point2d pb(scale * truth.track.x_px[Index(b)][k],
                         scale * truth.track.y_px[Index(b)][k]);
    const cv::Point2d d = pb - pa;
    const double t = std::clamp((p - pa).dot(d) / std::max(d.dot(d), 1e-9), 0.0, 1.0);
    best = std::min(best, cv::norm(p - (pa + t * d)));
  }
  return best;
}

struct Measured {
  std::map<std::string, long> frames, found;
  std::map<std::string, std::vector<double>> error_px;
  long wrong_person = 0;  // accepted frames whose hip is not the diver's
  digitize::PoseReport report;
};

// The scene's own plane-to-pixel map as a calibration (no lens model), for
// a picture `scale` times the rendered one.
capture::CalibrationResult SceneCalibration(const std::string& scene, double scale) {
  const auto truth = nlohmann::json::parse(std::ifstream(SceneDir(scene) / "truth.json"));
  const auto& h = truth["camera"]["plane_to_undistorted_pixel"];
  cv::Matx33d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = h[r][c];
  // Pixel centres: u' = scale (u + 0.5) - 0.5.
  const cv::Matx33d resize(scale, 0, 0.5 * scale - 0.5, 0, scale, 0.5 * scale - 0.5, 0, 0, 1);
  capture::CalibrationResult c;
  c.image_size = {static_cast<int>(truth["camera"]["width"].get<double>() * scale),
                  static_cast<int>(truth["camera"]["height"].get<double>() * scale)};
  c.plane_to_pixel = resize * m;
  c.pixel_to_plane = c.plane_to_pixel.inv();
  return c;
}

Measured Measure(const std::string& scene, const fs::path& video, double scale) {
  const Truth truth = ReadTruth(scene);
  digitize::PoseOptions options;
  // As the pipeline sets it from board.height_above_water_m: a 1 m board.
  options.water_y_m = -1.0;
  const capture::CalibrationResult calibration = SceneCalibration(scene, scale);
  Measured m;
  const LandmarkTrack track = digitize::DigitizePose(video, {}, options, &calibration, &m.report);
  EXPECT_EQ(track.size(), truth.track.size());
  const int hip = Index(Landmark::kHipR);
  for (std::size_t k = 0; k < std::min(track.size(), truth.phase.size()); ++k) {
    const std::string& phase = truth.phase[k];
    ++m.frames[phase];
    if (track.lost(k)) continue;
    ++m.found[phase];
    for (Landmark l : kNearSide)
      m.error_px[phase].push_back(SideAgnosticError(track, truth, l, k, scale));
    // The track's hip must lie on the diver: within 15 % of body height of
    // the diver's body in the truth (a reading of the diver's own hip can be
    // off the joint; a bystander or the person on the deck is 0.5 m or more
    // from the diver's body).
    const cv::Point2d found_hip(track.x_px[hip][k], track.y_px[hip][k]);
    const double off = DistanceFromTheDiver(truth, k, found_hip, scale);
    if (!(off <= 0.15 * scale * truth.body_height_px)) {
      ++m.wrong_person;
      std::printf("  frame %zu (%s): the track's hip (%.0f, %.0f) is %.0f px from the diver\n", k,
                  phase.c_str(), found_hip.x, found_hip.y, off);
    }
  }
  for (const auto& [phase, n] : m.frames)
    std::printf("%s %s: %s found in %ld of %ld frames (%.1f %%), median error %.1f px\n",
                scene.c_str(), scale == 1 ? "1280x720" : "640x360", phase.c_str(), m.found[phase],
                n, 100.0 * m.found[phase] / n, Median(m.error_px[phase]));
  std::printf("%s: %ld rejected candidates, %ld frames predicted, track end frame %ld\n",
              scene.c_str(), m.report.rejected_candidates, m.report.frames_predicted,
              m.report.track_end_frame);
  return m;
}

struct Somersaults {
  std::string scene;
  double min_flight_found;  // measured: all flight frames in both scenes at both sizes
};

void PrintTo(const Somersaults& s, std::ostream* os) { *os << s.scene; }

class Somersaulting : public ::testing::TestWithParam<std::tuple<Somersaults, double>> {};

// Through the somersaults the diver is found in most flight frames, within a
// few percent of body height on the near side; never on anyone else.
TEST_P(Somersaulting, TheDiverIsKeptThroughTheTurnsAndNeverMistaken) {
  const auto& [s, scale] = GetParam();
  const fs::path video = scale == 1 ? SceneDir(s.scene) / "video.mp4" : HalfSize(s.scene);
  const Measured m = Measure(s.scene, video, scale);
  const Truth truth = ReadTruth(s.scene);
  EXPECT_GE(static_cast<double>(m.found.at("flight")) / m.frames.at("flight"), s.min_flight_found);
  EXPECT_LT(Median(m.error_px.at("flight")), 0.06 * scale * truth.body_height_px);
  // On the board the model misreads the rendered body's legs in some frames
  // of the pike's hurdle at 720p (median 50-60 px there, 5 px at 360p and in
  // the tuck): printed, not held to a bound here (see the note).
  EXPECT_EQ(m.wrong_person, 0);
}

std::string SomersaultName(const ::testing::TestParamInfo<std::tuple<Somersaults, double>>& info) {
  return std::get<0>(info.param).scene + (std::get<1>(info.param) == 1 ? "_720p" : "_360p");
}

INSTANTIATE_TEST_SUITE_P(Rendered, Somersaulting,
                         ::testing::Combine(::testing::Values(Somersaults{"forward_1_5_tuck", 0.9},
                                                              Somersaults{"forward_2_5_pike", 0.9}),
                                            ::testing::Values(1.0, 0.5)),
                         SomersaultName);

// The share of a scene's upright frames (trunk within 45 degrees of
// vertical, in the air or on the board) in which the person detector, run
// afresh on a window three body heights wide around the diver (as the pose
// backend searches), finds a person whose hip lies within 20 % of body
// height of the diver's.
struct Detected {
  double upright_share;  // found with a score of at least 0.5
  double median_score;   // the diver's best detection score, upright frames
};

Detected UprightFramesDetected(const std::string& scene) {
  const Truth truth = ReadTruth(scene);
  digitize::PersonDetector detector({});
  cv::VideoCapture in((SceneDir(scene) / "video.mp4").string());
  const int hip = Index(Landmark::kHipR), shoulder = Index(Landmark::kShoulderR);
  const double h = truth.body_height_px;
  long upright = 0, found = 0;
  std::vector<double> scores;
  cv::Mat frame;
  for (std::size_t k = 0; in.read(frame) && k < truth.track.size(); ++k) {
    if (truth.phase[k] == "water") continue;
    const cv::Point2d hip_px(truth.track.x_px[hip][k], truth.track.y_px[hip][k]);
    const cv::Point2d up =
        cv::Point2d(truth.track.x_px[shoulder][k], truth.track.y_px[shoulder][k]) - hip_px;
    const bool is_upright = -up.y > std::cos(CV_PI / 4) * cv::norm(up);  // image y points down
    const auto people =
        detector.Detect(frame, {hip_px.x - 1.5 * h, hip_px.y - 1.5 * h, 3 * h, 3 * h}, 0.1);
    double best = 0;
    for (const auto& p : people)
      if (cv::norm(p.keypoints_px[0] - hip_px) < 0.2 * h) best = std::max(best, p.score);
    if (!is_upright) continue;
    ++upright;
    found += best >= 0.5;
    scores.push_back(best);
  }
  const Detected d{static_cast<double>(found) / std::max(upright, 1L), Median(scores)};
  std::printf(
      "%s: the person detector finds the diver in %ld of %ld upright frames (%.0f %%), "
      "median score %.2f\n",
      scene.c_str(), found, upright, 100.0 * d.upright_share, d.median_score);
  return d;
}

// The diver drawn as a person (scene.figure: human) is taken for one by the
// pose model: its person detector finds it in at least 80 % of its upright
// frames, surer than of the capsule figure (measured: in a window around
// the diver both are found in 99-100 % of upright frames, median scores
// 0.98 and 0.91), and its landmarks on the person are closer to the truth
// (measured: median near-side error 4.3 px against 8.0 px on the capsules,
// body height 245 px). Both figures' numbers are printed.
TEST(HumanFigure, ThePoseModelTakesTheRenderedPersonForOneAndReadsItCloser) {
  const Detected capsule = UprightFramesDetected("forward_dive_pike");
  const Detected human = UprightFramesDetected("human_forward_dive_pike");
  EXPECT_GE(human.upright_share, 0.8);
  EXPECT_GT(human.median_score, capsule.median_score);
  const Measured before =
      Measure("forward_dive_pike", SceneDir("forward_dive_pike") / "video.mp4", 1);
  const Measured after =
      Measure("human_forward_dive_pike", SceneDir("human_forward_dive_pike") / "video.mp4", 1);
  std::vector<double> all_before, all_after;
  for (const auto& [phase, e] : before.error_px)
    all_before.insert(all_before.end(), e.begin(), e.end());
  for (const auto& [phase, e] : after.error_px)
    all_after.insert(all_after.end(), e.begin(), e.end());
  const double h = ReadTruth("human_forward_dive_pike").body_height_px;
  std::printf(
      "BlazePose's median near-side landmark error: capsule figure %.1f px, person %.1f px "
      "(body height %.0f px)\n",
      Median(all_before), Median(all_after), h);
  EXPECT_LT(Median(all_after), Median(all_before));
  EXPECT_LT(Median(all_after), 0.04 * h);
  EXPECT_EQ(after.wrong_person, 0);
}

}  // namespace
}  // namespace divelab
