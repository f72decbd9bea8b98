// The body-model fit on a planar body whose motion is known: a smooth
// swing of every joint, the hip on a parabola in flight, landmarks with the
// noise and the misreads of a pose model.
#include "kinematics/body_model_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>
#include <random>

#include "core/error.h"
#include "kinematics/smoothing.h"

namespace divelab::kinematics {
namespace {

using Series = std::array<std::vector<double>, kLandmarkCount>;

constexpr double kPi = std::numbers::pi;

// A body of known lengths: a jump seen from the side. Up to `flight_from_s`
// the hip rises and sinks (a press), then it flies on a parabola at g while
// the joints keep moving smoothly.
struct KnownBody {
  double dt = 0.01;
  int n = 200;
  double flight_from_s = 1.0;
  std::vector<double> t;
  Series x, y;    // true landmarks
  Series ax, ay;  // their true accelerations (second differences of a fine grid)

  static constexpr double kTrunk = 0.50, kHead = 0.20, kUpperArm = 0.32, kForearm = 0.27,
                          kHand = 0.18, kThigh = 0.43, kShank = 0.43, kFoot = 0.22;

  // The hip and the absolute segment angles at time s.
  static void Pose(double s, double flight_from, std::array<double, 16>& q) {
    const double w = 2 * kPi * 1.2;
    if (s < flight_from) {
      q[0] = 0.1 * s;
      q[1] = 1.0 + 0.08 * std::sin(w * s);
    } else {
      const double u = s - flight_from;
      // Continuous position and velocity at the take-off.
      const double vy = 0.08 * w * std::cos(w * flight_from);
      q[0] = 0.1 * s;
      q[1] = 1.0 + 0.08 * std::sin(w * flight_from) + vy * u - 0.5 * 9.81 * u * u;
    }
    q[2] = kPi / 2 + 0.1 * std::sin(w * s);        // head
    q[3] = kPi / 2 + 0.3 * std::sin(w * s + 0.3);  // trunk
    q[4] = -kPi / 2 + 1.2 * std::sin(w * s);       // upper arm r
    q[5] = q[4] + 0.3 + 0.2 * std::sin(w * s);     // forearm r (flexed)
    q[6] = q[5];                                   // hand r
    q[7] = q[4] + 0.05;                            // upper arm l
    q[8] = q[5] + 0.05;
    q[9] = q[6] + 0.05;
    q[10] = -kPi / 2 + 0.4 * std::sin(w * s + 0.3);  // thigh r
    q[11] = q[10] - 0.3 - 0.3 * std::sin(w * s);     // shank r (knee flexed)
    q[12] = q[11] + kPi / 2;                         // foot r
    q[13] = q[10];
    q[14] = q[11];
    q[15] = q[12];
  }

  static std::array<std::array<double, 2>, kLandmarkCount> Points(const std::array<double, 16>& q) {
    std::array<std::array<double, 2>, kLandmarkCount> p{};
    auto step = [&](std::array<double, 2> from, double a, double len) {
      return std::array<double, 2>{from[0] + len * std::cos(a), from[1] + len * std::sin(a)};
    };
    const std::array<double, 2> hip{q[0], q[1]};
    const auto sh = step(hip, q[3], kTrunk);
    p[Index(Landmark::kHipR)] = hip;
    p[Index(Landmark::kShoulderR)] = p[Index(Landmark::kShoulderL)] = sh;
    p[Index(Landmark::kEarR)] = step(sh, q[2], kHead);
    p[Index(Landmark::kElbowR)] = step(sh, q[4], kUpperArm);
    p[Index(Landmark::kWristR)] = step(p[Index(Landmark::kElbowR)], q[5], kForearm);
    p[Index(Landmark::kFingertipR)] = step(p[Index(Landmark::kWristR)], q[6], kHand);
    p[Index(Landmark::kElbowL)] = step(sh, q[7], kUpperArm);
    p[Index(Landmark::kWristL)] = step(p[Index(Landmark::kElbowL)], q[8], kForearm);
    p[Index(Landmark::kFingertipL)] = step(p[Index(Landmark::kWristL)], q[9], kHand);
    p[Index(Landmark::kKneeR)] = step(hip, q[10], kThigh);
    p[Index(Landmark::kAnkleR)] = step(p[Index(Landmark::kKneeR)], q[11], kShank);
    p[Index(Landmark::kToeR)] = step(p[Index(Landmark::kAnkleR)], q[12], kFoot);
    p[Index(Landmark::kKneeL)] = step(hip, q[13], kThigh);
    p[Index(Landmark::kAnkleL)] = step(p[Index(Landmark::kKneeL)], q[14], kShank);
    p[Index(Landmark::kToeL)] = step(p[Index(Landmark::kAnkleL)], q[15], kFoot);
    return p;
  }

