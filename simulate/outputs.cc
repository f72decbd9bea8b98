#include "simulate/outputs.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/input_file.h"
#include "core/run_yaml.h"

namespace divelab::simulate {
namespace {

using Json = nlohmann::ordered_json;

Json StateJson(const TakeoffState& s) {
  return Json{{"touchdown_s", s.touchdown_s},
              {"max_depression_s", s.max_depression_s},
              {"max_depression_m", s.max_depression_m},
              {"takeoff_s", s.takeoff_s},
              {"takeoff_cg_y_m", s.cg_y_m},
              {"takeoff_cg_vy_m_per_s", s.cg_vy_m_per_s},
              {"height_m", s.height_m}};
}

Json RowJson(const ShiftRow& r, const Performance& p) {
  Json shifts = Json::object();
  for (size_t j = 0; j < r.shifts_s.size(); ++j) shifts[p.pattern_names[j]] = r.shifts_s[j];
  return Json{{"name", r.name},       {"shifts_s", shifts},     {"takeoff", StateJson(r.state)},
              {"y_ratio", r.y_ratio}, {"vy_ratio", r.vy_ratio}, {"height_ratio", r.height_ratio}};
}

}  // namespace

std::string BoardReport(const BoardSelection& selection, const std::vector<double>& points,
                        const std::filesystem::path& config_dir, bool json) {
  Json rows = Json::array();
  std::string text;
  for (double x : points) {
    if (!std::isfinite(x) || x < 0)
      throw ConfigError(fmt::format("contact point {} is not a distance from the free end", x),
                        {.key = "--at"}, "give metres from the free end, e.g. --at 0.2 0.4");
    BoardSelection s = selection;
    s.contact_m = x;
    const LumpedBoard b = ResolveBoard(s, config_dir);
    rows.push_back({{"contact_m", x},
                    {"stiffness_n_per_m", b.stiffness_n_per_m},
                    {"effective_mass_kg", b.effective_mass_kg},
                    {"damping_n_s_per_m", b.damping_n_s_per_m},
                    {"period_s", b.PeriodS()}});
    text += fmt::format("{:>9.3f} {:>12.0f} {:>10.2f} {:>10.2f} {:>9.3f}\n", x, b.stiffness_n_per_m,
                        b.effective_mass_kg, b.damping_n_s_per_m, b.PeriodS());
  }
  const char* model = selection.model == BoardModel::kTable           ? "table"
                      : selection.model == BoardModel::kFiniteElement ? "fe"
                                                                      : "lumped";
  if (json) {
    return Json{{"board", selection.file},
                {"model", model},
                {"fulcrum", selection.fulcrum},
                {"points", rows}}
               .dump(2) +
           "\n";
  }
  return fmt::format("board {} ({} model), fulcrum {}\n{:>9} {:>12} {:>10} {:>10} {:>9}\n",
                     selection.file, model, selection.fulcrum, "x m", "k N/m", "m kg", "b N s/m",
                     "period s") +
         text;
}

void WriteSimulationOutputs(const std::filesystem::path& dir, const Performance& perf,
                            const DiverBoardOptions& options, const TakeoffState& state,
                            const Trajectory& tr, const std::string& yaml) {
  std::vector<std::string> header = {"time_s", "phase"};
  for (const auto& s : perf.segment_names) {
    header.push_back(s + "_y_m");
    header.push_back(s + "_vy_m_per_s");
    header.push_back(s + "_ay_m_per_s2");
  }
  for (const char* c : {"board_y_m", "board_vy_m_per_s", "board_ay_m_per_s2", "cg_y_m",
                        "cg_vy_m_per_s", "cg_ay_m_per_s2", "contact_force_n", "energy_j"}) {
    header.push_back(c);
  }
  CsvWriter w(header);
  for (size_t k = 0; k < tr.time_s.size(); ++k) {
    std::vector<std::string> c = {FormatNumber(tr.time_s[k]), tr.phase[k]};
    for (size_t i = 0; i < perf.segments(); ++i) {
      c.push_back(FormatNumber(tr.y_m[i][k]));
      c.push_back(FormatNumber(tr.vy_m_per_s[i][k]));
      c.push_back(FormatNumber(tr.ay_m_per_s2[i][k]));
    }
    for (double v :
         {tr.board_y_m[k], tr.board_vy_m_per_s[k], tr.board_ay_m_per_s2[k], tr.cg_y_m[k],
          tr.cg_vy_m_per_s[k], tr.cg_ay_m_per_s2[k], tr.contact_force_n[k], tr.energy_j[k]}) {
      c.push_back(FormatNumber(v));
    }
    w.AddCells(c);
  }
  Json j = StateJson(state);
  j["observed_takeoff_s"] = perf.takeoff_s;
  j["board"] = {{"stiffness_n_per_m", options.board.stiffness_n_per_m},
                {"effective_mass_kg", options.board.effective_mass_kg},
                {"damping_n_s_per_m", options.board.damping_n_s_per_m}};
  j["solver_steps"] = state.steps;
  EnsureDirectory(dir);
  WriteFileAtomically(dir / "simulation.csv", w.text());
  WriteFileAtomically(dir / "takeoff.json", j.dump(2) + "\n");
  WriteRunYaml(dir, yaml);
}

std::string OptimisationTable(const OptimisationResult& r, const Performance& p) {
  std::string s = fmt::format(
      "timing optimisation ({} mode, shifts within +-{} steps of {:.4f} s; positive = later)\n",
      r.mode, r.steps_each_way, r.step_s);
  s += fmt::format("{:<40} {:>28} {:>8} {:>8} {:>8} {:>8}\n", "movement pattern", "shift s", "y_cg",
                   "vy_cg", "height", "h m");
  auto line = [&](const ShiftRow& row, int only) {
    std::string shifts;
    if (only >= 0) {
      shifts = fmt::format("{:+.3f}", row.shifts_s[only]);
    } else {
      for (size_t j = 0; j < row.shifts_s.size(); ++j) {
        shifts += fmt::format("{}{:+.3f}", j ? " " : "", row.shifts_s[j]);
      }
    }
    return fmt::format("{:<40} {:>28} {:>8.3f} {:>8.3f} {:>8.3f} {:>8.3f}\n", row.name, shifts,
                       row.y_ratio, row.vy_ratio, row.height_ratio, row.state.height_m);
  };
  for (size_t j = 0; j < r.jacobi.size(); ++j) {
    s += line(r.jacobi[j], j < p.pattern_names.size() ? static_cast<int>(j) : 0);
  }
  s += line(r.executed, -1);
  s += line(r.jacobi_combined, -1);
  s += line(r.gauss_seidel, -1);
  if (r.grid_simulations > 0) {
    s += line(r.grid, -1);
    s += fmt::format(
        "  ({}: {} grid points in {:.1f} s on {} threads; Jacobi {} the joint "
        "optimum, Gauss-Seidel {})\n",
        r.search == "grid" ? "the exhaustive grid" : "coarse to fine", r.grid_simulations,
        r.grid_seconds, r.threads, r.jacobi_missed_joint_optimum ? "missed" : "found",
        r.gauss_seidel_missed_joint_optimum ? "missed" : "found");
  }
  s += line(r.refined, -1);
  if (!r.narrowed.empty()) s += "  (" + r.narrowed + ")\n";
  if (!r.refinement_rejected.empty()) s += "  (" + r.refinement_rejected + ")\n";
  if (r.infeasible > 0)
    s += fmt::format(
        "  ({} shift combinations left out: they move a segment beyond the range the "
        "recording showed, optimise.body_margin_m)\n",
        r.infeasible);
  s += fmt::format("  shifts in pattern order: {}\n", fmt::join(p.pattern_names, ", "));
  return s;
}

void WriteOptimisationOutputs(const std::filesystem::path& dir, const OptimisationResult& r,
                              const Performance& p, const std::string& yaml) {
  Json jacobi = Json::array();
  for (const auto& row : r.jacobi) jacobi.push_back(RowJson(row, p));
  Json j{
      // The order of every row's shifts: a reader's JSON object may not
      // keep the order the keys were written in.
      {"patterns", p.pattern_names},
      {"mode", r.mode},
      {"start_s", r.start_s},
      {"step_s", r.step_s},
      {"steps_each_way", r.steps_each_way},
      {"executed", RowJson(r.executed, p)},
      {"jacobi", jacobi},
      {"jacobi_combined", RowJson(r.jacobi_combined, p)},
      {"gauss_seidel", RowJson(r.gauss_seidel, p)},
      {"gauss_seidel_sweeps", r.gauss_seidel_sweeps},
      {"search", r.search},
      {"grid", r.grid_simulations > 0 ? RowJson(r.grid, p) : Json()},
      {"infeasible_shift_combinations", r.infeasible},
      {"grid_simulations", r.grid_simulations},
      {"grid_seconds", r.grid_seconds},
      {"threads", r.threads},
      {"refined", RowJson(r.refined, p)},
      {"refinement_rejected", r.refinement_rejected.empty() ? Json() : Json(r.refinement_rejected)},
      {"height_gain_sd_m", std::isfinite(r.gain_sd_m) ? Json(r.gain_sd_m) : Json()},
      {"height_gain_sd_groups", r.gain_sd_groups},
      {"jacobi_missed_joint_optimum", r.jacobi_missed_joint_optimum},
      {"gauss_seidel_missed_joint_optimum", r.gauss_seidel_missed_joint_optimum},
      {"simulations", r.simulations}};
  std::vector<std::string> header = {"row"};
  for (const auto& n : p.pattern_names) header.push_back("shift_" + n + "_s");
  for (const char* c : {"takeoff_cg_y_m", "takeoff_cg_vy_m_per_s", "height_m", "y_ratio",
                        "vy_ratio", "height_ratio"}) {
    header.push_back(c);
  }
  CsvWriter w(header);
  auto add = [&](const ShiftRow& row) {
    std::vector<std::string> c = {"\"" + row.name + "\""};
    for (double v : row.shifts_s) c.push_back(FormatNumber(v));
    for (double v : {row.state.cg_y_m, row.state.cg_vy_m_per_s, row.state.height_m, row.y_ratio,
                     row.vy_ratio, row.height_ratio}) {
      c.push_back(FormatNumber(v));
    }
    w.AddCells(c);
  };
  for (const auto& row : r.jacobi) add(row);
  for (const ShiftRow* row : {&r.executed, &r.jacobi_combined, &r.gauss_seidel}) add(*row);
  if (r.grid_simulations > 0) add(r.grid);
  add(r.refined);
  EnsureDirectory(dir);
  WriteFileAtomically(dir / "optimisation.json", j.dump(2) + "\n");
  WriteFileAtomically(dir / "shifts.csv", w.text());
  WriteRunYaml(dir, yaml);
}

namespace {

Json ReadJsonFile(const std::filesystem::path& path) {
  return LoadJson(path, "stage output file", "re-run the stage that writes it");
}

TakeoffState StateFromJson(const Json& j) {
  TakeoffState s;
  s.touchdown_s = j.at("touchdown_s").get<double>();
  s.max_depression_s = j.at("max_depression_s").get<double>();
  s.max_depression_m = j.at("max_depression_m").get<double>();
  s.takeoff_s = j.at("takeoff_s").get<double>();
  s.cg_y_m = j.at("takeoff_cg_y_m").get<double>();
  s.cg_vy_m_per_s = j.at("takeoff_cg_vy_m_per_s").get<double>();
  s.height_m = j.at("height_m").get<double>();
  return s;
}

// A row's shifts in the order of `patterns` (the file's "patterns"): the
// JSON object of a row is read back with its keys sorted.
ShiftRow RowFromJson(const Json& j, const std::vector<std::string>& patterns) {
  ShiftRow r;
  r.name = j.at("name").get<std::string>();
  const Json& shifts = j.at("shifts_s");
  for (const auto& name : patterns) r.shifts_s.push_back(shifts.at(name).get<double>());
  r.state = StateFromJson(j.at("takeoff"));
  r.y_ratio = j.at("y_ratio").get<double>();
  r.vy_ratio = j.at("vy_ratio").get<double>();
  r.height_ratio = j.at("height_ratio").get<double>();
  return r;
}

}  // namespace

TakeoffState ReadTakeoffJson(const std::filesystem::path& path) {
  const Json j = ReadJsonFile(path);
  try {
    return StateFromJson(j);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("lacks a field: ") + e.what(), {.file = path.string()});
  }
}

