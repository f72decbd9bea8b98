#include "capture/camera_registration.h"

#include <fmt/format.h>

#include <ceres/ceres.h>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/frame_prefetcher.h"
#include "core/error.h"

namespace divelab::capture {
namespace internal {
// A frame's features (not in the anonymous namespace: CameraMotionCheck's
// state holds the first frame's).
struct Features {
  std::vector<cv::Point2d> points;  // undistorted
  cv::Mat descriptors;
};
}  // namespace internal

namespace {
using internal::Features;

// The aperture problem: a point on a straight edge (the water's edge, the
// board's top, a lane line, uniform in a rendered or blurred picture) is
// found again anywhere along the edge, so its match says nothing about the
// motion along it, and a RANSAC threshold of a pixel or two lets it through.
// Such matches hold the picture's scale along the edge near 1 whatever the
// zoom (a 456x256 pan's horizontal scale 10 % astray, the turn model's focal
// length half the true one). So a feature is kept only where the image's
// structure tensor over its patch has both directions: its smaller
// eigenvalue at least kCornerRatio of the larger.
constexpr double kCornerRatio = 0.15;
bool IsCorner(const cv::Mat& grey, const cv::KeyPoint& k) {
  const int half = std::max(3, static_cast<int>(std::lround(k.size / 8)));
  const int cx = static_cast<int>(std::lround(k.pt.x)), cy = static_cast<int>(std::lround(k.pt.y));
  if (cx - half - 1 < 0 || cy - half - 1 < 0 || cx + half + 1 >= grey.cols ||
      cy + half + 1 >= grey.rows)
    return false;
  double xx = 0, yy = 0, xy = 0;
  for (int y = cy - half; y <= cy + half; ++y) {
    const uchar* row = grey.ptr<uchar>(y);
    const uchar* up = grey.ptr<uchar>(y - 1);
    const uchar* down = grey.ptr<uchar>(y + 1);
    for (int x = cx - half; x <= cx + half; ++x) {
      const double gx = 0.5 * (row[x + 1] - row[x - 1]), gy = 0.5 * (down[x] - up[x]);
      xx += gx * gx;
      yy += gy * gy;
      xy += gx * gy;
    }
  }
  const double mean = 0.5 * (xx + yy);
  const double spread = std::sqrt(std::max(0.0, mean * mean - (xx * yy - xy * xy)));
  return mean - spread >= kCornerRatio * (mean + spread) && mean > 0;
}

Features Detect(const cv::Ptr<cv::ORB>& orb, int per_cell, const cv::Mat& image,
                const Intrinsics& lens) {
  cv::Mat grey;
  if (image.channels() == 3)
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else
    grey = image;
  // Spread over the picture: the strongest corners of a few high-contrast
  // things (a pole of tags) would take most of the features and hold the
  // homography only near them, leaving the picture's far side (the board,
  // the stands) free to drift by tens of pixels. So many corners are found
  // and each cell of an 8 x 6 grid keeps its strongest share.
  std::vector<cv::KeyPoint> found;
  orb->detect(grey, found);
  constexpr int kColumns = 8, kRows = 6;
  std::vector<std::vector<cv::KeyPoint>> cells(kColumns * kRows);
  for (const auto& k : found) {
    if (!IsCorner(grey, k)) continue;
    const int cx = std::clamp(static_cast<int>(k.pt.x * kColumns / grey.cols), 0, kColumns - 1);
    const int cy = std::clamp(static_cast<int>(k.pt.y * kRows / grey.rows), 0, kRows - 1);
    cells[static_cast<size_t>(cy * kColumns + cx)].push_back(k);
  }
  std::vector<cv::KeyPoint> keys;
  const int share = std::max(8, per_cell);
  for (auto& cell : cells) {
    cv::KeyPointsFilter::retainBest(cell, share);
    keys.insert(keys.end(), cell.begin(), cell.end());
  }
  Features f;
  orb->compute(grey, keys, f.descriptors);
  std::vector<cv::Point2d> raw;
  raw.reserve(keys.size());
  for (const auto& k : keys) raw.emplace_back(k.pt.x, k.pt.y);
  f.points = lens.valid() ? UndistortPoints(lens, raw) : raw;
  return f;
}

// The feature finder of RegisterCamera and CameraMotionCheck. Four times
// the corners wanted, then spread (Detect); a low FAST threshold finds the
// faint texture of walls and water too. Four pyramid levels (scales to
// 1.2^3 = 1.7 times the first frame's; a frame zoomed further is matched
// through the one before it): with eight the registration took 2.06 s on
// BM_Register and 1.43 s with four, the rendered pans' static points as
// close (1.80 and 1.76 px at 1280x720); with three, 2.14 px.
cv::Ptr<cv::ORB> MakeOrb(const RegistrationOptions& o) {
  return cv::ORB::create(4 * o.features, 1.2f, 4, 31, 0, 2, cv::ORB::HARRIS_SCORE, 31, 8);
}

struct Fit {
  cv::Matx33d h = cv::Matx33d::eye();  // from -> to
  int inliers = 0;
  double rms_px = 0;
  std::vector<cv::Point2d> from, to;          // the inliers
  std::vector<cv::Point2d> all_from, all_to;  // every match that passed the ratio test
};

// An ORB descriptor's 256 bits as four words.
using Bits = std::array<std::uint64_t, 4>;
std::vector<Bits> Words(const cv::Mat& descriptors) {
  if (descriptors.type() != CV_8U || descriptors.cols != static_cast<int>(sizeof(Bits)))
    throw InternalError("ORB descriptors are expected as rows of 32 bytes");
  std::vector<Bits> words(static_cast<size_t>(descriptors.rows));
  for (int i = 0; i < descriptors.rows; ++i)
    std::memcpy(words[static_cast<size_t>(i)].data(), descriptors.ptr(i), sizeof(Bits));
  return words;
}

// The nearest and the second nearest of `train` to each of `query`, by
// Hamming distance. Written out rather than cv::BFMatcher's knnMatch, which
// calls a dispatched distance function per pair (about 9 ns a pair here,
// 3.3 ms for two frames of 600 features, a third of the registration's
// time); cloned for the POPCNT instruction, which baseline x86-64 code may
// not assume, so each pair is a few cycles.
struct Nearest {
  size_t at = 0;
  int distance = std::numeric_limits<int>::max(), second = std::numeric_limits<int>::max();
};
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("popcnt", "default")))
#endif
void FindNearest(const std::vector<Bits>& query, const std::vector<Bits>& train,
                 std::vector<Nearest>& out) {
  out.assign(query.size(), Nearest{});
  for (size_t i = 0; i < query.size(); ++i) {
    const Bits& q = query[i];
    Nearest n;
    for (size_t j = 0; j < train.size(); ++j) {
      const Bits& t = train[j];
      const int d = std::popcount(q[0] ^ t[0]) + std::popcount(q[1] ^ t[1]) +
                    std::popcount(q[2] ^ t[2]) + std::popcount(q[3] ^ t[3]);
      if (d < n.distance) {
        n.second = n.distance;
        n.distance = d;
        n.at = j;
      } else if (d < n.second) {
        n.second = d;
      }
    }
    out[i] = n;
  }
}

