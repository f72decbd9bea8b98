// The registration of a camera that turns (capture/camera_registration.h):
// a known pan and zoom of a textured picture is found to a fraction of a
// pixel, a camera that stays still gives the identity exactly, and a frame
// that shares nothing with the ones before it is an error naming the frame.
#include "capture/camera_registration.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"

namespace divelab::capture {
namespace {
namespace turning {  // (the unity build shares the file scope)

namespace fs = std::filesystem;

constexpr int kWidth = 640, kHeight = 360;
constexpr double kFocal = 700;

// A wide textured picture (blobs and bars of many sizes) to film.
cv::Mat World() {
  cv::Mat world(kHeight + 400, kWidth + 400, CV_8UC3, cv::Scalar(120, 130, 140));
  cv::RNG rng(11);
  for (int i = 0; i < 900; ++i) {
    const cv::Point c(rng.uniform(0, world.cols), rng.uniform(0, world.rows));
    const cv::Scalar colour(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255));
    if (i % 2 == 0)
      cv::circle(world, c, rng.uniform(3, 25), colour, cv::FILLED, cv::LINE_AA);
    else
      cv::rectangle(world, c, c + cv::Point(rng.uniform(4, 40), rng.uniform(4, 40)), colour,
                    cv::FILLED);
  }
  return world;
}

// The first frame's pixels -> frame t's: a pan of `pan_deg_per_s` and a
// zoom of `zoom_per_s`, about the picture's centre.
cv::Matx33d Motion(double t, double pan_deg_per_s, double zoom_per_s) {
  const double a = pan_deg_per_s * t * CV_PI / 180, s = 1 + zoom_per_s * t;
  const double cx = (kWidth - 1) / 2.0, cy = (kHeight - 1) / 2.0;
  const cv::Matx33d k(kFocal, 0, cx, 0, kFocal, cy, 0, 0, 1);
  const cv::Matx33d ks(s * kFocal, 0, cx, 0, s * kFocal, cy, 0, 0, 1);
  const cv::Matx33d turn(std::cos(a), 0, -std::sin(a), 0, 1, 0, std::sin(a), 0, std::cos(a));
  return ks * turn * k.inv();
}

// 40 frames at 25 fps of the world through the motion (MJPG, nearly
// lossless); `broken_at` >= 0 replaces that frame with noise.
fs::path Film(const std::string& name, double pan, double zoom, int broken_at = -1) {
  const fs::path path =
      fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".avi");
  cv::VideoWriter out(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                      {kWidth, kHeight});
  const cv::Mat world = World();
  const cv::Matx33d offset(1, 0, -200, 0, 1, -200, 0, 0, 1);  // the world's margin
  cv::RNG rng(5);
  for (int i = 0; i < 40; ++i) {
    cv::Mat frame;
    cv::warpPerspective(world, frame, Motion(i / 25.0, pan, zoom) * offset, {kWidth, kHeight});
    if (i == broken_at) rng.fill(frame, cv::RNG::UNIFORM, 0, 255);
    out.write(frame);
  }
  return path;
}

double WorstError(const CameraRegistration& r, double pan, double zoom) {
  double worst = 0;
  for (const auto& f : r.frames) {
    const cv::Matx33d back = Motion(f.time_s, pan, zoom).inv();
    for (int gx = 1; gx < 8; ++gx) {
      for (int gy = 1; gy < 4; ++gy) {
        const cv::Vec3d p(kWidth * gx / 8.0, kHeight * gy / 4.0, 1);
        const cv::Vec3d a = f.to_first * p, b = back * p;
        worst = std::max(worst, std::hypot(a[0] / a[2] - b[0] / b[2], a[1] / a[2] - b[1] / b[2]));
      }
    }
  }
  return worst;
}

TEST(CameraRegistration, APanAndAZoomAreFoundToAFractionOfAPixel) {
  const fs::path video = Film("divelab_pan", 6, 0.1);
  const CameraRegistration r = RegisterCamera(video, {}, {}, {});
  ASSERT_EQ(r.frames.size(), 40u);
  // 6 deg/s over 1.56 s: 115 px of pan at the centre, 16 % of zoom.
  EXPECT_GT(r.largest_motion_px, 100);
  EXPECT_NEAR(r.focal_px, kFocal, 0.05 * kFocal);
  EXPECT_LT(WorstError(r, 6, 0.1), 1.0);
  EXPECT_TRUE(r.parallax_frames.empty()) << "a turn has no parallax";
  fs::remove(video);
}

TEST(CameraRegistration, AStillCameraIsTheIdentityExactly) {
  const fs::path video = Film("divelab_still", 0, 0);
  const CameraRegistration r = RegisterCamera(video, {}, {}, {});
  for (const auto& f : r.frames) EXPECT_EQ(f.to_first, cv::Matx33d::eye()) << f.frame;
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.back().find("did not move"), std::string::npos) << r.warnings.back();
  fs::remove(video);
}

