// AprilTag calibration on rendered scenes with known cameras.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <map>
#include <numeric>

#include "capture/calibration.h"
#include "core/error.h"
#include "scene_support.h"
#include "synth/camera.h"

namespace divelab::capture {
namespace {

using testing_support::CalibrationFor;
using testing_support::Render;
using testing_support::RenderedScene;

class CalibrationOnScenes : public ::testing::Test {
 protected:
  // Rendered on first use: ctest runs each test in its own process, and most
  // need only the plain scene.
  static const RenderedScene& Plain() {
    static const RenderedScene scene = Render(Root() / "plain");
    return scene;
  }
  static const RenderedScene& Distorted() {
    // Full HD for the lens test: libapriltag fits straight lines to the tag
    // edges, which the lens bends; at 960 px that biases the corners of the
    // outer tags by ~0.2 px, about 2 mm at 9 mm per pixel.
    static const RenderedScene scene = [] {
      std::string hd = testing_support::kSmallScene;
      hd.replace(hd.find("width: 960"), 10, "width: 1920");
      hd.replace(hd.find("height: 540"), 11, "height: 1080");
      hd.replace(hd.find("focal_px: 1100"), 14, "focal_px: 2200");
      return Render(Root() / "distorted", hd, "  distortion: [-0.12, 0.05, 0.0, 0.0]\n");
    }();
    return scene;
  }
  static std::filesystem::path Root() {
    return std::filesystem::temp_directory_path() / ("divelab_cal_" + std::to_string(::getpid()));
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(Root()); }

  // How far the calibration puts each tag corner from where it is: the
  // detected corners mapped to the plane, averaged over the frames, against
  // the configured corners (metres; the worst corner of all tags).
  static double MaxTagPositionError_m(const CalibrationResult& r, const RenderedScene& s,
                                      const CalibrationOptions& o) {
    const TagFamily family(o.family);
    const TagDetector detector(family, o.detector);
    VideoSource video(s.video, {});
    std::map<int, std::array<cv::Point2d, 4>> sum;
    std::map<int, int> count;
    while (auto f = video.Next()) {
      for (const auto& d : detector.Detect(f->image)) {
        for (std::size_t c = 0; c < 4; ++c) sum[d.id][c] += r.PixelToPlane(d.corners[c]);
        ++count[d.id];
      }
    }
    double worst = 0;
    for (const auto& t : o.tags) {
      if (count[t.id] == 0) continue;
      const auto plane = TargetCorners(t.centre_m, t.size_m, 0, true);
      for (std::size_t c = 0; c < 4; ++c) {
        worst = std::max(worst, cv::norm(sum[t.id][c] * (1.0 / count[t.id]) - plane[c]));
      }
    }
    return worst;
  }