// The homography taking `from`'s features onto `to`'s: each feature's
// nearest descriptor in `to`, kept where it is nearer than the second
// nearest by Lowe's ratio (0.8), then RANSAC. The ratio test reads only the
// two distances and a tie for the nearest fails it, so the matches are the
// ones knnMatch gave.
Fit Match(const Features& from, const Features& to, const RegistrationOptions& o) {
  Fit fit;
  if (from.descriptors.empty() || to.descriptors.empty()) return fit;
  std::vector<Nearest> nearest;
  FindNearest(Words(from.descriptors), Words(to.descriptors), nearest);
  std::vector<cv::Point2f> a, b;
  for (size_t i = 0; i < nearest.size(); ++i) {
    const Nearest& n = nearest[i];
    if (to.descriptors.rows < 2 ||
        static_cast<float>(n.distance) >= 0.8f * static_cast<float>(n.second))
      continue;
    a.emplace_back(from.points[i]);
    b.emplace_back(to.points[n.at]);
  }
  for (size_t i = 0; i < a.size(); ++i) {
    fit.all_from.emplace_back(a[i]);
    fit.all_to.emplace_back(b[i]);
  }
  if (static_cast<int>(a.size()) < o.min_inliers) return fit;
  cv::Mat mask;
  const cv::Mat h = cv::findHomography(a, b, cv::RANSAC, o.ransac_threshold_px, mask, 4000, 0.999);
  if (h.empty()) return fit;
  fit.h = cv::Matx33d(h);
  double sum = 0;
  for (int i = 0; i < mask.rows; ++i) {
    if (!mask.at<uchar>(i)) continue;
    const cv::Point2d e = Apply(fit.h, cv::Point2d(a[static_cast<size_t>(i)])) -
                          cv::Point2d(b[static_cast<size_t>(i)]);
    sum += e.dot(e);
    ++fit.inliers;
    fit.from.emplace_back(a[static_cast<size_t>(i)]);
    fit.to.emplace_back(b[static_cast<size_t>(i)]);
  }
  fit.rms_px = fit.inliers > 0 ? std::sqrt(sum / fit.inliers) : 0;
  return fit;
}

