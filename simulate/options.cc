#include "simulate/options.h"

#include <fmt/format.h>

#include "core/data_path.h"
#include "core/error.h"

namespace divelab::simulate {

std::filesystem::path FindConfiguredPath(const std::string& path, const std::filesystem::path& dir,
                                         const std::string& key) {
  const std::filesystem::path p(path);
  if (p.is_absolute()) return p;
  for (const auto& candidate : {dir / p, std::filesystem::path(p), DataPath(path)}) {
    std::error_code ec;
    if (std::filesystem::exists(candidate, ec)) return candidate;
  }
  throw Error(fmt::format("'{}' not found (looked beside the config, in the current folder and "
                          "in the divelab data root)",
                          path),
              {.key = key}, "shipped boards are in configs/boards/, the example in examples/");
}

LumpedBoard ResolveBoard(const BoardSelection& s, const std::filesystem::path& config_dir) {
  if (s.model == BoardModel::kLumped) {
    s.lumped.Check("board");
    return s.lumped;
  }
  BoardDefinition def;
  try {
    def = LoadBoardDefinition(FindConfiguredPath(s.file, config_dir, "board.file").string());
  } catch (Error& e) {
    if (e.context().key.empty()) e.WithKey("board.file");
    throw;
  }
  const double fulcrum = FulcrumSetting(def, s.fulcrum, "board.fulcrum");
  LumpedBoard b;
  if (s.model == BoardModel::kTable) {
    b = TabulatedBoard(def, s.extrapolate).At(fulcrum, s.contact_m);
    if (!s.use_damping) b.damping_n_s_per_m = 0;
  } else {
    b = BeamBoard(def, s.beam).At(fulcrum, s.contact_m);
  }
  b.Check("board");
  return b;
}

void ReproductionCheck::Check() const {
  auto in = [](double v, double hi, const char* key) {
    if (!(v > 0 && v <= hi)) {
      throw ConfigError(fmt::format("must be in (0, {}], got {}", hi, v),
                        {.key = std::string("simulate.check.") + key});
    }
  };
  in(max_takeoff_vy_error, 1.0, "max_takeoff_vy_error");
  in(max_takeoff_time_error_s, 1.0, "max_takeoff_time_error_s");
  in(max_depression_error, 1.0, "max_depression_error");
}

SimulateConfig ReadSimulateConfig(const ConfigSection& root, const std::filesystem::path& dir) {
  SimulateConfig c;
  BoardSelection& s = c.board_selection;
  const ConfigSection board = root.Section("board");
  s.file = board.GetString("file", s.file);
  s.model = board.GetEnum("model", s.model,
                          {{BoardModel::kTable, "table"},
                           {BoardModel::kFiniteElement, "fe"},
                           {BoardModel::kLumped, "lumped"}});
  s.fulcrum = board.GetString("fulcrum", s.fulcrum);
  s.contact_m = board.GetDouble("contact_m", s.contact_m);
  s.extrapolate = board.GetBool("extrapolate", s.extrapolate);
  s.use_damping = board.GetBool("use_damping", s.use_damping);
  s.lumped.stiffness_n_per_m = board.GetDouble("stiffness_n_per_m", s.lumped.stiffness_n_per_m);
  s.lumped.effective_mass_kg = board.GetDouble("effective_mass_kg", s.lumped.effective_mass_kg);
  s.lumped.damping_n_s_per_m = board.GetDouble("damping_n_s_per_m", s.lumped.damping_n_s_per_m);
  const ConfigSection beam = board.Section("beam");
  s.beam.subdivisions = beam.GetInt("subdivisions", s.beam.subdivisions);
  s.beam.mass_matrix =
      beam.GetEnum("mass_matrix", s.beam.mass_matrix,
                   {{MassMatrix::kConsistent, "consistent"}, {MassMatrix::kLumped, "lumped"}});
  s.beam.total_mass_kg = beam.GetDouble("total_mass_kg", s.beam.total_mass_kg);
  s.beam.Check();

  DiverBoardOptions& o = c.simulation;
  const ConfigSection sim = root.Section("simulate");
  o.contact_mass_fraction = sim.GetDouble("contact_mass_fraction", o.contact_mass_fraction);
  o.depart_on_zero_force = sim.GetBool("depart_on_zero_force", o.depart_on_zero_force);
  o.depart_at_board_rest = sim.GetBool("depart_at_board_rest", o.depart_at_board_rest);
  o.flight_after_takeoff_s = sim.GetDouble("flight_after_takeoff_s", o.flight_after_takeoff_s);
  o.output_step_s = sim.GetDouble("output_step_s", o.output_step_s);
  o.relative_tolerance = sim.GetDouble("relative_tolerance", o.relative_tolerance);
  o.absolute_tolerance = sim.GetDouble("absolute_tolerance", o.absolute_tolerance);
  o.max_duration_s = sim.GetDouble("max_duration_s", o.max_duration_s);
  o.outside_data = sim.GetEnum("outside_data", o.outside_data,
                               {{OutsideData::kError, "error"}, {OutsideData::kZero, "zero"}});

  const ConfigSection check = sim.Section("check");
  c.check.max_takeoff_vy_error =
      check.GetDouble("max_takeoff_vy_error", c.check.max_takeoff_vy_error);
  c.check.max_takeoff_time_error_s =
      check.GetDouble("max_takeoff_time_error_s", c.check.max_takeoff_time_error_s);
  c.check.max_depression_error =
      check.GetDouble("max_depression_error", c.check.max_depression_error);
  c.check.Check();

  OptimiseOptions& p = c.optimise;
  const ConfigSection opt = root.Section("optimise");
  p.mode =
      opt.GetEnum("mode", p.mode,
                  {{SimulationStart::kTouchdown, "contact"}, {SimulationStart::kHurdle, "hurdle"}});
  p.shift_range_s = opt.GetDouble("shift_range_s", p.shift_range_s);
  p.step_s = opt.GetDouble("step_s", p.step_s);
  // optimise.exhaustive (a boolean) is read as an alias of the search it
  // meant: true the grid, false the coordinate searches alone.
  if (opt.Has("exhaustive")) {
    const JointSearch alias =
        opt.GetBool("exhaustive", true) ? JointSearch::kGrid : JointSearch::kCoordinate;
    if (opt.Has("search") && opt.GetEnum("search", alias,
                                         {{JointSearch::kGrid, "grid"},
                                          {JointSearch::kCoordinate, "coordinate"},
                                          {JointSearch::kCoarseToFine, "coarse_to_fine"}}) != alias)
      throw ConfigError(
          "optimise.exhaustive (an older name) says another search than "
          "optimise.search",
          {.key = "optimise.exhaustive"}, "remove optimise.exhaustive");
    p.search = alias;
  }
  p.search = opt.GetEnum("search", p.search,
                         {{JointSearch::kGrid, "grid"},
                          {JointSearch::kCoordinate, "coordinate"},
                          {JointSearch::kCoarseToFine, "coarse_to_fine"}});
  p.coarse_starts = opt.GetInt("coarse_starts", p.coarse_starts);
  p.refine = opt.GetBool("refine", p.refine);
  p.max_refinement_gain_m = opt.GetDouble("max_refinement_gain_m", p.max_refinement_gain_m);
  p.threads = opt.GetInt("threads", p.threads);
  p.max_sweeps = opt.GetInt("max_sweeps", p.max_sweeps);
  p.grid_relative_tolerance = opt.GetDouble("grid_relative_tolerance", p.grid_relative_tolerance);
  p.confirm_best = opt.GetInt("confirm_best", p.confirm_best);
  p.body_margin_m = opt.GetDouble("body_margin_m", p.body_margin_m);
  p.Check();

  o.board = ResolveBoard(s, dir);
  o.Check();
  if (s.model != BoardModel::kLumped) {
    const BoardDefinition def =
        LoadBoardDefinition(FindConfiguredPath(s.file, dir, "board.file").string());
    c.free_length_m = FulcrumSetting(def, s.fulcrum, "board.fulcrum");
  }
  return c;
}

}  // namespace divelab::simulate
