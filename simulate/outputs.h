// Files and printed tables of the simulate stage.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "simulate/experiment.h"
#include "simulate/optimise.h"
#include "simulate/options.h"

namespace divelab::simulate {

/// Stiffness, effective mass and period at contact points (text or JSON).
std::string BoardReport(const BoardSelection& selection, const std::vector<double>& points_m,
                        const std::filesystem::path& config_dir, bool json);

/// simulation.csv (every segment's, the board's and the CG's y, vy, ay, the
/// contact force, energy), takeoff.json and run.yaml.
void WriteSimulationOutputs(const std::filesystem::path& dir, const Performance& perf,
                            const DiverBoardOptions& options, const TakeoffState& state,
                            const Trajectory& trajectory, const std::string& effective_yaml);

/// The thesis's Tables 2-3 / 2-4 and the joint optimum, as text.
std::string OptimisationTable(const OptimisationResult& result, const Performance& perf);

/// optimisation.json, shifts.csv (the table) and run.yaml.
void WriteOptimisationOutputs(const std::filesystem::path& dir, const OptimisationResult& result,
                              const Performance& perf, const std::string& effective_yaml);

/// Reads takeoff.json back (a resumed analysis); errors name the file and field.
TakeoffState ReadTakeoffJson(const std::filesystem::path& path);

/// Reads optimisation.json back: the executed, Jacobi, Gauss-Seidel, grid and
/// refined rows (their shifts and take-off states), with the pattern names.
OptimisationResult ReadOptimisationJson(const std::filesystem::path& path,
                                        std::vector<std::string>* pattern_names);

/// experiment.csv, summary.txt and run.yaml.
void WriteExperimentOutputs(const std::filesystem::path& dir, const ExperimentResult& result,
                            const std::string& effective_yaml);

}  // namespace divelab::simulate