// A camera on a pan-and-tilt head, zooming: a frame's pixel p goes to the
// first frame's K R K_s^-1 p, K the first frame's camera matrix (focal f,
// the picture's centre), K_s its focal zoomed by s, R the tilt and the pan.
// Two angles and a zoom per frame and one focal length for all: the eight
// free numbers of a homography, or a roll besides, let the few features of
// a pool (a pole of tags, the board, the water's edge) leave the picture's
// far side loose by tens of pixels (a roll of 1 deg is 11 px at the edge of
// a 1280 px picture), which the features did not pin.
struct TurnResidual {
  TurnResidual(cv::Point2d from, cv::Point2d to, cv::Point2d centre)
      : from_(from), to_(to), centre_(centre) {}
  template <typename T>
  bool operator()(const T* turn, const T* zoom, const T* focal, T* residual) const {
    const T& f = focal[0];
    const T fs = f * zoom[0];
    const T x = (T(from_.x) - T(centre_.x)) / fs, y = (T(from_.y) - T(centre_.y)) / fs;
    // Tilt about the camera's horizontal axis, then pan about its vertical.
    const T ct = cos(turn[0]), st = sin(turn[0]), cp = cos(turn[1]), sp = sin(turn[1]);
    const T y1 = ct * y - st, z1 = st * y + ct;
    const T turned[3] = {cp * x + sp * z1, y1, -sp * x + cp * z1};
    residual[0] = f * turned[0] / turned[2] + T(centre_.x) - T(to_.x);
    residual[1] = f * turned[1] / turned[2] + T(centre_.y) - T(to_.y);
    return true;
  }

 private:
  cv::Point2d from_, to_, centre_;
};

// A frame registered only through the one before it (the first frame's view
// left behind): its features and their matches in the previous frame must
// land on the same pixel of the first frame, each through its own frame's
// turn. Without this such frames were held by the smoothness alone, which
// extrapolates the last matched frames' turn (8 px astray at the corners of
// a 456x256 pan after a second).
struct StepResidual {
  StepResidual(cv::Point2d here, cv::Point2d before, cv::Point2d centre)
      : here_(here, centre), before_(before, centre) {}
  template <typename T>
  bool operator()(const T* turn, const T* zoom, const T* turn_before, const T* zoom_before,
                  const T* focal, T* residual) const {
    T a[2], b[2];
    here_(turn, zoom, focal, a);
    before_(turn_before, zoom_before, focal, b);
    residual[0] = a[0] - b[0];
    residual[1] = a[1] - b[1];
    return true;
  }

 private:
  // Each end as a match to the origin (0, 0): its residual is where it lands.
  struct End {
    End(cv::Point2d p, cv::Point2d centre) : turn(p, cv::Point2d(0, 0), centre) {}
    template <typename T>
    void operator()(const T* t, const T* z, const T* f, T* out) const {
      turn(t, z, f, out);
    }
    TurnResidual turn;
  };
  End here_, before_;
};

