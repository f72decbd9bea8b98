// Springboard models. Positions along the board are measured from the free
// end (the tip); the fulcrum setting is the fulcrum's distance from the free
// end (m), a continuous setting (the thesis's ahead / centered / back settings
// of the Duraflex Model A are 2.59 / 2.88 / 3.17 m).
//
//  * LumpedBoard: the single-degree-of-freedom spring-mass(-damper) the
//    diver-board model uses at the contact point.
//  * TabulatedBoard: stiffness, effective mass and damping interpolated from
//    measurements (load-deflection regression; free-vibration period and decay).
//  * BeamBoard: Euler-Bernoulli finite elements (cubic Hermite) of the board:
//    static stiffness anywhere, natural frequencies and modes, effective mass,
//    and the participating effective mass ratio after an impulse.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "core/config.h"

namespace divelab::simulate {

/// The board at one contact point as a lumped mass-spring-damper.
struct LumpedBoard {
  double stiffness_n_per_m = 7490.0;  // thesis simulation listing, forward layout jump
  double effective_mass_kg = 13.75;
  double damping_n_s_per_m = 0.0;
  /// Throws divelab::Error naming `<prefix>.stiffness_n_per_m` etc.
  void Check(const std::string& prefix = "board") const;
  double PeriodS() const;
};

struct BeamElement {
  double x_start_m = 0, x_end_m = 0, second_moment_m4 = 0, area_m2 = 0;
};
struct StaticTest {
  double fulcrum_m = 0, x_m = 0;
  std::vector<double> loads_n, deflections_m;
};
struct VibrationTest {
  double fulcrum_m = 0, x_m = 0, period_s = 0, decay_slope_per_s = 0;
  double stiffness_n_per_m = 0;  // 0: use the static regression at that point
};

/// A board as described in configs/boards/*.yaml.
struct BoardDefinition {
  std::string name, source;
  double length_m = 0, width_m = 0, nominal_mass_kg = 0;
  std::map<std::string, double> fulcrum_settings_m;
  double youngs_modulus_pa = 0, density_kg_per_m3 = 0;
  std::vector<BeamElement> elements;
  std::vector<StaticTest> static_tests;
  std::vector<VibrationTest> vibration_tests;
};

/// Loads a board file; errors name the file, line and key (e.g. beam.elements).
BoardDefinition LoadBoardDefinition(const std::string& path);
BoardDefinition ReadBoardDefinition(const ConfigSection& root, const std::string& source);

/// A fulcrum setting by name ("centered") or as a number of metres ("2.88").
double FulcrumSetting(const BoardDefinition& board, const std::string& setting,
                      const std::string& key = "board.fulcrum");

/// Hooke's law fitted through the origin (deflection on load): the stiffness (N/m).
double RegressionStiffness(const StaticTest& test);
/// Effective mass and damping of a free vibration with the given stiffness:
/// omega_d^2 = k/m - (b/2m)^2 and decay rate b/2m = -slope.
LumpedBoard FromVibration(double stiffness_n_per_m, double period_s, double decay_slope_per_s);

class TabulatedBoard {
 public:
  /// Builds the (fulcrum x position) grid from the board's measurements.
  explicit TabulatedBoard(const BoardDefinition& board, bool extrapolate = false);

  /// Dynamic stiffness, effective mass and damping at a contact point.
  LumpedBoard At(double fulcrum_m, double x_m) const;
  /// Static (load-deflection) stiffness.
  double StaticStiffness(double fulcrum_m, double x_m) const;
  double Period(double fulcrum_m, double x_m) const;
  const std::vector<double>& fulcrums() const { return fulcrums_; }
  const std::vector<double>& positions() const { return positions_; }

 private:
  double Interpolate(const Eigen::MatrixXd& table, double fulcrum_m, double x_m) const;
  std::string name_;
  bool extrapolate_;
  std::vector<double> fulcrums_, positions_;
  Eigen::MatrixXd static_k_, dynamic_k_, mass_, damping_, period_;  // [fulcrum][x]
};

enum class MassMatrix { kConsistent, kLumped };

struct BeamOptions {
  /// Each element of the geometry is split into this many finite elements.
  int subdivisions = 4;
  MassMatrix mass_matrix = MassMatrix::kConsistent;
  /// Scale the section masses so the board weighs this much (0: density x
  /// area). 61 kg: a Duraflex Maxiflex Model B board (the thesis's board family).
  double total_mass_kg = 61.0;
  void Check() const;  // key: board.beam.*
};

/// Euler-Bernoulli beam: hinge (pin) at the far end, the fulcrum a simple
/// support, free at the tip. Nodes are placed at the fulcrum and load point.
class BeamBoard {
 public:
  BeamBoard(const BoardDefinition& board, BeamOptions options);

  /// Static stiffness (N/m) for a point load at x_m from the free end.
  double StaticStiffness(double fulcrum_m, double x_m) const;
  /// Natural frequencies (Hz), lowest first.
  std::vector<double> NaturalFrequencies(double fulcrum_m, int count) const;
  /// Static stiffness / (2 pi f1)^2: the mass of the equivalent oscillator at x.
  double EffectiveMass(double fulcrum_m, double x_m) const;
  /// Lumped board at x: static stiffness, effective mass, no damping.
  LumpedBoard At(double fulcrum_m, double x_m) const;

  /// Thesis eq. 2.3.11 through one period of the first mode after an impulse at x:
  /// sum(m_i y_i) / (m_total y_x) against time, and its mean over the period.
  struct Participation {
    std::vector<double> time_s, ratio;
    double mean_ratio = 0;
  };
  Participation ParticipatingMassRatio(double fulcrum_m, double x_m, int samples = 200) const;

  double total_mass_kg() const { return total_mass_kg_; }
  double mass_scale() const { return mass_scale_; }

 private:
  struct Mesh;
  Mesh Build(double fulcrum_m, const std::vector<double>& points) const;
  BoardDefinition board_;
  BeamOptions options_;
  double mass_scale_ = 1.0;
  double total_mass_kg_ = 0;
};

}  // namespace divelab::simulate