  // The largest mapping error at points spread over the picture (metres).
  static double MaxMappingError_m(const CalibrationResult& r, const RenderedScene& s) {
    const synth::CameraModel camera(s.scene.camera);
    double worst = 0;
    for (const cv::Point2d m : {cv::Point2d(0, 0), cv::Point2d(-3, 2), cv::Point2d(2, -0.8),
                                cv::Point2d(-3.5, -1.0), cv::Point2d(2.5, 2.8)}) {
      worst = std::max(worst, cv::norm(r.PixelToPlane(camera.Project(m)) - m));
    }
    return worst;
  }
};

TEST_F(CalibrationOnScenes, RecoversScalePositionsAndReprojectsUnderHalfAPixel) {
  auto o = CalibrationFor(Plain());
  o.frame_step = 1;  // every tag in every frame
  const auto r = CalibrateVideo(Plain().video, {}, o);
  EXPECT_NEAR(r.scale_m_per_px / Plain().truth.scale_m_per_px - 1, 0.0, 0.003);
  EXPECT_LT(r.rms_error_px, 0.5);
  EXPECT_LT(MaxTagPositionError_m(r, Plain(), o), 0.002);
  for (const auto& t : r.tag_reports) {
    EXPECT_TRUE(t.consistent) << t.warning;
    EXPECT_EQ(t.frames_seen, static_cast<long>(Plain().dive.track.size())) << t.id;
  }
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  // The mapping agrees with the true camera over the whole picture (a few
  // millimetres at 9 mm per pixel, far from the tags).
  EXPECT_LT(MaxMappingError_m(r, Plain()), 0.006);
}

// With the default frame step the fixed tags are looked for in every fifth
// frame, but the board tag is followed in every frame: the same tip track as
// a search of every whole frame (to a millimetre: the homography is fitted
// to fewer corners).
TEST_F(CalibrationOnScenes, BoardTipIsTrackedInEveryFrameBetweenTheWholeSearches) {
  auto o = CalibrationFor(Plain());
  ASSERT_EQ(o.frame_step, 5);
  const auto r = CalibrateVideo(Plain().video, {}, o);
  o.frame_step = 1;
  const auto every = CalibrateVideo(Plain().video, {}, o);
  ASSERT_EQ(r.board_tip_track.size(), every.board_tip_track.size());
  EXPECT_GT(r.board_tip_track.size(), Plain().dive.track.size() * 8 / 10);
  for (size_t i = 0; i < r.board_tip_track.size(); ++i) {
    EXPECT_EQ(r.board_tip_track[i].frame, every.board_tip_track[i].frame);
    EXPECT_NEAR(r.board_tip_track[i].tip_m.y, every.board_tip_track[i].tip_m.y, 0.001);
  }
}

// calibration.camera: registered on a camera that never moved: the frames'
// motion (found on a thread beside the tags' pass) is the identity, so the
// tags, carried into the first frame's pixels, calibrate as a static
// camera's do, to the same homography and the same board tip in every frame.
TEST_F(CalibrationOnScenes, ARegisteredCameraThatStaysStillCalibratesAsAStaticOne) {
  const auto o = CalibrationFor(Plain());
  auto registered = o;
  registered.registered_camera = true;
  const auto still = CalibrateVideo(Plain().video, {}, o);
  const auto r = CalibrateVideo(Plain().video, {}, registered);
  EXPECT_TRUE(r.registered_camera);
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR(r.pixel_to_plane.val[i], still.pixel_to_plane.val[i],
                1e-9 * (1 + std::abs(still.pixel_to_plane.val[i])));
  ASSERT_EQ(r.board_tip_track.size(), still.board_tip_track.size());
  for (size_t i = 0; i < r.board_tip_track.size(); ++i)
    EXPECT_EQ(r.board_tip_track[i].tip_m, still.board_tip_track[i].tip_m) << i;
  EXPECT_TRUE(std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
    return w.find("did not move") != std::string::npos;
  }));
}

TEST_F(CalibrationOnScenes, DetectedCornersSitOnTheTrueCorners) {
  // Pixel conventions agree: the detector's corners match the projected
  // corners of the rendered tags (OpenCV convention, centres at integers).
  const TagFamily family("tag36h11");
  const TagDetector detector(family, {});
  VideoSource video(Plain().video, {});
  const auto frame = video.Next();
  ASSERT_TRUE(frame);
  cv::Point2d mean(0, 0);
  int n = 0;
  for (const auto& d : detector.Detect(frame->image)) {
    for (const auto& t : Plain().truth.tags) {
      if (t.id != d.id) continue;
      for (std::size_t c = 0; c < 4; ++c) {
        const cv::Point2d e = d.corners[c] - t.corners_px[0][c];
        EXPECT_LT(cv::norm(e), 0.35) << "tag " << t.id << " corner " << c;
        mean += e;
        ++n;
      }
    }
  }
  ASSERT_GE(n, 20);
  mean *= 1.0 / n;
  EXPECT_LT(std::abs(mean.x), 0.1);
  EXPECT_LT(std::abs(mean.y), 0.1);
}

TEST_F(CalibrationOnScenes, WithLensDistortionTheSameAfterUndistortion) {
  const auto with = CalibrateVideo(Distorted().video, {}, CalibrationFor(Distorted(), true));
  EXPECT_NEAR(with.scale_m_per_px / Distorted().truth.scale_m_per_px - 1, 0.0, 0.003);
  EXPECT_LT(with.rms_error_px, 0.5);
  EXPECT_LT(MaxTagPositionError_m(with, Distorted(), CalibrationFor(Distorted(), true)), 0.002);
  EXPECT_LT(MaxMappingError_m(with, Distorted()), 0.006);
  // Without the lens model the homography absorbs some of the distortion
  // near the tags, but the mapping away from them is centimetres off.
  const auto without = CalibrateVideo(Distorted().video, {}, CalibrationFor(Distorted(), false));
  EXPECT_GT(without.rms_error_px, with.rms_error_px);
  EXPECT_GT(MaxMappingError_m(without, Distorted()), 4 * MaxMappingError_m(with, Distorted()));
}

TEST_F(CalibrationOnScenes, TracksTheBoardTipFromTheBoardTag) {
  const auto r = CalibrateVideo(Plain().video, {}, CalibrationFor(Plain()));
  ASSERT_GT(r.board_tip_track.size(), Plain().dive.track.size() / 2);
  double worst = 0;
  for (const auto& s : r.board_tip_track) {
    EXPECT_LT(std::abs(s.tip_m.x), 0.01) << s.frame;
    // The frames where the tag was followed, not decoded, are judged below.
    if (std::binary_search(r.board_tip_followed_frames.begin(), r.board_tip_followed_frames.end(),
                           s.frame))
      continue;
    const double truth = Plain().dive.truth.board_y_m[static_cast<std::size_t>(s.frame)];
    worst = std::max(worst, std::abs(s.tip_m.y - truth));
  }
  EXPECT_LT(worst, 0.004) << "worst " << worst;  // the board moves up to half a metre
}

