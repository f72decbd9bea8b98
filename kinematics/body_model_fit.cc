#include "kinematics/body_model_fit.h"

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <future>
#include <memory>
#include <numbers>

#include "core/error.h"
#include "core/numeric.h"

namespace divelab::kinematics {

void BodyModelOptions::Check() const {
  auto positive = [](double v, const char* key) {
    if (!(v > 0) || !std::isfinite(v)) {
      throw ConfigError(fmt::format("must be a positive number, got {}", v),
                        {.key = std::string("smoothing.model.") + key});
    }
  };
  auto non_negative = [](double v, const char* key) {
    if (!(v >= 0) || !std::isfinite(v)) {
      throw ConfigError(fmt::format("must be zero or positive, got {}", v),
                        {.key = std::string("smoothing.model.") + key});
    }
  };
  positive(loss_scale_m, "loss_scale_m");
  if (cutoff_candidates_hz.empty()) {
    throw ConfigError("needs at least one cut-off frequency",
                      {.key = "smoothing.model.cutoff_candidates_hz"});
  }
  for (double c : cutoff_candidates_hz) positive(c, "cutoff_candidates_hz");
  if (cv_block_frames < 1 || cv_block_frames > 100) {
    throw ConfigError(fmt::format("must be 1..100 frames, got {}", cv_block_frames),
                      {.key = "smoothing.model.cv_block_frames"});
  }
  if (jackknife_groups < 0 || jackknife_groups == 1 || jackknife_groups > 20) {
    throw ConfigError(fmt::format("must be 0 or 2..20, got {}", jackknife_groups),
                      {.key = "smoothing.model.jackknife_groups"});
  }
  if (cv_folds < 2 || cv_folds > 20) {
    throw ConfigError(fmt::format("must be 2..20, got {}", cv_folds),
                      {.key = "smoothing.model.cv_folds"});
  }
  positive(length_prior_sd_fraction, "length_prior_sd_fraction");
  auto range = [](double lo, double hi, const char* key) {
    if (!(lo < hi) || lo < -180 || hi > 180) {
      throw ConfigError(
          fmt::format("the range {}..{} deg must be increasing within -180..180", lo, hi),
          {.key = std::string("smoothing.model.") + key});
    }
  };
  range(hip_min_deg, hip_max_deg, "hip_min_deg");
  range(knee_min_deg, knee_max_deg, "knee_min_deg");
  range(ankle_min_deg, ankle_max_deg, "ankle_min_deg");
  range(elbow_min_deg, elbow_max_deg, "elbow_min_deg");
  positive(joint_range_sd_deg, "joint_range_sd_deg");
  non_negative(side_difference_sd_deg, "side_difference_sd_deg");
  non_negative(flight_acceleration_sd_m_per_s2, "flight_acceleration_sd_m_per_s2");
  non_negative(contact_toe_sd_m, "contact_toe_sd_m");
  non_negative(contact_force_sd_m_per_s2, "contact_force_sd_m_per_s2");
  positive(contact_board_sd_fraction, "contact_board_sd_fraction");
  if (!(cg_systematic_sd_m >= 0 && cg_systematic_sd_m <= 0.2)) {
    throw ConfigError(fmt::format("must be in [0, 0.2] m, got {}", cg_systematic_sd_m),
                      {.key = "smoothing.model.cg_systematic_sd_m"});
  }
  non_negative(flight_angular_momentum_rate_sd, "flight_angular_momentum_rate_sd");
  if (max_iterations < 1 || max_iterations > 10000) {
    throw ConfigError(fmt::format("must be 1..10000, got {}", max_iterations),
                      {.key = "smoothing.model.max_iterations"});
  }
  if (threads < 1 || threads > 256) {
    throw ConfigError(fmt::format("must be 1..256, got {}", threads),
                      {.key = "smoothing.model.threads"});
  }
}

namespace {

// Per-frame unknowns: the hip (x, y) and the absolute angle (rad, from +x,
// counter-clockwise) of each segment of the chain.
constexpr int kPoseSize = 16;
enum Angle {
  kHead = 2,  // shoulder centre -> ear
  kTrunk,     // hip -> shoulder centre
  kUpperArmR,
  kForearmR,
  kHandR,
  kUpperArmL,
  kForearmL,
  kHandL,
  kThighR,
  kShankR,
  kFootR,
  kThighL,
  kShankL,
  kFootL,
};
// Per-clip unknowns: the lengths, one per segment kind (both sides share one),
// and the shoulder reading's rise (below).
constexpr int kSegmentLengthCount = 8;
constexpr int kLengthCount = kSegmentLengthCount + 1;
enum Length {
  kLHead,
  kLTrunk,
  kLUpperArm,
  kLForearm,
  kLHand,
  kLThigh,
  kLShank,
  kLFoot,
  // A pose model's shoulder point rises along the trunk with the arms, by
  // this much (m) with the arms straight up (it keys on the shoulder's
  // outline, which lifts with the arm). A moving joint for the arms to hang
  // from was tried too: with the arms up most of a clip it traded against
  // the trunk's length, and on a poorly read clip the body's proportions ran
  // away (a trunk of 4 cm, shanks of 77).
  kLShoulderReadingRise,
};
// The segment lengths' bounds, as fractions of the clip's robust lengths.
constexpr double kShortestLengthFraction = 0.5, kLongestLengthFraction = 1.25;
// Sd (m) of the rise's prior towards none, and its most.
constexpr double kShoulderRisePriorSd_m = 0.05;
constexpr double kShoulderRiseMax_m = 0.15;

template <typename T>
using Point = std::array<T, 2>;

// The chain, parents first: each segment's angle and length, the landmark it
// starts from and the one it ends at. In the plane both shoulders are the
// shoulder centre (shoulder_l is set beside shoulder_r) and the hip is the root.
struct Link {
  int angle, length;
  Landmark from, to;
};
constexpr std::array<Link, 14> kLinks = {{
    {kTrunk, kLTrunk, Landmark::kHipR, Landmark::kShoulderR},
    {kHead, kLHead, Landmark::kShoulderR, Landmark::kEarR},
    {kUpperArmR, kLUpperArm, Landmark::kShoulderR, Landmark::kElbowR},
    {kForearmR, kLForearm, Landmark::kElbowR, Landmark::kWristR},
    {kHandR, kLHand, Landmark::kWristR, Landmark::kFingertipR},
    {kUpperArmL, kLUpperArm, Landmark::kShoulderR, Landmark::kElbowL},
    {kForearmL, kLForearm, Landmark::kElbowL, Landmark::kWristL},
    {kHandL, kLHand, Landmark::kWristL, Landmark::kFingertipL},
    {kThighR, kLThigh, Landmark::kHipR, Landmark::kKneeR},
    {kShankR, kLShank, Landmark::kKneeR, Landmark::kAnkleR},
    {kFootR, kLFoot, Landmark::kAnkleR, Landmark::kToeR},
    {kThighL, kLThigh, Landmark::kHipR, Landmark::kKneeL},
    {kShankL, kLShank, Landmark::kKneeL, Landmark::kAnkleL},
    {kFootL, kLFoot, Landmark::kAnkleL, Landmark::kToeL},
}};

// How far the arms are raised, 0 (down along the trunk) to 1 (straight up
// along it), both arms' mean: (1 - cos) / 2 of each upper arm's angle from
// hanging down.
template <typename T>
T ArmElevation(const T* q) {
  return T(0.25) * (T(2) + cos(q[kUpperArmR] - q[kTrunk]) + cos(q[kUpperArmL] - q[kTrunk]));
}

// The links from the hip to each landmark, hip first (at most four: hip ->
// shoulder -> elbow -> wrist -> fingertip), found from kLinks.
struct Chain {
  int steps = 0;
  std::array<int, 4> link{};  // indices into kLinks
};
constexpr std::array<Chain, kLandmarkCount> kChains = [] {
  std::array<Chain, kLandmarkCount> c{};
  for (int l = 0; l < kLandmarkCount; ++l) {
    const Landmark target = static_cast<Landmark>(l) == Landmark::kShoulderL
                                ? Landmark::kShoulderR
                                : static_cast<Landmark>(l);
    std::array<int, 4> up{};  // from the landmark towards the hip
    int n = 0;
    for (Landmark at = target; at != Landmark::kHipR;) {
      for (int i = 0; i < static_cast<int>(kLinks.size()); ++i) {
        if (kLinks[static_cast<size_t>(i)].to == at) {
          up[static_cast<size_t>(n++)] = i;
          at = kLinks[static_cast<size_t>(i)].from;
          break;
        }
      }
    }
    Chain& ch = c[static_cast<size_t>(l)];
    ch.steps = n;
    for (int i = 0; i < n; ++i)
      ch.link[static_cast<size_t>(i)] = up[static_cast<size_t>(n - 1 - i)];
  }
  return c;
}();

// One landmark by forward kinematics (cheaper than all 16 for its residual).
template <typename T>
Point<T> LandmarkPoint(const T* q, const T* len, int landmark) {
  Point<T> p{q[0], q[1]};
  const Chain& ch = kChains[static_cast<size_t>(landmark)];
  for (int i = 0; i < ch.steps; ++i) {
    const Link& k = kLinks[static_cast<size_t>(ch.link[static_cast<size_t>(i)])];
    p[0] += len[k.length] * cos(q[k.angle]);
    p[1] += len[k.length] * sin(q[k.angle]);
  }
  return p;
}

// Where the pose model reads a landmark on this body: the landmark, but for
// the shoulders, which it reads risen with the arms.
template <typename T>
Point<T> ReadingOf(const T* q, const T* len, int landmark) {
  Point<T> p = LandmarkPoint(q, len, landmark);
  if (landmark == Index(Landmark::kShoulderR) || landmark == Index(Landmark::kShoulderL)) {
    const T rise = len[kLShoulderReadingRise] * ArmElevation(q);
    p[0] += rise * cos(q[kTrunk]);
    p[1] += rise * sin(q[kTrunk]);
  }
  return p;
}

// The segments of the two sides, right then left.
constexpr std::array<std::pair<int, int>, 6> kSidePairs = {{{kUpperArmR, kUpperArmL},
                                                            {kForearmR, kForearmL},
                                                            {kHandR, kHandL},
                                                            {kThighR, kThighL},
                                                            {kShankR, kShankL},
                                                            {kFootR, kFootL}}};

// One landmark seen in one frame: the model's point minus the measurement,
// scaled by the square root of its confidence. There are sixteen a frame,
// the bulk of the problem, so their derivatives are written out: the hip's
// position, and along the landmark's chain each link's L (-sin a, cos a) by
// its angle and (cos a, sin a) by its length; for the shoulders the
// reading's rise (ReadingOf) too.
class LandmarkCost final : public ceres::SizedCostFunction<2, kPoseSize, kLengthCount> {
 public:
  LandmarkCost(int landmark, double x, double y, double sqrt_weight)
      : landmark_(landmark), x_(x), y_(y), w_(sqrt_weight) {}
  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    const double* q = p[0];
    const double* len = p[1];
    double* jq = jacobians != nullptr ? jacobians[0] : nullptr;
    double* jl = jacobians != nullptr ? jacobians[1] : nullptr;
    if (jq != nullptr) {
      std::fill_n(jq, 2 * kPoseSize, 0.0);
      jq[0] = w_;
      jq[kPoseSize + 1] = w_;
    }
    if (jl != nullptr) std::fill_n(jl, 2 * kLengthCount, 0.0);
    double px = q[0], py = q[1];
    const Chain& ch = kChains[static_cast<size_t>(landmark_)];
    for (int i = 0; i < ch.steps; ++i) {
      const Link& k = kLinks[static_cast<size_t>(ch.link[static_cast<size_t>(i)])];
      const double c = std::cos(q[k.angle]), sn = std::sin(q[k.angle]), l = len[k.length];
      px += l * c;
      py += l * sn;
      if (jq != nullptr) {
        jq[k.angle] += -w_ * l * sn;
        jq[kPoseSize + k.angle] += w_ * l * c;
      }
      if (jl != nullptr) {
        jl[k.length] += w_ * c;
        jl[kLengthCount + k.length] += w_ * sn;
      }
    }
    if (landmark_ == Index(Landmark::kShoulderR) || landmark_ == Index(Landmark::kShoulderL)) {
      // rise = R E, E = (2 + cos(u_r - t) + cos(u_l - t)) / 4, along the trunk.
      const double t = q[kTrunk], ct = std::cos(t), st = std::sin(t);
      const double sr = std::sin(q[kUpperArmR] - t), sl = std::sin(q[kUpperArmL] - t);
      const double e = ArmElevation(q), rise_len = len[kLShoulderReadingRise];
      px += rise_len * e * ct;
      py += rise_len * e * st;
      if (jq != nullptr) {
        const double de_dt = 0.25 * (sr + sl), de_dr = -0.25 * sr, de_dl = -0.25 * sl;
        jq[kTrunk] += w_ * rise_len * (de_dt * ct - e * st);
        jq[kPoseSize + kTrunk] += w_ * rise_len * (de_dt * st + e * ct);
        jq[kUpperArmR] += w_ * rise_len * de_dr * ct;
        jq[kPoseSize + kUpperArmR] += w_ * rise_len * de_dr * st;
        jq[kUpperArmL] += w_ * rise_len * de_dl * ct;
        jq[kPoseSize + kUpperArmL] += w_ * rise_len * de_dl * st;
      }
      if (jl != nullptr) {
        jl[kLShoulderReadingRise] += w_ * e * ct;
        jl[kLengthCount + kLShoulderReadingRise] += w_ * e * st;
      }
    }
    r[0] = w_ * (px - x_);
    r[1] = w_ * (py - y_);
    return true;
  }