// A pan-and-tilt head turns smoothly: each frame's tilt, pan and zoom
// between its neighbours', to within a second difference of kSmoothPx at
// the picture's edge (a pan accelerating at 50 deg/s^2 moves 0.1 px a frame
// squared at 100 fps, 2 px at 25 fps). A frame whose own matches are few
// (a splash, the diver across the picture) takes its turn from them.
constexpr double kSmoothPx = 1.0;
// Below this the registration's motion is the features' noise (0.2 px at
// the corners of a rendered still 1280x720 clip).
constexpr double kStillPx = 0.5;
// The focal length's guess as a prior on its logarithm (below, where it is
// added).
struct FocalPrior {
  FocalPrior(double guess, double weight) : guess_(guess), weight_(weight) {}
  template <typename T>
  bool operator()(const T* focal, T* residual) const {
    residual[0] = weight_ * log(focal[0] / guess_);
    return true;
  }

 private:
  double guess_, weight_;
};

struct SmoothTurn {
  explicit SmoothTurn(double half_width_px) : half_width_px_(half_width_px) {}
  template <typename T>
  bool operator()(const T* ta, const T* za, const T* tb, const T* zb, const T* tc, const T* zc,
                  const T* focal, T* residual) const {
    for (int i = 0; i < 2; ++i) residual[i] = focal[0] * (ta[i] - 2.0 * tb[i] + tc[i]) / kSmoothPx;
    residual[2] = half_width_px_ * (za[0] - 2.0 * zb[0] + zc[0]) / kSmoothPx;
    return true;
  }

 private:
  double half_width_px_;
};

cv::Matx33d TurnHomography(const double turn[2], double zoom, double focal, cv::Point2d c) {
  const double ct = std::cos(turn[0]), st = std::sin(turn[0]), cp = std::cos(turn[1]),
               sp = std::sin(turn[1]);
  const cv::Matx33d tilt(1, 0, 0, 0, ct, -st, 0, st, ct), pan(cp, 0, sp, 0, 1, 0, -sp, 0, cp);
  const cv::Matx33d r = pan * tilt;
  const cv::Matx33d k(focal, 0, c.x, 0, focal, c.y, 0, 0, 1);
  const cv::Matx33d ks_inv = cv::Matx33d(focal * zoom, 0, c.x, 0, focal * zoom, c.y, 0, 0, 1).inv();
  return k * r * ks_inv;
}

}  // namespace

void RegistrationOptions::Check() const {
  if (features < 200 || features > 50000)
    throw ConfigError("must be in [200, 50000]", {.key = "calibration.registration.features"});
  if (!(ransac_threshold_px > 0 && ransac_threshold_px <= 10))
    throw ConfigError("must be in (0, 10] px",
                      {.key = "calibration.registration.ransac_threshold_px"});
  if (min_inliers < 8 || min_inliers > 5000)
    throw ConfigError("must be in [8, 5000]", {.key = "calibration.registration.min_inliers"});
}

RegistrationOptions ReadRegistrationOptions(const ConfigSection& root) {
  const ConfigSection s = root.Section("calibration").Section("registration");
  RegistrationOptions o;
  o.features = s.GetInt("features", o.features);
  o.ransac_threshold_px = s.GetDouble("ransac_threshold_px", o.ransac_threshold_px);
  o.min_inliers = s.GetInt("min_inliers", o.min_inliers);
  o.Check();
  return o;
}

