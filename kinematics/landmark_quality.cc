#include "kinematics/landmark_quality.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "core/landmark_track.h"
#include "core/numeric.h"

namespace divelab::kinematics {
namespace {

using L = Landmark;

// The segments whose image length is checked: both arms and legs, the trunk
// to either shoulder and the neck.
struct Bone {
  L a, b;
};
constexpr std::array<Bone, 16> kBones = {{
    {L::kShoulderR, L::kElbowR},
    {L::kElbowR, L::kWristR},
    {L::kWristR, L::kFingertipR},
    {L::kShoulderL, L::kElbowL},
    {L::kElbowL, L::kWristL},
    {L::kWristL, L::kFingertipL},
    {L::kHipR, L::kKneeR},
    {L::kKneeR, L::kAnkleR},
    {L::kAnkleR, L::kToeR},
    {L::kHipR, L::kKneeL},
    {L::kKneeL, L::kAnkleL},
    {L::kAnkleL, L::kToeL},
    {L::kHipR, L::kShoulderR},
    {L::kHipR, L::kShoulderL},
    {L::kShoulderR, L::kEarR},
    {L::kShoulderL, L::kEarR},
}};

std::string FrameList(const std::vector<long>& frames) {
  std::string out;
  size_t i = 0;
  while (i < frames.size()) {
    size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
    if (!out.empty()) out += ", ";
    out += j == i ? std::to_string(frames[i]) : fmt::format("{}-{}", frames[i], frames[j]);
    i = j + 1;
  }
  return out;
}

}  // namespace

void InputOptions::Check() const {
  if (!(min_confidence >= 0 && min_confidence < 1)) {
    throw Error(fmt::format("must be in [0, 1), got {}", min_confidence),
                {.key = "input.min_confidence"});
  }
  if (!(silhouette_window_s > 0 && silhouette_window_s <= 2)) {
    throw Error(fmt::format("must be in (0, 2] s, got {}", silhouette_window_s),
                {.key = "input.silhouette_window_s"});
  }
  if (!(max_gap_s >= 0 && max_gap_s <= 1)) {
    throw Error(fmt::format("must be in [0, 1] s, got {}", max_gap_s), {.key = "input.max_gap_s"});
  }
  if (!(max_segment_stretch > 0 && max_segment_stretch <= 2)) {
    throw Error(fmt::format("must be in (0, 2], got {}", max_segment_stretch),
                {.key = "input.max_segment_stretch"});
  }
  if (!(min_segment_fraction >= 0 && min_segment_fraction < 1)) {
    throw Error(fmt::format("must be in [0, 1), got {}", min_segment_fraction),
                {.key = "input.min_segment_fraction"});
  }
  if (!(max_jump_m > 0 && max_jump_m <= 5)) {
    throw Error(fmt::format("must be in (0, 5] m, got {}", max_jump_m),
                {.key = "input.max_jump_m"});
  }
  if (!(max_landmark_acceleration_m_per_s2 >= 0 && max_landmark_acceleration_m_per_s2 <= 2000)) {
    throw Error(
        fmt::format("must be in [0, 2000] m/s^2, got {}", max_landmark_acceleration_m_per_s2),
        {.key = "input.max_landmark_acceleration_m_per_s2"});
  }
  if (!(min_leg_drop_fraction >= 0 && min_leg_drop_fraction < 1)) {
    throw Error(fmt::format("must be in [0, 1), got {}", min_leg_drop_fraction),
                {.key = "input.min_leg_drop_fraction"});
  }
  if (!(max_flight_pose_jump_deg >= 0 && max_flight_pose_jump_deg <= 180)) {
    throw Error(fmt::format("must be in [0, 180] deg, got {}", max_flight_pose_jump_deg),
                {.key = "input.max_flight_pose_jump_deg"});
  }
  if (min_landmarks_for_pose < 1 || min_landmarks_for_pose > kLandmarkCount) {
    throw Error(fmt::format("must be in [1, {}], got {}", kLandmarkCount, min_landmarks_for_pose),
                {.key = "input.min_landmarks_for_pose"});
  }
}

Landmark Counterpart(Landmark l) {
  switch (l) {
    case L::kShoulderR:
      return L::kShoulderL;
    case L::kElbowR:
      return L::kElbowL;
    case L::kWristR:
      return L::kWristL;
    case L::kFingertipR:
      return L::kFingertipL;
    case L::kShoulderL:
      return L::kShoulderR;
    case L::kElbowL:
      return L::kElbowR;
    case L::kWristL:
      return L::kWristR;
    case L::kFingertipL:
      return L::kFingertipR;
    case L::kKneeR:
      return L::kKneeL;
    case L::kAnkleR:
      return L::kAnkleL;
    case L::kToeR:
      return L::kToeL;
    case L::kKneeL:
      return L::kKneeR;
    case L::kAnkleL:
      return L::kAnkleR;
    case L::kToeL:
      return L::kToeR;
    default:
      return l;
  }
}

bool IsFarSide(Landmark l, bool near_right) {
  if (Counterpart(l) == l) return false;
  const bool right = LandmarkName(l).ends_with("_r");
  return right != near_right;
}

PreparedLandmarks PrepareLandmarks(const InputOptions& o, const LandmarkTrack& track) {
  o.Check();
  const size_t n = track.size();
  PreparedLandmarks p;
  std::array<std::vector<uint8_t>, kLandmarkCount> valid;
  for (int l = 0; l < kLandmarkCount; ++l) {
    valid[l].assign(n, 0);
    for (size_t k = 0; k < n; ++k) {
      valid[l][k] = std::isfinite(track.x_m[l][k]) && std::isfinite(track.y_m[l][k]) &&
                    track.confidence[l][k] >= o.min_confidence && !track.lost(k);
    }
  }
  auto pos = [&](L l, size_t k) {
    return std::pair{track.x_m[Index(l)][k], track.y_m[Index(l)][k]};
  };
  auto length = [&](const Bone& b, size_t k) {
    const auto [ax, ay] = pos(b.a, k);
    const auto [bx, by] = pos(b.b, k);
    return std::hypot(bx - ax, by - ay);
  };

  if (o.reject_outliers) {
    // Segment lengths: a sample whose every checked segment is impossible goes.
    std::array<double, kBones.size()> median{};
    for (size_t s = 0; s < kBones.size(); ++s) {
      std::vector<double> lengths;
      for (size_t k = 0; k < n; ++k) {
        if (valid[Index(kBones[s].a)][k] && valid[Index(kBones[s].b)][k])
          lengths.push_back(length(kBones[s], k));
      }
      median[s] = lengths.size() >= 5 ? Median(lengths) : kNaN;
    }
    for (size_t k = 0; k < n; ++k) {
      for (int round = 0; round < kLandmarkCount; ++round) {
        std::array<int, kLandmarkCount> bad{}, good{};
        for (size_t s = 0; s < kBones.size(); ++s) {
          const int a = Index(kBones[s].a), b = Index(kBones[s].b);
          if (!std::isfinite(median[s]) || !valid[a][k] || !valid[b][k]) continue;
          const double len = length(kBones[s], k);
          const bool wrong = len > (1 + o.max_segment_stretch) * median[s] ||
                             len < o.min_segment_fraction * median[s];
          (wrong ? bad : good)[a]++;
          (wrong ? bad : good)[b]++;
        }
        // Blame the landmark with the most impossible segments, and the fewest
        // possible ones (the shared end of two bad segments, not their far ends).
        int worst = -1;
        for (int l = 0; l < kLandmarkCount; ++l) {
          if (bad[l] == 0 || !valid[l][k]) continue;
          if (worst < 0 || bad[l] > bad[worst] ||
              (bad[l] == bad[worst] &&
               (good[l] < good[worst] ||
                (good[l] == good[worst] && track.confidence[l][k] < track.confidence[worst][k])))) {
            worst = l;
          }
        }
        if (worst < 0) break;
        valid[worst][k] = 0;
        ++p.outlier_samples[worst];
      }
    }
    // Continuity: far from the median of its neighbours in time, by more than
    // the pose model's error and what the motion itself can give.
    const double dt = n > 1 ? MedianFrameInterval(track.time_s) : 0;
    // The two are independent, so they add in quadrature.
    const double max_jump_m =
        std::hypot(o.max_jump_m, 1.25 * o.max_landmark_acceleration_m_per_s2 * dt * dt);
    for (int l = 0; l < kLandmarkCount; ++l) {
      std::vector<uint8_t> keep = valid[l];
      for (size_t k = 0; k < n; ++k) {
        if (!valid[l][k]) continue;
        std::vector<double> xs, ys;
        for (int d : {-2, -1, 1, 2}) {
          const long j = static_cast<long>(k) + d;
          if (j < 0 || j >= static_cast<long>(n) || !valid[l][static_cast<size_t>(j)]) continue;
          xs.push_back(track.x_m[l][static_cast<size_t>(j)]);
          ys.push_back(track.y_m[l][static_cast<size_t>(j)]);
        }
        if (xs.size() < 3) continue;
        if (std::hypot(track.x_m[l][k] - CentredMedian(xs), track.y_m[l][k] - CentredMedian(ys)) >
            max_jump_m) {
          keep[k] = 0;
          ++p.outlier_samples[l];
        }
      }
      valid[l] = keep;
    }
  }

  // Lost frames.
  p.lost.assign(n, 0);
  std::vector<long> lost_frames;
  for (size_t k = 0; k < n; ++k) {
    int count = 0;
    for (int l = 0; l < kLandmarkCount; ++l) count += valid[l][k];
    if (track.lost(k) || count < o.min_landmarks_for_pose) {
      p.lost[k] = 1;
      lost_frames.push_back(track.frame[k]);
      for (int l = 0; l < kLandmarkCount; ++l) valid[l][k] = 0;
    }
  }
  p.lost_frames = static_cast<long>(lost_frames.size());
  if (!lost_frames.empty()) {
    p.warnings.push_back(fmt::format("the person was not seen in {} frame(s): {}",
                                     lost_frames.size(), FrameList(lost_frames)));
  }
  if (p.lost_frames == static_cast<long>(n)) {
    throw Error("no frame has enough trusted landmarks", {.file = track.source},
                fmt::format("each frame needs {} landmarks with confidence >= input.min_confidence "
                            "= {}; check the landmark file",
                            o.min_landmarks_for_pose, o.min_confidence));
  }

  // The near side.
  if (o.near_side == NearSide::kAuto) {
    double right = 0, left = 0;
    for (int l = 0; l < kLandmarkCount; ++l) {
      const L c = Counterpart(static_cast<L>(l));
      if (c == static_cast<L>(l)) continue;
      double sum = 0;
      for (size_t k = 0; k < n; ++k)
        if (valid[l][k]) sum += track.confidence[l][k];
      (LandmarkName(static_cast<L>(l)).ends_with("_r") ? right : left) += sum;
    }
    p.near_right = right >= left;
  } else {
    p.near_right = o.near_side == NearSide::kRight;
  }

  for (int l = 0; l < kLandmarkCount; ++l) {
    p.x_m[l].assign(n, kNaN);
    p.y_m[l].assign(n, kNaN);
    p.weight[l].assign(n, 0.0);
    p.substituted[l].assign(n, 0);
    for (size_t k = 0; k < n; ++k) {
      if (!valid[l][k]) continue;
      p.x_m[l][k] = track.x_m[l][k];
      p.y_m[l][k] = track.y_m[l][k];
      p.weight[l][k] = std::max(track.confidence[l][k], 1e-3);
    }
  }

  // Gaps: runs of missing samples in frames where the person was seen. A
  // pose model's track (it says which frames it saw) may lose a near-side
  // landmark too: the counterpart stands in, and frames with neither lose
  // their pose.
  const bool pose_model = !track.pose.empty();
  std::vector<uint8_t> newly_lost(n, 0);
  for (int pass = 0; pass < 2; ++pass) {
    // Pass 0: far-side (and, for a pose model, near-side) substitution; pass
    // 1: what remains unbridgeable.
    for (int l = 0; l < kLandmarkCount; ++l) {
      const L lm = static_cast<L>(l);
      const int c = Index(Counterpart(lm));
      const bool far = IsFarSide(lm, p.near_right);
      const std::string name(LandmarkName(lm));
      bool any = false;
      for (size_t j = 0; j < n; ++j) any |= p.weight[l][j] > 0;
      std::vector<long> substituted_frames;
      size_t k = 0;
      while (k < n) {
        if (p.weight[l][k] > 0 || p.lost[k]) {
          ++k;
          continue;
        }
        size_t j = k;
        while (j < n && p.weight[l][j] == 0 && !p.lost[j]) ++j;
        const double from = k == 0 ? track.time_s[0] : track.time_s[k - 1];
        const double to = j == n ? track.time_s[n - 1] : track.time_s[j];
        const bool long_gap = to - from > o.max_gap_s + 1e-9 || !any;
        if (long_gap && pass == 0 && c != l &&
            ((far && o.far_side == FarSidePolicy::kSubstitute) || (!far && pose_model))) {
          for (size_t i = k; i < j; ++i) {
            if (!valid[c][i]) continue;
            p.x_m[l][i] = track.x_m[c][i];
            p.y_m[l][i] = track.y_m[c][i];
            p.weight[l][i] = std::max(track.confidence[c][i], 1e-3);
            p.substituted[l][i] = 1;
            ++p.substituted_samples[l];
            substituted_frames.push_back(track.frame[i]);
          }
        } else if (long_gap && pass == 1) {
          if (pose_model) {
            for (size_t i = k; i < j; ++i) newly_lost[i] = 1;
          } else if (far && c != l) {
            throw Error(fmt::format("landmarks {} and {} are both missing for {:.3f} s (frames {} "
                                    "to {}), more than input.max_gap_s = {} s",
                                    name, LandmarkName(Counterpart(lm)), to - from, track.frame[k],
                                    track.frame[j - 1], o.max_gap_s),
                        {.file = track.source, .frame = track.frame[k]},
                        "digitise the missing frames, trim the recording, or raise "
                        "input.max_gap_s");
          } else {
            throw Error(
                fmt::format("landmark {} is missing for {:.3f} s (frames {} to {}), more than "
                            "input.max_gap_s = {} s{}",
                            name, to - from, track.frame[k], track.frame[j - 1], o.max_gap_s,
                            far      ? " (far side; input.far_side is error)"
                            : c != l ? " on the side facing the camera"
                                     : ""),
                {.file = track.source, .frame = track.frame[k]},
                far ? "set input.far_side: substitute, or digitise the missing frames"
                    : "digitise the missing frames, trim the recording, raise input.max_gap_s, "
                      "or check input.near_side");
          }
        }
        k = j;
      }
      if (!substituted_frames.empty()) {
        p.warnings.push_back(fmt::format(
            "{} ({} side) missing for more than input.max_gap_s: taken from {} in {} frame(s): {}",
            name, far ? "far" : "near", LandmarkName(Counterpart(lm)), substituted_frames.size(),
            FrameList(substituted_frames)));
      }
    }
  }
  std::vector<long> pose_lost_frames;
  for (size_t k = 0; k < n; ++k) {
    if (!newly_lost[k]) continue;
    p.lost[k] = 1;
    ++p.lost_frames;
    pose_lost_frames.push_back(track.frame[k]);
    for (int l = 0; l < kLandmarkCount; ++l) {
      p.x_m[l][k] = p.y_m[l][k] = kNaN;
      p.weight[l][k] = 0;
      p.substituted[l][k] = 0;
    }
  }
  if (!pose_lost_frames.empty()) {
    p.warnings.push_back(fmt::format(
        "a landmark with no stand-in was missing for more than input.max_gap_s: {} frame(s) "
        "count as without a pose: {}",
        pose_lost_frames.size(), FrameList(pose_lost_frames)));
  }
  return p;
}

LegMisreads SetAsideLegsAboveTheHips(double min_drop_fraction, int last_upright_index,
                                     const std::vector<double>& hip_y_m,
                                     PreparedLandmarks& prepared) {
  const size_t n = prepared.lost.size();
  LegMisreads out;
  out.frame.assign(n, 0);
  if (min_drop_fraction <= 0 || last_upright_index < 0) return out;
  const int hip = Index(L::kHipR);
  const std::array<std::array<int, 3>, 2> legs = {
      {{Index(L::kKneeR), Index(L::kAnkleR), Index(L::kToeR)},
       {Index(L::kKneeL), Index(L::kAnkleL), Index(L::kToeL)}}};
  auto seen = [&](int l, size_t k) { return prepared.weight[l][k] > 0; };
  auto distance = [&](int a, int b, size_t k) {
    return std::hypot(prepared.x_m[a][k] - prepared.x_m[b][k],
                      prepared.y_m[a][k] - prepared.y_m[b][k]);
  };
  // A misread leg keeps its length (it is a whole limb put elsewhere), so
  // the clip's lengths say how long a leg is.
  std::vector<double> lengths;
  for (size_t k = 0; k < n; ++k) {
    for (const auto& leg : legs) {
      if (seen(hip, k) && seen(leg[0], k) && seen(leg[1], k))
        lengths.push_back(distance(hip, leg[0], k) + distance(leg[0], leg[1], k));
    }
  }
  constexpr size_t kFewestLegs = 10;
  if (lengths.size() < kFewestLegs) return out;
  std::sort(lengths.begin(), lengths.end());
  const double leg_m = lengths[static_cast<size_t>(0.7 * static_cast<double>(lengths.size() - 1))];
  const size_t last = std::min(n - 1, static_cast<size_t>(last_upright_index));
  const double min_drop_m = min_drop_fraction * leg_m;
  for (size_t k = 0; k <= last && k < hip_y_m.size(); ++k) {
    if (!std::isfinite(hip_y_m[k])) continue;
    for (const auto& leg : legs) {
      const bool up = (seen(leg[1], k) && hip_y_m[k] - prepared.y_m[leg[1]][k] < min_drop_m) ||
                      (seen(leg[2], k) && hip_y_m[k] - prepared.y_m[leg[2]][k] < min_drop_m);
      if (!up) continue;
      for (int l : leg) {
        if (prepared.weight[l][k] > 0) ++out.samples;
        prepared.weight[l][k] = 0;
      }
      out.frame[k] = 1;
    }
    out.frames += out.frame[k];
  }
  return out;
}

FlightMisreads SetAsideInconsistentFlightFrames(double max_jump_deg, int first_index,
                                                PreparedLandmarks& prepared) {
  const int n = static_cast<int>(prepared.lost.size());
  FlightMisreads out;
  out.frame.assign(static_cast<size_t>(n), 0);
  if (max_jump_deg <= 0 || first_index < 0 || first_index >= n) return out;
  const int hip = Index(L::kHipR);
  const int shoulder = Index(prepared.near_right ? L::kShoulderR : L::kShoulderL);
  const int knee = Index(prepared.near_right ? L::kKneeR : L::kKneeL);
  // Per frame: the trunk's attitude and the hip's included angle (rad).
  std::vector<double> trunk(static_cast<size_t>(n), kNaN), hip_angle(static_cast<size_t>(n), kNaN);
  for (int k = 0; k < n; ++k) {
    const auto ku = static_cast<size_t>(k);
    if (prepared.lost[ku] || !(prepared.weight[hip][ku] > 0) ||
        !(prepared.weight[shoulder][ku] > 0) || !(prepared.weight[knee][ku] > 0))
      continue;
    auto direction = [&](int l) {
      return std::atan2(prepared.x_m[l][ku] - prepared.x_m[hip][ku],
                        prepared.y_m[l][ku] - prepared.y_m[hip][ku]);
    };
    trunk[ku] = direction(shoulder);
    hip_angle[ku] = std::abs(std::remainder(trunk[ku] - direction(knee), 2 * std::numbers::pi));
  }
  const double limit = max_jump_deg * std::numbers::pi / 180;
  const double turn = 2 * std::numbers::pi;
  auto readable = [&](int k) { return k >= 0 && k < n && std::isfinite(trunk[k]); };
  // Frame k against a prediction of its trunk and hip from frames a and b:
  // the midpoint when they straddle it, the line through them carried on
  // when both lie on one side (the clip's ends, a gap).
  auto agrees = [&](int k, int a, int b) {
    const auto ku = static_cast<size_t>(k), au = static_cast<size_t>(a),
               bu = static_cast<size_t>(b);
    const double f = static_cast<double>(k - a) / static_cast<double>(b - a);
    const double trunk_at = trunk[au] + f * std::remainder(trunk[bu] - trunk[au], turn);
    const double hip_at = hip_angle[au] + f * (hip_angle[bu] - hip_angle[au]);
    return std::abs(std::remainder(trunk[ku] - trunk_at, turn)) <= limit &&
           std::abs(hip_angle[ku] - hip_at) <= limit;
  };
  std::vector<uint8_t> bad(static_cast<size_t>(n), 0);
  for (int k = first_index; k < n; ++k) {
    bool consistent = false, straddled = false;
    for (int j = 1; j <= 2 && readable(k); ++j) {
      if (!readable(k - j) || !readable(k + j)) continue;
      straddled = true;
      consistent = consistent || agrees(k, k - j, k + j);
    }
    if (readable(k) && !straddled) {
      consistent = (readable(k - 1) && readable(k - 2) && agrees(k, k - 2, k - 1)) ||
                   (readable(k + 1) && readable(k + 2) && agrees(k, k + 1, k + 2));
    }
    bad[static_cast<size_t>(k)] = consistent ? 0 : 1;
  }
  // A pose model that keeps losing and finding the body (gaps of a few
  // frames between readings) has lost its shape as surely as one that
  // misreads it; a long gap it owned up to (the tracker lost a tight tuck)
  // says nothing of the frames it did read. And only over a whole window's
  // run: two misreads beside a gap are not a body lost.
  constexpr int kHalfWindow = 5;
  constexpr double kMostlyMisread = 0.4;
  constexpr int kShortGap = 3;
  std::vector<uint8_t> flicker(static_cast<size_t>(n), 0);
  for (int k = 0; k < n;) {
    int end = k;
    while (end < n && prepared.lost[static_cast<size_t>(end)]) ++end;
    if (end > k && end - k <= kShortGap && k > 0 && end < n)
      for (int j = k; j < end; ++j) flicker[static_cast<size_t>(j)] = 1;
    k = std::max(end, k + 1);
  }
  std::vector<uint8_t> mostly(static_cast<size_t>(n), 0);
  for (int k = first_index; k < n; ++k) {
    int count = 0, misread = 0;
    for (int j = std::max(0, k - kHalfWindow); j <= std::min(n - 1, k + kHalfWindow); ++j) {
      const auto ju = static_cast<size_t>(j);
      if (prepared.lost[ju] && !flicker[ju]) continue;
      ++count;
      misread += flicker[ju] || (j >= first_index && bad[ju]) ? 1 : 0;
    }
    mostly[static_cast<size_t>(k)] = count > 0 && misread > kMostlyMisread * count ? 1 : 0;
  }
  for (int k = first_index; k < n; ++k)
    out.frame[static_cast<size_t>(k)] = bad[static_cast<size_t>(k)];
  for (int k = first_index; k < n;) {
    int end = k;
    while (end < n && mostly[static_cast<size_t>(end)]) ++end;
    if (end - k >= 2 * kHalfWindow + 1)
      for (int j = k; j < end; ++j) out.frame[static_cast<size_t>(j)] = 1;
    k = std::max(end, k + 1);
  }
  for (int k = first_index; k < n; ++k)
    if (prepared.lost[static_cast<size_t>(k)]) out.frame[static_cast<size_t>(k)] = 0;
  for (int k = first_index; k < n; ++k) {
    const auto ku = static_cast<size_t>(k);
    if (!out.frame[ku]) continue;
    prepared.lost[ku] = 1;
    for (auto& w : prepared.weight) w[ku] = 0;
    ++out.frames;
  }
  return out;
}

}  // namespace divelab::kinematics
