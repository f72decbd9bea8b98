#include "digitize/tracking.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace divelab::digitize {

void TrackingOptions::Check() const {
  if (!(max_gap_s >= 0)) throw Error("must be >= 0", {.key = "digitize.tracking.max_gap_s"});
  if (!(swap_ratio > 0 && swap_ratio < 1))
    throw Error("must be in (0, 1)", {.key = "digitize.tracking.swap_ratio"});
}

TrackingOptions ReadTrackingOptions(const ConfigSection& root) {
  const ConfigSection s = root.Section("digitize").Section("tracking");
  TrackingOptions o;
  o.max_gap_s = s.GetDouble("max_gap_s", o.max_gap_s);
  o.fix_swaps = s.GetBool("fix_swaps", o.fix_swaps);
  o.swap_ratio = s.GetDouble("swap_ratio", o.swap_ratio);
  o.Check();
  return o;
}

namespace {

using L = Landmark;
// The left/right limbs, as (right, left) pairs along each chain.
const std::vector<std::vector<std::pair<L, L>>> kLimbs = {
    {{L::kShoulderR, L::kShoulderL},
     {L::kElbowR, L::kElbowL},
     {L::kWristR, L::kWristL},
     {L::kFingertipR, L::kFingertipL}},
    {{L::kKneeR, L::kKneeL}, {L::kAnkleR, L::kAnkleL}, {L::kToeR, L::kToeL}},
};

void SwapSample(LandmarkTrack& t, int a, int b, std::size_t i) {
  std::swap(t.x_m[a][i], t.x_m[b][i]);
  std::swap(t.y_m[a][i], t.y_m[b][i]);
  std::swap(t.confidence[a][i], t.confidence[b][i]);
  if (!t.x_px[a].empty() && !t.x_px[b].empty()) {
    std::swap(t.x_px[a][i], t.x_px[b][i]);
    std::swap(t.y_px[a][i], t.y_px[b][i]);
  }
}

// Cubic Hermite between two samples with slopes from their neighbours.
void FillSeries(std::vector<double>& v, const std::vector<double>& t, std::size_t a,
                std::size_t b) {
  auto slope = [&](std::size_t i, std::size_t j) { return (v[j] - v[i]) / (t[j] - t[i]); };
  const double ma = (a > 0 && std::isfinite(v[a - 1])) ? slope(a - 1, a) : slope(a, b);
  const double mb = (b + 1 < v.size() && std::isfinite(v[b + 1])) ? slope(b, b + 1) : slope(a, b);
  const double h = t[b] - t[a];
  for (std::size_t i = a + 1; i < b; ++i) {
    const double s = (t[i] - t[a]) / h;
    const double h00 = 2 * s * s * s - 3 * s * s + 1, h10 = s * s * s - 2 * s * s + s;
    const double h01 = -2 * s * s * s + 3 * s * s, h11 = s * s * s - s * s;
    v[i] = h00 * v[a] + h10 * h * ma + h01 * v[b] + h11 * h * mb;
  }
}

}  // namespace

TrackingReport CleanTrack(LandmarkTrack& track, const TrackingOptions& options) {
  options.Check();
  TrackingReport report;
  const std::size_t n = track.size();
  // A track without a calibration (pixels only) is cleaned in pixels.
  bool metric = false;
  for (int l = 0; l < kLandmarkCount && !metric; ++l)
    metric = std::any_of(track.x_m[l].begin(), track.x_m[l].end(),
                         [](double v) { return std::isfinite(v); });
  auto& xs = metric || track.x_px[0].empty() ? track.x_m : track.x_px;
  auto& ys = metric || track.x_px[0].empty() ? track.y_m : track.y_px;
  if (options.fix_swaps) {
    for (std::size_t i = 1; i < n; ++i) {
      bool swapped = false;
      for (const auto& limb : kLimbs) {
        double keep = 0, swap = 0;
        int used = 0;
        for (const auto& [r, l] : limb) {
          const int ri = Index(r), li = Index(l);
          auto d = [&](int a, int b) {
            return std::hypot(xs[a][i] - xs[b][i - 1], ys[a][i] - ys[b][i - 1]);
          };
          const double kr = d(ri, ri), kl = d(li, li), sr = d(ri, li), sl = d(li, ri);
          if (!std::isfinite(kr + kl + sr + sl)) continue;
          keep += kr + kl;
          swap += sr + sl;
          ++used;
        }
        if (used == 0 || !(swap < options.swap_ratio * keep)) continue;
        for (const auto& [r, l] : limb) SwapSample(track, Index(r), Index(l), i);
        swapped = true;
      }
      if (swapped) report.swapped_frames.push_back(track.frame[i]);
    }
  }
  for (int l = 0; l < kLandmarkCount; ++l) {
    auto& filled = track.filled[l];
    filled.assign(n, 0);
    std::size_t i = 0;
    while (i < n) {
      if (std::isfinite(xs[l][i])) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < n && !std::isfinite(xs[l][j])) ++j;
      const std::string name(LandmarkName(static_cast<Landmark>(l)));
      // Frames where the digitiser did not find the person are not a gap of
      // this landmark (they are reported once, as lost frames).
      bool lost = false;
      for (std::size_t k = i; k < j; ++k) lost |= track.lost(k);
      if (lost) {
        i = j;
        continue;
      }
      if (i == 0 || j == n) {
        report.warnings.push_back(
            fmt::format("{} is missing in frames {}-{} at the {} of the recording: left as a gap",
                        name, track.frame[i], track.frame[j - 1], i == 0 ? "start" : "end"));
      } else if (track.time_s[j] - track.time_s[i - 1] <= options.max_gap_s + 1e-12) {
        if (metric) {
          for (auto* v : {&track.x_m[l], &track.y_m[l]}) FillSeries(*v, track.time_s, i - 1, j);
        }
        if (!track.x_px[l].empty()) {
          for (auto* v : {&track.x_px[l], &track.y_px[l]}) FillSeries(*v, track.time_s, i - 1, j);
        }
        for (std::size_t k = i; k < j; ++k) {
          filled[k] = 1;
          track.confidence[l][k] =
              std::min(track.confidence[l][i - 1], track.confidence[l][j]) * 0.5;
        }
        report.filled_samples += static_cast<long>(j - i);
      } else {
        report.warnings.push_back(
            fmt::format("{} is missing in frames {}-{} ({:.3f} s, longer than "
                        "digitize.tracking.max_gap_s = {} s): left as a gap",
                        name, track.frame[i], track.frame[j - 1],
                        track.time_s[j] - track.time_s[i - 1], options.max_gap_s));
      }
      i = j;
    }
  }
  return report;
}

}  // namespace divelab::digitize