 private:
  int landmark_;
  double x_, y_, w_;
};

// The jerk of every unknown over four consecutive frames: the third divided
// difference (times 3! = the third derivative), scaled so that its square
// summed over the clip is lambda times the integral of the squared jerk.
// Angles count as arcs of a characteristic 0.5 m, so that one weight serves
// positions and angles alike.
class JerkCost final
    : public ceres::SizedCostFunction<kPoseSize, kPoseSize, kPoseSize, kPoseSize, kPoseSize> {
 public:
  JerkCost(std::array<double, 4> c, double scale) : c_(c), scale_(scale) {}
  // Linear in the poses, so its derivatives are constants: written out, where
  // automatic differentiation over the four frames' 64 unknowns was a third
  // of the fit's time.
  bool Evaluate(double const* const* q, double* r, double** jacobians) const override {
    for (int j = 0; j < kPoseSize; ++j) {
      r[j] = Unit(j) * (c_[0] * q[0][j] + c_[1] * q[1][j] + c_[2] * q[2][j] + c_[3] * q[3][j]);
    }
    if (jacobians == nullptr) return true;
    for (int i = 0; i < 4; ++i) {
      if (jacobians[i] == nullptr) continue;
      std::fill_n(jacobians[i], kPoseSize * kPoseSize, 0.0);
      for (int j = 0; j < kPoseSize; ++j) jacobians[i][j * kPoseSize + j] = Unit(j) * c_[i];
    }
    return true;
  }

 private:
  double Unit(int j) const { return scale_ * (j < 2 ? 1.0 : 0.5); }
  std::array<double, 4> c_;
  double scale_;
};

// The physics priors couple three or four frames through the whole body.
// Automatic differentiation over all their unknowns at once (57 to 73 per
// residual, each frame's forward kinematics repeated for every residual it
// enters) made them two thirds of the fit's time. Instead each frame's
// landmarks come with their derivatives by the frame's pose and the lengths
// (LandmarksOfFrame), and the priors, linear or bilinear in the landmarks,
// chain those by hand. BodyModelFit.ThePhysicsPriorsDerivativesAreTheirOwn
// checks every residual's derivatives against numeric differentiation.
constexpr int kFrameUnknowns = kPoseSize + kLengthCount;
constexpr int kCoordinates = 2 * kLandmarkCount;

// One frame's 16 landmarks (x, y interleaved) and, when asked, their
// derivatives with respect to the frame's pose (columns 0-15) and the
// lengths (16-24).
struct FrameLandmarks {
  Eigen::Matrix<double, kCoordinates, 1> p;
  Eigen::Matrix<double, kCoordinates, kFrameUnknowns> d;
};

FrameLandmarks LandmarksOfFrame(const double* q, const double* len, bool derivatives) {
  // Each link adds L (cos a, sin a) to its parent's point, so a landmark's
  // derivatives are its parent's plus L (-sin a, cos a) by the link's angle
  // and (cos a, sin a) by its length: written out, at a fraction of what
  // automatic differentiation of the chain costs.
  FrameLandmarks f;
  const int hip = Index(Landmark::kHipR);
  f.p(2 * hip) = q[0];
  f.p(2 * hip + 1) = q[1];
  if (derivatives) {
    f.d.setZero();
    f.d(2 * hip, 0) = 1.0;
    f.d(2 * hip + 1, 1) = 1.0;
  }
  for (const Link& k : kLinks) {
    const int from = Index(k.from), to = Index(k.to);
    const double c = std::cos(q[k.angle]), sn = std::sin(q[k.angle]), l = len[k.length];
    f.p(2 * to) = f.p(2 * from) + l * c;
    f.p(2 * to + 1) = f.p(2 * from + 1) + l * sn;
    if (derivatives) {
      f.d.row(2 * to) = f.d.row(2 * from);
      f.d.row(2 * to + 1) = f.d.row(2 * from + 1);
      f.d(2 * to, k.angle) += -l * sn;
      f.d(2 * to + 1, k.angle) += l * c;
      f.d(2 * to, kPoseSize + k.length) += c;
      f.d(2 * to + 1, kPoseSize + k.length) += sn;
    }
    if (k.to == Landmark::kShoulderR) {
      const int left = Index(Landmark::kShoulderL);
      f.p.segment<2>(2 * left) = f.p.segment<2>(2 * to);
      if (derivatives) f.d.middleRows<2>(2 * left) = f.d.middleRows<2>(2 * to);
    }
  }
  return f;
}

// The CG's rows: cg = W p, W 2 x 32 from the landmark weights.
Eigen::Matrix<double, 2, kCoordinates> CgRows(const LandmarkRow& w) {
  Eigen::Matrix<double, 2, kCoordinates> m = Eigen::Matrix<double, 2, kCoordinates>::Zero();
  for (int l = 0; l < kLandmarkCount; ++l) {
    m(0, 2 * l) = w(l);
    m(1, 2 * l + 1) = w(l);
  }
  return m;
}

// Writes g' dP (a residual's derivatives by the frame's landmarks, g, through
// the frame's forward kinematics) into row-major Jacobians: the frame's pose
// block, and added into the lengths' block (each when asked for).
template <int Residuals>
void ChainFrame(const Eigen::Matrix<double, Residuals, kCoordinates>& g, const FrameLandmarks& f,
                double* pose_jacobian, double* length_jacobian) {
  const Eigen::Matrix<double, Residuals, kFrameUnknowns> j = g * f.d;
  for (int r = 0; r < Residuals; ++r) {
    if (pose_jacobian != nullptr)
      for (int c = 0; c < kPoseSize; ++c) pose_jacobian[r * kPoseSize + c] = j(r, c);
    if (length_jacobian != nullptr)
      for (int c = 0; c < kLengthCount; ++c)
        length_jacobian[r * kLengthCount + c] += j(r, kPoseSize + c);
  }
}

// In flight the CG's second divided difference is (0, -g).
class FreeFallCost final
    : public ceres::SizedCostFunction<2, kPoseSize, kPoseSize, kPoseSize, kLengthCount> {
 public:
  FreeFallCost(std::array<double, 3> c, double g, double inv_sd, const LandmarkRow& cg_weights)
      : c_(c), g_(g), inv_sd_(inv_sd), w_(CgRows(cg_weights)) {}
  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    const bool derivatives = jacobians != nullptr;
    Eigen::Vector2d sum(0, g_);
    std::array<FrameLandmarks, 3> f;
    for (int i = 0; i < 3; ++i) {
      f[i] = LandmarksOfFrame(p[i], p[3], derivatives);
      sum += c_[i] * (w_ * f[i].p);
    }
    r[0] = inv_sd_ * sum(0);
    r[1] = inv_sd_ * sum(1);
    if (!derivatives) return true;
    if (jacobians[3] != nullptr) std::fill_n(jacobians[3], 2 * kLengthCount, 0.0);
    for (int i = 0; i < 3; ++i) {
      const Eigen::Matrix<double, 2, kCoordinates> g = inv_sd_ * c_[i] * w_;
      ChainFrame<2>(g, f[i], jacobians[i], jacobians[3]);
    }
    return true;
  }

