#include "synth/landmark_dive.h"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <random>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/numeric.h"
#include "core/run_yaml.h"
#include "kinematics/rotation.h"
#include "kinematics/segment_model.h"

namespace divelab::synth {
namespace {

constexpr double kG = 9.81;

// A joint-angle profile: keyframes (time from touchdown, degrees) joined by the
// quintic smoothstep, so the angle is C2 and its accelerations stay continuous.
// A jump's drive off a rigid floor (the segment ending at key `drive`)
// starts as the quintic does but ends at full extension still moving (at
// twice the mean rate, the body held there against the joints' stops),
// u^3 / 2 + 2 u^4 - 3 u^5 / 2: a jumper extends fast to the end, so the
// take-off (the CG decelerating at g) comes at 98 % of the extension, not
// half-way as with a symmetric profile, and the body lands in its take-off
// posture.
struct Profile {
  std::vector<std::pair<double, double>> keys;
  size_t drive = 0;
  /// A landing's catch (the segment ending at this key): it starts moving
  /// at once and eases out, 1 - (1 - u)^3.
  size_t catching = 0;
  double operator()(double t) const {
    if (t <= keys.front().first) return keys.front().second;
    if (t >= keys.back().first) return keys.back().second;
    for (size_t i = 1; i < keys.size(); ++i) {
      if (t <= keys[i].first) {
        const double u = (t - keys[i - 1].first) / (keys[i].first - keys[i - 1].first);
        const double s = i == catching ? 1 - (1 - u) * (1 - u) * (1 - u)
                         : i == drive  ? u * u * u * (0.5 + 2 * u - 1.5 * u * u)
                                       : u * u * u * (10 - 15 * u + 6 * u * u);
        return keys[i - 1].second + s * (keys[i].second - keys[i - 1].second);
      }
    }
    return keys.back().second;
  }
};

// Segment directions as angles from vertical-up, positive toward +x (the water).
// Early in board contact the board is still nearly unloaded and can only push:
// the flexion starts gently (zero relative acceleration at touchdown) so the
// contact force stays positive; the arms pass touchdown mid-swing.
const Profile kFoot{{{-0.40, 150},
                     {-0.05, 140},
                     {0.0, 135},
                     {0.18, 100},
                     {0.26, 98},
                     {0.36, 122},
                     {0.44, 150},
                     {0.58, 160},
                     {0.90, 150}}};
const Profile kShank{{{-0.40, 0},
                      {0.0, 5},
                      {0.18, 28},
                      {0.32, 10},
                      {0.42, 0},
                      {0.58, -5},
                      {0.76, -35},
                      {0.92, -10}}};
const Profile kThigh{{{-0.40, 0},
                      {0.0, -5},
                      {0.18, -40},
                      {0.32, -15},
                      {0.42, 0},
                      {0.58, 0},
                      {0.74, -30},
                      {0.90, -5}}};
const Profile kTrunk{
    {{-0.40, -3}, {0.0, 5}, {0.18, 25}, {0.34, 5}, {0.44, -2}, {0.62, 5}, {0.80, 35}, {0.92, 15}}};
const Profile kHeadRel{{{-0.40, 0}, {0.15, -10}, {0.50, 5}, {0.80, 20}}};
const Profile kUpperArm{{{-0.40, 10}, {0.14, 200}, {0.42, 20}, {0.52, 0}, {0.64, 10}, {0.88, 150}}};
const Profile kElbowBend{{{-0.40, 0}, {0.14, 20}, {0.32, 10}, {0.52, 0}, {0.90, 30}}};
const Profile kWristBend{{{-0.40, 0}, {0.20, 15}, {0.52, 0}, {0.90, 10}}};

constexpr double kLeftArmLag_s = 0.02;
// How soon a dry-land jumper's joints stop extending after the take-off (s).
constexpr double kJointStop_s = 0.03;

// A standing press (back and inward dives), time from the start of the press:
// the knees dip as the arms swing down and back, then the legs drive and the
// arms swing forward and up to overhead as the board recoils. Held still
// before 0.
const Profile kStandFoot{{{0.0, 112}, {0.35, 106}, {0.68, 152}}};
const Profile kStandShank{{{0.0, 0}, {0.35, 22}, {0.66, 0}}};
const Profile kStandThigh{{{0.0, 0}, {0.35, -32}, {0.66, 0}}};
const Profile kStandTrunk{{{0.0, 0}, {0.35, 14}, {0.66, -6}}};
const Profile kStandHeadRel{{{0.0, 0}, {0.66, -8}}};
const Profile kStandUpperArm{{{0.0, 180}, {0.35, 215}, {0.70, 15}}};
const Profile kStandElbowBend{{{0.0, 5}, {0.35, 10}, {0.70, 5}}};
const Profile kStandWristBend{{{0.0, 0}, {0.35, 10}, {0.70, 0}}};

// Jumps from the floor, time from the start of the press. A countermovement
// jump: a deep dip (slow enough that the CG never falls faster than g) with
// the arms swinging down and back, then the drive, the arms through to
// overhead. A squat jump: the same drive from the bottom of the dip (held
// still before 0), a little slower without the stretch before it.
const Profile kCmjFoot{{{0.0, 112}, {0.55, 104}, {0.85, 152}}, 2};
const Profile kCmjShank{{{0.0, 0}, {0.55, 36}, {0.85, 0}}, 2};
const Profile kCmjThigh{{{0.0, 0}, {0.55, -60}, {0.85, 0}}, 2};
const Profile kCmjTrunk{{{0.0, 0}, {0.55, 38}, {0.85, -4}}, 2};
const Profile kCmjHeadRel{{{0.0, 0}, {0.85, -6}}};
const Profile kCmjUpperArm{{{0.0, 180}, {0.55, 225}, {0.85, 10}}, 2};
const Profile kCmjElbowBend{{{0.0, 5}, {0.55, 10}, {0.85, 5}}, 2};
const Profile kCmjWristBend{{{0.0, 0}, {0.55, 10}, {0.85, 0}}, 2};
const Profile kSquatFoot{{{0.0, 104}, {0.34, 152}}, 1};
const Profile kSquatShank{{{0.0, 36}, {0.34, 0}}, 1};
const Profile kSquatThigh{{{0.0, -60}, {0.34, 0}}, 1};
const Profile kSquatTrunk{{{0.0, 38}, {0.34, -4}}, 1};
const Profile kSquatHeadRel{{{0.0, 0}, {0.34, -6}}};
const Profile kSquatUpperArm{{{0.0, 225}, {0.34, 10}}, 1};
const Profile kSquatElbowBend{{{0.0, 10}, {0.34, 5}}, 1};
const Profile kSquatWristBend{{{0.0, 10}, {0.34, 0}}, 1};

struct Profiles {
  const Profile &foot, &shank, &thigh, &trunk, &head, &upper_arm, &elbow, &wrist;
  // The recoil, over which the whole body may lean about the toes
  // (motion.takeoff_lean_deg), which sends the diver out toward the water.
  double lean_from, lean_to;
  // The far arm swings this much later (s). A dry-land jumper's arms move
  // together: one pose at the landing, from which the catch starts.
  double left_arm_lag_s = kLeftArmLag_s;
};
const Profiles kHurdleProfiles{kFoot,     kShank,     kThigh,     kTrunk, kHeadRel,
                               kUpperArm, kElbowBend, kWristBend, 0.30,   0.46};
const Profiles kStandingProfiles{
    kStandFoot,     kStandShank,     kStandThigh,     kStandTrunk, kStandHeadRel,
    kStandUpperArm, kStandElbowBend, kStandWristBend, 0.35,        0.66};
const Profiles kCmjProfiles{kCmjFoot,     kCmjShank,     kCmjThigh,     kCmjTrunk, kCmjHeadRel,
                            kCmjUpperArm, kCmjElbowBend, kCmjWristBend, 0.55,      0.85,
                            0.0};
const Profiles kSquatProfiles{kSquatFoot,
                              kSquatShank,
                              kSquatThigh,
                              kSquatTrunk,
                              kSquatHeadRel,
                              kSquatUpperArm,
                              kSquatElbowBend,
                              kSquatWristBend,
                              0.0,
                              0.34,
                              0.0};

// A landing on the floor, time from the toes' touching down, from the pose
// the body held in the air: the heels come down and the knees and hips bend
// to take up the fall over catch_s, then the diver stands up with the arms
// coming down. The catch starts at the speed of the fall (its segment eases
// out only, 1 - (1 - u)^3), so the CG comes down without a jump in its
// velocity and decelerates from the touchdown.
struct LandingProfiles {
  Profile foot, shank, thigh, trunk, head, upper_arm, elbow, wrist;
  Profiles profiles{foot, shank, thigh, trunk, head, upper_arm, elbow, wrist, 0.0, 1.0, 0.0};
  LandingProfiles(const Profiles& air, double t, double catch_s)
      : foot{Keys(air.foot(t), 112, 112, catch_s)},
        shank{Keys(air.shank(t), 32, 0, catch_s)},
        thigh{Keys(air.thigh(t), -52, 0, catch_s)},
        trunk{Keys(air.trunk(t), 30, 0, catch_s)},
        head{Keys(air.head(t), -4, 0, catch_s)},
        upper_arm{Keys(air.upper_arm(t), 100, 180, catch_s)},
        elbow{Keys(air.elbow(t), 8, 5, catch_s)},
        wrist{Keys(air.wrist(t), 5, 0, catch_s)} {}
  LandingProfiles(const LandingProfiles&) = delete;
  LandingProfiles& operator=(const LandingProfiles&) = delete;

