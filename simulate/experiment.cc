#include "simulate/experiment.h"

#include <fmt/format.h>

#include "core/csv.h"
#include "core/error.h"

namespace divelab::simulate {

namespace {

const std::vector<std::string> kSweepKeys = {"board.fulcrum",           "board.contact_m",
                                             "board.stiffness_n_per_m", "board.effective_mass_kg",
                                             "athlete.body_mass_kg",    "optimise.shift_range_s"};

}  // namespace

ExperimentSpec ReadExperimentSpec(const ConfigSection& root) {
  const ConfigSection e = root.Section("experiment");
  ExperimentSpec s;
  s.name = e.GetString("name", "experiment");
  s.landmarks = e.GetString("landmarks", "");
  s.kinematics_dir = e.GetString("kinematics", "");
  if (s.landmarks.empty() == s.kinematics_dir.empty()) {
    throw Error(
        "give exactly one of experiment.landmarks (a landmark CSV) or "
        "experiment.kinematics (a `divelab kinematics` output folder)",
        {.key = "experiment.landmarks"});
  }
  const ConfigSection sweep = e.Section("sweep");
  s.sweep_key = sweep.GetEnum("key", s.sweep_key, kSweepKeys);
  s.values = sweep.GetDoubleList("values", {});
  if (s.values.empty()) {
    throw Error("needs at least one value", {.key = "experiment.sweep.values"});
  }
  s.optimise = e.GetBool("optimise", s.optimise);
  return s;
}

ExperimentResult RunExperiment(const ExperimentSpec& spec, const kinematics::KinematicsOptions& ko,
                               const SimulateConfig& base, const std::filesystem::path& dir) {
  ExperimentResult result;
  result.spec = spec;
  Performance perf;
  if (!spec.landmarks.empty()) {
    const auto track = kinematics::ReadLandmarkCsv(
        FindConfiguredPath(spec.landmarks, dir, "experiment.landmarks"));
    perf = PerformanceFromKinematics(kinematics::ComputeKinematics(ko, track));
  } else {
    perf = LoadPerformance(FindConfiguredPath(spec.kinematics_dir, dir, "experiment.kinematics"));
  }
  result.pattern_names = perf.pattern_names;
  for (double value : spec.values) {
    SimulateConfig c = base;
    Performance p = perf;
    BoardSelection& b = c.board_selection;
    if (spec.sweep_key == "board.fulcrum") {
      b.fulcrum = fmt::format("{}", value);
    } else if (spec.sweep_key == "board.contact_m") {
      b.contact_m = value;
    } else if (spec.sweep_key == "athlete.body_mass_kg") {
      if (!(value > 0)) throw Error("body mass must be > 0", {.key = "experiment.sweep.values"});
      const double scale = value / perf.total_mass_kg();
      for (double& m : p.masses_kg) m *= scale;
    } else if (spec.sweep_key == "optimise.shift_range_s") {
      c.optimise.shift_range_s = value;
      c.optimise.Check();
    }
    c.simulation.board = ResolveBoard(b, dir);
    if (spec.sweep_key == "board.stiffness_n_per_m") c.simulation.board.stiffness_n_per_m = value;
    if (spec.sweep_key == "board.effective_mass_kg") c.simulation.board.effective_mass_kg = value;
    try {
      c.simulation.Check();
    } catch (Error& e) {
      e.WithHint(fmt::format("while sweeping {} = {}", spec.sweep_key, value));
      throw;
    }
    ExperimentRow row;
    row.value = value;
    row.board = c.simulation.board;
    DiverBoardSimulator sim(c.simulation, p);
    row.executed = sim.Run(SimulationStart::kTouchdown, std::vector<double>(p.segments() - 1, 0.0));
    if (spec.optimise) {
      const OptimisationResult o = OptimiseTiming(c.optimise, c.simulation, p);
      row.optimised = true;
      row.best = o.refined.state;
      row.best_shifts_s = o.refined.shifts_s;
    }
    result.rows.push_back(row);
  }
  return result;
}

std::string ExperimentResult::Csv() const {
  std::vector<std::string> header = {
      spec.sweep_key,     "board_stiffness_n_per_m", "board_effective_mass_kg",
      "touchdown_s",      "max_depression_s",        "takeoff_s",
      "max_depression_m", "takeoff_cg_y_m",          "takeoff_cg_vy_m_per_s",
      "height_m",         "optimised_height_m"};
  for (const auto& n : pattern_names) header.push_back("optimal_shift_" + n + "_s");
  CsvWriter w(header);
  for (const auto& r : rows) {
    std::vector<double> v = {r.value,
                             r.board.stiffness_n_per_m,
                             r.board.effective_mass_kg,
                             r.executed.touchdown_s,
                             r.executed.max_depression_s,
                             r.executed.takeoff_s,
                             r.executed.max_depression_m,
                             r.executed.cg_y_m,
                             r.executed.cg_vy_m_per_s,
                             r.executed.height_m,
                             r.optimised ? r.best.height_m : std::nan("")};
    for (size_t j = 0; j < pattern_names.size(); ++j) {
      v.push_back(r.optimised ? r.best_shifts_s[j] : std::nan(""));
    }
    w.AddRow(v);
  }
  return w.text();
}

std::string ExperimentResult::Summary() const {
  std::string s = fmt::format("{}: {} over {} values\n", spec.name, spec.sweep_key, rows.size());
  s += fmt::format("{:>14} {:>10} {:>8} {:>9} {:>9} {:>9}{}\n", spec.sweep_key, "k N/m", "m kg",
                   "depr m", "vy m/s", "h m", spec.optimise ? "    best h m" : "");
  for (const auto& r : rows) {
    s += fmt::format("{:>14.4g} {:>10.0f} {:>8.2f} {:>9.3f} {:>9.3f} {:>9.3f}", r.value,
                     r.board.stiffness_n_per_m, r.board.effective_mass_kg,
                     r.executed.max_depression_m, r.executed.cg_vy_m_per_s, r.executed.height_m);
    if (r.optimised) s += fmt::format("    {:>8.3f}", r.best.height_m);
    s += "\n";
  }
  return s;
}

}  // namespace divelab::simulate