  KnownBody() {
    for (int l = 0; l < kLandmarkCount; ++l) {
      for (auto* v : {&x[l], &y[l], &ax[l], &ay[l]}) v->resize(n);
    }
    const double e = 1e-4;  // step of the accelerations' differences
    for (int k = 0; k < n; ++k) {
      const double s = k * dt;
      t.push_back(s);
      std::array<double, 16> q0, qm, qp;
      Pose(s, flight_from_s, q0);
      Pose(s - e, flight_from_s, qm);
      Pose(s + e, flight_from_s, qp);
      const auto p0 = Points(q0), pm = Points(qm), pp = Points(qp);
      for (int l = 0; l < kLandmarkCount; ++l) {
        x[l][k] = p0[l][0];
        y[l][k] = p0[l][1];
        ax[l][k] = (pp[l][0] - 2 * p0[l][0] + pm[l][0]) / (e * e);
        ay[l][k] = (pp[l][1] - 2 * p0[l][1] + pm[l][1]) / (e * e);
      }
    }
  }
};

// Landmarks as a pose model gives them: iid noise of `sd_m`, and every
// 25th sample of the far-side leg swapped for the near side's arm with a
// high confidence (a misread the robust loss must shrug off).
struct Observed {
  Series x, y, w;
  std::vector<uint8_t> lost;
};
Observed Observe(const KnownBody& b, double sd_m, bool misreads, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sd_m);
  Observed o;
  o.lost.assign(b.n, 0);
  for (int l = 0; l < kLandmarkCount; ++l) {
    o.x[l].resize(b.n);
    o.y[l].resize(b.n);
    o.w[l].assign(b.n, 0.9);
    for (int k = 0; k < b.n; ++k) {
      o.x[l][k] = b.x[l][k] + noise(rng);
      o.y[l][k] = b.y[l][k] + noise(rng);
    }
  }
  if (misreads) {
    for (int k = 5; k < b.n; k += 25) {
      for (auto [leg, arm] : {std::pair{Landmark::kKneeL, Landmark::kElbowR},
                              std::pair{Landmark::kAnkleL, Landmark::kWristR},
                              std::pair{Landmark::kToeL, Landmark::kFingertipR}}) {
        o.x[Index(leg)][k] = b.x[Index(arm)][k];
        o.y[Index(leg)][k] = b.y[Index(arm)][k];
      }
    }
  }
  return o;
}

// Each coordinate smoothed on its own (the spline by GCV): the first guess,
// and the comparison.
struct PerCoordinate {
  Series px, py, ax, ay;
};
PerCoordinate SplineEach(const std::vector<double>& t, const Observed& o) {
  PerCoordinate s;
  SmoothingOptions opts;
  for (int l = 0; l < kLandmarkCount; ++l) {
    const SmoothedSignal sx = Smooth(opts, t, o.x[l], o.w[l]);
    const SmoothedSignal sy = Smooth(opts, t, o.y[l], o.w[l]);
    s.px[l] = sx.position;
    s.py[l] = sy.position;
    s.ax[l] = sx.acceleration;
    s.ay[l] = sy.acceleration;
  }
  return s;
}

double RmsError(const Series& a, const Series& truth, int from, int to) {
  double ss = 0;
  int n = 0;
  for (int l = 0; l < kLandmarkCount; ++l) {
    for (int k = from; k < to; ++k) {
      ss += std::pow(a[l][k] - truth[l][k], 2);
      ++n;
    }
  }
  return std::sqrt(ss / n);
}

BodyModelPriors NoPriors() {
  BodyModelPriors p;
  p.flight_first = 1;
  p.flight_last = 0;
  return p;
}

TEST(BodyModelFit, RecoversTheSegmentLengthsFromNoisyLandmarks) {
  const KnownBody body;
  const Observed o = Observe(body, 0.02, false, 1);
  const PerCoordinate start = SplineEach(body.t, o);
  const BodyModelFit fit = FitBodyModel(BodyModelOptions{}, NoPriors(), body.t, o.x, o.y, o.w,
                                        o.lost, start.px, start.py);
  ASSERT_TRUE(fit.converged) << fit.message;
  // 200 frames of 2 cm noise: each length's estimate has an sd well under
  // a centimetre; the prior towards the clip's 70th percentile pulls a little.
  const std::array<double, 8> truth = {KnownBody::kHead,    KnownBody::kTrunk, KnownBody::kUpperArm,
                                       KnownBody::kForearm, KnownBody::kHand,  KnownBody::kThigh,
                                       KnownBody::kShank,   KnownBody::kFoot};
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_NEAR(fit.segment_length_m[i], truth[i], 0.015) << "length " << i;
  }
  // The residual is the noise: 2 cm per coordinate, 2.8 cm per point.
  EXPECT_NEAR(fit.rms_residual_m, 0.02 * std::sqrt(2.0), 0.008);
}