 private:
  std::array<double, 3> c_;
  double g_, inv_sd_;
  Eigen::Matrix<double, 2, kCoordinates> w_;
};

// The planar angular momentum about the CG at the middle of three frames
// (velocities by central differences), the analysis's own formula
// (kinematics/rotation.cc): the segments' CG motion about the body's CG plus
// each segment's spin, m rho^2 (d x d') with d the segment's vector. From the
// landmarks b and their velocities v; bilinear in the two.
template <typename T>
T AngularMomentumFrom(const std::array<Point<T>, kLandmarkCount>& b,
                      const std::array<Point<T>, kLandmarkCount>& v, const BodyModelPriors& p) {
  Point<T> cg{T(0), T(0)}, cg_v{T(0), T(0)};
  for (int l = 0; l < kLandmarkCount; ++l) {
    cg[0] += p.cg_weights(l) * b[l][0];
    cg[1] += p.cg_weights(l) * b[l][1];
    cg_v[0] += p.cg_weights(l) * v[l][0];
    cg_v[1] += p.cg_weights(l) * v[l][1];
  }
  T h(0);
  for (int s = 0; s < kSegmentCount; ++s) {
    Point<T> r{-cg[0], -cg[1]}, u{-cg_v[0], -cg_v[1]};
    for (int l = 0; l < kLandmarkCount; ++l) {
      const double w = p.segment_weights(s, l);
      if (w == 0) continue;
      r[0] += w * b[l][0];
      r[1] += w * b[l][1];
      u[0] += w * v[l][0];
      u[1] += w * v[l][1];
    }
    const double m = p.segment_mass_kg[s], rho = p.radius_of_gyration[s];
    h += m * (r[1] * u[0] - r[0] * u[1]);
    const SegmentEnds ends = SegmentEndpoints(static_cast<Segment>(s));
    const int i = Index(ends.proximal), j = Index(ends.distal);
    const Point<T> d{b[j][0] - b[i][0], b[j][1] - b[i][1]};
    const Point<T> dv{v[j][0] - v[i][0], v[j][1] - v[i][1]};
    h += m * rho * rho * (d[1] * dv[0] - d[0] * dv[1]);
  }
  return h;
}

