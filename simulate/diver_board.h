// The diver-springboard model (thesis section 2.4.1): the diver as n vertical
// point masses (arms, head_and_torso, upper_legs, lower_legs, feet) moved by
// internal system forces expressed through the movement patterns (relative
// accelerations between adjacent segments, eqs. 2.4.9-2.4.10), gravity and the
// board's reaction on the lowest segment; the board a lumped mass-spring(-damper).
//
// With the relative accelerations r_j(t) prescribed, eq. 2.4.9 says every
// segment moves with the common acceleration of the whole body plus the sum of
// the relative accelerations below it: y_i'' = y_n'' + sum_{j>=i} r_j. So:
//   airborne:  M y_cg'' = -M g                     (the board vibrates freely)
//   on board:  (M + m_b) y_b'' = -M g - k y_b - b y_b' - sum_i m_i d_i(t),  y_n = y_b + h
// with d_i = sum_{j>=i} r_j. Phases: hurdle flight -> touchdown (the feet reach
// the board: momentum exchange between the feet and a reduced board mass) ->
// depression -> recoil -> take-off (the contact force falls to zero, or the
// board is back at its rest position moving up) -> flight. Touchdown and
// take-off are found by CVODE's root finding.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "simulate/board.h"
#include "simulate/performance.h"

namespace divelab::simulate {

enum class OutsideData { kError, kZero };

struct DiverBoardOptions {
  LumpedBoard board;
  /// At touchdown the feet exchange momentum with this fraction of the board's
  /// effective mass (thesis: the participating mass starts near zero; 1e-5).
  double contact_mass_fraction = 1e-5;
  /// Take-off criteria (thesis), in the recoil (after the maximum depression):
  /// the feet accelerate away faster than the unloaded board (the contact
  /// force reaches zero) ...
  bool depart_on_zero_force = true;
  /// ... or the board is back at its rest position, moving up.
  bool depart_at_board_rest = true;
  double flight_after_takeoff_s = 0.3;  // recorded flight
  double output_step_s = 0.01;          // recorded sample spacing
  /// CVODE tolerances: 1e-7 puts the take-off height within a few micrometres
  /// of the converged value (see the tolerance test) at a third of the cost of 1e-9.
  double relative_tolerance = 1e-7;
  double absolute_tolerance = 1e-9;
  double max_duration_s = 3.0;
  /// Pattern values needed outside the recording: an error, or zero.
  OutsideData outside_data = OutsideData::kError;
  /// A dry-land jump (dive.surface: floor): the toes on a rigid floor at
  /// y = 0, which pushes with M (a_CG + g) - nothing bends, so the take-off
  /// is where that push reaches zero with the CG going up. The board's
  /// options are not used.
  bool rigid_floor = false;
  void Check() const;  // keys: simulate.*, board.*
};

enum class SimulationStart {
  kTouchdown,  // board contact only: the observed touchdown state
  kHurdle,     // hurdle + contact: from the start of the hurdle flight
};

struct TakeoffState {
  double touchdown_s = 0, max_depression_s = 0, takeoff_s = 0;
  double max_depression_m = 0;  // board tip at its lowest (m, negative down)
  double cg_y_m = 0, cg_vy_m_per_s = 0;
  /// h = v^2 / 2g + y at take-off (thesis eq. 2.5.1).
  double height_m = 0;
  double touchdown_momentum_kg_m_per_s = 0;  // feet + reduced board, before the exchange
  double touchdown_momentum_after_kg_m_per_s = 0;
  long steps = 0;
  std::vector<long> solver_statistics;  // see Cvode::Statistics
};

/// Recorded motion: [segment][sample], the board, the CG and the contact force.
struct Trajectory {
  std::vector<double> time_s;
  std::vector<std::vector<double>> y_m, vy_m_per_s, ay_m_per_s2;
  std::vector<double> board_y_m, board_vy_m_per_s, board_ay_m_per_s2;
  std::vector<double> cg_y_m, cg_vy_m_per_s, cg_ay_m_per_s2;
  std::vector<double> contact_force_n;
  std::vector<std::string> phase;  // hurdle, contact, flight
  /// Total mechanical energy (J): kinetic + potential of the diver, board
  /// kinetic + spring energy (the board's own weight is balanced at rest).
  std::vector<double> energy_j;
};

/// Runs simulations of one performance; reusable (one CVODE instance), so an
/// optimiser keeps one per thread.
class DiverBoardSimulator {
 public:
  DiverBoardSimulator(const DiverBoardOptions& options, const Performance& performance);
  ~DiverBoardSimulator();
  DiverBoardSimulator(const DiverBoardSimulator&) = delete;
  DiverBoardSimulator& operator=(const DiverBoardSimulator&) = delete;

  /// One simulation with pattern j shifted by shifts_s[j] (s, positive = later),
  /// optionally recording the motion. Throws divelab::Error on solver failure
  /// and, with OutsideData::kError, when a shift needs data outside the recording.
  TakeoffState Run(SimulationStart start, const std::vector<double>& shifts_s,
                   Trajectory* record = nullptr);

  const Performance& performance() const;
  const DiverBoardOptions& options() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace divelab::simulate
