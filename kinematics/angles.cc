#include "kinematics/angles.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/numeric.h"

namespace divelab::kinematics {
namespace {

double Wrap(double deg) {
  while (deg > 180.0) deg -= 360.0;
  while (deg <= -180.0) deg += 360.0;
  return deg;
}

}  // namespace

int FacingSign(Facing facing, const std::array<std::vector<double>, kLandmarkCount>& x, int from,
               int to) {
  if (facing == Facing::kPositiveX) return 1;
  if (facing == Facing::kNegativeX) return -1;
  return ToesFacing(x, from, to).sum >= 0 ? 1 : -1;
}

ToesEvidence ToesFacing(const std::array<std::vector<double>, kLandmarkCount>& x, int from,
                        int to) {
  ToesEvidence e;
  const auto& tr = x[Index(Landmark::kToeR)];
  const auto& ar = x[Index(Landmark::kAnkleR)];
  const auto& tl = x[Index(Landmark::kToeL)];
  const auto& al = x[Index(Landmark::kAnkleL)];
  // A landmark read back without its column is empty: only the samples
  // all four have.
  const size_t n = std::min({tr.size(), ar.size(), tl.size(), al.size()});
  const size_t end = to < 0 ? n : std::min(n, static_cast<size_t>(to));
  for (size_t k = static_cast<size_t>(std::max(0, from)); k < end; ++k) {
    for (const double d : {tr[k] - ar[k], tl[k] - al[k]}) {
      if (!std::isfinite(d)) continue;
      e.sum += d;
      if (d > 0) ++e.plus;
      if (d < 0) ++e.minus;
    }
  }
  return e;
}

JointAngles ComputeJointAngles(int s, const std::array<std::vector<double>, kLandmarkCount>& x,
                               const std::array<std::vector<double>, kLandmarkCount>& y) {
  using L = Landmark;
  const size_t n = x[0].size();
  JointAngles out;
  auto add = [&](const std::string& name) {
    out.names.push_back(name);
    out.values.emplace_back(n, std::nan(""));
    return out.values.size() - 1;
  };
  const size_t elbow_r = add("elbow_r_deg"), elbow_l = add("elbow_l_deg");
  const size_t shoulder_r = add("shoulder_r_deg"), shoulder_l = add("shoulder_l_deg");
  const size_t hip_r = add("hip_r_deg"), hip_l = add("hip_l_deg");
  const size_t knee_r = add("knee_r_deg"), knee_l = add("knee_l_deg");
  const size_t ankle_r = add("ankle_r_deg"), ankle_l = add("ankle_l_deg");
  const size_t trunk = add("trunk_lean_deg"), head = add("head_deg");

  for (size_t k = 0; k < n; ++k) {
    auto px = [&](L l) { return x[Index(l)][k]; };
    auto py = [&](L l) { return y[Index(l)][k]; };
    // Direction of a -> b, as the angle from vertical-up, positive toward the
    // way the diver faces (a forward somersault increases every direction).
    auto dir = [&](double ax, double ay, double bx, double by) {
      return std::atan2(s * (bx - ax), by - ay) * kDegreesPerRadian;
    };
    auto dirl = [&](L a, L b) { return dir(px(a), py(a), px(b), py(b)); };
    auto included = [&](L a, L o, L b) {
      const double ux = px(a) - px(o), uy = py(a) - py(o);
      const double vx = px(b) - px(o), vy = py(b) - py(o);
      return std::atan2(std::abs(ux * vy - uy * vx), ux * vx + uy * vy) * kDegreesPerRadian;
    };
    const double msx = 0.5 * (px(L::kShoulderR) + px(L::kShoulderL));
    const double msy = 0.5 * (py(L::kShoulderR) + py(L::kShoulderL));
    const double trunk_up = dir(px(L::kHipR), py(L::kHipR), msx, msy);  // hip -> shoulders

    out.values[elbow_r][k] = included(L::kShoulderR, L::kElbowR, L::kWristR);
    out.values[elbow_l][k] = included(L::kShoulderL, L::kElbowL, L::kWristL);
    const double trunk_down = Wrap(trunk_up + 180.0);
    out.values[shoulder_r][k] = Wrap(trunk_down - dirl(L::kShoulderR, L::kElbowR));
    out.values[shoulder_l][k] = Wrap(trunk_down - dirl(L::kShoulderL, L::kElbowL));
    const double thigh_r_up = dirl(L::kKneeR, L::kHipR);
    const double thigh_l_up = dirl(L::kKneeL, L::kHipR);
    out.values[hip_r][k] = 180.0 - Wrap(trunk_up - thigh_r_up);
    out.values[hip_l][k] = 180.0 - Wrap(trunk_up - thigh_l_up);
    const double shank_r_up = dirl(L::kAnkleR, L::kKneeR);
    const double shank_l_up = dirl(L::kAnkleL, L::kKneeL);
    out.values[knee_r][k] = 180.0 - Wrap(shank_r_up - thigh_r_up);
    out.values[knee_l][k] = 180.0 - Wrap(shank_l_up - thigh_l_up);
    out.values[ankle_r][k] = Wrap(dirl(L::kAnkleR, L::kToeR) - shank_r_up);
    out.values[ankle_l][k] = Wrap(dirl(L::kAnkleL, L::kToeL) - shank_l_up);
    out.values[trunk][k] = Wrap(trunk_up);
    out.values[head][k] = Wrap(dir(msx, msy, px(L::kEarR), py(L::kEarR)) - trunk_up);
  }
  return out;
}

}  // namespace divelab::kinematics
