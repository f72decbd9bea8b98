// The pictures of the report: key frames (JPEG, for the page) and the
// overlay video. Both stream the analysed video once; no frame is kept but
// the key frames' small copies.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <csignal>
#include <cstdio>
#include <deque>
#include <set>

#include <fmt/format.h>

#include "capture/video_source.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "report/report.h"
#include "report/report_internal.h"

namespace divelab::report {
namespace fs = std::filesystem;

namespace {

std::string PhaseLabel(const std::string& phase) {
  if (phase == "hurdle") return "hurdle";
  if (phase == "contact") return "board contact";
  if (phase == "flight") return "flight";
  if (phase == "after") return "after the flight";
  return phase;
}

void Caption(cv::Mat& image, const std::string& text, cv::Point org, double scale) {
  cv::putText(image, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0},
              std::max(3, static_cast<int>(4 * scale)), cv::LINE_AA);
  cv::putText(image, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, {255, 255, 255},
              std::max(1, static_cast<int>(1.5 * scale)), cv::LINE_AA);
}

}  // namespace

std::vector<KeyFrame> DrawKeyFrames(const fs::path& dir, const nlohmann::ordered_json& data,
                                    const fs::path& video, const ReportOptions& options) {
  return DrawKeyFrames(LoadFrameTracks(dir, data), data, video, options);
}