 private:
  static Profile Keys(double from, double dip, double stand, double catch_s) {
    Profile p{{{0.0, from}, {catch_s, dip}, {catch_s + 0.5, stand}}};
    p.catching = 1;
    return p;
  }
};

struct Lengths {
  double foot, shank, thigh, trunk, neck, upper_arm, forearm, hand;
};

// Segment lengths as fractions of height (after Drillis and Contini, as drawn by Winter).
Lengths LengthsFor(double h) {
  return {0.130 * h, 0.246 * h, 0.245 * h, 0.288 * h, 0.112 * h, 0.186 * h, 0.146 * h, 0.108 * h};
}

// The average's lengths with the body's own proportions.
Lengths LengthsFor(const LandmarkDiveOptions& o) {
  Lengths len = LengthsFor(o.height_m);
  len.shank *= o.leg_length_factor;
  len.thigh *= o.leg_length_factor;
  len.trunk *= o.trunk_length_factor;
  len.upper_arm *= o.arm_length_factor;
  len.forearm *= o.arm_length_factor;
  return len;
}

using Pose = std::array<Eigen::Vector2d, kLandmarkCount>;

Eigen::Vector2d Dir(double deg) {
  return {std::sin(deg * kRadiansPerDegree), std::cos(deg * kRadiansPerDegree)};
}

// Landmarks relative to the right toe at time t from touchdown (or from the
// start of a standing press).
double SmoothStep(double u);

Pose PoseAt(const Lengths& len, double t, const Profiles& pr = kHurdleProfiles,
            double lean_deg = 0.0, double ankle_delay_s = 0.0) {
  Pose p;
  using L = Landmark;
  auto leg = [&](L toe, L ankle, L knee) {
    p[Index(toe)] = {0, 0};
    p[Index(ankle)] = p[Index(toe)] - len.foot * Dir(pr.foot(t - ankle_delay_s));
    p[Index(knee)] = p[Index(ankle)] + len.shank * Dir(pr.shank(t));
  };
  leg(L::kToeR, L::kAnkleR, L::kKneeR);
  leg(L::kToeL, L::kAnkleL, L::kKneeL);
  p[Index(L::kHipR)] = p[Index(L::kKneeR)] + len.thigh * Dir(pr.thigh(t));
  const Eigen::Vector2d shoulder = p[Index(L::kHipR)] + len.trunk * Dir(pr.trunk(t));
  p[Index(L::kShoulderR)] = shoulder;
  p[Index(L::kShoulderL)] = shoulder;
  p[Index(L::kEarR)] = shoulder + len.neck * Dir(pr.trunk(t) + pr.head(t));
  auto arm = [&](L s, L e, L w, L f, double ta) {
    const double ua = pr.upper_arm(ta);
    const double fa = ua - pr.elbow(ta);
    const double hd = fa - pr.wrist(ta);
    p[Index(e)] = p[Index(s)] + len.upper_arm * Dir(ua);
    p[Index(w)] = p[Index(e)] + len.forearm * Dir(fa);
    p[Index(f)] = p[Index(w)] + len.hand * Dir(hd);
  };
  arm(L::kShoulderR, L::kElbowR, L::kWristR, L::kFingertipR, t);
  arm(L::kShoulderL, L::kElbowL, L::kWristL, L::kFingertipL, t - pr.left_arm_lag_s);
  if (lean_deg != 0) {
    // Clockwise about the toes (toward +x, the way the diver faces).
    const double a =
        lean_deg * kRadiansPerDegree * SmoothStep((t - pr.lean_from) / (pr.lean_to - pr.lean_from));
    const double c = std::cos(a), s = std::sin(a);
    for (auto& q : p) q = Eigen::Vector2d(q.x() * c + q.y() * s, -q.x() * s + q.y() * c);
  }
  return p;
}

// The body model with the *true* segment masses: the within-segment
// distribution is Dempster's, the five totals are the options'.
struct TrueBody {
  Lengths len;
  kinematics::SegmentModel model;
  double mass;
  const Profiles& profiles;
  double lean_deg = 0;
  double ankle_delay_s = 0;
  Pose PoseAt(double t) const { return synth::PoseAt(len, t, profiles, lean_deg, ankle_delay_s); }
  // CG relative to the right toe.
  Eigen::Vector2d Offset(double t) const {
    const Pose p = PoseAt(t);
    Eigen::Vector2d cg(0, 0);
    for (int l = 0; l < kLandmarkCount; ++l) cg += model.cg_weights()(l) * p[l];
    return cg;
  }
  Eigen::Vector2d OffsetDot(double t) const {
    const double h = 1e-4;
    return (Offset(t + h) - Offset(t - h)) / (2 * h);
  }
  Eigen::Vector2d OffsetDdot(double t) const {
    const double h = 1e-3;
    return (Offset(t + h) - 2 * Offset(t) + Offset(t - h)) / (h * h);
  }
};

// ---- flight: a position, and the rotation that conserves angular momentum ----

// Joint angles (degrees) of the chain used in flight; every segment's
// direction is the trunk's plus these (see ChainPose).
struct Joints {
  double hip = 0, knee = 0, foot = 0, head = 0;
  double shoulder_r = 0, elbow_r = 0, wrist_r = 0;
  double shoulder_l = 0, elbow_l = 0, wrist_l = 0;
};

double AngleOf(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  const Eigen::Vector2d d = to - from;
  return std::atan2(d.x(), d.y()) /
         kRadiansPerDegree;  // from vertical-up, clockwise (toward +x) positive
}

double Wrap(double deg) {
  while (deg > 180) deg -= 360;
  while (deg <= -180) deg += 360;
  return deg;
}

// The pose for a trunk direction and joint angles, hip at the origin.
// thigh = trunk + 180 - hip flexion; shank = thigh + knee flexion;
// foot = shank - foot angle; upper arm = trunk + 180 - shoulder flexion;
// forearm = upper arm - elbow flexion; hand = forearm - wrist flexion.
Pose ChainPose(const Lengths& len, double trunk, const Joints& j) {
  using L = Landmark;
  Pose p;
  p[Index(L::kHipR)] = {0, 0};
  const double thigh = trunk + 180 - j.hip, shank = thigh + j.knee, foot = shank - j.foot;
  for (auto [knee, ankle, toe] : {std::array<L, 3>{L::kKneeR, L::kAnkleR, L::kToeR},
                                  std::array<L, 3>{L::kKneeL, L::kAnkleL, L::kToeL}}) {
    p[Index(knee)] = p[Index(L::kHipR)] + len.thigh * Dir(thigh);
    p[Index(ankle)] = p[Index(knee)] + len.shank * Dir(shank);
    p[Index(toe)] = p[Index(ankle)] + len.foot * Dir(foot);
  }
  const Eigen::Vector2d shoulder = len.trunk * Dir(trunk);
  p[Index(L::kShoulderR)] = shoulder;
  p[Index(L::kShoulderL)] = shoulder;
  p[Index(L::kEarR)] = shoulder + len.neck * Dir(trunk + j.head);
  auto arm = [&](L e, L w, L f, double sh, double el, double wr) {
    const double ua = trunk + 180 - sh, fa = ua - el, hd = fa - wr;
    p[Index(e)] = shoulder + len.upper_arm * Dir(ua);
    p[Index(w)] = p[Index(e)] + len.forearm * Dir(fa);
    p[Index(f)] = p[Index(w)] + len.hand * Dir(hd);
  };
  arm(L::kElbowR, L::kWristR, L::kFingertipR, j.shoulder_r, j.elbow_r, j.wrist_r);
  arm(L::kElbowL, L::kWristL, L::kFingertipL, j.shoulder_l, j.elbow_l, j.wrist_l);
  return p;
}

// The joint angles of a pose (the inverse of ChainPose).
Joints JointsOf(const Pose& p, double* trunk_out) {
  using L = Landmark;
  const double trunk = AngleOf(p[Index(L::kHipR)], p[Index(L::kShoulderR)]);
  const double thigh = AngleOf(p[Index(L::kHipR)], p[Index(L::kKneeR)]);
  const double shank = AngleOf(p[Index(L::kKneeR)], p[Index(L::kAnkleR)]);
  const double foot = AngleOf(p[Index(L::kAnkleR)], p[Index(L::kToeR)]);
  Joints j;
  j.hip = Wrap(trunk + 180 - thigh);
  j.knee = Wrap(shank - thigh);
  j.foot = Wrap(shank - foot);
  j.head = Wrap(AngleOf(p[Index(L::kShoulderR)], p[Index(L::kEarR)]) - trunk);
  auto arm = [&](L s, L e, L w, L f, double& sh, double& el, double& wr) {
    const double ua = AngleOf(p[Index(s)], p[Index(e)]);
    const double fa = AngleOf(p[Index(e)], p[Index(w)]);
    const double hd = AngleOf(p[Index(w)], p[Index(f)]);
    sh = Wrap(trunk + 180 - ua);
    el = Wrap(ua - fa);
    wr = Wrap(fa - hd);
  };
  arm(L::kShoulderR, L::kElbowR, L::kWristR, L::kFingertipR, j.shoulder_r, j.elbow_r, j.wrist_r);
  arm(L::kShoulderL, L::kElbowL, L::kWristL, L::kFingertipL, j.shoulder_l, j.elbow_l, j.wrist_l);
  *trunk_out = trunk;
  return j;
}

Joints Target(FlightPosition position, bool head_first) {
  Joints j;
  j.foot = 10;  // toes pointed
  auto arms = [&](double sh, double el) {
    j.shoulder_r = j.shoulder_l = sh;
    j.elbow_r = j.elbow_l = el;
  };
  switch (position) {
    case FlightPosition::kPike:
      j.hip = 140;
      arms(115, 0);  // a semi-closed pike: straight arms, fingertips at the shins
      break;
    case FlightPosition::kTuck:
      j.hip = 130;
      j.knee = 135;
      arms(70, 70);  // hands on the shins
      break;
    case FlightPosition::kLayout:
    case FlightPosition::kHold:
      arms(head_first ? 175 : 0, 0);
      break;
  }
  return j;
}

Joints Blend(const Joints& a, const Joints& b, double s) {
  auto mix = [&](double x, double y) { return x + s * Wrap(y - x); };
  Joints j;
  j.hip = mix(a.hip, b.hip);
  j.knee = mix(a.knee, b.knee);
  j.foot = mix(a.foot, b.foot);
  j.head = mix(a.head, b.head);
  j.shoulder_r = mix(a.shoulder_r, b.shoulder_r);
  j.elbow_r = mix(a.elbow_r, b.elbow_r);
  j.wrist_r = mix(a.wrist_r, b.wrist_r);
  j.shoulder_l = mix(a.shoulder_l, b.shoulder_l);
  j.elbow_l = mix(a.elbow_l, b.elbow_l);
  j.wrist_l = mix(a.wrist_l, b.wrist_l);
  return j;
}

double SmoothStep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}

// The body after take-off: its shape (joint angles) follows smooth profiles
// from the take-off pose to the flight position and, from kickout_s, to the
// entry position; its orientation follows from the angular momentum:
// H = A(shape) * omega + B(shape, shape rate), so omega = (H - B) / A.
class FlightMotion {
 public:
  FlightMotion(const LandmarkDiveOptions& o, const Lengths& len,
               const kinematics::SegmentModel& model, const Pose& takeoff_pose)
      : o_(o), len_(len), model_(model) {
    start_ = JointsOf(takeoff_pose, &trunk0_);
    target_ = Target(o.flight_position, o.head_first);
    entry_ = Target(FlightPosition::kLayout, o.head_first);
    // Integrate the trunk angle on a fine grid (RK4 on omega(tau), which
    // does not depend on the angle itself).
    const double end = o.flight_s + 0.05;
    const int n = static_cast<int>(std::ceil(end / kStep)) + 1;
    angle_.resize(static_cast<std::size_t>(n));
    angle_[0] = trunk0_;
    for (int i = 1; i < n; ++i) {
      const double t = (i - 1) * kStep;
      const double w1 = Omega(t), w2 = Omega(t + kStep / 2), w4 = Omega(t + kStep);
      angle_[static_cast<std::size_t>(i)] = angle_[static_cast<std::size_t>(i - 1)] +
                                            kStep / 6 * (w1 + 4 * w2 + w4) / kRadiansPerDegree;
    }
  }

