// The markerless backend through tight somersaults on rendered dives (one
// and a half in tuck, two and a half in pike, at 1280x720 and at 640x360),
// and never on the wrong person: the pike's scene has someone standing on
// the deck beside the entry and someone walking across after it.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/landmark_track.h"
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
  const fs::path out = fs::temp_directory_path() / fmt::format("divelab_half_{}.avi", scene);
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

struct Measured {
  std::map<std::string, long> frames, found;
  std::map<std::string, std::vector<double>> error_px;
  long wrong_person = 0;  // accepted frames whose hip is not the diver's
  digitize::PoseReport report;
};

Measured Measure(const std::string& scene, const fs::path& video, double scale) {
  const Truth truth = ReadTruth(scene);
  digitize::PoseOptions options;
  Measured m;
  const LandmarkTrack track = digitize::DigitizePose(video, {}, options, nullptr, &m.report);
  EXPECT_EQ(track.size(), truth.track.size());
  const int hip = Index(Landmark::kHipR);
  for (std::size_t k = 0; k < std::min(track.size(), truth.phase.size()); ++k) {
    const std::string& phase = truth.phase[k];
    ++m.frames[phase];
    if (track.lost(k)) continue;
    ++m.found[phase];
    for (Landmark l : kNearSide) {
      const int i = Index(l);
      const double e = std::hypot(track.x_px[i][k] - scale * truth.track.x_px[i][k],
                                  track.y_px[i][k] - scale * truth.track.y_px[i][k]);
      m.error_px[phase].push_back(std::isfinite(e) ? e : 1e9);
    }
    const double hip_error = std::hypot(track.x_px[hip][k] - scale * truth.track.x_px[hip][k],
                                        track.y_px[hip][k] - scale * truth.track.y_px[hip][k]);
    if (!(hip_error <= 0.15 * scale * truth.body_height_px)) ++m.wrong_person;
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
  double min_flight_found;  // measured, less a margin (see issue 15's closing note)
};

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
  EXPECT_LT(Median(m.error_px.at("contact")), 0.04 * scale * truth.body_height_px);
  EXPECT_EQ(m.wrong_person, 0);
}

std::string SomersaultName(const ::testing::TestParamInfo<std::tuple<Somersaults, double>>& info) {
  return std::get<0>(info.param).scene + (std::get<1>(info.param) == 1 ? "_720p" : "_360p");
}

INSTANTIATE_TEST_SUITE_P(Rendered, Somersaulting,
                         ::testing::Combine(::testing::Values(Somersaults{"forward_1_5_tuck", 0.5},
                                                              Somersaults{"forward_2_5_pike", 0.5}),
                                            ::testing::Values(1.0, 0.5)),
                         SomersaultName);

}  // namespace
}  // namespace divelab