TEST(BodyModelFit, AccelerationsBeatEachCoordinateSmoothedOnItsOwn) {
  const KnownBody body;
  const Observed o = Observe(body, 0.03, true, 2);
  const PerCoordinate spline = SplineEach(body.t, o);
  const BodyModelFit fit = FitBodyModel(BodyModelOptions{}, NoPriors(), body.t, o.x, o.y, o.w,
                                        o.lost, spline.px, spline.py);
  // Away from the ends, where either method extrapolates.
  const int from = 10, to = body.n - 10;
  const double model_error = RmsError(fit.ay, body.ay, from, to);
  const double spline_error = RmsError(spline.ay, body.ay, from, to);
  EXPECT_LT(model_error, 0.6 * spline_error)
      << "model " << model_error << " m/s^2, spline " << spline_error << " m/s^2";
  // The misread far leg must not pull the fit to the arm.
  EXPECT_LT(RmsError(fit.py, body.y, from, to), 0.03);
  // The cross-validation scored every candidate and chose one of them.
  EXPECT_EQ(fit.cv_scores.size(), BodyModelOptions{}.cutoff_candidates_hz.size());
  bool chosen_is_candidate = false;
  for (const auto& [cutoff, score] : fit.cv_scores) {
    EXPECT_TRUE(std::isfinite(score));
    chosen_is_candidate = chosen_is_candidate || cutoff == fit.cutoff_hz;
  }
  EXPECT_TRUE(chosen_is_candidate);
}

TEST(BodyModelFit, AFootReadTurnedBackThroughTheShankStaysInTheAnklesRange) {
  // For 0.4 s both toes are read behind the ankles, each foot turned a half
  // turn about its ankle (a pose model's least sure point, misread in a row
  // with a pose model's confidence). A foot cannot point that way: the
  // ankle's range keeps the fitted feet forward, the toes near the truth and
  // the accelerations of the feet, which the ankle pattern is made of, a
  // body's.
  const KnownBody body;
  Observed o = Observe(body, 0.02, false, 4);
  const int from = 60, to = 100;
  for (int k = from; k < to; ++k) {
    for (auto [toe, ankle] : {std::pair{Landmark::kToeR, Landmark::kAnkleR},
                              std::pair{Landmark::kToeL, Landmark::kAnkleL}}) {
      o.x[Index(toe)][k] = 2 * body.x[Index(ankle)][k] - body.x[Index(toe)][k];
      o.y[Index(toe)][k] = 2 * body.y[Index(ankle)][k] - body.y[Index(toe)][k];
    }
  }
  const PerCoordinate start = SplineEach(body.t, o);
  auto toe_error = [&](const BodyModelFit& fit) {
    double ss = 0;
    for (int k = from; k < to; ++k)
      ss += std::pow(fit.px[Index(Landmark::kToeR)][k] - body.x[Index(Landmark::kToeR)][k], 2) +
            std::pow(fit.py[Index(Landmark::kToeR)][k] - body.y[Index(Landmark::kToeR)][k], 2);
    return std::sqrt(ss / (to - from));
  };
  BodyModelOptions bounded;
  bounded.cutoff_candidates_hz = {5.0};  // no cross-validation: it is not what is tested
  const BodyModelFit fit =
      FitBodyModel(bounded, NoPriors(), body.t, o.x, o.y, o.w, o.lost, start.px, start.py);
  BodyModelOptions open = bounded;
  open.ankle_min_deg = -180;
  open.ankle_max_deg = 180;
  const BodyModelFit unbounded =
      FitBodyModel(open, NoPriors(), body.t, o.x, o.y, o.w, o.lost, start.px, start.py);
  std::cout << "toe error: " << toe_error(fit) << " m in range, " << toe_error(unbounded)
            << " m without one\n";
  // The data say the foot points back, and the barrier is a soft one: the
  // fit may go to the range's edge, 40 degrees of dorsiflexion, where the
  // toe is 2 x 0.22 m x sin 20 deg = 0.15 m from the truth, and a few
  // degrees past it (the barrier's sd is 3 deg): 45 deg is 0.17 m.
  EXPECT_LT(toe_error(fit), 0.17);
  EXPECT_GT(toe_error(unbounded), 2 * toe_error(fit));
}