  double TrunkAngle(double tau) const {
    const double u = std::clamp(tau / kStep, 0.0, static_cast<double>(angle_.size() - 1));
    const auto i = std::min(static_cast<std::size_t>(u), angle_.size() - 2);
    return angle_[i] + (u - static_cast<double>(i)) * (angle_[i + 1] - angle_[i]);
  }

  // Landmarks relative to the CG at tau after take-off.
  Pose Offsets(double tau) const {
    Pose p = ChainPose(len_, TrunkAngle(tau), JointsAt(tau));
    const Eigen::Vector2d cg = Cg(p);
    for (auto& q : p) q -= cg;
    return p;
  }

 private:
  static constexpr double kStep = 1e-3;
  const LandmarkDiveOptions& o_;
  const Lengths& len_;
  const kinematics::SegmentModel& model_;
  Joints start_, target_, entry_;
  double trunk0_ = 0;
  std::vector<double> angle_;

  Joints JointsAt(double tau) const {
    const Joints in = Blend(start_, target_, SmoothStep(tau / o_.position_reached_s));
    if (o_.kickout_s <= 0 || tau <= o_.kickout_s) return in;
    return Blend(in, entry_, SmoothStep((tau - o_.kickout_s) / 0.15));
  }

  Eigen::Vector2d Cg(const Pose& p) const {
    Eigen::Vector2d cg(0, 0);
    for (int l = 0; l < kLandmarkCount; ++l) cg += model_.cg_weights()(l) * p[l];
    return cg;
  }