std::vector<KeyFrame> DrawKeyFrames(const FrameTracks& tracks, const nlohmann::ordered_json& data,
                                    const fs::path& video, const ReportOptions& options) {
  std::map<long, std::vector<const nlohmann::ordered_json*>> wanted;
  for (const auto& e : data["events"]) wanted[e["frame"].get<long>()].push_back(&e);
  std::vector<KeyFrame> out;
  if (wanted.empty()) return out;
  // Only the key frames get their picture decoded into BGR; without trimming
  // a frame's index is the number of frames read before it.
  capture::VideoSource source(video, capture::VideoOptions{});
  const long last = wanted.rbegin()->first;
  while (auto f = source.Next(wanted.count(source.frames_read()) > 0)) {
    if (f->index > last) break;
    const auto it = wanted.find(f->index);
    if (it == wanted.end() || f->image.empty()) continue;
    // The picture around the diver: the pose's box with a body's length of
    // margin (a coach wants the joints, not the pool), the whole frame
    // without a pose.
    const auto* fr = tracks.At(f->index);
    cv::Rect crop(0, 0, f->image.cols, f->image.rows);
    if (fr) {
      double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
      for (const auto& p : fr->points)
        if (p)
          x0 = std::min(x0, p->x_px), y0 = std::min(y0, p->y_px), x1 = std::max(x1, p->x_px),
          y1 = std::max(y1, p->y_px);
      if (x1 > x0 && y1 > y0) {
        const double size = std::max({x1 - x0, y1 - y0, 80.0}) * 1.8;
        const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
        // 4:3 pictures, as wide as tall enough for the body turned any way.
        const double w = std::min<double>(f->image.cols, size * 4 / 3);
        const double h = std::min<double>(f->image.rows, size);
        const double left = std::clamp(cx - w / 2, 0.0, f->image.cols - w);
        const double top = std::clamp(cy - h / 2, 0.0, f->image.rows - h);
        crop = cv::Rect(static_cast<int>(left), static_cast<int>(top), static_cast<int>(w),
                        static_cast<int>(h)) &
               cv::Rect(0, 0, f->image.cols, f->image.rows);
      }
    }
    const double scale = static_cast<double>(options.key_frame_width_px) / crop.width;
    cv::Mat small;
    cv::resize(f->image(crop), small, {}, scale, scale,
               scale < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
    if (fr) DrawPose(small, *fr, crop.tl(), scale, true, tracks.near_side == "l");
    // The analysis's clock (it may re-time the video: video.frame_rate_hz).
    const double time_s = fr ? fr->time_s : f->time_s;
    for (const auto* e : it->second) {
      cv::Mat picture = small.clone();
      Caption(picture,
              fmt::format("{}  t = {:.3f} s  frame {}", (*e)["label"].get<std::string>(), time_s,
                          f->index),
              {10, 24}, 0.6);
      std::vector<uchar> jpeg;
      cv::imencode(".jpg", picture, jpeg, {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality});
      out.push_back({(*e)["id"].get<std::string>(), (*e)["label"].get<std::string>(), f->index,
                     time_s, std::string(jpeg.begin(), jpeg.end())});
    }
  }
  // In the order of the events, as the page shows them.
  std::vector<KeyFrame> ordered;
  for (const auto& e : data["events"])
    for (const auto& k : out)
      if (k.event == e["id"].get<std::string>()) ordered.push_back(k);
  return ordered;
}

namespace {

// Frames out to the ffmpeg program (H.264; x264 is deterministic for a fixed
// thread count, so two encoder threads on any machine give the same bytes
// every run, in 60 % of one thread's time), or to OpenCV's writer when ffmpeg
// is not installed.
class OverlayWriter {
 public:
  OverlayWriter(const fs::path& tmp, cv::Size size, double rate_hz) : size_(size) {
    if (const auto ffmpeg = FindProgram({"ffmpeg"})) {
      const std::string cmd = fmt::format(
          "'{}' -loglevel error -y -f rawvideo -pix_fmt yuv420p -s {}x{} -r {:.6f} -i - -an "
          "-c:v libx264 -preset veryfast -crf 23 -pix_fmt yuv420p -threads 2 -x264-params "
          "threads=2 -fflags +bitexact -flags:v +bitexact -map_metadata -1 -movflags +faststart "
          "-f mp4 '{}'",
          ffmpeg->string(), size.width, size.height, rate_hz, tmp.string());
      if (tmp.string().find('\'') == std::string::npos) pipe_ = popen(cmd.c_str(), "w");
    }
    if (!pipe_) {
      writer_.open(tmp.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'),
                   rate_hz, size);
      if (!writer_.isOpened())
        writer_.open(tmp.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                     rate_hz, size);
      if (!writer_.isOpened())
        throw ResourceError("cannot write the overlay video " + tmp.string(), {},
                            "install ffmpeg, or leave the overlay out (--no-overlay)");
    }
  }
  ~OverlayWriter() {
    if (pipe_) pclose(pipe_);
  }
  OverlayWriter(const OverlayWriter&) = delete;
  OverlayWriter& operator=(const OverlayWriter&) = delete;

  void Write(const cv::Mat& frame) {
    if (pipe_) {
      // Converted here, on OpenCV's vectorised and threaded code, rather than
      // by ffmpeg's single-threaded scaler: half the bytes through the pipe
      // and a third less of the overlay's time (measured on the demo dive).
      cv::cvtColor(frame, yuv_, cv::COLOR_BGR2YUV_I420);
      const size_t bytes = yuv_.total() * yuv_.elemSize();
      if (fwrite(yuv_.data, 1, bytes, pipe_) != bytes) failed_ = true;
    } else {
      writer_.write(frame);
    }
  }
  void Finish() {
    if (pipe_) {
      const int rc = pclose(pipe_);
      pipe_ = nullptr;
      if (rc != 0 || failed_)
        throw ResourceError("the ffmpeg program failed writing the overlay video", {},
                            "check the disk space and that ffmpeg has libx264 (Debian's does)");
    } else {
      writer_.release();
    }
  }

 private:
  cv::Size size_;
  FILE* pipe_ = nullptr;
  cv::VideoWriter writer_;
  cv::Mat yuv_;  // the frame as the pipe takes it (planar 4:2:0)
  bool failed_ = false;
};

}  // namespace

void WriteOverlayVideo(const fs::path& dir, const nlohmann::ordered_json& data,
                       const fs::path& video, const ReportOptions& options, const fs::path& out) {
  WriteOverlayVideo(LoadFrameTracks(dir, data), video, options, out);
}

void WriteOverlayVideo(const FrameTracks& tracks, const fs::path& video,
                       const ReportOptions& options, const fs::path& out) {
  capture::VideoSource source(video, capture::VideoOptions{});
  const auto& info = source.info();
  const cv::Size size(info.width - info.width % 2, info.height - info.height % 2);
  // Unique: two reports of one folder must not write one temporary file.
  const fs::path tmp = TemporarySibling(out);
  // A reader that goes away must be an error we report, not a signal that kills us.
  const auto old_sigpipe = std::signal(SIGPIPE, SIG_IGN);
  try {
    OverlayWriter writer(tmp, size, info.rate_hz > 0 ? info.rate_hz : 30.0);
    std::deque<std::pair<double, cv::Point2d>> trace;
    const double line = std::max(1.0, info.width / 640.0);
    while (auto f = source.Next(true)) {
      cv::Mat image = f->image(cv::Rect({0, 0}, size));
      const auto* fr = tracks.At(f->index);
      // The analysis's clock where it has the frame (it may re-time the video).
      const double now = fr ? fr->time_s : f->time_s;
      if (fr && fr->cg_px) trace.emplace_back(now, *fr->cg_px);
      while (!trace.empty() && trace.front().first < now - options.cg_trace_s) trace.pop_front();
      for (size_t i = 1; i < trace.size(); ++i)
        cv::line(image, trace[i - 1].second, trace[i].second, {255, 255, 0},
                 static_cast<int>(std::lround(line)), cv::LINE_AA);
      // The fitted parabola ahead of the diver, half a second on.
      const auto& fl = tracks.flight;
      if (fl.valid && now >= fl.takeoff_time_s && now <= fl.end_time_s) {
        std::vector<cv::Point> ahead;
        for (double dt = 0; dt <= 0.5; dt += 0.02) {
          const double t = now + dt - fl.takeoff_time_s;
          if (now + dt > fl.end_time_s) break;
          if (const auto p = tracks.ToPixel(fl.x_m + fl.vx * t,
                                            fl.y_m + fl.vy * t - 0.5 * fl.g * t * t, f->index))
            ahead.emplace_back(static_cast<int>(std::lround(p->x)),
                               static_cast<int>(std::lround(p->y)));
        }
        for (size_t i = 1; i < ahead.size(); i += 2)
          cv::line(image, ahead[i - 1], ahead[i], {0, 215, 255}, static_cast<int>(line),
                   cv::LINE_AA);
      }
      if (fr) {
        DrawPose(image, *fr, {0, 0}, 1.0, false, tracks.near_side == "l");
        if (fr->board_tip_px) {
          cv::drawMarker(image, *fr->board_tip_px, {255, 0, 255}, cv::MARKER_TRIANGLE_UP,
                         static_cast<int>(14 * line), static_cast<int>(line), cv::LINE_AA);
        }
      }
      // A registered camera: where the first frame's view is in this one
      // (the frame every landmark is carried to), and how far it moved.
      std::string moved;
      if (tracks.calibration && tracks.calibration->registered_camera) {
        const auto& c = *tracks.calibration;
        std::vector<cv::Point> view;
        double shift = 0;
        const cv::Point2d centre(0.5 * info.width, 0.5 * info.height);
        for (const cv::Point2d corner :
             {cv::Point2d(0, 0), cv::Point2d(info.width, 0), cv::Point2d(info.width, info.height),
              cv::Point2d(0, info.height), centre}) {
          const auto p = c.PlaneToPixel(c.PixelToPlane(corner, -1), f->index);
          if (!p) break;
          if (corner == centre)
            shift = cv::norm(*p - centre);
          else
            view.emplace_back(static_cast<int>(std::lround(p->x)),
                              static_cast<int>(std::lround(p->y)));
        }
        if (view.size() == 4) {
          cv::polylines(image, view, true, {200, 200, 200}, static_cast<int>(line), cv::LINE_AA);
          moved = fmt::format("camera moved {:.0f} px", shift);
        }
      }
      const std::string phase = fr && !fr->phase.empty() ? PhaseLabel(fr->phase) : "no pose";
      Caption(image, fmt::format("{}   t = {:.2f} s   frame {}", phase, now, f->index),
              {static_cast<int>(12 * line), static_cast<int>(30 * line)}, 0.7 * line);
      if (!moved.empty())
        Caption(image, moved, {static_cast<int>(12 * line), static_cast<int>(58 * line)},
                0.6 * line);
      writer.Write(image);
    }
    writer.Finish();
  } catch (...) {
    std::signal(SIGPIPE, old_sigpipe);
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::signal(SIGPIPE, old_sigpipe);
  MoveIntoPlace(tmp, out);
}

}  // namespace divelab::report