// The bilinear form's matrix: h = b' M v over the interleaved coordinates.
Eigen::Matrix<double, kCoordinates, kCoordinates> AngularMomentumMatrix(const BodyModelPriors& p) {
  Eigen::Matrix<double, kCoordinates, kCoordinates> m;
  for (int i = 0; i < kCoordinates; ++i) {
    for (int j = 0; j < kCoordinates; ++j) {
      std::array<Point<double>, kLandmarkCount> b{}, v{};
      b[i / 2][i % 2] = 1.0;
      v[j / 2][j % 2] = 1.0;
      m(i, j) = AngularMomentumFrom(b, v, p);
    }
  }
  return m;
}

// In flight (no twist) the angular momentum about the CG does not change:
// frames k-1..k+2 give it at k (h0) and at k+1 (h1).
class AngularMomentumCost final
    : public ceres::SizedCostFunction<1, kPoseSize, kPoseSize, kPoseSize, kPoseSize, kLengthCount> {
 public:
  using Matrix = Eigen::Matrix<double, kCoordinates, kCoordinates>;
  AngularMomentumCost(double dt_k, double dt_k1, double step, double inv_sd,
                      std::shared_ptr<const Matrix> m)
      : dt_k_(dt_k), dt_k1_(dt_k1), scale_(inv_sd / step), m_(std::move(m)) {}
  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    const bool derivatives = jacobians != nullptr;
    std::array<FrameLandmarks, 4> f;
    for (int i = 0; i < 4; ++i) f[i] = LandmarksOfFrame(p[i], p[4], derivatives);
    const Matrix& m = *m_;
    const Eigen::Matrix<double, kCoordinates, 1> v0 = (f[2].p - f[0].p) / dt_k_;
    const Eigen::Matrix<double, kCoordinates, 1> v1 = (f[3].p - f[1].p) / dt_k1_;
    const double h0 = f[1].p.dot(m * v0), h1 = f[2].p.dot(m * v1);
    r[0] = scale_ * (h1 - h0);
    if (!derivatives) return true;
    // dh0: P0 -M'P1/dt_k, P1 M v0, P2 M'P1/dt_k; dh1: P1 -M'P2/dt_k1, P2 M v1, P3 M'P2/dt_k1.
    const Eigen::Matrix<double, kCoordinates, 1> mt1 = m.transpose() * f[1].p,
                                                 mt2 = m.transpose() * f[2].p;
    std::array<Eigen::Matrix<double, 1, kCoordinates>, 4> g;
    g[0] = scale_ * (mt1 / dt_k_).transpose();
    g[1] = scale_ * (-mt2 / dt_k1_ - m * v0).transpose();
    g[2] = scale_ * (m * v1 - mt1 / dt_k_).transpose();
    g[3] = scale_ * (mt2 / dt_k1_).transpose();
    if (jacobians[4] != nullptr) std::fill_n(jacobians[4], kLengthCount, 0.0);
    for (int i = 0; i < 4; ++i) ChainFrame<1>(g[i], f[i], jacobians[i], jacobians[4]);
    return true;
  }

 private:
  double dt_k_, dt_k1_, scale_;
  std::shared_ptr<const Matrix> m_;
};

// In contact the CG's second divided difference is what the board's force
// gives it: (-k y_b - m_b y_b'') / M - g, with the board (k, m_b) fitted.
class ContactForceCost final
    : public ceres::SizedCostFunction<1, kPoseSize, kPoseSize, kPoseSize, kLengthCount, 2> {
 public:
  ContactForceCost(std::array<double, 3> c, double board_y, double board_ay, double body_mass,
                   double g, double inv_sd, const LandmarkRow& cg_weights)
      : c_(c),
        board_y_(board_y),
        board_ay_(board_ay),
        body_mass_(body_mass),
        g_(g),
        inv_sd_(inv_sd),
        w_(CgRows(cg_weights).row(1)) {}
  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    const bool derivatives = jacobians != nullptr;
    const double* board = p[4];
    double sum = 0;
    std::array<FrameLandmarks, 3> f;
    for (int i = 0; i < 3; ++i) {
      f[i] = LandmarksOfFrame(p[i], p[3], derivatives);
      sum += c_[i] * w_.dot(f[i].p);
    }
    const double target = (-board[0] * board_y_ - board[1] * board_ay_) / body_mass_ - g_;
    r[0] = inv_sd_ * (sum - target);
    if (!derivatives) return true;
    if (jacobians[3] != nullptr) std::fill_n(jacobians[3], kLengthCount, 0.0);
    for (int i = 0; i < 3; ++i) {
      const Eigen::Matrix<double, 1, kCoordinates> g = inv_sd_ * c_[i] * w_;
      ChainFrame<1>(g, f[i], jacobians[i], jacobians[3]);
    }
    if (jacobians[4] != nullptr) {
      jacobians[4][0] = inv_sd_ * board_y_ / body_mass_;
      jacobians[4][1] = inv_sd_ * board_ay_ / body_mass_;
    }
    return true;
  }

 private:
  std::array<double, 3> c_;
  double board_y_, board_ay_, body_mass_, g_, inv_sd_;
  Eigen::Matrix<double, 1, kCoordinates> w_;
};

// In contact both toes at the board's surface plus a per-clip offset (the
// toe landmark sits above the sole).
struct ToeOnBoardResidual {
  double board_y, inv_sd;
  template <typename T>
  bool operator()(const T* q, const T* len, const T* offset, T* r) const {
    r[0] = inv_sd * (LandmarkPoint(q, len, Index(Landmark::kToeR))[1] - board_y - offset[0]);
    r[1] = inv_sd * (LandmarkPoint(q, len, Index(Landmark::kToeL))[1] - board_y - offset[0]);
    return true;
  }
};

// An angle difference beyond a range, sign (q[a] - q[b] - offset) outside
// [lo, hi]: a residual that is zero inside and grows linearly outside
// (smooth enough for the solver: its square is C1). A joint's range, or with
// lo = hi = 0 a left segment's angle about its right counterpart's. Linear
// in two unknowns, so its derivatives are written out.
class AngleDifferenceCost final : public ceres::SizedCostFunction<1, kPoseSize> {
 public:
  AngleDifferenceCost(int a, int b, double offset_rad, double sign, double lo_rad, double hi_rad,
                      double inv_sd)
      : a_(a), b_(b), offset_(offset_rad), sign_(sign), lo_(lo_rad), hi_(hi_rad), inv_sd_(inv_sd) {}
  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    const double* q = p[0];
    // Not wrapped: a wrap at +-180 deg would sit inside a deep pike's reach
    // and turn a slight overfold into a violation of the other bound.
    const double x = sign_ * (q[a_] - q[b_] - offset_);
    const bool inside = x > lo_ && x < hi_;
    r[0] = inv_sd_ * (x - std::clamp(x, lo_, hi_));
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill_n(jacobians[0], kPoseSize, 0.0);
      if (!inside) {
        jacobians[0][a_] += inv_sd_ * sign_;
        jacobians[0][b_] -= inv_sd_ * sign_;
      }
    }
    return true;
  }

 private:
  int a_, b_;
  double offset_, sign_, lo_, hi_, inv_sd_;
};

// The divided-difference coefficients for points t[0..n-1]: f[t0..tn-1] =
// sum c_i f(t_i); times (n-1)! they give the (n-1)th derivative.
template <size_t N>
std::array<double, N> DividedDifference(const double* t) {
  std::array<double, N> c{};
  double factorial = 1;
  for (size_t i = 2; i < N; ++i) factorial *= static_cast<double>(i);
  for (size_t i = 0; i < N; ++i) {
    double d = 1;
    for (size_t j = 0; j < N; ++j) {
      if (j != i) d *= t[i] - t[j];
    }
    c[i] = factorial / d;
  }
  return c;
}