CameraRegistration RegisterCamera(const std::filesystem::path& video,
                                  const VideoOptions& video_options, const RegistrationOptions& o,
                                  const Intrinsics& lens) {
  o.Check();
  VideoSource source(video, video_options);
  const VideoInfo info = source.info();
  const cv::Ptr<cv::ORB> orb = MakeOrb(o);
  const int per_cell = o.features / 48;
  CameraRegistration r;
  // Each frame's matches to the first (at most kKept of them: a clip's
  // registration holds a few kilobytes a frame), for the turn model.
  constexpr size_t kKept = 150, kKeptMatches = 600;
  using Pairs = std::vector<std::pair<cv::Point2d, cv::Point2d>>;
  std::vector<Pairs> pairs, matches, steps;  // steps: a chained frame's to its keyframe
  Features first, previous;
  cv::Matx33d previous_to_first = cv::Matx33d::eye();
  const cv::Point2d centre((info.width - 1) / 2.0, (info.height - 1) / 2.0);
  // A frame's matches to the first: its RANSAC inliers (the turn model's
  // first data) and every match that passed the ratio test (the second
  // round's, kept where the first round's turn model agrees).
  const auto keep = [&](const Fit& fit, bool inliers) {
    const size_t stride = std::max<size_t>(1, fit.from.size() / kKept);
    for (size_t k = 0; inliers && k < fit.from.size(); k += stride)
      pairs.back().emplace_back(fit.from[k], fit.to[k]);
    const size_t every = std::max<size_t>(1, fit.all_from.size() / kKeptMatches);
    for (size_t k = 0; k < fit.all_from.size(); k += every)
      matches.back().emplace_back(fit.all_from[k], fit.all_to[k]);
  };
  // Decoding a frame ahead while the features of this one are found: ORB
  // leaves the second core idle for part of each frame.
  {
    FramePrefetcher frames(source, 2);
    while (auto frame = frames.Next()) {
      FrameRegistration f;
      f.frame = frame->index;
      f.time_s = frame->time_s;
      Features here = Detect(orb, per_cell, frame->image, lens);
      pairs.emplace_back();
      matches.emplace_back();
      steps.emplace_back();
      if (r.frames.empty()) {
        first = here;
        f.inliers = static_cast<int>(here.points.size());
      } else {
        Fit fit = Match(here, first, o);
        if (fit.inliers < o.min_inliers) {
          // The first frame's view is left behind: through the previous frame.
          const Fit step = Match(here, previous, o);
          if (step.inliers < o.min_inliers) {
            throw Error(
                fmt::format("frame {} cannot be registered to the ones before it ({} and {} "
                            "matches agree with one camera motion, {} needed): the camera "
                            "turns too fast, or too little in the picture stands still",
                            frame->index, fit.inliers, step.inliers, o.min_inliers),
                {.file = video.string(), .key = "calibration.camera", .frame = frame->index},
                "film with a slower pan, or lower calibration.registration.min_inliers");
          }
          const size_t stride = std::max<size_t>(1, step.from.size() / kKept);
          for (size_t k = 0; k < step.from.size(); k += stride)
            steps.back().emplace_back(step.from[k], step.to[k]);
          // Its matches to the first frame are too few for a homography of
          // its own, not for the turn model's three numbers: they hold the
          // frame to the first where they agree with it.
          keep(fit, fit.inliers >= o.min_inliers / 2);
          fit.h = previous_to_first * step.h;
          fit.inliers = step.inliers;
          fit.rms_px = step.rms_px;
          f.chained = true;
        } else {
          keep(fit, true);
        }
        f.to_first = fit.h;
        f.inliers = fit.inliers;
        f.rms_px = fit.rms_px;
      }
      previous = std::move(here);
      previous_to_first = f.to_first;
      r.frames.push_back(f);
    }
  }
  if (r.frames.empty())
    throw Error("no frame of the video could be read to register", {.file = video.string()});

  // The turn model over the frames matched to the first: one focal length,
  // each frame's tilt, pan and zoom (Ceres), tied to its neighbours by the
  // smoothness. The homographies' inliers are its data; a Huber loss keeps a
  // stray match from pulling.
  double focal = 1.2 * std::max(info.width, info.height);
  const double guess = focal;
  std::vector<std::array<double, 3>> turns(r.frames.size(), {0, 0, 1});  // tilt, pan, zoom
  // Twice: on the homographies' inliers, then on the matches the first
  // round's turn model keeps (a loose homography's inliers hold some wrong
  // matches and miss right ones at the picture's far side).
  for (int round = 0; round < 2; ++round) {
    ceres::Problem problem;
    for (size_t k = 1; k < r.frames.size(); ++k) {
      if (pairs[k].size() < static_cast<size_t>(o.min_inliers) / 2) continue;
      for (const auto& [from, to] : pairs[k]) {
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TurnResidual, 2, 2, 1, 1>(
                                     new TurnResidual(from, to, centre)),
                                 new ceres::HuberLoss(o.ransac_threshold_px), turns[k].data(),
                                 turns[k].data() + 2, &focal);
      }
    }
    for (size_t k = 1; k < r.frames.size(); ++k) {
      for (const auto& [here, before] : steps[k]) {
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<StepResidual, 2, 2, 1, 2, 1, 1>(
                                     new StepResidual(here, before, centre)),
                                 new ceres::HuberLoss(o.ransac_threshold_px), turns[k].data(),
                                 turns[k].data() + 2, turns[k - 1].data(), turns[k - 1].data() + 2,
                                 &focal);
      }
    }
    if (problem.NumResidualBlocks() == 0) break;
    const bool smooth = r.frames.size() >= 3;
    if (smooth) {
      for (size_t k = 1; k + 1 < r.frames.size(); ++k) {
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<SmoothTurn, 3, 2, 1, 2, 1, 2, 1, 1>(
                new SmoothTurn(0.5 * info.width)),
            nullptr, turns[k - 1].data(), turns[k - 1].data() + 2, turns[k].data(),
            turns[k].data() + 2, turns[k + 1].data(), turns[k + 1].data() + 2, &focal);
      }
      // The first frame is the reference.
      problem.SetParameterBlockConstant(turns[0].data());
      problem.SetParameterBlockConstant(turns[0].data() + 2);
    }
    problem.SetParameterLowerBound(&focal, 0, 0.2 * info.width);
    // The focal length shows only in the perspective of a turn (a 10 deg
    // pan stretches the picture's far side 1.5 % more than its near side),
    // which a small picture's few features barely see: left free, their
    // noise took a 456x256 pan's focal length to half the true one and its
    // horizontal scale 10 % astray. So a guess of it (a 45 deg field of
    // view) holds it, as strongly as all the data hold it elsewhere at
    // a factor e from the guess: the data move it where the turns show it
    // (a 1280x720 pan's, 1.4 % from the truth).
    const double weight = std::sqrt(static_cast<double>(problem.NumResidualBlocks()));
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<FocalPrior, 1, 1>(new FocalPrior(guess, weight)), nullptr,
        &focal);
    ceres::Solver::Options so;
    // The frames' blocks are chained by the smoothness: a sparse problem.
    so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
    so.max_num_iterations = 100;
    so.num_threads = 1;  // the same answer on any machine
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    r.focal_px = focal;
    for (size_t k = 1; k < r.frames.size(); ++k) {
      FrameRegistration& f = r.frames[k];
      const bool own = pairs[k].size() >= static_cast<size_t>(o.min_inliers) / 2;
      // A chained frame without matches to the first keeps its chain unless
      // the smoothness carries its neighbours' turn to it.
      if (!own && !(smooth && problem.HasParameterBlock(turns[k].data()))) continue;
      f.to_first = TurnHomography(turns[k].data(), turns[k][2], focal, centre);
      const auto error = [&](const std::pair<cv::Point2d, cv::Point2d>& p) {
        return cv::norm(Apply(f.to_first, p.first) - p.second);
      };
      if (round == 0) {
        Pairs kept;
        for (const auto& p : matches[k])
          if (error(p) <= o.ransac_threshold_px) kept.push_back(p);
        if (kept.size() >= static_cast<size_t>(o.min_inliers) / 2) pairs[k] = std::move(kept);
      }
      // A chained frame's matches to the first that agree with its turn
      // hold it in the second round where they are enough.
      if (pairs[k].size() < static_cast<size_t>(o.min_inliers) / 2) continue;
      double sum = 0;
      for (const auto& p : pairs[k]) sum += error(p) * error(p);
      f.rms_px = std::sqrt(sum / static_cast<double>(pairs[k].size()));
      f.inliers = static_cast<int>(pairs[k].size());
    }
  }
  // Parallax: a camera that moves sideways (a phone carried along the deck)
  // shifts the near things against the far ones, which no turn holds. The
  // turn model keeps one depth (the most features); another depth's matches
  // to the first frame are its outliers, agreeing among themselves on a
  // motion of their own that parts from the turn's more and more as the
  // camera travels. A walker or the diver gives a handful of such matches;
  // a repeated pattern (a pole of tags, one matched to its neighbour) gives
  // a motion of its own too, but a fixed period apart from the turn's, not
  // a growing one: so the second motion must be found in many frames and
  // part further from the turn the later the frame (rank correlation).
  std::vector<std::pair<double, double>> parted;  // frame index, px apart
  for (size_t k = 1; k < r.frames.size(); ++k) {
    const FrameRegistration& f = r.frames[k];
    std::vector<cv::Point2f> a, b;
    for (const auto& [from, to] : matches[k]) {
      if (cv::norm(Apply(f.to_first, from) - to) <= 3 * o.ransac_threshold_px) continue;
      a.emplace_back(from);
      b.emplace_back(to);
    }
    const size_t enough =
        std::max<size_t>(static_cast<size_t>(o.min_inliers) / 2, pairs[k].size() / 4);
    if (a.size() < std::max<size_t>(enough, 8)) continue;
    // At most 500 tries: a second motion holding a third of these matches
    // is missed in a frame 1 time in 500, and it must show in many frames;
    // the outliers of a turn alone ran the 2000 tries every frame (0.1 s a
    // clip) for nothing.
    cv::Mat mask;
    const cv::Mat h = cv::findHomography(a, b, cv::RANSAC, o.ransac_threshold_px, mask, 500, 0.99);
    if (h.empty() || static_cast<size_t>(cv::countNonZero(mask)) < enough) continue;
    std::vector<double> apart;
    for (int i = 0; i < mask.rows; ++i) {
      if (!mask.at<uchar>(i)) continue;
      const cv::Point2d p(a[static_cast<size_t>(i)]);
      apart.push_back(cv::norm(Apply(cv::Matx33d(h), p) - Apply(f.to_first, p)));
    }
    std::nth_element(apart.begin(), apart.begin() + static_cast<long>(apart.size() / 2),
                     apart.end());
    parted.emplace_back(static_cast<double>(k), apart[apart.size() / 2]);
  }
  if (parted.size() >= std::max<size_t>(5, r.frames.size() / 5)) {
    // Spearman's rank correlation of the frame and how far apart.
    const auto ranks = [&](auto value) {
      std::vector<size_t> order(parted.size());
      for (size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(),
                [&](size_t x, size_t y) { return value(parted[x]) < value(parted[y]); });
      std::vector<double> rank(parted.size());
      for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<double>(i);
      return rank;
    };
    const auto rf = ranks([](const auto& p) { return p.first; });
    const auto rd = ranks([](const auto& p) { return p.second; });
    const double n = static_cast<double>(parted.size());
    double d2 = 0;
    for (size_t i = 0; i < parted.size(); ++i) d2 += (rf[i] - rd[i]) * (rf[i] - rd[i]);
    const double rho = 1 - 6 * d2 / (n * (n * n - 1));
    if (rho >= 0.7) {
      double most = 0;
      for (const auto& p : parted) most = std::max(most, p.second);
      for (const auto& p : parted)
        r.parallax_frames.push_back(r.frames[static_cast<size_t>(p.first)].frame);
      r.warnings.push_back(fmt::format(
          "the picture moves two ways in {} of {} frames, parting by up to {:.0f} px as the clip "
          "goes on: the camera moved sideways, not only turned, and the near and far things "
          "shift against each other (parallax), which no registration holds; the plane of the "
          "dive is registered only as well as its own features led. Film from a tripod head "
          "that turns, or from a fixed camera (calibration.camera static)",
          parted.size(), r.frames.size(), most));
    }
  }
  // A camera that did not move: its frames are the first frame's exactly,
  // not a few tenths of a pixel of noise in the features (no drift).
  double moved_px = 0;
  for (const FrameRegistration& f : r.frames) {
    for (const cv::Point2d corner : {cv::Point2d(0, 0), cv::Point2d(2 * centre.x, 0),
                                     cv::Point2d(0, 2 * centre.y), 2 * centre}) {
      moved_px = std::max(moved_px, cv::norm(Apply(f.to_first, corner) - corner));
    }
  }
  if (moved_px < kStillPx) {
    for (FrameRegistration& f : r.frames) f.to_first = cv::Matx33d::eye();
    r.warnings.push_back(fmt::format(
        "the camera did not move (its picture's corners stay within {:.2f} px of the first "
        "frame's): calibration.camera static would do",
        moved_px));
  }
  for (const FrameRegistration& f : r.frames)
    r.largest_motion_px =
        std::max(r.largest_motion_px, cv::norm(Apply(f.to_first, centre) - centre));
  if (!source.warning().empty()) r.warnings.push_back(source.warning());
  return r;
}

