// Streaming video input: timestamps, rate override, trimming, bad files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <fmt/format.h>
#include "capture/frame_prefetcher.h"
#include "capture/video_source.h"

#include "core/error.h"
#include "tests/support/error_of.h"

namespace divelab::capture {
namespace {

class VideoFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("divelab_video_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // A video whose frame i shows the number i as a bar of i*4 pixels.
  std::filesystem::path Write(const std::string& name, int frames, double fps,
                              const char* fourcc = "MJPG") {
    const auto path = dir_ / name;
    cv::VideoWriter w(path.string(), cv::CAP_FFMPEG,
                      cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), fps,
                      cv::Size(320, 240));
    EXPECT_TRUE(w.isOpened());
    for (int i = 0; i < frames; ++i) {
      cv::Mat3b m(240, 320, cv::Vec3b(30, 30, 30));
      cv::rectangle(m, cv::Rect(0, 100, 4 * i + 1, 40), cv::Scalar(255, 255, 255), cv::FILLED);
      w.write(m);
    }
    return path;
  }
  std::filesystem::path dir_;
};

using divelab::testing_support::ErrorOf;

TEST_F(VideoFiles, ReadsEveryFrameWithItsTimestamp) {
  const auto path = Write("a.avi", 40, 100.0);
  VideoSource v(path, {});
  EXPECT_EQ(v.info().width, 320);
  EXPECT_DOUBLE_EQ(v.info().container_rate_hz, 100.0);
  long n = 0;
  while (auto f = v.Next()) {
    EXPECT_EQ(f->index, n);
    EXPECT_NEAR(f->time_s, n / 100.0, 1e-6);
    // The right frame: its bar is 4 * index + 1 pixels long.
    const cv::Mat row = f->image.row(120);
    int bright = 0;
    for (int x = 0; x < 320; ++x) bright += row.at<cv::Vec3b>(0, x)[0] > 128;
    EXPECT_NEAR(bright, 4 * n + 1, 2);
    ++n;
  }
  EXPECT_EQ(n, 40);
  EXPECT_TRUE(v.warning().empty());
}

// Read ahead on a thread: the same frames, in order, as reading directly;
// the end stays the end.
TEST_F(VideoFiles, PrefetchingGivesTheSameFramesInOrder) {
  const auto path = Write("p.avi", 25, 50.0);
  VideoSource direct(path, {}), ahead(path, {});
  FramePrefetcher frames(ahead, 2);
  long n = 0;
  while (auto want = direct.Next()) {
    const auto got = frames.Next();
    ASSERT_TRUE(got.has_value()) << "frame " << n;
    EXPECT_EQ(got->index, want->index);
    EXPECT_DOUBLE_EQ(got->time_s, want->time_s);
    EXPECT_EQ(cv::norm(got->image, want->image, cv::NORM_INF), 0.0) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, 25);
  EXPECT_FALSE(frames.Next().has_value());
  EXPECT_FALSE(frames.Next().has_value());
  EXPECT_EQ(frames.frames_read(), 25);
}

// A consumer that stops early (an error in a later stage) must not leave the
// reader blocked on a full queue.
TEST_F(VideoFiles, APrefetcherLeftEarlyStopsItsReader) {
  const auto path = Write("q.avi", 40, 50.0);
  VideoSource source(path, {});
  {
    FramePrefetcher frames(source, 3);
    for (int i = 0; i < 2; ++i) ASSERT_TRUE(frames.Next().has_value());
  }                                            // joins here; a hang fails the test by its timeout
  EXPECT_LE(source.frames_read(), 2 + 3 + 1);  // read ahead by the queue's size at most
}

TEST_F(VideoFiles, AFrameRateOverrideRescalesTheClock) {
  // High-speed footage stored at 25 fps, really filmed at 100.
  const auto path = Write("slow.avi", 20, 25.0);
  VideoOptions o;
  o.frame_rate_hz = 100;
  VideoSource v(path, o);
  std::vector<double> t;
  while (auto f = v.Next()) t.push_back(f->time_s);
  ASSERT_EQ(t.size(), 20u);
  EXPECT_NEAR(t[19], 19 / 100.0, 1e-6);
}

TEST_F(VideoFiles, TrimsByFrameAndByTime) {
  const auto path = Write("a.avi", 50, 50.0);
  VideoOptions by_frame;
  by_frame.start_frame = 10;
  by_frame.end_frame = 20;
  VideoSource a(path, by_frame);
  std::vector<long> idx;
  while (auto f = a.Next()) idx.push_back(f->index);
  ASSERT_EQ(idx.size(), 10u);
  EXPECT_EQ(idx.front(), 10);
  EXPECT_EQ(idx.back(), 19);
  VideoOptions by_time;
  by_time.start_s = 0.5;
  by_time.end_s = 0.7;
  VideoSource b(path, by_time);
  std::vector<double> t;
  while (auto f = b.Next()) t.push_back(f->time_s);
  ASSERT_FALSE(t.empty());
  EXPECT_NEAR(t.front(), 0.5, 1e-6);
  EXPECT_NEAR(t.back(), 0.7, 1e-6);
}

TEST_F(VideoFiles, VariableFrameIntervalsAreKept) {
  // A file with a 0.1 s gap after frame 10 (made with the ffmpeg tool).
  if (std::system("command -v ffmpeg > /dev/null") != 0) GTEST_SKIP() << "ffmpeg not installed";
  const auto path = dir_ / "vfr.mkv";
  const std::string cmd =
      "ffmpeg -loglevel error -y -f lavfi -i testsrc=size=160x120:rate=50 -t 0.5 -vf "
      "\"setpts='(N/50+gte(N,10)*0.1)/TB'\" -fps_mode vfr -c:v libx264 " +
      path.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  VideoSource v(path, {});
  std::vector<double> t;
  while (auto f = v.Next()) t.push_back(f->time_s);
  // -t 0.5 cuts the output clock: 10 frames, the gap, 10 frames.
  ASSERT_EQ(t.size(), 20u);
  EXPECT_NEAR(t[9], 9 / 50.0, 1e-3);
  EXPECT_NEAR(t[10] - t[9], 0.02 + 0.1, 1e-3);
  EXPECT_NEAR(t[11] - t[10], 0.02, 1e-3);
  // The decoder's last frames come without a timestamp and step on.
  EXPECT_NEAR(t[19], 0.48, 1e-3);
}

TEST_F(VideoFiles, AMissingFileOrANonVideoIsAClearError) {
  EXPECT_NE(ErrorOf([&] { VideoSource(dir_ / "nope.mp4", {}); }).find("video file not found"),
            std::string::npos);
  std::ofstream(dir_ / "notes.mp4") << "these are my notes, not a video\n";
  const std::string e = ErrorOf([&] {
    VideoSource v(dir_ / "notes.mp4", {});
    v.Next();
  });
  EXPECT_TRUE(e.find("cannot open the file as a video") != std::string::npos ||
              e.find("no video stream") != std::string::npos ||
              e.find("no frames") != std::string::npos)
      << e;
  EXPECT_NE(e.find("notes.mp4"), std::string::npos);
}

TEST_F(VideoFiles, AVideoWithoutFramesIsAnError) {
  const auto path = Write("empty.avi", 0, 25.0);
  const std::string e = ErrorOf([&] {
    VideoSource v(path, {});
    while (v.Next()) {
    }
  });
  EXPECT_FALSE(e.empty());
  EXPECT_NE(e.find("empty.avi"), std::string::npos) << e;
}

TEST_F(VideoFiles, ATruncatedStreamKeepsTheFramesReadAndSaysWhereItEnded) {
  const auto path = Write("cut.avi", 60, 25.0);
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size / 2);
  VideoSource v(path, {});
  long n = 0;
  while (auto f = v.Next()) ++n;
  EXPECT_GT(n, 5);
  EXPECT_LT(n, 60);
  if (v.info().container_frame_count > n + 1) {
    EXPECT_NE(v.warning().find("truncated or corrupt"), std::string::npos) << v.warning();
    EXPECT_NE(v.warning().find(fmt::format("last good frame is {}", n - 1)), std::string::npos)
        << v.warning();
  }
}

TEST(Timestamps, GoingBackwardsIsAnErrorNamingTheFrame) {
  EXPECT_NO_THROW(CheckTimestampOrder("v.mp4", 3, 0.02, 0.03));
  try {
    CheckTimestampOrder("v.mp4", 7, 0.07, 0.05);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.context().frame, 7);
    EXPECT_NE(std::string(e.what()).find("timestamps go backwards"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("genpts"), std::string::npos);
  }
}

TEST(VideoOptionsCheck, InvalidTrimmingNamesTheKey) {
  VideoOptions o;
  o.end_frame = 0;
  try {
    o.Check();
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "video.end_frame");
  }
}

}  // namespace
}  // namespace divelab::capture
