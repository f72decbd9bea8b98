#include "simulate/diver_board.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "kinematics/kinematics.h"
#include "synth/landmark_dive.h"

namespace divelab::simulate {
namespace {

// A performance made in code: n segments, given patterns, all segments falling
// at `vy` at touchdown.
Performance MakePerformance(std::vector<double> masses, double vy,
                            const std::function<double(int, double)>& pattern) {
  Performance p;
  p.source = "test";
  const size_t n = masses.size();
  p.masses_kg = masses;
  for (size_t i = 0; i < n; ++i) p.segment_names.push_back("s" + std::to_string(i));
  for (size_t j = 0; j + 1 < n; ++j) p.pattern_names.push_back("p" + std::to_string(j));
  for (int k = 0; k <= 200; ++k) p.time_s.push_back(k * 0.01);
  p.y_m.resize(n);
  p.vy_m_per_s.resize(n);
  p.patterns.resize(n - 1);
  for (size_t i = 0; i < n; ++i) {
    for (double t : p.time_s) {
      p.y_m[i].push_back(0.1 + 0.3 * (n - 1 - i) + vy * (t - 0.5));
      p.vy_m_per_s[i].push_back(vy);
    }
  }
  for (size_t j = 0; j + 1 < n; ++j) {
    for (double t : p.time_s) p.patterns[j].push_back(pattern(static_cast<int>(j), t));
  }
  p.hurdle_start_s = 0.0;
  p.touchdown_s = 0.5;
  p.takeoff_s = 0.9;
  p.feet_height_m = p.y_m[n - 1][50];
  return p;
}

const std::vector<double> kDempster70 = {7.0, 40.46, 14.0, 6.51, 2.03};

TEST(DiverBoardModel, RigidDiverConservesEnergyThroughContact) {
  const Performance p = MakePerformance(kDempster70, -3.5, [](int, double) { return 0.0; });
  DiverBoardOptions o;
  o.board = {7000, 13.75, 0.0};
  // With a reduced contact mass the feet alone would slow at touchdown and the
  // diver would no longer be rigid; the invariant is checked without it.
  o.contact_mass_fraction = 0.0;
  o.output_step_s = 0.002;
  o.relative_tolerance = 1e-10;
  o.absolute_tolerance = 1e-12;
  DiverBoardSimulator sim(o, p);
  Trajectory tr;
  const TakeoffState s = sim.Run(SimulationStart::kTouchdown, {0, 0, 0, 0}, &tr);
  double e0 = 0, worst = 0;
  for (size_t k = 0; k < tr.time_s.size(); ++k) {
    if (tr.phase[k] != "contact") continue;
    if (e0 == 0) e0 = tr.energy_j[k];
    worst = std::max(worst, std::abs(tr.energy_j[k] - e0) / std::abs(e0));
  }
  EXPECT_LT(worst, 1e-6);
  // A rigid diver leaves when the board is back at rest (the spring can no longer
  // push): the same speed as at touchdown, up.
  EXPECT_NEAR(s.cg_vy_m_per_s, 3.5, 3.5e-3);
  // Contact starts and ends at the unloaded rest position, above the loaded
  // equilibrium x0 = Mg/k: the contact lasts (2 pi - 2 phi) / omega.
  const double omega = std::sqrt(7000 / (70 + 13.75)), x0 = 70 * 9.81 / 7000;
  const double phi = std::atan(3.5 / (omega * x0));
  EXPECT_NEAR(s.takeoff_s - s.touchdown_s, (2 * std::numbers::pi - 2 * phi) / omega, 1e-4);
  EXPECT_GT(s.max_depression_s, s.touchdown_s);
  EXPECT_LT(s.max_depression_s, s.takeoff_s);
}

TEST(DiverBoardModel, FreeFallInFlightAndMomentumAcrossTouchdown) {
  auto bump = [](int j, double t) {
    // Arm swing-like bump on the first pattern, a smaller one on the hip.
    const double u = (t - 0.55) / 0.3;
    if (u < 0 || u > 1) return 0.0;
    return (j == 0 ? 40.0 : 10.0) * std::sin(2 * std::numbers::pi * u);
  };
  const Performance p = MakePerformance(kDempster70, -3.5, bump);
  DiverBoardOptions o;
  o.contact_mass_fraction = 0.05;
  DiverBoardSimulator sim(o, p);
  Trajectory tr;
  const TakeoffState s = sim.Run(SimulationStart::kHurdle, {0, 0, 0, 0}, &tr);
  EXPECT_NEAR(s.touchdown_momentum_after_kg_m_per_s, s.touchdown_momentum_kg_m_per_s, 1e-12);
  int flight = 0;
  for (size_t k = 0; k < tr.time_s.size(); ++k) {
    if (tr.phase[k] == "contact") continue;
    EXPECT_NEAR(tr.cg_ay_m_per_s2[k], -9.81, 1e-9) << tr.time_s[k];
    ++flight;
  }
  EXPECT_GT(flight, 40);
  // The hurdle: free fall from 1.75 m above the board at -3.5 m/s.
  const double expected = (-3.5 + std::sqrt(3.5 * 3.5 + 2 * 9.81 * 1.75)) / 9.81;
  EXPECT_NEAR(s.touchdown_s, expected, 1e-6);
}

// A wild reading of the first frames (a markerless fresh detection: an arm
// at 53 m/s) is left out of the stretch before the contact instead of
// failing the simulation; the contact itself is untouched.
TEST(DiverBoardModel, ImpossibleFramesBeforeTheContactAreLeftOut) {
  const auto dive = synth::MakeLandmarkDive(synth::LandmarkDiveOptions{});
  auto k = kinematics::ComputeKinematics(kinematics::KinematicsOptions{}, dive.track);
  const Performance clean = PerformanceFromKinematics(k);
  ASSERT_LT(clean.time_s.front(), k.time_s[3]);  // the clean stretch starts earlier
  for (size_t i = 0; i < 3; ++i) k.segments[0].vy_m_per_s[i] = 53.0;
  const Performance p = PerformanceFromKinematics(k);
  EXPECT_DOUBLE_EQ(p.time_s.front(), k.time_s[3]);
  EXPECT_DOUBLE_EQ(p.touchdown_s, clean.touchdown_s);
  EXPECT_DOUBLE_EQ(p.takeoff_s, clean.takeoff_s);
  EXPECT_EQ(p.time_s.back(), clean.time_s.back());
}

// A dry-land jump on the rigid floor (the floor's push M (a_CG + g), the
// take-off where it vanishes): driven by the generator's own movement
// patterns (markers' 2 mm noise) it leaves the floor as the jumper did, and
// the timing optimisation runs on it.
TEST(DiverBoardModel, ARigidFloorGivesTheJumpersTakeoff) {
  for (const bool squat : {false, true}) {
    SCOPED_TRACE(squat ? "squat jump" : "countermovement jump");
    synth::LandmarkDiveOptions so;
    so.floor = so.standing = true;
    so.squat_jump = squat;
    so.track_board_tip = false;
    so.landmark_noise_sd_m = 0.002;
    const auto dive = synth::MakeLandmarkDive(so);
    kinematics::KinematicsOptions ko;
    ko.phases.surface = kinematics::Surface::kFloor;
    const auto k = kinematics::ComputeKinematics(ko, dive.track);
    const Performance p = PerformanceFromKinematics(k);
    DiverBoardOptions o;
    o.rigid_floor = true;
    DiverBoardSimulator sim(o, p);
    Trajectory tr;
    const TakeoffState s = sim.Run(SimulationStart::kTouchdown, {0, 0, 0, 0}, &tr);
    EXPECT_NEAR(s.cg_vy_m_per_s, dive.truth.takeoff_cg_vy_m_per_s,
                0.05 * dive.truth.takeoff_cg_vy_m_per_s);
    EXPECT_NEAR(s.takeoff_s, dive.truth.takeoff_s, 0.03);
    for (size_t i = 0; i < tr.time_s.size(); ++i) {
      EXPECT_EQ(tr.board_y_m[i], 0.0);  // nothing bends
      // In the push the floor only pushes until the take-off. (In the dip
      // the smoothed patterns may ask for a fall a little faster than g for
      // a frame or two, which the prescribed motion carries through.)
      if (tr.phase[i] == "contact" && tr.cg_vy_m_per_s[i] > 0) {
        EXPECT_GE(tr.contact_force_n[i], -1e-6) << tr.time_s[i];
      }
    }
  }
}

TEST(DiverBoardModel, ReproducesItsOwnMotionThroughTheKinematicsStage) {
  // Thesis Fig. 2-22 check: simulate from movement patterns, extract the
  // patterns again from the simulated segment trajectories, simulate again.
  const auto dive = synth::MakeLandmarkDive(synth::LandmarkDiveOptions{});
  const auto k = kinematics::ComputeKinematics(kinematics::KinematicsOptions{}, dive.track);
  const Performance p1 = PerformanceFromKinematics(k);
  DiverBoardOptions o;
  o.board = {7000, 13.75, 0.0};
  o.flight_after_takeoff_s = 0.3;
  DiverBoardSimulator sim1(o, p1);
  Trajectory tr;
  const TakeoffState s1 = sim1.Run(SimulationStart::kTouchdown, {0, 0, 0, 0}, &tr);

  Performance p2 = p1;
  p2.time_s = tr.time_s;
  p2.y_m = tr.y_m;
  p2.vy_m_per_s = tr.vy_m_per_s;
  p2.patterns =
      kinematics::MovementPatternsFromSegments(kinematics::SmoothingOptions{}, tr.time_s, tr.y_m);
  p2.touchdown_s = tr.time_s.front();
  // The feet over the toes, as the first simulation used them, on the new time grid.
  for (auto* series :
       {&p2.feet_over_toes_m, &p2.feet_over_toes_vy_m_per_s, &p2.feet_over_toes_ay_m_per_s2}) {
    std::vector<double> resampled;
    for (double t : tr.time_s)
      resampled.push_back(kinematics::InterpolateAt(p1.time_s, *series, t));
    *series = resampled;
  }
  DiverBoardSimulator sim2(o, p2);
  const TakeoffState s2 = sim2.Run(SimulationStart::kTouchdown, {0, 0, 0, 0});
  EXPECT_NEAR(s2.cg_vy_m_per_s / s1.cg_vy_m_per_s, 1.0, 0.01);
  EXPECT_NEAR(s2.takeoff_s, s1.takeoff_s, 0.01);
  EXPECT_NEAR(s2.max_depression_s, s1.max_depression_s, 0.01);
}

TEST(DiverBoardModel, SimulatesTheSyntheticJumpItWasMeasuredFrom) {
  // The synthetic jump obeys the same lumped board: from its measured movement
  // patterns the model must find its take-off.
  synth::LandmarkDiveOptions so;
  const auto dive = synth::MakeLandmarkDive(so);
  const auto k = kinematics::ComputeKinematics(kinematics::KinematicsOptions{}, dive.track);
  DiverBoardOptions o;
  o.board = {so.board_stiffness_n_per_m, so.board_mass_kg, 0.0};
  DiverBoardSimulator sim(o, PerformanceFromKinematics(k));
  const TakeoffState s = sim.Run(SimulationStart::kTouchdown, {0, 0, 0, 0});
  EXPECT_NEAR(s.cg_vy_m_per_s / dive.truth.takeoff_cg_vy_m_per_s, 1.0, 0.03);
  EXPECT_NEAR(s.takeoff_s, dive.truth.takeoff_s, 0.02);
  EXPECT_NEAR(s.max_depression_s, dive.truth.max_depression_s, 0.02);
}

TEST(DiverBoardModel, TwoSegmentArmSwingIsBestDuringDepression) {
  // Sprigings & Watson's two-segment diver (thesis Fig. 2-23): the arms'
  // positive relative acceleration should fall within board depression.
  const double lobe = 0.12;  // s of positive relative acceleration
  auto swing = [&](int, double t) {
    const double u = (t - 0.50) / (2 * lobe);
    return (u < 0 || u > 1) ? 0.0 : 60.0 * std::sin(2 * std::numbers::pi * u);
  };
  const Performance p = MakePerformance({7.0, 63.0}, -3.5, swing);
  DiverBoardOptions o;
  o.board = {7000, 13.75, 0.0};
  DiverBoardSimulator sim(o, p);
  double best_h = -1, best_shift = 0;
  TakeoffState best;
  for (int f = -10; f <= 30; ++f) {
    const TakeoffState s = sim.Run(SimulationStart::kTouchdown, {f * 0.01});
    if (s.height_m > best_h) {
      best_h = s.height_m;
      best_shift = f * 0.01;
      best = s;
    }
  }
  const double lobe_start = 0.50 + best_shift, lobe_end = lobe_start + lobe;
  EXPECT_GE(lobe_start, best.touchdown_s - 0.011);
  EXPECT_LE(lobe_end, best.max_depression_s + 0.011);
  // And it matters: the worst timing gives clearly less height.
  const TakeoffState late = sim.Run(SimulationStart::kTouchdown, {0.30});
  EXPECT_LT(late.height_m, best_h - 0.01);
}

TEST(DiverBoardModel, ShiftBeyondTheRecordingIsAnError) {
  const Performance p = MakePerformance(kDempster70, -3.5, [](int, double) { return 1.0; });
  DiverBoardSimulator sim(DiverBoardOptions{}, p);
  try {
    sim.Run(SimulationStart::kTouchdown, {0.8, 0, 0, 0});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outside the recording"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("optimise.shift_range_s"), std::string::npos);
  }
  DiverBoardOptions zero;
  zero.outside_data = OutsideData::kZero;
  DiverBoardSimulator lenient(zero, p);
  EXPECT_NO_THROW(lenient.Run(SimulationStart::kTouchdown, {0.8, 0, 0, 0}));
}

// Unshifted, a simulation that runs past the recorded movement is not the
// optimisation's doing: the error names simulate.outside_data, not the
// shift range (which `divelab simulate` does not use).
TEST(DiverBoardModel, AnUnshiftedSimulationPastTheRecordingBlamesTheRecording) {
  Performance p = MakePerformance(kDempster70, -3.5, [](int, double) { return 1.0; });
  // The recording ends 0.2 s into the contact, before the board recoils.
  const size_t keep = 71;
  p.time_s.resize(keep);
  for (auto* series : {&p.y_m, &p.vy_m_per_s, &p.patterns})
    for (auto& s : *series) s.resize(keep);
  p.takeoff_s = 0.7;
  DiverBoardSimulator sim(DiverBoardOptions{}, p);
  try {
    sim.Run(SimulationStart::kTouchdown, {0, 0, 0, 0});
    FAIL() << "a simulation past the recording was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "simulate.outside_data") << e.what();
    EXPECT_NE(std::string(e.what()).find("lasts longer than the recorded movement"),
              std::string::npos)
        << e.what();
  }
}

TEST(DiverBoardModel, NonPhysicalInputsAreErrors) {
  DiverBoardOptions o;
  o.board.effective_mass_kg = 0;
  const Performance p = MakePerformance(kDempster70, -3.5, [](int, double) { return 0.0; });
  EXPECT_THROW(DiverBoardSimulator(o, p), Error);
  Performance bad = p;
  bad.masses_kg[2] = -1;
  EXPECT_THROW(DiverBoardSimulator(DiverBoardOptions{}, bad), Error);
}

}  // namespace
}  // namespace divelab::simulate