OptimisationResult ReadOptimisationJson(const std::filesystem::path& path,
                                        std::vector<std::string>* pattern_names) {
  const Json j = ReadJsonFile(path);
  OptimisationResult r;
  try {
    r.mode = j.at("mode").get<std::string>();
    r.start_s = j.at("start_s").get<double>();
    r.step_s = j.at("step_s").get<double>();
    r.steps_each_way = j.at("steps_each_way").get<int>();
    const auto patterns = j.at("patterns").get<std::vector<std::string>>();
    if (pattern_names != nullptr) *pattern_names = patterns;
    r.executed = RowFromJson(j.at("executed"), patterns);
    for (const auto& row : j.at("jacobi")) r.jacobi.push_back(RowFromJson(row, patterns));
    r.jacobi_combined = RowFromJson(j.at("jacobi_combined"), patterns);
    r.gauss_seidel = RowFromJson(j.at("gauss_seidel"), patterns);
    r.gauss_seidel_sweeps = j.at("gauss_seidel_sweeps").get<int>();
    r.search = j.value("search", std::string("grid"));  // written before there was a choice
    r.grid_simulations = j.at("grid_simulations").get<long>();
    if (r.grid_simulations > 0) r.grid = RowFromJson(j.at("grid"), patterns);
    r.grid_seconds = j.at("grid_seconds").get<double>();
    r.threads = j.at("threads").get<int>();
    r.refined = RowFromJson(j.at("refined"), patterns);
    r.jacobi_missed_joint_optimum = j.at("jacobi_missed_joint_optimum").get<bool>();
    r.gauss_seidel_missed_joint_optimum = j.at("gauss_seidel_missed_joint_optimum").get<bool>();
    r.simulations = j.at("simulations").get<long>();
    if (j.contains("height_gain_sd_m") && j["height_gain_sd_m"].is_number())
      r.gain_sd_m = j["height_gain_sd_m"].get<double>();
    r.gain_sd_groups = j.value("height_gain_sd_groups", 0);
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("lacks a field: ") + e.what(), {.file = path.string()});
  }
  return r;
}

void WriteExperimentOutputs(const std::filesystem::path& dir, const ExperimentResult& r,
                            const std::string& yaml) {
  EnsureDirectory(dir);
  WriteFileAtomically(dir / "experiment.csv", r.Csv());
  WriteFileAtomically(dir / "summary.txt", r.Summary());
  WriteRunYaml(dir, yaml);
}

}  // namespace divelab::simulate