struct CameraMotionCheck::State {
  RegistrationOptions options;
  Intrinsics lens;
  double every_s = 0.5;
  cv::Ptr<cv::ORB> orb;
  Features first;
  bool have_first = false;
  double next_s = 0;
  double moved_px = 0;
  long moved_at = -1;
};

CameraMotionCheck::CameraMotionCheck(const RegistrationOptions& options, const Intrinsics& lens,
                                     double every_s)
    : state_(std::make_unique<State>()) {
  options.Check();
  state_->options = options;
  state_->lens = lens;
  state_->every_s = every_s;
  state_->orb = MakeOrb(options);
}

CameraMotionCheck::~CameraMotionCheck() = default;

void CameraMotionCheck::Look(const cv::Mat& image, long frame, double time_s) {
  State& s = *state_;
  if (s.have_first && time_s < s.next_s) return;
  s.next_s = time_s + s.every_s;
  // Half size past 1000 px across: a quarter of the work (16 ms a look at
  // 1280x720 in full), a pixel of precision at most against a 5 px limit.
  // (The lens model is for the full picture: undistorted at full size.)
  const bool halve = image.cols >= 1000 && !s.lens.valid();
  cv::Mat small;
  if (halve) cv::resize(image, small, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  const cv::Mat& looked = halve ? small : image;
  const double scale = halve ? 2.0 : 1.0;
  Features here = Detect(s.orb, s.options.features / 48, looked, s.lens);
  if (!s.have_first) {
    s.first = std::move(here);
    s.have_first = true;
    return;
  }
  // Too few matches to the first (a cut, a splash across the picture) is
  // not a measure of motion: left out.
  const Fit fit = Match(here, s.first, s.options);
  if (fit.inliers < s.options.min_inliers) return;
  const double w = looked.cols - 1, h = looked.rows - 1;
  for (const cv::Point2d corner :
       {cv::Point2d(0, 0), cv::Point2d(w, 0), cv::Point2d(0, h), cv::Point2d(w, h)}) {
    const double moved = scale * cv::norm(Apply(fit.h, corner) - corner);
    if (moved > s.moved_px) {
      s.moved_px = moved;
      s.moved_at = frame;
    }
  }
}

double CameraMotionCheck::moved_px() const { return state_->moved_px; }
long CameraMotionCheck::moved_at_frame() const { return state_->moved_at; }

std::string CameraMotionCheck::Warning(double limit_px) const {
  if (!(state_->moved_px > limit_px)) return "";
  return fmt::format(
      "{} {:.0f} px against the first frame's (frame {}): the camera "
      "turned, zoomed or was moved, but calibration.camera is static, so every frame is read "
      "through the first frame's scale and position and the diver's motion includes the "
      "camera's. For a camera that pans or zooms set calibration.camera: registered; film from a "
      "fixed tripod for static",
      kWarningStart, state_->moved_px, state_->moved_at);
}

void ExtendToEveryFrame(const CameraRegistration& registration, CalibrationResult& r) {
  r.moving_camera = true;
  r.registered_camera = true;
  r.frames.clear();
  r.registration_focal_px = registration.focal_px;
  for (const auto& f : registration.frames) {
    r.frames.push_back({f.frame, f.time_s, f.inliers, true, r.pixel_to_plane * f.to_first});
    r.registration_rms_px = std::max(r.registration_rms_px, f.rms_px);
  }
  const long chained = std::count_if(registration.frames.begin(), registration.frames.end(),
                                     [](const FrameRegistration& f) { return f.chained; });
  if (chained > 0) {
    r.warnings.push_back(fmt::format(
        "the camera's view moved so far from the first frame's that {} frame(s) are registered "
        "through the frames before them (their error adds up)",
        chained));
  }
  for (const auto& w : registration.warnings) r.warnings.push_back(w);
}

}  // namespace divelab::capture
