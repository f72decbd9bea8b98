// Timing optimisation (thesis section 2.5): shift the movement patterns in
// time to maximise the flight height h = v^2/2g + y at take-off.
//
//  * Jacobi (the thesis's first search): each pattern alone over the shift
//    grid, the others as executed; also the whole sequence shifted together.
//  * Gauss-Seidel (the second): each pattern in turn at the others' best
//    shifts, repeated until nothing changes.
//  * The joint search over every combination of whole-step shifts of all
//    patterns (optimise.search): the exhaustive grid (21^4 = 194,481
//    simulations for +-10 frames, on all cores), or coarse to fine (a grid of
//    every fourth step, then hill climbs at halving strides from its best
//    points and the coordinate searches' answers; a few thousand at most).
//  * Refinement: sub-frame golden-section searches from the best grid point.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "simulate/diver_board.h"

namespace divelab::simulate {

/// How the shifts of all patterns are searched jointly (optimise.search).
enum class JointSearch {
  kGrid,          // every grid point: the reference, slow without the body check
  kCoordinate,    // none beyond the thesis's coordinate searches (Jacobi, Gauss-Seidel)
  kCoarseToFine,  // a coarse grid, then hill climbs at halving strides
};

struct OptimiseOptions {
  SimulationStart mode = SimulationStart::kTouchdown;
  /// Shifts range over [-shift_range_s, +shift_range_s] (s).
  double shift_range_s = 0.10;
  /// Grid step (s); 0: the recording's frame interval.
  double step_s = 0.0;
  JointSearch search = JointSearch::kCoarseToFine;
  /// Coarse to fine: the climbs start from this many of the coarse grid's
  /// best points (and from the coordinate searches' answers).
  int coarse_starts = 8;
  bool refine = true;
  /// The refinement's answer is kept only when it adds at most this to the
  /// best grid point's height (m); beyond, between the recorded frames the
  /// height is not a body's smooth function of the timing (the patterns
  /// are interpolated there), and the grid's answer stands.
  double max_refinement_gain_m = 0.02;
  /// Worker threads for the joint search; 0: all cores.
  int threads = 0;
  int max_sweeps = 20;  // Gauss-Seidel
  /// The joint search screens at this CVODE relative tolerance (the
  /// take-off height to within ~1.5 mm, 2.5x faster than the model's 1e-7); its best
  /// `confirm_best` points are then re-simulated at the model's tolerance.
  double grid_relative_tolerance = 3e-5;
  int confirm_best = 16;
  /// A re-timing must stay a body's motion: the five segments are vertical
  /// masses without joints, so a shifted pattern could carry one segment
  /// through its neighbour. Each pair's relative displacement in the contact,
  /// integrated from the shifted pattern, must stay within the range the
  /// recording showed, widened by this margin (m); other shifts are not
  /// considered. A negative value switches the check off.
  double body_margin_m = 0.01;
  void Check() const;  // key: optimise.*
};

/// One row of the thesis's Tables 2-3 / 2-4.
struct ShiftRow {
  std::string name;  // pattern name, "whole sequence", "as executed", "optimised ..."
  std::vector<double> shifts_s;
  TakeoffState state;
  double y_ratio = 1, vy_ratio = 1, height_ratio = 1;  // relative to the executed performance
};

struct OptimisationResult {
  std::string mode;  // "contact" or "hurdle"
  double start_s = 0;
  double step_s = 0;
  int steps_each_way = 0;
  ShiftRow executed;
  std::vector<ShiftRow> jacobi;  // one per pattern, then the whole sequence
  ShiftRow jacobi_combined, gauss_seidel, grid, refined;
  int gauss_seidel_sweeps = 0;
  long simulations = 0;
  /// The joint search: "grid", "coarse_to_fine" or "coordinate" (none); the
  /// grid points it looked at (simulated, or left out as infeasible), none
  /// without a joint search.
  std::string search;
  long grid_simulations = 0;
  double grid_seconds = 0;
  int threads = 1;
  /// Shift combinations left out because they move a segment beyond what
  /// the body showed it can (optimise.body_margin_m), of those simulated or screened.
  long infeasible = 0;
  /// Set when the shift range was narrowed to the movement patterns the
  /// recording holds (what it was, what it became).
  std::string narrowed;
  /// Set when the refinement's answer was put aside (what it gave, what stands).
  std::string refinement_rejected;
  /// The sd of the best timing's gain (m) that the movement patterns' own
  /// uncertainty gives (a grouped jackknife: the gain of the same shifts on
  /// each refit's patterns); NaN when unknown.
  double gain_sd_m = std::numeric_limits<double>::quiet_NaN();
  int gain_sd_groups = 0;
  bool jacobi_missed_joint_optimum = false;
  bool gauss_seidel_missed_joint_optimum = false;
};

/// Runs all searches. Throws divelab::Error (key optimise.shift_range_s) when
/// the shifts would need movement patterns outside the recording.
OptimisationResult OptimiseTiming(const OptimiseOptions& options,
                                  const DiverBoardOptions& simulation,
                                  const Performance& performance);

/// The start time the optimiser simulates from: the observed touchdown, or in
/// hurdle mode the hurdle start, moved later by the shift range when the
/// recording starts with the hurdle (so every shift has data).
double OptimisationStart(const OptimiseOptions& options, const Performance& performance);

/// The flight height (m) that re-timing the patterns by `shifts_s` adds to
/// the performance as executed, simulated as OptimiseTiming does.
double HeightGain(const OptimiseOptions& options, const DiverBoardOptions& simulation,
                  const Performance& performance, const std::vector<double>& shifts_s);

/// The gain's sd from jackknife replicates of the performance (delete-a-group:
/// sqrt((G - 1) / G * sum (g_i - mean)^2)); NaN with fewer than 2 that simulate.
double JackknifeGainSd(const OptimiseOptions& options, const DiverBoardOptions& simulation,
                       const std::vector<Performance>& replicates,
                       const std::vector<double>& shifts_s, int* used = nullptr);

}  // namespace divelab::simulate
