#include "simulate/optimise.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "core/error.h"
#include "kinematics/kinematics.h"
#include "simulate/outputs.h"
#include "synth/landmark_dive.h"

namespace divelab::simulate {
namespace {

const Performance& Synthetic() {
  static const Performance p = [] {
    const auto dive = synth::MakeLandmarkDive(synth::LandmarkDiveOptions{});
    return PerformanceFromKinematics(
        kinematics::ComputeKinematics(kinematics::KinematicsOptions{}, dive.track));
  }();
  return p;
}

DiverBoardOptions Board() {
  DiverBoardOptions o;
  o.board = {7000, 13.75, 0.0};
  return o;
}

OptimiseOptions Small() {
  OptimiseOptions o;
  o.shift_range_s = 0.03;  // 7^4 = 2401 grid simulations: quick enough under sanitizers
  o.threads = 2;
  return o;
}

TEST(TimingOptimisation, JointGridIsAtLeastAsGoodAsTheCoordinateSearches) {
  OptimiseOptions o = Small();
  o.search = JointSearch::kGrid;
  const OptimisationResult r = OptimiseTiming(o, Board(), Synthetic());
  EXPECT_EQ(r.search, "grid");
  EXPECT_EQ(r.grid_simulations, 7 * 7 * 7 * 7);
  EXPECT_EQ(r.jacobi.size(), 5u);  // four patterns and the whole sequence
  EXPECT_DOUBLE_EQ(r.executed.height_ratio, 1.0);
  for (const auto& row : r.jacobi) EXPECT_GE(row.height_ratio, 1.0) << row.name;
  EXPECT_GE(r.gauss_seidel.state.height_m, r.jacobi_combined.state.height_m - 1e-6);
  EXPECT_GE(r.grid.state.height_m, r.gauss_seidel.state.height_m - 1e-6);
  EXPECT_GE(r.grid.state.height_m, r.jacobi_combined.state.height_m - 1e-6);
  EXPECT_GE(r.refined.state.height_m, r.grid.state.height_m - 1e-9);
  EXPECT_EQ(r.jacobi_missed_joint_optimum,
            r.grid.state.height_m > r.jacobi_combined.state.height_m + 1e-6);
  for (double s : r.refined.shifts_s) EXPECT_LE(std::abs(s), 0.03 + 1e-12);
  // The ratios are what the thesis tabulates.
  const auto& arm = r.jacobi[0];
  EXPECT_NEAR(arm.height_ratio, arm.state.height_m / r.executed.state.height_m, 1e-12);
}

// optimisation.json read back (a run resumed after the optimise stage) gives
// every row's shifts in the patterns' order, arm swing first, not in the
// sorted order of the keys (which put the ankle first and moved a hip shift
// onto the knee).
TEST(TimingOptimisation, TheWrittenResultReadsBackInThePatternsOrder) {
  OptimiseOptions o = Small();
  o.search = JointSearch::kCoordinate;
  OptimisationResult r = OptimiseTiming(o, Board(), Synthetic());
  r.refined.shifts_s = {0.01, -0.02, 0.03, -0.01};
  const auto dir = std::filesystem::temp_directory_path() /
                   ("divelab_optimisation_round_trip_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  WriteOptimisationOutputs(dir, r, Synthetic(), "");
  std::vector<std::string> names;
  const OptimisationResult back = ReadOptimisationJson(dir / "optimisation.json", &names);
  EXPECT_EQ(names, Synthetic().pattern_names);
  EXPECT_EQ(back.refined.shifts_s, r.refined.shifts_s);
  ASSERT_EQ(back.jacobi.size(), r.jacobi.size());
  for (std::size_t i = 0; i < r.jacobi.size(); ++i)
    EXPECT_EQ(back.jacobi[i].shifts_s, r.jacobi[i].shifts_s) << i;
  std::filesystem::remove_all(dir);
}

// The refinement's answer is kept only within optimise.max_refinement_gain_m
// of the best grid point; beyond, the grid's answer stands, with a note.
TEST(TimingOptimisation, ARefinementFarAboveTheGridIsPutAside) {
  OptimiseOptions o = Small();
  o.shift_range_s = 0.04;
  o.step_s = 0.02;  // a coarse grid (5^4 points), so that there is something to refine
  o.body_margin_m = -1;
  const OptimisationResult kept = OptimiseTiming(o, Board(), Synthetic());
  const double over_grid_m = kept.refined.state.height_m - kept.grid.state.height_m;
  ASSERT_GT(over_grid_m, 1e-7) << "the refinement found nothing to refine";
  EXPECT_TRUE(kept.refinement_rejected.empty());
  o.max_refinement_gain_m = over_grid_m / 2;
  const OptimisationResult put_aside = OptimiseTiming(o, Board(), Synthetic());
  EXPECT_DOUBLE_EQ(put_aside.refined.state.height_m, put_aside.grid.state.height_m);
  EXPECT_EQ(put_aside.refined.shifts_s, put_aside.grid.shifts_s);
  EXPECT_NE(put_aside.refinement_rejected.find("optimise.max_refinement_gain_m"), std::string::npos)
      << put_aside.refinement_rejected;
  o.max_refinement_gain_m = 0.6;
  EXPECT_THROW(OptimiseTiming(o, Board(), Synthetic()), Error);
}

// The coarse-to-fine search against the exhaustive grid, without the body's
// check (every point feasible: the largest search): the same best point, in
// a fraction of the simulations.
TEST(TimingOptimisation, CoarseToFineFindsTheExhaustiveGridsOptimum) {
  OptimiseOptions o = Small();
  o.shift_range_s = 0.05;  // 11^4 = 14,641 grid points, a coarse stride of 2 steps
  o.body_margin_m = -1;
  o.refine = false;
  o.search = JointSearch::kGrid;
  const OptimisationResult grid = OptimiseTiming(o, Board(), Synthetic());
  o.search = JointSearch::kCoarseToFine;
  const OptimisationResult fast = OptimiseTiming(o, Board(), Synthetic());
  EXPECT_EQ(fast.search, "coarse_to_fine");
  EXPECT_EQ(grid.grid_simulations, 11 * 11 * 11 * 11);
  EXPECT_LT(fast.grid_simulations, grid.grid_simulations / 4);
  EXPECT_EQ(fast.grid.shifts_s, grid.grid.shifts_s);
  EXPECT_EQ(fast.grid.state.height_m, grid.grid.state.height_m);
  EXPECT_NE(fast.grid.name.find("coarse to fine"), std::string::npos) << fast.grid.name;
}

TEST(TimingOptimisation, SameAnswerWithOneOrTwoThreads) {
  OptimiseOptions one = Small(), two = Small();
  one.threads = 1;
  one.refine = two.refine = false;
  const OptimisationResult a = OptimiseTiming(one, Board(), Synthetic());
  const OptimisationResult b = OptimiseTiming(two, Board(), Synthetic());
  EXPECT_EQ(a.grid.shifts_s, b.grid.shifts_s);
  EXPECT_EQ(a.grid.state.height_m, b.grid.state.height_m);
}

TEST(TimingOptimisation, HurdleModeStartsLateEnoughForEveryShift) {
  OptimiseOptions o = Small();
  o.mode = SimulationStart::kHurdle;
  o.search = JointSearch::kCoordinate;
  const OptimisationResult r = OptimiseTiming(o, Board(), Synthetic());
  EXPECT_NEAR(r.start_s, Synthetic().time_s.front() + 0.03, 1e-12);
  EXPECT_EQ(r.mode, "hurdle");
  EXPECT_GE(r.gauss_seidel.height_ratio, 1.0);
}

TEST(TimingOptimisation, AShiftRangeBeyondTheRecordingIsNarrowedToItWithANote) {
  OptimiseOptions o = Small();
  o.shift_range_s = 0.45;  // touchdown is only 0.4 s into the recording
  o.search = JointSearch::kCoordinate;
  const Performance p = Synthetic();
  const OptimisationResult r = OptimiseTiming(o, Board(), p);
  EXPECT_NE(r.narrowed.find("optimise.shift_range_s"), std::string::npos) << r.narrowed;
  EXPECT_NE(r.narrowed.find("the recording covers"), std::string::npos) << r.narrowed;
  // Every shift finds its patterns inside the recording.
  const double range = r.steps_each_way * r.step_s;
  EXPECT_LE(r.start_s - range, p.time_s.front() + 1e-9 + r.step_s);
  EXPECT_GE(r.start_s - range, p.time_s.front() - 1e-9);
  EXPECT_LE(p.takeoff_s + 0.05 + range, p.time_s.back() + 1e-9);
  for (double s : r.refined.shifts_s) EXPECT_LE(std::abs(s), range + 1e-12);
  // Within the recording, nothing is narrowed.
  o.shift_range_s = 0.03;
  EXPECT_TRUE(OptimiseTiming(o, Board(), p).narrowed.empty());
}

TEST(TimingOptimisation, ShiftsThatCarryASegmentBeyondWhatTheBodyShowedAreLeftOut) {
  OptimiseOptions o = Small();
  o.body_margin_m = -1;  // no check
  const OptimisationResult free = OptimiseTiming(o, Board(), Synthetic());
  EXPECT_EQ(free.infeasible, 0);
  o.body_margin_m = 0;
  const OptimisationResult body = OptimiseTiming(o, Board(), Synthetic());
  EXPECT_GT(body.infeasible, 0);
  // Fewer choices: never higher than the unconstrained optimum, never below
  // the dive as executed (no shift at all is always a body's motion).
  EXPECT_LE(body.refined.state.height_m, free.refined.state.height_m + 1e-9);
  EXPECT_GE(body.refined.state.height_m, body.executed.state.height_m);
}

// Within 1.5 mm: at the corners of the range (all patterns shifted by 0.1 s)
// the two tolerances differ by up to 1.3 mm, depending on the touchdown time
// to a tenth of a millisecond; the best grid points are re-simulated at the
// fine tolerance anyway.
TEST(TimingOptimisation, ScreeningToleranceKeepsTheHeightWithinAMillimetreAndAHalf) {
  DiverBoardOptions fine = Board(), coarse = Board();
  coarse.relative_tolerance = OptimiseOptions{}.grid_relative_tolerance;
  coarse.absolute_tolerance = 1e-2 * coarse.relative_tolerance;
  DiverBoardSimulator a(fine, Synthetic()), b(coarse, Synthetic());
  // Across the default +-0.1 s range, patterns shifted together and apart.
  for (double s : {-0.1, -0.07, -0.03, 0.0, 0.02, 0.05, 0.1}) {
    for (const std::vector<double>& shifts :
         {std::vector<double>{s, -s, s, 0}, std::vector<double>{s, s, s, s},
          std::vector<double>{0, 0.5 * s, -s, s}}) {
      const auto x = a.Run(SimulationStart::kTouchdown, shifts);
      const auto y = b.Run(SimulationStart::kTouchdown, shifts);
      EXPECT_NEAR(x.height_m, y.height_m, 1.5e-3)
          << s << " take-off " << x.takeoff_s << " vs " << y.takeoff_s << " shifts " << shifts[0]
          << "," << shifts[1] << "," << shifts[2] << "," << shifts[3];
    }
  }
}

}  // namespace
}  // namespace divelab::simulate