  // The trunk's angular velocity (rad/s, clockwise) that keeps H constant.
  double Omega(double tau) const {
    // Shape with the trunk upright; its rate by central differences.
    const double h = 1e-4;
    Pose p0 = ChainPose(len_, 0, JointsAt(tau)), pm = ChainPose(len_, 0, JointsAt(tau - h)),
         pp = ChainPose(len_, 0, JointsAt(tau + h));
    const Eigen::Vector2d c0 = Cg(p0), cm = Cg(pm), cp = Cg(pp);
    std::array<Eigen::Vector2d, kLandmarkCount> pos, vel, turn;
    for (int l = 0; l < kLandmarkCount; ++l) {
      pos[l] = p0[l] - c0;
      vel[l] = ((pp[l] - cp) - (pm[l] - cm)) / (2 * h);
      turn[l] = {pos[l].y(), -pos[l].x()};  // velocity of a unit clockwise rotation
    }
    // H(omega) is linear: H = B + A * omega.
    const double b = AngularMomentum(model_, pos, vel);
    const double a = AngularMomentum(model_, pos, turn);
    // The option is in the plane's convention (positive: the top toward the
    // water); the motion is made facing +x, so a diver facing the board
    // turns the other way in it.
    const double momentum = (o_.faces_board ? -1.0 : 1.0) * o_.takeoff_angular_momentum_kg_m2_per_s;
    return (momentum - b) / a;
  }
};

// Box-Muller on mt19937_64: the same numbers on every standard library.
class Noise {
 public:
  explicit Noise(uint64_t seed) : rng_(seed) {}
  double Gaussian(double sd) {
    if (sd == 0) return 0;
    const double u1 = (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53;
    return sd * std::sqrt(-2 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  }
  double Uniform(double half) {
    return half * (2 * (static_cast<double>(rng_() >> 11) * 0x1.0p-53) - 1);
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace

double AngularMomentum(const kinematics::SegmentModel& model,
                       const std::array<Eigen::Vector2d, kLandmarkCount>& position,
                       const std::array<Eigen::Vector2d, kLandmarkCount>& velocity) {
  std::array<double, kSegmentCount> rods{};
  rods.fill(1.0 / std::sqrt(12.0));
  return kinematics::AngularMomentum(model, rods, position, velocity);
}

kinematics::SegmentModel TrueSegmentModel(const LandmarkDiveOptions& o) {
  kinematics::SegmentParameters params = kinematics::LoadSegmentParameters(
      kinematics::AnthropometricTable::kDempster, kinematics::Sex::kMale);
  const auto table5 = kinematics::BodySegmentFractions(params);
  for (int s = 0; s < kSegmentCount; ++s) {
    const int b = Index(BodySegmentOf(static_cast<Segment>(s)));
    params.mass_fraction[s] *= o.mass_fractions[b] / table5[b];
  }
  return kinematics::SegmentModel(params, 0.57, o.body_mass_kg);
}

void LandmarkDiveOptions::Check() const {
  // Physical ranges: a diver, a board, a camera; they also bound the work
  // (a flight of 1e6 s or 1e7 samples a second would never finish).
  RequireRange(body_mass_kg, 15, 200, "athlete.body_mass_kg", "kg");
  RequireRange(height_m, 1, 2.5, "athlete.height_m", "m");
  RequireRange(leg_length_factor, 0.8, 1.2, "athlete.proportions.legs", "");
  RequireRange(trunk_length_factor, 0.8, 1.2, "athlete.proportions.trunk", "");
  RequireRange(arm_length_factor, 0.8, 1.2, "athlete.proportions.arms", "");
  RequireRange(hurdle_s, 0.1, 2, "motion.hurdle_s", "s");
  RequireRange(flight_s, 0.05, 3, "motion.flight_s", "s");
  RequireRange(board_stiffness_n_per_m, 1000, 100000, "board.stiffness_n_per_m", "N/m");
  RequireRange(board_mass_kg, 1, 100, "board.effective_mass_kg", "kg");
  RequireRange(sample_rate_hz, 10, 2000, "camera.sample_rate_hz", "Hz");
  RequireRange(touchdown_vy_m_per_s, -10, 0, "motion.touchdown_vy_m_per_s", "m/s");
  if (!(touchdown_vy_m_per_s < 0)) {
    throw Error(fmt::format("must be < 0 (falling onto the board), got {}", touchdown_vy_m_per_s),
                {.key = "motion.touchdown_vy_m_per_s"});
  }
  double sum = 0;
  for (double f : mass_fractions) {
    if (!(f > 0)) throw Error("every fraction must be > 0", {.key = "athlete.mass_fractions"});
    sum += f;
  }
  if (std::abs(sum - 1) > 1e-6) {
    throw Error(fmt::format("fractions sum to {}, not 1", sum), {.key = "athlete.mass_fractions"});
  }
  if (time_jitter_s < 0 || time_jitter_s >= 0.4 / sample_rate_hz) {
    throw Error("must be in [0, 0.4 / sample_rate_hz)", {.key = "camera.time_jitter_s"});
  }
  if (landmark_noise_sd_m < 0 || board_noise_sd_m < 0) {
    throw Error("noise must be >= 0", {.key = "noise.landmark_sd_m"});
  }
  if (!(position_reached_s > 0)) throw Error("must be > 0", {.key = "motion.position_reached_s"});
  if (kickout_s < 0 || (kickout_s > 0 && kickout_s < position_reached_s)) {
    throw Error("must be 0 (no opening) or after motion.position_reached_s",
                {.key = "motion.kickout_s"});
  }
  if (standing && !(stand_s >= 0 && stand_s <= 5)) {
    throw Error("must be in [0, 5] s", {.key = "motion.stand_s"});
  }
  if (!(takeoff_lean_deg >= -20 && takeoff_lean_deg <= 60)) {
    throw Error("must be in [-20, 60] deg", {.key = "motion.takeoff_lean_deg"});
  }
  if (!(ankle_delay_s >= -0.1 && ankle_delay_s <= 0.1)) {
    throw Error("must be in [-0.1, 0.1] s", {.key = "motion.ankle_delay_s"});
  }
  if (!(contact_x_m >= -1.0 && contact_x_m <= 0.2)) {
    throw Error("must be in [-1, 0.2] m (negative: on the board)", {.key = "motion.contact_x_m"});
  }
  if (floor && !standing) {
    throw Error("a jump from the floor starts standing", {.key = "motion.takeoff"},
                "set motion.takeoff: standing (or dive.surface: springboard)");
  }
  if (squat_jump && !floor) {
    throw Error("a squat jump is a dry-land jump", {.key = "motion.jump"},
                "set dive.surface: floor, or motion.jump: countermovement");
  }
  if (floor && !(landing_s >= 0 && landing_s <= 3)) {
    throw Error("must be in [0, 3] s", {.key = "motion.landing_s"});
  }
  if (floor && flight_position != FlightPosition::kHold) {
    throw Error("a jump from the floor keeps its own shape in the air (hold)",
                {.key = "motion.flight_position"});
  }
  if (flight_position == FlightPosition::kHold && takeoff_angular_momentum_kg_m2_per_s != 0) {
    throw Error("a rotation needs a flight position (layout, pike or tuck)",
                {.key = "motion.takeoff_angular_momentum_kg_m2_per_s"});
  }
}

LandmarkDiveOptions ReadLandmarkDiveOptions(const ConfigSection& root) {
  LandmarkDiveOptions o;
  const auto a = root.Section("athlete");
  o.body_mass_kg = a.GetDouble("body_mass_kg", o.body_mass_kg);
  // 0 is analyze's "unknown" (configs/default.yaml): the rendered diver then
  // has the generator's own height.
  if (const double h = a.GetDouble("height_m", o.height_m); h != 0) o.height_m = h;
  const auto fr = a.GetDoubleList(
      "mass_fractions", std::vector<double>(o.mass_fractions.begin(), o.mass_fractions.end()));
  if (fr.size() != kBodySegmentCount) {
    throw Error("needs 5 values: arms, head_and_torso, upper_legs, lower_legs, feet",
                {.key = "athlete.mass_fractions"});
  }
  std::copy(fr.begin(), fr.end(), o.mass_fractions.begin());
  const auto prop = a.Section("proportions");
  o.leg_length_factor = prop.GetDouble("legs", o.leg_length_factor);
  o.trunk_length_factor = prop.GetDouble("trunk", o.trunk_length_factor);
  o.arm_length_factor = prop.GetDouble("arms", o.arm_length_factor);
  const auto m = root.Section("motion");
  o.hurdle_s = m.GetDouble("hurdle_s", o.hurdle_s);
  o.touchdown_vy_m_per_s = m.GetDouble("touchdown_vy_m_per_s", o.touchdown_vy_m_per_s);
  o.hurdle_vx_m_per_s = m.GetDouble("hurdle_vx_m_per_s", o.hurdle_vx_m_per_s);
  o.flight_s = m.GetDouble("flight_s", o.flight_s);
  o.flight_position = m.GetEnum("flight_position", o.flight_position,
                                {{FlightPosition::kHold, "hold"},
                                 {FlightPosition::kLayout, "layout"},
                                 {FlightPosition::kPike, "pike"},
                                 {FlightPosition::kTuck, "tuck"}});
  o.position_reached_s = m.GetDouble("position_reached_s", o.position_reached_s);
  o.kickout_s = m.GetDouble("kickout_s", o.kickout_s);
  o.head_first = m.GetEnum("entry", o.head_first, {{false, "feet"}, {true, "head"}});
  o.standing = m.GetEnum("takeoff", o.standing, {{false, "hurdle"}, {true, "standing"}});
  o.stand_s = m.GetDouble("stand_s", o.stand_s);
  o.faces_board = m.GetEnum("facing", o.faces_board, {{false, "water"}, {true, "board"}});
  o.contact_x_m = m.GetDouble("contact_x_m", o.contact_x_m);
  o.takeoff_lean_deg = m.GetDouble("takeoff_lean_deg", o.takeoff_lean_deg);
  o.ankle_delay_s = m.GetDouble("ankle_delay_s", o.ankle_delay_s);
  o.takeoff_angular_momentum_kg_m2_per_s =
      m.GetDouble("takeoff_angular_momentum_kg_m2_per_s", o.takeoff_angular_momentum_kg_m2_per_s);
  o.squat_jump = m.GetEnum("jump", o.squat_jump, {{false, "countermovement"}, {true, "squat"}});
  o.landing_s = m.GetDouble("landing_s", o.landing_s);
  o.floor =
      root.Section("dive").GetEnum("surface", o.floor, {{false, "springboard"}, {true, "floor"}});
  if (o.floor) o.track_board_tip = false;
  const auto b = root.Section("board");
  o.board_stiffness_n_per_m = b.GetDouble("stiffness_n_per_m", o.board_stiffness_n_per_m);
  o.board_mass_kg = b.GetDouble("effective_mass_kg", o.board_mass_kg);
  if (!o.floor) o.track_board_tip = b.GetBool("track_tip", o.track_board_tip);
  const auto c = root.Section("camera");
  o.sample_rate_hz = c.GetDouble("sample_rate_hz", o.sample_rate_hz);
  o.start_time_s = c.GetDouble("start_time_s", o.start_time_s);
  o.time_jitter_s = c.GetDouble("time_jitter_s", o.time_jitter_s);
  const auto n = root.Section("noise");
  o.landmark_noise_sd_m = n.GetDouble("landmark_sd_m", o.landmark_noise_sd_m);
  o.board_noise_sd_m = n.GetDouble("board_sd_m", o.board_noise_sd_m);
  o.seed = static_cast<uint64_t>(n.GetInt("seed", static_cast<int>(o.seed)));
  o.Check();
  return o;
}

LandmarkDive MakeLandmarkDive(const LandmarkDiveOptions& o) {
  o.Check();
  // The true body: Dempster's table with the five totals rescaled.
  const Profiles& profiles = o.squat_jump ? kSquatProfiles
                             : o.floor    ? kCmjProfiles
                             : o.standing ? kStandingProfiles
                                          : kHurdleProfiles;
  const TrueBody body{LengthsFor(o), TrueSegmentModel(o), o.body_mass_kg,
                      profiles,      o.takeoff_lean_deg,  o.ankle_delay_s};
  const double M = o.body_mass_kg, mb = o.board_mass_kg, k = o.board_stiffness_n_per_m;

  // Board contact: integrate the board (RK4, fine fixed step) from touchdown
  // until the contact force vanishes during the recoil.
  // Absolute time of touchdown, or of the start of a standing press (the
  // diver stands still on the loaded board before it).
  const double t_td = o.start_time_s + (o.standing ? o.stand_s : o.hurdle_s);
  auto rel = [&](double t) { return t - t_td; };
  const Eigen::Vector2d cg_td = body.Offset(0.0);  // toe at the origin at touchdown
  const double toe_v_td = o.touchdown_vy_m_per_s - body.OffsetDot(0.0).y();
  auto board_acc = [&](double t, double y) {
    return (-k * y - M * (body.OffsetDdot(rel(t)).y() + kG)) / (M + mb);
  };
  auto contact_force = [&](double t, double y) {
    return M * (board_acc(t, y) + body.OffsetDdot(rel(t)).y() + kG);
  };
  struct BoardState {
    double t, y, v;
  };
  std::vector<BoardState> contact;
  const double dt = 1e-4;
  // Standing: the board starts at its static deflection under the diver, at
  // rest, from the start of the recording.
  BoardState s =
      o.standing ? BoardState{o.start_time_s, -M * kG / k, 0.0} : BoardState{t_td, 0.0, toe_v_td};
  contact.push_back(s);
  double t_low = t_td, y_low = 0, peak_force = 0, min_force = 1e300;
  double t_to = -1;
  if (o.floor) {
    // A rigid floor: the toes stay at y = 0 and the floor's push is what
    // accelerates the CG, M (o'' + g). It can only push: a dip that falls
    // faster than g would leave the floor, which no jump here means to do.
    double cg_low = body.Offset(rel(s.t)).y();
    for (int step = 0; step < 200000; ++step) {
      const double t = s.t + dt;
      const double force = M * (body.OffsetDdot(rel(t)).y() + kG);
      const double cg_y = body.Offset(rel(t)).y();
      if (cg_y < cg_low) cg_low = cg_y, t_low = t;
      if (force <= 0) {
        if (body.OffsetDot(rel(t)).y() <= 0) {
          throw Error(fmt::format("synthetic jump: the dip at {:.3f} s falls faster than g", t),
                      {.key = "motion.jump"});
        }
        const double f0 = M * (body.OffsetDdot(rel(s.t)).y() + kG);
        t_to = s.t + f0 / (f0 - force) * dt;
        contact.push_back({t_to, 0.0, 0.0});
        break;
      }
      peak_force = std::max(peak_force, force);
      min_force = std::min(min_force, force);
      s = {t, 0.0, 0.0};
      contact.push_back(s);
    }
  }
  for (int step = 0; step < 200000 && !o.floor; ++step) {
    auto f = [&](double t, double y, double v) {
      return std::array<double, 2>{v, board_acc(t, y)};
    };
    const auto k1 = f(s.t, s.y, s.v);
    const auto k2 = f(s.t + dt / 2, s.y + dt / 2 * k1[0], s.v + dt / 2 * k1[1]);
    const auto k3 = f(s.t + dt / 2, s.y + dt / 2 * k2[0], s.v + dt / 2 * k2[1]);
    const auto k4 = f(s.t + dt, s.y + dt * k3[0], s.v + dt * k3[1]);
    BoardState next{s.t + dt, s.y + dt / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
                    s.v + dt / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])};
    const double force = contact_force(next.t, next.y);
    if (next.y < y_low) {
      y_low = next.y;
      t_low = next.t;
    }
    if (next.v > 0 && force <= 0) {
      // Take-off between s and next: interpolate the zero of the force.
      const double f0 = contact_force(s.t, s.y);
      const double u = f0 / (f0 - force);
      t_to = s.t + u * dt;
      contact.push_back({t_to, s.y + u * (next.y - s.y), s.v + u * (next.v - s.v)});
      break;
    }
    peak_force = std::max(peak_force, force);
    min_force = std::min(min_force, force);
    s = next;
    contact.push_back(s);
  }
  if (t_to < 0) throw Error("synthetic dive: the diver never leaves the board");
  const BoardState dep = contact.back();
  const Eigen::Vector2d off_to = body.Offset(rel(t_to));
  const Eigen::Vector2d offd_to = body.OffsetDot(rel(t_to));
  const double cg_y_to = dep.y + off_to.y(), cg_vy_to = dep.v + offd_to.y();
  const double cg_x_to = off_to.x(), cg_vx_to = offd_to.x();
  const double board_w = std::sqrt(k / mb);

  auto board_at = [&](double t) -> std::array<double, 3> {  // y, v, a
    if (o.floor || (!o.standing && t <= t_td)) return {0, 0, 0};
    const double t_contact = o.standing ? o.start_time_s : t_td;
    if (t >= t_to) {  // free vibration of the unloaded board
      const double tau = t - t_to;
      const double y = dep.y * std::cos(board_w * tau) + dep.v / board_w * std::sin(board_w * tau);
      const double v = -dep.y * board_w * std::sin(board_w * tau) + dep.v * std::cos(board_w * tau);
      return {y, v, -board_w * board_w * y};
    }
    const size_t i = std::min<size_t>(static_cast<size_t>(std::max(0.0, t - t_contact) / dt),
                                      contact.size() - 2);
    const BoardState& a = contact[i];
    const BoardState& b = contact[i + 1];
    const double u = (t - a.t) / (b.t - a.t);
    const double y = a.y + u * (b.y - a.y);
    return {y, a.v + u * (b.v - a.v), board_acc(t, y)};
  };

  LandmarkDive dive;
  LandmarkDiveTruth& truth = dive.truth;
  truth.touchdown_s = t_td;
  truth.standing = o.standing;
  truth.takeoff_s = t_to;
  truth.max_depression_s = t_low;
  truth.takeoff_cg_y_m = cg_y_to;
  truth.takeoff_cg_vy_m_per_s = cg_vy_to;
  truth.apex_height_m = cg_y_to + cg_vy_to * cg_vy_to / (2 * kG);
  truth.peak_contact_force_n = peak_force;
  truth.min_contact_force_n = min_force;
  truth.segment_mass_kg = body.model.body_segment_mass_kg();

  // A dry-land jump: in the air the joints run on from the take-off's
  // motion and stop within a few hundredths of a second, as a jumper's do
  // once the push is over, then come back to the take-off's posture by the
  // landing, coming to rest as the toes touch: profile time runs on by
  // p(tau) = s (1 - exp(-tau / s)) (1 - (tau / T)^2)^2, with T = 2 vy / g
  // the flight that lands at the take-off's CG height. The toes' return to
  // y = 0 on the way down is found on a fine grid and interpolated.
  const double air_s = 2 * cg_vy_to / kG;
  auto pose_time = [&](double t) {
    if (!o.floor || t <= t_to) return rel(t);
    const double tau = std::min(t - t_to, air_s), u = tau / air_s;
    return rel(t_to) +
           kJointStop_s * (1 - std::exp(-tau / kJointStop_s)) * (1 - u * u) * (1 - u * u);
  };
  double t_land = std::numeric_limits<double>::infinity();
  Eigen::Vector2d toe_land(0, 0);
  if (o.floor) {
    auto toe_y = [&](double tau) {
      return cg_y_to + cg_vy_to * tau - 0.5 * kG * tau * tau -
             body.Offset(pose_time(t_to + tau)).y();
    };
    double prev = toe_y(0.02);
    for (double tau = 0.02 + dt; tau < 5; tau += dt) {
      const double y = toe_y(tau);
      if (y <= 0 && cg_vy_to - kG * tau < 0) {
        const double at = tau - dt + prev / (prev - y) * dt;
        t_land = t_to + at;
        toe_land = {cg_x_to + cg_vx_to * at - body.Offset(pose_time(t_land)).x(), 0.0};
        break;
      }
      prev = y;
    }
    if (!std::isfinite(t_land)) throw Error("synthetic jump: the diver never lands");
  }
  // The catch lasts as long as makes its first motion the fall's speed (the
  // toes stop, the CG does not): with a catch of 1 s the CG starts down at
  // dO/dt, so catch_s = dO/dt / vy at the touchdown.
  const double air_pose_time = std::isfinite(t_land) ? pose_time(t_land) : 0.0;
  double catch_s = 0.25;
  if (o.floor) {
    const LandingProfiles unit(body.profiles, air_pose_time, 1.0);
    const TrueBody probe{body.len, body.model, M, unit.profiles};
    const double h = 1e-5;
    const double rate = (probe.Offset(h).y() - probe.Offset(0.0).y()) / h;
    const double vy_land = cg_vy_to - kG * (t_land - t_to);
    catch_s = std::clamp(rate / vy_land, 0.1, 0.6);
  }
  const LandingProfiles landing_profiles(body.profiles, air_pose_time, catch_s);
  const TrueBody landing{body.len, body.model, M, landing_profiles.profiles};
  if (o.floor) {
    truth.floor = true;
    truth.landing_s = t_land;
    truth.landing_cg_y_m = landing.Offset(0.0).y();
  }

  const double facing = o.faces_board ? -1.0 : 1.0;
  std::optional<FlightMotion> flight;
  if (o.flight_position != FlightPosition::kHold) {
    flight.emplace(o, body.len, body.model, body.PoseAt(rel(t_to)));
  }

  Noise noise(o.seed);
  kinematics::LandmarkTrack& track = dive.track;
  track.source = "synthetic";
  const double t_end = o.floor ? t_land + o.landing_s : t_to + o.flight_s;
  const int n = static_cast<int>(std::floor((t_end - o.start_time_s) * o.sample_rate_hz)) + 1;
  for (int l = 0; l < kLandmarkCount; ++l) {
    track.x_m[l].resize(n);
    track.y_m[l].resize(n);
    track.confidence[l].assign(n, 1.0);
  }
  if (o.track_board_tip) track.board_tip_y_m.resize(n);
  for (int i = 0; i < n; ++i) {
    double t = o.start_time_s + i / o.sample_rate_hz;
    if (i > 0) t += noise.Uniform(o.time_jitter_s);
    track.time_s.push_back(t);
    track.frame.push_back(i);
    const bool landed = t >= t_land;
    const Pose pose = landed ? landing.PoseAt(t - t_land) : body.PoseAt(pose_time(t));
    const Eigen::Vector2d off = landed ? landing.Offset(t - t_land) : body.Offset(pose_time(t));
    Eigen::Vector2d cg, toe;
    double vy = 0, ay = 0;
    std::string phase;
    const auto board = board_at(t);
    if (t < t_td && !o.standing) {
      const double tau = t - t_td;
      cg = {cg_td.x() + o.hurdle_vx_m_per_s * tau,
            cg_td.y() + o.touchdown_vy_m_per_s * tau - 0.5 * kG * tau * tau};
      vy = o.touchdown_vy_m_per_s - kG * tau;
      ay = -kG;
      toe = cg - off;
      phase = "hurdle";
      if (toe.y() < -1e-9)
        throw Error("synthetic dive: the toes pass through the board in the hurdle");
    } else if (landed) {
      toe = toe_land;
      cg = toe + off;
      vy = landing.OffsetDot(t - t_land).y();
      ay = landing.OffsetDdot(t - t_land).y();
      phase = "landing";
    } else if (t <= t_to) {
      toe = {0.0, board[0]};
      cg = toe + off;
      vy = board[1] + body.OffsetDot(rel(t)).y();
      ay = board[2] + body.OffsetDdot(rel(t)).y();
      phase = "contact";
    } else {
      const double tau = t - t_to;
      cg = {cg_x_to + cg_vx_to * tau, cg_y_to + cg_vy_to * tau - 0.5 * kG * tau * tau};
      vy = cg_vy_to - kG * tau;
      ay = -kG;
      toe = cg - off;
      phase = "flight";
    }
    Pose world;
    for (int l = 0; l < kLandmarkCount; ++l) world[l] = toe + pose[l];
    if (flight && t > t_to) {
      const Pose offsets = flight->Offsets(t - t_to);
      for (int l = 0; l < kLandmarkCount; ++l) world[l] = cg + offsets[l];
    }
    // The motion is made facing +x with the toes at the tip; a diver facing
    // the board is its mirror image, standing contact_x_m from the tip.
    for (auto& q : world) q.x() = o.contact_x_m + facing * q.x();
    cg.x() = o.contact_x_m + facing * cg.x();
    truth.trunk_angle_deg.push_back(
        AngleOf(world[Index(Landmark::kHipR)], world[Index(Landmark::kShoulderR)]));
    for (int l = 0; l < kLandmarkCount; ++l) {
      const Eigen::Vector2d p = world[l];
      track.x_m[l][i] = p.x() + noise.Gaussian(o.landmark_noise_sd_m);
      track.y_m[l][i] = p.y() + noise.Gaussian(o.landmark_noise_sd_m);
    }
    if (o.track_board_tip) track.board_tip_y_m[i] = board[0] + noise.Gaussian(o.board_noise_sd_m);
    truth.cg_x_m.push_back(cg.x());
    truth.cg_y_m.push_back(cg.y());
    truth.cg_vy_m_per_s.push_back(vy);
    truth.cg_ay_m_per_s2.push_back(ay);
    truth.board_y_m.push_back(board[0]);
    truth.board_ay_m_per_s2.push_back(board[2]);
    truth.phase.push_back(phase);
  }
  return dive;
}

nlohmann::ordered_json TruthJson(const LandmarkDiveTruth& t) {
  using Json = nlohmann::ordered_json;
  Json masses = Json::object();
  for (int b = 0; b < kBodySegmentCount; ++b) {
    masses[std::string(BodySegmentName(static_cast<BodySegment>(b)))] = t.segment_mass_kg[b];
  }
  Json events = t.standing ? Json{{"press_start", t.touchdown_s},
                                  {"touchdown", nullptr},
                                  {"max_depression", t.max_depression_s},
                                  {"takeoff", t.takeoff_s}}
                           : Json{{"touchdown", t.touchdown_s},
                                  {"max_depression", t.max_depression_s},
                                  {"takeoff", t.takeoff_s}};
  if (t.floor) {
    events["landing"] = t.landing_s;
    return Json{{"surface", "floor"},
                {"events_s", events},
                {"segment_mass_kg", masses},
                {"takeoff_cg_y_m", t.takeoff_cg_y_m},
                {"takeoff_cg_vy_m_per_s", t.takeoff_cg_vy_m_per_s},
                {"apex_height_m", t.apex_height_m},
                {"rise_m", t.apex_height_m - t.takeoff_cg_y_m},
                {"flight_time_s", t.landing_s - t.takeoff_s},
                {"landing_cg_y_m", t.landing_cg_y_m},
                {"peak_contact_force_n", t.peak_contact_force_n}};
  }
  return Json{{"events_s", events},
              {"segment_mass_kg", masses},
              {"takeoff_cg_y_m", t.takeoff_cg_y_m},
              {"takeoff_cg_vy_m_per_s", t.takeoff_cg_vy_m_per_s},
              {"apex_height_m", t.apex_height_m},
              {"peak_contact_force_n", t.peak_contact_force_n}};
}

void WriteLandmarkDive(const std::filesystem::path& dir, const LandmarkDive& dive,
                       const std::string& effective_config_yaml) {
  const auto truth = TruthJson(dive.truth);
  EnsureDirectory(dir);
  WriteFileAtomically(dir / "landmarks.csv",
                      "# synthetic springboard jump made by `divelab synth` (see README)\n" +
                          kinematics::LandmarkCsvText(dive.track));
  WriteFileAtomically(dir / "truth.json", truth.dump(2) + "\n");
  WriteRunYaml(dir, effective_config_yaml);
}

}  // namespace divelab::synth