TEST(BodyModelFit, TheFlightPriorMakesTheCentreOfMassFallAtG) {
  const KnownBody body;
  const Observed o = Observe(body, 0.03, false, 3);
  const PerCoordinate spline = SplineEach(body.t, o);
  // The CG as the hip alone: the test's body has its hip on the parabola.
  BodyModelPriors priors;
  priors.cg_weights = LandmarkRow::Zero();
  priors.cg_weights(Index(Landmark::kHipR)) = 1.0;
  priors.flight_first = static_cast<int>(body.flight_from_s / body.dt) + 2;
  priors.flight_last = body.n - 1;
  BodyModelOptions options;
  options.cutoff_candidates_hz = {7.0};
  const BodyModelFit with =
      FitBodyModel(options, priors, body.t, o.x, o.y, o.w, o.lost, spline.px, spline.py);
  options.flight_acceleration_sd_m_per_s2 = 0;
  const BodyModelFit without =
      FitBodyModel(options, priors, body.t, o.x, o.y, o.w, o.lost, spline.px, spline.py);
  auto rms_g_error = [&](const BodyModelFit& f) {
    double ss = 0;
    int n = 0;
    for (int k = priors.flight_first + 2; k < body.n - 2; ++k) {
      ss += std::pow(f.ay[Index(Landmark::kHipR)][k] + 9.81, 2);
      ++n;
    }
    return std::sqrt(ss / n);
  };
  // The prior's sd is 0.5 m/s^2; without it, 3 cm noise at a 7 Hz cut-off
  // leaves accelerations of metres per second squared.
  EXPECT_LT(rms_g_error(with), 0.6);
  EXPECT_GT(rms_g_error(without), 2 * rms_g_error(with));
}

// The physics priors' and the landmarks' derivatives are written out by hand
// (for speed); the solver checks each residual's against numeric
// differentiation at every step and stops with "Gradient Error" on a
// mismatch. Every prior is on: free fall and the angular momentum in
// flight, the toes on the board and the board's force in contact.
TEST(BodyModelFit, ThePhysicsPriorsDerivativesAreTheirOwn) {
  const KnownBody body;
  const Observed o = Observe(body, 0.02, false, 5);
  const PerCoordinate spline = SplineEach(body.t, o);
  BodyModelPriors priors;
  for (int l = 0; l < kLandmarkCount; ++l) priors.cg_weights(l) = 1.0 / kLandmarkCount;
  // Any segment weights serve a check of derivatives; these vary by segment.
  for (int s = 0; s < kSegmentCount; ++s) {
    for (int l = 0; l < kLandmarkCount; ++l)
      priors.segment_weights(s, l) = ((s * 7 + l * 3) % 5 == 0) ? 0.5 : 0.0;
    priors.segment_mass_kg[s] = 4.0 + s;
    priors.radius_of_gyration[s] = 0.2 + 0.02 * s;
  }
  priors.angular_momentum = true;
  priors.flight_first = static_cast<int>(body.flight_from_s / body.dt) + 2;
  priors.flight_last = body.n - 1;
  priors.contact_first = 10;
  priors.contact_last = 60;
  priors.board_y_m.assign(body.n, std::nan(""));
  priors.contact_board_y_m.assign(body.n, std::nan(""));
  priors.contact_board_ay_m_per_s2.assign(body.n, std::nan(""));
  for (int k = priors.contact_first; k <= priors.contact_last; ++k) {
    priors.board_y_m[k] = body.y[Index(Landmark::kToeR)][k];
    priors.contact_board_y_m[k] = -0.3 * std::sin(0.05 * k);
    priors.contact_board_ay_m_per_s2[k] = 40 * std::sin(0.05 * k);
  }
  priors.board_stiffness_n_per_m = 7000;
  priors.board_effective_mass_kg = 13.75;
  priors.body_mass_kg = 70;
  BodyModelOptions options;
  options.cutoff_candidates_hz = {7.0};
  options.jackknife_groups = 0;
  options.max_iterations = 2;
  options.threads = 1;
  options.check_gradients = true;
  // The joint ranges' barrier has a kink at each bound, where a numeric
  // derivative straddling it disagrees with any exact one: the test body's
  // joints are kept well inside.
  options.hip_min_deg = options.knee_min_deg = options.elbow_min_deg = -120;
  options.hip_max_deg = options.knee_max_deg = options.elbow_max_deg = 179;
  options.ankle_min_deg = -170;
  options.ankle_max_deg = 179;
  const BodyModelFit fit =
      FitBodyModel(options, priors, body.t, o.x, o.y, o.w, o.lost, spline.px, spline.py);
  EXPECT_EQ(fit.message.find("Gradient"), std::string::npos) << fit.message;
  EXPECT_TRUE(fit.held_angular_momentum);
  EXPECT_TRUE(fit.held_contact_force);
  EXPECT_GE(fit.iterations, 1);
}

