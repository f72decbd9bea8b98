// Reading the simulate stage's config sections: board, simulate, optimise.
#pragma once

#include <filesystem>
#include <string>

#include "core/config.h"
#include "simulate/board.h"
#include "simulate/diver_board.h"
#include "simulate/optimise.h"

namespace divelab::simulate {

enum class BoardModel { kTable, kFiniteElement, kLumped };

/// Which board, set how, and where the diver lands on it.
struct BoardSelection {
  std::string file = "configs/boards/duraflex_model_a.yaml";
  BoardModel model = BoardModel::kTable;
  std::string fulcrum = "centered";  // a named setting or metres from the free end
  double contact_m = 0.2;            // contact point, from the free end
  bool extrapolate = false;
  bool use_damping = true;  // the table model's damping (the thesis neglected it)
  BeamOptions beam;
  LumpedBoard lumped;  // model: lumped
};

/// How close the simulated board contact must come to what the video shows
/// for the simulation, and what rests on it (the timing optimisation and the
/// advice drawn from it), to be trusted (config section simulate.check; the
/// thesis's Fig. 2-22 comparison).
struct ReproductionCheck {
  /// The take-off's vertical velocity, relative to the flight parabola's.
  double max_takeoff_vy_error = 0.10;
  /// The take-off time against the video's (s).
  double max_takeoff_time_error_s = 0.05;
  /// The board's maximum depression, relative to the tracked tip's (when tracked).
  double max_depression_error = 0.25;
  void Check() const;  // keys: simulate.check.*
};

struct SimulateConfig {
  BoardSelection board_selection;
  DiverBoardOptions simulation;  // .board resolved from the selection
  OptimiseOptions optimise;
  ReproductionCheck check;
  /// The board's free end to its fulcrum (m; 0 for board.model lumped).
  double free_length_m = 0;
};

/// Reads the sections board, simulate and optimise, loads the board file
/// (relative paths: from the config file's folder, then the divelab data root)
/// and resolves the lumped board at the contact point.
SimulateConfig ReadSimulateConfig(const ConfigSection& root,
                                  const std::filesystem::path& config_dir);

/// A file or folder named in a config: an absolute path, or relative to the
/// config file's folder, the current folder or the divelab data root, in that
/// order. Throws divelab::Error naming `key` when none exists.
std::filesystem::path FindConfiguredPath(const std::string& path,
                                         const std::filesystem::path& config_dir,
                                         const std::string& key);

/// The lumped board of a selection (for sweeps that change one setting).
LumpedBoard ResolveBoard(const BoardSelection& selection, const std::filesystem::path& config_dir);

}  // namespace divelab::simulate