TEST(CameraRegistration, AFrameSharingNothingWithTheOthersIsAnErrorNamingIt) {
  const fs::path video = Film("divelab_cut", 3, 0, 17);
  try {
    RegisterCamera(video, {}, {}, {});
    ADD_FAILURE() << "a frame of noise was registered";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().frame, 17);
    EXPECT_EQ(e.context().key, "calibration.camera");
    EXPECT_NE(std::string(e.what()).find("cannot be registered"), std::string::npos) << e.what();
  }
  fs::remove(video);
}

// A camera taken as still that pans and zooms: the check registers a frame
// every half second to the first and says how far the picture's corners
// moved (within 2 px of the true motion's) and what to set; a still one and
// a frame of noise (not comparable: left out) say nothing.
TEST(CameraMotionCheck, APanningCameraTakenAsStillIsMeasuredAndNamed) {
  const auto check = [](const fs::path& video) {
    auto c = std::make_unique<CameraMotionCheck>();
    VideoSource source(video, {});
    while (auto f = source.Next()) c->Look(f->image, f->index, f->time_s);
    return c;
  };
  const fs::path pan = Film("divelab_check_pan", 6, 0.1);
  const auto moved = check(pan);
  // The frames looked at: 0, 13, 26, 39 (every 0.5 s or more at 25 fps).
  double truth = 0;
  for (const int frame : {13, 26, 39}) {
    const cv::Matx33d back = Motion(frame / 25.0, 6, 0.1).inv();
    for (const cv::Vec3d& p :
         {cv::Vec3d(0, 0, 1), cv::Vec3d(kWidth - 1, 0, 1), cv::Vec3d(0, kHeight - 1, 1),
          cv::Vec3d(kWidth - 1, kHeight - 1, 1)}) {
      const cv::Vec3d q = back * p;
      truth = std::max(truth, std::hypot(q[0] / q[2] - p[0], q[1] / q[2] - p[1]));
    }
  }
  EXPECT_GT(truth, 100);
  EXPECT_NEAR(moved->moved_px(), truth, 2.0);
  EXPECT_EQ(moved->moved_at_frame(), 39);
  EXPECT_NE(moved->Warning().find("calibration.camera: registered"), std::string::npos)
      << moved->Warning();
  const fs::path still = Film("divelab_check_still", 0, 0, 13);
  const auto kept = check(still);
  EXPECT_LT(kept->moved_px(), 1.0);
  EXPECT_TRUE(kept->Warning().empty()) << kept->Warning();
  fs::remove(pan);
  fs::remove(still);
}

// A camera carried sideways past two depths: the far wall (the top 60 % of
// the picture) slides 2 px a frame, the near things (the bottom 40 %)
// 5 px. No turn holds both; the warning names the parallax.
TEST(CameraRegistration, ACameraMovingSidewaysIsWarnedOfItsParallax) {
  const fs::path path =
      fs::temp_directory_path() / ("divelab_parallax_" + std::to_string(::getpid()) + ".avi");
  {
    cv::VideoWriter out(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25,
                        {kWidth, kHeight});
    const cv::Mat world = World();
    cv::Mat near;
    cv::flip(world, near, -1);  // another texture for the near layer
    const int split = kHeight * 6 / 10;
    for (int i = 0; i < 40; ++i) {
      cv::Mat frame(kHeight, kWidth, CV_8UC3);
      world(cv::Rect(2 * i, 0, kWidth, split)).copyTo(frame(cv::Rect(0, 0, kWidth, split)));
      near(cv::Rect(5 * i, split, kWidth, kHeight - split))
          .copyTo(frame(cv::Rect(0, split, kWidth, kHeight - split)));
      out.write(frame);
    }
  }
  const CameraRegistration r = RegisterCamera(path, {}, {}, {});
  fs::remove(path);
  EXPECT_GT(r.parallax_frames.size(), 10u);
  const bool warned = std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
    return w.find("parallax") != std::string::npos;
  });
  EXPECT_TRUE(warned);
}

}  // namespace turning
}  // namespace
}  // namespace divelab::capture