// The same input gives the same numbers, and the cross-validation's folds
// and the jackknife's refits, run side by side on two threads, give the
// scores they give one after another on one (each fit is on one thread
// either way). Also run under ThreadSanitizer (scripts/test).
TEST(BodyModelFit, IsDeterministic) {
  const KnownBody body;
  const Observed o = Observe(body, 0.03, true, 4);
  const PerCoordinate spline = SplineEach(body.t, o);
  BodyModelOptions options;
  options.cutoff_candidates_hz = {3.0, 6.0};
  options.threads = 2;
  const BodyModelFit a =
      FitBodyModel(options, NoPriors(), body.t, o.x, o.y, o.w, o.lost, spline.px, spline.py);
  const BodyModelFit b =
      FitBodyModel(options, NoPriors(), body.t, o.x, o.y, o.w, o.lost, spline.px, spline.py);
  EXPECT_EQ(a.cutoff_hz, b.cutoff_hz);
  for (int l = 0; l < kLandmarkCount; ++l) {
    for (int k = 0; k < body.n; ++k) ASSERT_EQ(a.ay[l][k], b.ay[l][k]) << l << " " << k;
  }
  ASSERT_EQ(a.jackknife_ay.size(), 4u);
  ASSERT_EQ(b.jackknife_ay.size(), 4u);
  for (size_t g = 0; g < a.jackknife_ay.size(); ++g)
    for (int l = 0; l < kLandmarkCount; ++l) ASSERT_EQ(a.jackknife_ay[g][l], b.jackknife_ay[g][l]);
  options.threads = 1;
  const BodyModelFit one =
      FitBodyModel(options, NoPriors(), body.t, o.x, o.y, o.w, o.lost, spline.px, spline.py);
  ASSERT_EQ(one.cv_scores.size(), a.cv_scores.size());
  for (size_t i = 0; i < a.cv_scores.size(); ++i) {
    EXPECT_EQ(one.cv_scores[i].first, a.cv_scores[i].first);
    EXPECT_EQ(one.cv_scores[i].second, a.cv_scores[i].second);
  }
}

TEST(BodyModelFit, TooFewFramesWithAPoseIsAnErrorThatSaysWhatToDo) {
  const KnownBody body;
  Observed o = Observe(body, 0.01, false, 5);
  for (int k = 8; k < body.n; ++k) o.lost[k] = 1;
  const PerCoordinate spline = SplineEach(body.t, Observe(body, 0.01, false, 5));
  try {
    FitBodyModel(BodyModelOptions{}, NoPriors(), body.t, o.x, o.y, o.w, o.lost, spline.px,
                 spline.py);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("at least 10 frames"), std::string::npos) << e.what();
    EXPECT_NE(e.hint().find("smoothing.method: spline"), std::string::npos);
  }
}

TEST(BodyModelFit, OptionsOutOfRangeNameTheirKey) {
  BodyModelOptions o;
  o.cv_folds = 1;
  try {
    o.Check();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "smoothing.model.cv_folds");
    EXPECT_EQ(e.kind(), ErrorKind::kConfig);
  }
  BodyModelOptions p;
  p.hip_min_deg = 100;
  p.hip_max_deg = 90;
  EXPECT_THROW(p.Check(), Error);
  BodyModelOptions q;
  q.cutoff_candidates_hz = {5.0, std::nan("")};
  EXPECT_THROW(q.Check(), Error);
  BodyModelOptions ankle;
  ankle.ankle_min_deg = 120;
  try {
    ankle.Check();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "smoothing.model.ankle_min_deg");
  }
}

}  // namespace
}  // namespace divelab::kinematics
