// Experiments: sweep one setting (fulcrum, contact point, stiffness, board
// mass, body mass, shift range) and simulate (and optionally optimise) the
// same performance at every value.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/config.h"
#include "kinematics/kinematics.h"
#include "simulate/options.h"

namespace divelab::simulate {

struct ExperimentSpec {
  std::string name;
  /// The performance: a landmark CSV (the kinematics stage runs on it) or a
  /// `divelab kinematics` output folder.
  std::string landmarks, kinematics_dir;
  /// board.fulcrum, board.contact_m, board.stiffness_n_per_m,
  /// board.effective_mass_kg, athlete.body_mass_kg or optimise.shift_range_s.
  std::string sweep_key = "board.fulcrum";
  std::vector<double> values;
  bool optimise = false;
};

/// Reads the `experiment` section (the other sections are the base config).
ExperimentSpec ReadExperimentSpec(const ConfigSection& root);

struct ExperimentRow {
  double value = 0;
  LumpedBoard board;
  TakeoffState executed;
  bool optimised = false;
  TakeoffState best;
  std::vector<double> best_shifts_s;
};

struct ExperimentResult {
  ExperimentSpec spec;
  std::vector<std::string> pattern_names;
  std::vector<ExperimentRow> rows;
  std::string Csv() const;
  std::string Summary() const;
};

ExperimentResult RunExperiment(const ExperimentSpec& spec,
                               const kinematics::KinematicsOptions& kinematics,
                               const SimulateConfig& base, const std::filesystem::path& config_dir);

}  // namespace divelab::simulate