struct Data {
  const std::vector<double>& t;
  const std::array<std::vector<double>, kLandmarkCount>& x;
  const std::array<std::vector<double>, kLandmarkCount>& y;
  const std::array<std::vector<double>, kLandmarkCount>& w;
  const std::vector<uint8_t>& lost;
};

struct Solution {
  std::vector<std::array<double, kPoseSize>> pose;  // per fitted frame
  std::array<double, kLengthCount> length{};
  std::array<double, kLengthCount> length_prior{};  // the clip's robust lengths
  double toe_offset = 0;
  bool converged = false;
  int iterations = 0;
  std::string message;
  bool held_angular_momentum = false;  // its prior had frames to act on
  bool held_contact_force = false;
  std::array<double, 2> board{};  // the contact's board: k (N/m), m_b (kg)
};

bool Seen(const Data& d, int l, int k) {
  return d.w[l][k] > 0 && !d.lost[k] && std::isfinite(d.x[l][k]) && std::isfinite(d.y[l][k]);
}

// Builds and solves one problem. `left_out(k)` says which frames' landmarks
// the fit may not see (the cross-validation's blocks).
template <typename LeftOut>
Solution Solve(const BodyModelOptions& o, const BodyModelPriors& priors, const Data& d, int first,
               int last, double cutoff_hz, const Solution& start, const LeftOut& left_out,
               int max_iterations, bool physics) {
  Solution s = start;
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  double* len = s.length.data();
  problem.AddParameterBlock(len, kLengthCount);
  // A segment's length stays within what foreshortening and the pose model's
  // reading of it can make of the clip's robust length: a limb out of the
  // plane looks shorter, none looks much longer. Without the bounds a
  // poorly read clip (capsules, whose legs the pose model reads short at
  // the bottom of the press while the toes are held to the tracked board)
  // can trade the proportions away: a trunk of 14 cm on thighs of 87.
  for (int i = 0; i < kSegmentLengthCount; ++i) {
    problem.SetParameterLowerBound(len, i,
                                   std::max(0.02, kShortestLengthFraction * start.length_prior[i]));
    problem.SetParameterUpperBound(len, i, kLongestLengthFraction * start.length_prior[i]);
  }
  for (int i = kSegmentLengthCount; i < kLengthCount; ++i) {
    problem.SetParameterLowerBound(len, i, 0.0);
    problem.SetParameterUpperBound(len, i, kShoulderRiseMax_m);
  }
  for (auto& q : s.pose) problem.AddParameterBlock(q.data(), kPoseSize);

  const int n = last - first + 1;
  const ceres::Matrix anchor_sqrt_info = 1e-3 * ceres::Matrix::Identity(kPoseSize, kPoseSize);
  for (int i = 0; i < n; ++i) {
    const int k = first + i;
    double* q = s.pose[i].data();
    if (!left_out(k)) {
      for (int l = 0; l < kLandmarkCount; ++l) {
        if (!Seen(d, l, k)) continue;
        auto* cost = new LandmarkCost(l, d.x[l][k], d.y[l][k], std::sqrt(std::min(1.0, d.w[l][k])));
        problem.AddResidualBlock(cost, new ceres::HuberLoss(o.loss_scale_m), q, len);
      }
    }
    // Keeps a direction of the pose no landmark determines (a hand never
    // seen) from drifting: a very weak pull to the starting guess.
    auto* anchor = new ceres::NormalPrior(
        anchor_sqrt_info, Eigen::Map<const ceres::Vector>(start.pose[i].data(), kPoseSize));
    problem.AddResidualBlock(anchor, nullptr, q);
  }
  // Smoothness: lambda = 1 / (h (2 pi f_c)^6), the spline's equivalent cut-off.
  const double h = (d.t[last] - d.t[first]) / std::max(1, n - 1);
  const double lambda = 1.0 / (h * std::pow(2 * std::numbers::pi * cutoff_hz, 6));
  for (int i = 0; i + 3 < n; ++i) {
    const int k = first + i;
    const auto c = DividedDifference<4>(&d.t[k]);
    const double span = (d.t[k + 3] - d.t[k]) / 3.0;
    auto* cost = new JerkCost(c, std::sqrt(lambda * span));
    problem.AddResidualBlock(cost, nullptr, s.pose[i].data(), s.pose[i + 1].data(),
                             s.pose[i + 2].data(), s.pose[i + 3].data());
  }
  // Joint ranges.
  const double sign = priors.facing_sign >= 0 ? 1.0 : -1.0;
  struct Joint {
    int proximal, distal;
    double offset, sign, lo, hi;
  };
  const std::vector<Joint> joints = {
      {kTrunk, kThighR, std::numbers::pi, -sign, o.hip_min_deg, o.hip_max_deg},
      {kTrunk, kThighL, std::numbers::pi, -sign, o.hip_min_deg, o.hip_max_deg},
      {kThighR, kShankR, 0, sign, o.knee_min_deg, o.knee_max_deg},
      {kThighL, kShankL, 0, sign, o.knee_min_deg, o.knee_max_deg},
      // The foot points the way the diver faces: at right angles to the
      // shank it is a quarter turn from it, and pointing it turns it on in
      // the knee's flexing sense.
      {kShankR, kFootR, -sign * std::numbers::pi / 2, sign, o.ankle_min_deg, o.ankle_max_deg},
      {kShankL, kFootL, -sign * std::numbers::pi / 2, sign, o.ankle_min_deg, o.ankle_max_deg},
      {kUpperArmR, kForearmR, 0, -sign, o.elbow_min_deg, o.elbow_max_deg},
      {kUpperArmL, kForearmL, 0, -sign, o.elbow_min_deg, o.elbow_max_deg},
  };
  // The segment angles are unwrapped each on its own: the whole turns
  // between two of them, once per clip, from the starting pose's median.
  std::vector<double> turns(joints.size());
  for (size_t jj = 0; jj < joints.size(); ++jj) {
    std::vector<double> d(n);
    for (int i = 0; i < n; ++i) {
      d[i] =
          start.pose[i][joints[jj].proximal] - start.pose[i][joints[jj].distal] - joints[jj].offset;
    }
    std::nth_element(d.begin(), d.begin() + n / 2, d.end());
    turns[jj] = 2 * std::numbers::pi * std::round(d[n / 2] / (2 * std::numbers::pi));
  }
  for (int i = 0; i < n; ++i) {
    for (size_t jj = 0; jj < joints.size(); ++jj) {
      const Joint& j = joints[jj];
      auto* cost = new AngleDifferenceCost(j.proximal, j.distal, j.offset + turns[jj], j.sign,
                                           j.lo * kRadiansPerDegree, j.hi * kRadiansPerDegree,
                                           1.0 / (o.joint_range_sd_deg * kRadiansPerDegree));
      // Robust: where the pose model reads the body inverted (legs for
      // arms), the barrier must not outweigh every landmark of the frame.
      problem.AddResidualBlock(cost, new ceres::HuberLoss(3.0), s.pose[i].data());
    }
  }
  // The two sides together.
  if (o.side_difference_sd_deg > 0) {
    for (int i = 0; i < n; ++i) {
      for (const auto& [right, left] : kSidePairs) {
        // The arms may swing apart (a late arm, a hand to the nose): thrice the legs' sd.
        const double sd = o.side_difference_sd_deg * (right < kThighR ? 3.0 : 1.0);
        auto* cost =
            new AngleDifferenceCost(left, right, 0, 1, 0, 0, 1.0 / (sd * kRadiansPerDegree));
        problem.AddResidualBlock(cost, new ceres::HuberLoss(2.0), s.pose[i].data());
      }
    }
  }
  // Free fall in flight.
  if (physics && o.flight_acceleration_sd_m_per_s2 > 0) {
    const int from = std::max(first + 1, priors.flight_first);
    const int to = std::min(last - 1, priors.flight_last);
    for (int k = from; k <= to; ++k) {
      const int i = k - first;
      const auto c = DividedDifference<3>(&d.t[k - 1]);
      auto* cost = new FreeFallCost(c, priors.gravity_m_per_s2,
                                    1.0 / o.flight_acceleration_sd_m_per_s2, priors.cg_weights);
      problem.AddResidualBlock(cost, nullptr, s.pose[i - 1].data(), s.pose[i].data(),
                               s.pose[i + 1].data(), len);
    }
  }
  // The angular momentum in flight.
  if (physics && priors.angular_momentum && o.flight_angular_momentum_rate_sd > 0) {
    const int from = std::max(first + 1, priors.flight_first);
    const int to = std::min(last - 2, priors.flight_last - 1);
    const auto am_matrix = std::make_shared<const AngularMomentumCost::Matrix>(
        from <= to ? AngularMomentumMatrix(priors) : AngularMomentumCost::Matrix::Zero());
    for (int k = from; k <= to; ++k) {
      const int i = k - first;
      auto* cost =
          new AngularMomentumCost(d.t[k + 1] - d.t[k - 1], d.t[k + 2] - d.t[k], d.t[k + 1] - d.t[k],
                                  1.0 / o.flight_angular_momentum_rate_sd, am_matrix);
      problem.AddResidualBlock(cost, nullptr, s.pose[i - 1].data(), s.pose[i].data(),
                               s.pose[i + 1].data(), s.pose[i + 2].data(), len);
      s.held_angular_momentum = true;
    }
  }
  // The toes on the board.
  if (physics && o.contact_toe_sd_m > 0 && !priors.board_y_m.empty()) {
    for (const auto& [window_first, window_last] :
         {std::pair{priors.contact_first, priors.contact_last},
          std::pair{priors.landed_first, priors.landed_last}}) {
      const int from = std::max(first, window_first);
      const int to = std::min(last, window_last);
      for (int k = from; k <= to; ++k) {
        if (!std::isfinite(priors.board_y_m[k])) continue;
        auto* cost =
            new ceres::AutoDiffCostFunction<ToeOnBoardResidual, 2, kPoseSize, kLengthCount, 1>(
                new ToeOnBoardResidual{priors.board_y_m[k], 1.0 / o.contact_toe_sd_m});
        problem.AddResidualBlock(cost, new ceres::HuberLoss(3.0), s.pose[k - first].data(), len,
                                 &s.toe_offset);
      }
    }
  }
  // The board's force in contact.
  if (physics && o.contact_force_sd_m_per_s2 > 0 && !priors.contact_board_y_m.empty() &&
      priors.board_stiffness_n_per_m > 0 && priors.body_mass_kg > 0) {
    const int from = std::max(first + 1, priors.contact_first + 1);
    const int to = std::min(last - 1, priors.contact_last - 1);
    for (int k = from; k <= to; ++k) {
      const double yb = priors.contact_board_y_m[k], ab = priors.contact_board_ay_m_per_s2[k];
      if (!std::isfinite(yb) || !std::isfinite(ab)) continue;
      const int i = k - first;
      auto* cost = new ContactForceCost(DividedDifference<3>(&d.t[k - 1]), yb, ab,
                                        priors.body_mass_kg, priors.gravity_m_per_s2,
                                        1.0 / o.contact_force_sd_m_per_s2, priors.cg_weights);
      problem.AddResidualBlock(cost, nullptr, s.pose[i - 1].data(), s.pose[i].data(),
                               s.pose[i + 1].data(), len, s.board.data());
      s.held_contact_force = true;
    }
    if (s.held_contact_force) {
      // The board about the configured one; a stiffness of at least a fifth
      // of it and a mass of at least none.
      const double k0 = priors.board_stiffness_n_per_m, m0 = priors.board_effective_mass_kg;
      if (!(s.board[0] > 0)) s.board = {k0, m0};
      ceres::Vector mean(2);
      mean << k0, m0;
      ceres::Matrix sqrt_info = ceres::Matrix::Zero(2, 2);
      sqrt_info(0, 0) = 1.0 / (o.contact_board_sd_fraction * k0);
      sqrt_info(1, 1) = 1.0 / (o.contact_board_sd_fraction * std::max(m0, 1.0));
      problem.AddResidualBlock(new ceres::NormalPrior(sqrt_info, mean), nullptr, s.board.data());
      problem.SetParameterLowerBound(s.board.data(), 0, 0.2 * k0);
      problem.SetParameterLowerBound(s.board.data(), 1, 0.0);
    }
  }
  // The lengths' prior: towards the clip's robust lengths.
  {
    ceres::Vector mean(kLengthCount);
    ceres::Matrix sqrt_info = ceres::Matrix::Zero(kLengthCount, kLengthCount);
    for (int i = 0; i < kLengthCount; ++i) {
      mean(i) = start.length_prior[i];
      sqrt_info(i, i) =
          1.0 / (i < kSegmentLengthCount ? o.length_prior_sd_fraction * start.length_prior[i]
                                         : kShoulderRisePriorSd_m);
    }
    problem.AddResidualBlock(new ceres::NormalPrior(sqrt_info, mean), nullptr, len);
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = max_iterations;
  so.num_threads = o.threads;
  so.function_tolerance = 1e-4;
  so.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  // Gauss-Newton-like first steps: the starting guess is close.
  so.initial_trust_region_radius = 1e8;
  so.gradient_tolerance = 1e-9;
  so.parameter_tolerance = 1e-8;
  so.logging_type = ceres::SILENT;
  if (o.check_gradients) {
    so.check_gradients = true;
    so.gradient_check_relative_precision = 1e-6;
  }
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  s.converged = summary.termination_type == ceres::CONVERGENCE;
  s.iterations = static_cast<int>(summary.iterations.size());
  s.message = summary.message;
  return s;
}

// The starting guess: the lengths from the confident frames (the 70th
// percentile: a limb out of the plane only looks shorter), the angles from the
// initial landmarks, unwrapped in time.
Solution StartingGuess(const Data& d, const std::array<std::vector<double>, kLandmarkCount>& ix,
                       const std::array<std::vector<double>, kLandmarkCount>& iy, int first,
                       int last, bool near_right) {
  using L = Landmark;
  struct Seg {
    int angle, length;
    std::vector<L> from;  // proximal point: the mean of these
    L to;
  };
  const std::vector<Seg> segs = {
      {kHead, kLHead, {L::kShoulderR, L::kShoulderL}, L::kEarR},
      {kTrunk, kLTrunk, {L::kHipR}, L::kShoulderR},
      {kUpperArmR, kLUpperArm, {L::kShoulderR}, L::kElbowR},
      {kForearmR, kLForearm, {L::kElbowR}, L::kWristR},
      {kHandR, kLHand, {L::kWristR}, L::kFingertipR},
      {kUpperArmL, kLUpperArm, {L::kShoulderL}, L::kElbowL},
      {kForearmL, kLForearm, {L::kElbowL}, L::kWristL},
      {kHandL, kLHand, {L::kWristL}, L::kFingertipL},
      {kThighR, kLThigh, {L::kHipR}, L::kKneeR},
      {kShankR, kLShank, {L::kKneeR}, L::kAnkleR},
      {kFootR, kLFoot, {L::kAnkleR}, L::kToeR},
      {kThighL, kLThigh, {L::kHipR}, L::kKneeL},
      {kShankL, kLShank, {L::kKneeL}, L::kAnkleL},
      {kFootL, kLFoot, {L::kAnkleL}, L::kToeL},
  };
  const int n = last - first + 1;
  Solution s;
  s.pose.assign(n, {});
  std::array<std::vector<double>, kLengthCount> lengths;
  std::vector<double> trunk_arms_down;  // the trunk's lengths with the arms down
  for (int i = 0; i < n; ++i) {
    const int k = first + i;
    s.pose[i][0] = ix[Index(L::kHipR)][k];
    s.pose[i][1] = iy[Index(L::kHipR)][k];
    double trunk = kNaN;
    for (const Seg& g : segs) {
      double fx = 0, fy = 0;
      for (L f : g.from) {
        fx += ix[Index(f)][k] / static_cast<double>(g.from.size());
        fy += iy[Index(f)][k] / static_cast<double>(g.from.size());
      }
      const double dx = ix[Index(g.to)][k] - fx, dy = iy[Index(g.to)][k] - fy;
      double a = std::atan2(dy, dx);
      if (i > 0) {  // unwrap: the nearest turn to the previous frame's angle
        const double prev = s.pose[i - 1][g.angle];
        a += 2 * std::numbers::pi * std::round((prev - a) / (2 * std::numbers::pi));
      }
      s.pose[i][g.angle] = a;
      bool confident = Seen(d, Index(g.to), k) && d.w[Index(g.to)][k] >= 0.5;
      for (L f : g.from) confident = confident && Seen(d, Index(f), k) && d.w[Index(f)][k] >= 0.5;
      if (confident) lengths[g.length].push_back(std::hypot(dx, dy));
      if (confident && g.length == kLTrunk) trunk = std::hypot(dx, dy);
    }
    // The trunk's length is the hip-to-shoulder distance with the arms down:
    // raised, they lift the shoulder's reading (kLShoulderReadingRise).
    if (std::isfinite(trunk) && ArmElevation(s.pose[i].data()) < 0.25) {
      trunk_arms_down.push_back(trunk);
    }
  }
  // Enough arms-down frames (a standing start, a board contact) give the
  // trunk's length; a clip without them has the arms up throughout and its
  // rise is not told apart from the trunk's length.
  if (trunk_arms_down.size() >= 10) lengths[kLTrunk] = trunk_arms_down;
  // The far side's limbs start where the near side's are (the camera sees
  // them worst, and a pose model swaps them).
  for (auto& q : s.pose) {
    for (const auto& [right, left] : kSidePairs) {
      if (near_right) {
        q[left] = q[right];
      } else {
        q[right] = q[left];
      }
    }
  }
  const std::array<double, kSegmentLengthCount> fallback = {0.25, 0.5,  0.3,  0.27,
                                                            0.19, 0.43, 0.43, 0.2};
  for (int i = 0; i < kSegmentLengthCount; ++i) {
    const double v = Percentile(lengths[i], 0.7);
    s.length[i] = std::isfinite(v) && v > 0.02 ? v : fallback[i];
  }
  s.length_prior = s.length;
  return s;
}

// Fills NaN runs of one series by linear interpolation (held at the ends).
std::vector<double> Filled(std::vector<double> v, int first, int last) {
  int prev = -1;
  for (int k = first; k <= last; ++k) {
    if (!std::isfinite(v[k])) continue;
    if (prev < 0) {
      for (int j = first; j < k; ++j) v[j] = v[k];
    } else {
      for (int j = prev + 1; j < k; ++j) {
        const double f = static_cast<double>(j - prev) / (k - prev);
        v[j] = v[prev] + f * (v[k] - v[prev]);
      }
    }
    prev = k;
  }
  if (prev >= 0) {
    for (int j = prev + 1; j <= last; ++j) v[j] = v[prev];
  }
  return v;
}

// Mean robust loss of the landmarks in the frames `chosen` says, and their count.
template <typename Chosen>
std::pair<double, int> HeldOutLoss(const BodyModelOptions& o, const Data& d, const Solution& s,
                                   int first, const Chosen& chosen) {
  double sum = 0;
  int count = 0;
  ceres::HuberLoss loss(o.loss_scale_m);
  for (size_t i = 0; i < s.pose.size(); ++i) {
    const int k = first + static_cast<int>(i);
    if (!chosen(k)) continue;
    for (int l = 0; l < kLandmarkCount; ++l) {
      if (!Seen(d, l, k)) continue;
      const Point<double> p = ReadingOf(s.pose[i].data(), s.length.data(), l);
      const double r2 = std::min(1.0, d.w[l][k]) *
                        (std::pow(p[0] - d.x[l][k], 2) + std::pow(p[1] - d.y[l][k], 2));
      double rho[3];
      loss.Evaluate(r2, rho);
      sum += rho[0];
      ++count;
    }
  }
  return {count > 0 ? sum / count : kNaN, count};
}

// Runs independent fits job(0..count-1, options) side by side, at most
// options.threads at a time (this thread takes one of each batch), each
// solver on one thread then: every fit is deterministic on its own thread,
// so the results do not depend on the scheduling. The jobs write only their
// own slots.
void RunSideBySide(int count, const BodyModelOptions& options,
                   const std::function<void(int, const BodyModelOptions&)>& job) {
  const int parallel = std::max(1, std::min(options.threads, count));
  BodyModelOptions one_thread = options;
  one_thread.threads = 1;
  const BodyModelOptions& each = parallel > 1 ? one_thread : options;
  // Each thread takes the next job when it is done with one: the fits differ
  // in length. Each job writes only its own results, so the order they run
  // in changes nothing.
  std::atomic<int> next{0};
  const auto worker = [&] {
    for (int i = next++; i < count; i = next++) job(i, each);
  };
  std::vector<std::future<void>> running;
  for (int w = 1; w < parallel; ++w) running.push_back(std::async(std::launch::async, worker));
  worker();
  for (auto& r : running) r.get();
}

// The landmarks of a solution over samples [first, last] (NaN elsewhere),
// with three-point differences for their velocities and accelerations (the
// jerk-penalised fit is smooth at the frame scale), one-sided at the ends.
void FillMotion(const Solution& s, const std::vector<double>& time_s, int first, int last,
                BodyModelFit& fit) {
  const int total = static_cast<int>(time_s.size());
  for (int l = 0; l < kLandmarkCount; ++l) {
    for (auto* v : {&fit.px[l], &fit.py[l], &fit.vx[l], &fit.vy[l], &fit.ax[l], &fit.ay[l]}) {
      v->assign(total, kNaN);
    }
  }
  const int n = last - first + 1;
  for (int i = 0; i < n; ++i) {
    const FrameLandmarks f = LandmarksOfFrame(s.pose[i].data(), s.length.data(), false);
    for (int l = 0; l < kLandmarkCount; ++l) {
      fit.px[l][first + i] = f.p(2 * l);
      fit.py[l][first + i] = f.p(2 * l + 1);
    }
  }
  for (int l = 0; l < kLandmarkCount; ++l) {
    for (auto [p, v, a] : {std::tuple{&fit.px[l], &fit.vx[l], &fit.ax[l]},
                           std::tuple{&fit.py[l], &fit.vy[l], &fit.ay[l]}}) {
      for (int k = first + 1; k < last; ++k) {
        const double h1 = time_s[k] - time_s[k - 1], h2 = time_s[k + 1] - time_s[k];
        const double s1 = ((*p)[k] - (*p)[k - 1]) / h1, s2 = ((*p)[k + 1] - (*p)[k]) / h2;
        (*v)[k] = (s1 * h2 + s2 * h1) / (h1 + h2);
        (*a)[k] = 2 * (s2 - s1) / (h1 + h2);
      }
      (*v)[first] = (*v)[first + 1] - ((*a)[first + 1]) * (time_s[first + 1] - time_s[first]);
      (*a)[first] = (*a)[first + 1];
      (*v)[last] = (*v)[last - 1] + ((*a)[last - 1]) * (time_s[last] - time_s[last - 1]);
      (*a)[last] = (*a)[last - 1];
    }
  }
}

}  // namespace