// At the bottom of the press the diver's foot covers a corner of the board
// tag and libapriltag decodes nothing; followed by its appearance, the tip
// there is within 8 mm of the truth: the decoded appearance's own error (4 mm
// above), the match's 0.3 px (2.7 mm at this scene's 9 mm per pixel) and its
// turn's 0.5 deg over the tip's 0.2 m offset (1.7 mm). Measured 4.0-5.4 mm
// over the encodings x264 gives this scene and the builds (decoded 1.9-3.7);
// a wrong match would be centimetres off. Without the follower those frames
// have no tip.
TEST_F(CalibrationOnScenes, TheBoardTipIsFollowedWhereTheFootHidesACornerOfItsTag) {
  const auto r = CalibrateVideo(Plain().video, {}, CalibrationFor(Plain()));
  ASSERT_FALSE(r.board_tip_followed_frames.empty());
  double worst = 0, deepest = 0;
  for (const auto& s : r.board_tip_track) {
    if (!std::binary_search(r.board_tip_followed_frames.begin(), r.board_tip_followed_frames.end(),
                            s.frame))
      continue;
    const double truth = Plain().dive.truth.board_y_m[static_cast<std::size_t>(s.frame)];
    worst = std::max(worst, std::abs(s.tip_m.y - truth));
    deepest = std::min(deepest, truth);
  }
  EXPECT_LT(worst, 0.008) << "worst " << worst;
  EXPECT_LT(deepest, -0.3) << "the hidden frames are those of the deep press";
  EXPECT_NE(r.board_tip_source.find("followed"), std::string::npos);
  auto off = CalibrationFor(Plain());
  off.board_follow.enabled = false;
  const auto without = CalibrateVideo(Plain().video, {}, off);
  EXPECT_TRUE(without.board_tip_followed_frames.empty());
  EXPECT_EQ(without.board_tip_track.size() + r.board_tip_followed_frames.size(),
            r.board_tip_track.size());
}

TEST_F(CalibrationOnScenes, FramesWithoutTagsDoNotBreakAStaticCalibration) {
  const auto o = CalibrationFor(Plain());
  const TagFamily family(o.family);
  const TagDetector detector(family, o.detector);
  std::vector<FrameTags> frames;
  VideoSource video(Plain().video, {});
  while (auto f = video.Next()) {
    frames.push_back({f->index, f->time_s, detector.Detect(f->image)});
    frames.push_back({f->index + 1000, f->time_s, {}});  // e.g. a splash or a bystander
  }
  const auto r = Calibrate(o, frames, {960, 540});
  EXPECT_NEAR(r.scale_m_per_px / Plain().truth.scale_m_per_px - 1, 0.0, 0.003);
  EXPECT_LT(r.rms_error_px, 0.5);
  const long without_tags =
      std::count_if(r.frames.begin(), r.frames.end(), [](const auto& f) { return f.tags == 0; });
  EXPECT_EQ(without_tags, static_cast<long>(Plain().dive.track.size()));
}

TEST_F(CalibrationOnScenes, AWrongTagSizeIsReportedAsInconsistent) {
  auto o = CalibrationFor(Plain());
  o.tags[2].size_m = 0.25;  // printed at 0.30 m
  const auto r = CalibrateVideo(Plain().video, {}, o);
  const auto& rep = r.tag_reports[2];
  EXPECT_FALSE(rep.consistent);
  EXPECT_FALSE(rep.used);
  EXPECT_NEAR(rep.measured_size_m, 0.30, 0.003);
  EXPECT_NE(rep.warning.find("configured as 0.2500 m"), std::string::npos) << rep.warning;
  // The other tags still calibrate the camera.
  EXPECT_NEAR(r.scale_m_per_px / Plain().truth.scale_m_per_px - 1, 0.0, 0.003);
  for (std::size_t i = 0; i < r.tag_reports.size(); ++i) {
    if (i != 2) {
      EXPECT_TRUE(r.tag_reports[i].consistent) << r.tag_reports[i].warning;
    }
  }
}