BodyModelFit FitBodyModel(const BodyModelOptions& options, const BodyModelPriors& priors,
                          const std::vector<double>& time_s,
                          const std::array<std::vector<double>, kLandmarkCount>& x,
                          const std::array<std::vector<double>, kLandmarkCount>& y,
                          const std::array<std::vector<double>, kLandmarkCount>& weight,
                          const std::vector<uint8_t>& lost,
                          const std::array<std::vector<double>, kLandmarkCount>& start_x,
                          const std::array<std::vector<double>, kLandmarkCount>& start_y) {
  options.Check();
  const int total = static_cast<int>(time_s.size());
  const Data d{time_s, x, y, weight, lost};
  int first = 0, last = total - 1;
  while (first < total && lost[first]) ++first;
  while (last >= first && lost[last]) --last;
  const int seen = [&] {
    int c = 0;
    for (int k = first; k <= last; ++k) c += lost[k] ? 0 : 1;
    return c;
  }();
  if (last - first + 1 < 10 || seen < 10) {
    throw Error(
        fmt::format("the body model needs at least 10 frames with a pose; the clip has {}", seen),
        {}, "set smoothing.method: spline, or digitise a longer clip");
  }

  std::array<std::vector<double>, kLandmarkCount> ix, iy;
  for (int l = 0; l < kLandmarkCount; ++l) {
    ix[l] = Filled(start_x[l], first, last);
    iy[l] = Filled(start_y[l], first, last);
    for (int k = first; k <= last; ++k) {
      if (!std::isfinite(ix[l][k]) || !std::isfinite(iy[l][k])) {
        throw Error(fmt::format("the body model has no starting point for {}",
                                LandmarkName(static_cast<Landmark>(l))),
                    {}, "set smoothing.method: spline");
      }
    }
  }
  const Solution start = StartingGuess(d, ix, iy, first, last, priors.near_right);

  BodyModelFit fit;
  fit.first = first;
  fit.last = last;
  double cutoff = options.cutoff_candidates_hz.front();
  if (options.cutoff_candidates_hz.size() > 1) {
    // From the lightest smoothing down, stopping at the first candidate that
    // predicts the held-out blocks worse than the best so far: the held-out
    // loss has one minimum in the weight on every rendered dive, and the
    // lightest wins on most, so the search costs two or three candidates'
    // fits instead of all of them.
    std::vector<double> candidates = options.cutoff_candidates_hz;
    std::sort(candidates.begin(), candidates.end(), std::greater<>());
    double best = std::numeric_limits<double>::infinity();
    // The folds' fits are independent: side by side, those of as many
    // candidates at a time as there are threads (three folds on two threads
    // would leave one idle for a third of the time). A candidate scored past
    // the stopping point is dropped, so the answer is that of one at a time.
    const int folds = options.cv_folds;
    const int at_once = std::max(1, options.threads);
    bool stopped = false;
    for (std::size_t c0 = 0; c0 < candidates.size() && !stopped; c0 += at_once) {
      const int n = static_cast<int>(std::min<std::size_t>(at_once, candidates.size() - c0));
      std::vector<std::pair<double, int>> held_out(static_cast<size_t>(n * folds));
      RunSideBySide(n * folds, options, [&](int job, const BodyModelOptions& each) {
        const double c = candidates[c0 + static_cast<std::size_t>(job / folds)];
        const int f = job % folds;
        const auto out = [&](int k) {
          return ((k - first) / options.cv_block_frames) % folds == f;
        };
        const Solution s = Solve(each, priors, d, first, last, c, start, out, 25, false);
        held_out[static_cast<size_t>(job)] = HeldOutLoss(options, d, s, first, out);
      });
      for (int i = 0; i < n && !stopped; ++i) {
        double score = 0;
        int counted = 0;
        for (int f = 0; f < folds; ++f) {
          const auto& [loss, count] = held_out[static_cast<size_t>(i * folds + f)];
          if (count == 0) continue;
          score += loss;
          ++counted;
        }
        score = counted > 0 ? score / counted : kNaN;
        const double c = candidates[c0 + static_cast<std::size_t>(i)];
        fit.cv_scores.emplace_back(c, score);
        if (score < best) {
          best = score;
          cutoff = c;
        } else if (std::isfinite(best)) {
          stopped = true;
        }
      }
    }
    std::sort(fit.cv_scores.begin(), fit.cv_scores.end());
  }
  fit.cutoff_hz = cutoff;
  // The physics priors join a solution that already explains the landmarks:
  // from the starting guess (every landmark smoothed on its own, the pose
  // model's misreads in it) the free fall's residuals are hundreds of m/s^2,
  // and the solver contorts the body to meet them.
  const auto all = [](int) { return false; };
  const Solution data_only =
      Solve(options, priors, d, first, last, cutoff, start, all, options.max_iterations, false);
  const Solution s =
      Solve(options, priors, d, first, last, cutoff, data_only, all, options.max_iterations, true);
  fit.converged = s.converged;
  fit.held_angular_momentum = s.held_angular_momentum;
  fit.held_contact_force = s.held_contact_force;
  if (s.held_contact_force) {
    fit.board_stiffness_n_per_m = s.board[0];
    fit.board_effective_mass_kg = s.board[1];
  }
  fit.iterations = s.iterations;
  fit.message = s.message;
  std::copy_n(s.length.begin(), kSegmentLengthCount, fit.segment_length_m.begin());
  fit.shoulder_reading_rise_m = s.length[kLShoulderReadingRise];

  FillMotion(s, time_s, first, last, fit);
  // The jackknife: the same fit, its physics included, without each group
  // of blocks in turn, from the fit's own answer (a few iterations).
  // Side by side as the cross-validation's folds.
  const int groups = options.jackknife_groups;
  fit.jackknife_ay.resize(static_cast<size_t>(groups));
  if (fit.held_contact_force)
    fit.jackknife_board_stiffness_n_per_m.assign(static_cast<size_t>(groups), kNaN);
  RunSideBySide(groups, options, [&](int g, const BodyModelOptions& each) {
    const auto out = [&](int k) { return ((k - first) / options.cv_block_frames) % groups == g; };
    const Solution jack = Solve(each, priors, d, first, last, cutoff, s, out, 10, true);
    BodyModelFit j;
    FillMotion(jack, time_s, first, last, j);
    fit.jackknife_ay[static_cast<size_t>(g)] = std::move(j.ay);
    if (fit.held_contact_force)
      fit.jackknife_board_stiffness_n_per_m[static_cast<size_t>(g)] = jack.board[0];
  });
  double rss = 0;
  int count = 0;
  for (int k = first; k <= last; ++k) {
    for (int l = 0; l < kLandmarkCount; ++l) {
      if (!Seen(d, l, k) || weight[l][k] < 0.5) continue;
      rss += std::pow(fit.px[l][k] - x[l][k], 2) + std::pow(fit.py[l][k] - y[l][k], 2);
      ++count;
    }
  }
  fit.rms_residual_m = count > 0 ? std::sqrt(rss / count) : kNaN;
  return fit;
}

}  // namespace divelab::kinematics