TEST_F(CalibrationOnScenes, AWrongIdIsReported) {
  auto o = CalibrationFor(Plain());
  o.tags[1].id = 9;  // tag 1 is what is on the pole
  const auto r = CalibrateVideo(Plain().video, {}, o);
  EXPECT_EQ(r.unexpected_ids, std::vector<int>{1});
  EXPECT_EQ(r.never_seen, std::vector<int>{9});
  const std::string all = std::accumulate(r.warnings.begin(), r.warnings.end(), std::string());
  EXPECT_NE(all.find("tag 1 is seen but not configured"), std::string::npos) << all;
}

TEST_F(CalibrationOnScenes, NoTagFoundNamesTheExpectedAndSeenIds) {
  auto o = CalibrationFor(Plain());
  for (auto& t : o.tags) t.id += 100;
  try {
    CalibrateVideo(Plain().video, {}, o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("expected ids 100, 101, 102, 103, 105"), std::string::npos) << m;
    EXPECT_NE(m.find("seen ids 0, 1, 2, 3, 5"), std::string::npos) << m;
  }
}

TEST_F(CalibrationOnScenes, AMovingCameraNeedsTwoTagsPerFrame) {
  auto o = CalibrationFor(Plain());
  o.moving_camera = true;
  const auto r = CalibrateVideo(Plain().video, {}, o);
  ASSERT_FALSE(r.frames.empty());
  for (const auto& f : r.frames) {
    ASSERT_TRUE(f.calibrated) << f.frame;
    const cv::Point2d px = r.PlaneToPixel({0.5, 0.5});
    EXPECT_LT(cv::norm(r.PixelToPlane(px, f.frame) - cv::Point2d(0.5, 0.5)), 0.005);
  }
  o.tags.resize(1);
  try {
    CalibrateVideo(Plain().video, {}, o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("2 needed"), std::string::npos) << e.what();
  }
}

TEST(CalibrationOptionsRead, BadValuesNameTheirKey) {
  auto read = [](const std::string& yaml) -> std::string {
    auto c = Config::FromString(yaml, "c.yaml");
    try {
      ReadOptions(*c, [](const ConfigSection& root) { return ReadCalibrationOptions(root); });
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(read("calibration:\n  family: tag99\n").find("unknown AprilTag family"),
            std::string::npos);
  EXPECT_NE(
      read("calibration:\n  tags:\n    - {id: 1, size_m: 0}\n").find("calibration.tags.0.size_m"),
      std::string::npos);
  EXPECT_NE(read("calibration:\n  tags:\n    - {id: 1, size_m: 0.1}\n    - {id: 1, size_m: 0.1}\n")
                .find("listed twice"),
            std::string::npos);
  EXPECT_NE(
      read("calibration:\n  intrinsics: {fx: 900, distortion: [0.1]}\n").find("4 or 5 values"),
      std::string::npos);
}

// A camera that moves maps the plane into each frame's own picture (the
// overlay draws the CG, the board's tip and the parabola there): a frame
// whose view moved 40 px right sees a plane point 40 px left of where the
// first frame does; a frame the calibration does not map has no pixel.
TEST(CalibrationResultMapping, APlanePointIsDrawnInEachFramesOwnPicture) {
  CalibrationResult c;
  c.moving_camera = c.registered_camera = true;
  c.pixel_to_plane = cv::Matx33d(0.01, 0, -6.4, 0, -0.01, 3.6, 0, 0, 1);
  c.plane_to_pixel = c.pixel_to_plane.inv();
  // Frame 1's pixel p is the first frame's p + (40, 0).
  const cv::Matx33d to_first(1, 0, 40, 0, 1, 0, 0, 0, 1);
  c.frames = {{0, 0.0, 10, true, c.pixel_to_plane},
              {1, 0.04, 10, true, c.pixel_to_plane * to_first},
              {2, 0.08, 0, false, c.pixel_to_plane}};
  const cv::Point2d m(0.5, 1.0);
  const cv::Point2d first = c.PlaneToPixel(m);
  ASSERT_TRUE(c.PlaneToPixel(m, 0));
  EXPECT_NEAR(cv::norm(*c.PlaneToPixel(m, 0) - first), 0, 1e-9);
  ASSERT_TRUE(c.PlaneToPixel(m, 1));
  EXPECT_NEAR(c.PlaneToPixel(m, 1)->x, first.x - 40, 1e-9);
  EXPECT_NEAR(c.PlaneToPixel(m, 1)->y, first.y, 1e-9);
  EXPECT_FALSE(c.PlaneToPixel(m, 2));
  EXPECT_FALSE(c.PlaneToPixel(m, 7));
  // Round trip through the frame's own pixel.
  EXPECT_NEAR(cv::norm(c.PixelToPlane(*c.PlaneToPixel(m, 1), 1) - m), 0, 1e-9);
}

}  // namespace
}  // namespace divelab::capture
