#include "simulate/performance.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"
#include "core/input_file.h"
#include "kinematics/flight.h"

namespace divelab::simulate {
namespace {

// What a segment of a diver on a springboard can do: within 10 m of the board
// and slower than 20 m/s (a 10 m platform entry is 14 m/s).
constexpr double kMaxHeightFromBoardM = 10;
constexpr double kMaxSegmentSpeedMPerS = 20;
// A segment's acceleration relative to its neighbour: a fast arm swing or
// knee extension reaches tens of m/s^2, a landmark's jitter through a weak
// smoothing a few hundred; 100 g is no human movement.
constexpr double kMaxPatternMPerS2 = 1000;
// The board contact: a hurdle's lasts 0.3..0.6 s, a standing press's up to
// about 2 s; under 0.1 s the board has no time to bend and recoil.
constexpr double kMinContactS = 0.1, kMaxContactS = 3.0;

// Each of the five segments' share of the body mass, wide around the
// anthropometric tables (Dempster, de Leva: arms 10 %, head and trunk 50 %,
// thighs 28 %, shanks 9 %, feet 3 %): a share outside these is a typing
// error, not a body.
struct MassShare {
  BodySegment segment;
  double min, max;
};
constexpr std::array<MassShare, kBodySegmentCount> kMassShares = {{
    {BodySegment::kArms, 0.04, 0.2},
    {BodySegment::kHeadAndTorso, 0.35, 0.75},
    {BodySegment::kUpperLegs, 0.12, 0.45},
    {BodySegment::kLowerLegs, 0.04, 0.18},
    {BodySegment::kFeet, 0.01, 0.06},
}};

}  // namespace

double Performance::total_mass_kg() const {
  double m = 0;
  for (double v : masses_kg) m += v;
  return m;
}

void Performance::StateAt(double t, double* positions, double* velocities) const {
  // One bracket for all series (they share the time grid).
  size_t k = 0;
  if (t <= time_s.front()) {
    k = 0;
  } else if (t >= time_s.back()) {
    k = time_s.size() - 2;
  } else {
    k = static_cast<size_t>(std::upper_bound(time_s.begin(), time_s.end(), t) - time_s.begin()) - 1;
  }
  const double u = std::clamp((t - time_s[k]) / (time_s[k + 1] - time_s[k]), 0.0, 1.0);
  for (size_t i = 0; i < y_m.size(); ++i) {
    positions[i] = y_m[i][k] + u * (y_m[i][k + 1] - y_m[i][k]);
    velocities[i] = vy_m_per_s[i][k] + u * (vy_m_per_s[i][k + 1] - vy_m_per_s[i][k]);
  }
}

void Performance::Check() const {
  const size_t n = segments();
  if (n < 2) throw Error("a performance needs at least two segments", {.file = source});
  if (patterns.size() != n - 1 || y_m.size() != n || vy_m_per_s.size() != n) {
    throw Error("a performance needs one movement pattern fewer than segments", {.file = source});
  }
  for (size_t i = 0; i < n; ++i) {
    if (!(masses_kg[i] > 0)) {
      throw Error(fmt::format("segment {} has mass {} kg; masses must be > 0", segment_names.at(i),
                              masses_kg[i]),
                  {.file = source, .key = "masses"});
    }
  }
  if (time_s.size() < 4) throw Error("too few samples", {.file = source});
  for (const auto* series : {&y_m, &vy_m_per_s, &patterns}) {
    for (const auto& s : *series) {
      if (s.size() != time_s.size()) throw Error("series of unequal length", {.file = source});
      for (double v : s) {
        if (!std::isfinite(v)) throw Error("a series holds a non-finite value", {.file = source});
      }
    }
  }
  for (const auto* s :
       {&feet_over_toes_m, &feet_over_toes_vy_m_per_s, &feet_over_toes_ay_m_per_s2}) {
    if (!s->empty() && s->size() != time_s.size()) {
      throw Error("feet-over-toes series of the wrong length", {.file = source});
    }
  }
  if (!(touchdown_s >= time_s.front() && touchdown_s <= time_s.back())) {
    throw Error(fmt::format("touchdown at {} s is outside the recording", touchdown_s),
                {.file = source});
  }
  // A diver, not any mass: the simulation's answers mean nothing outside these.
  double mass = 0;
  for (double m : masses_kg) mass += m;
  if (!(mass >= 15 && mass <= 200)) {
    throw Error(fmt::format("the segments weigh {} kg together; a diver weighs 15..200 kg", mass),
                {.file = source, .key = "masses"}, "check the masses (kg, not g or lb)");
  }
  // The five segments of the thesis's diver (a performance made in code may
  // name others, and then only the total is checked).
  for (size_t i = 0; i < n && n == kBodySegmentCount; ++i) {
    const MassShare& share = kMassShares[i];
    if (segment_names[i] != BodySegmentName(share.segment)) break;
    const double fraction = masses_kg[i] / mass;
    if (!(fraction >= share.min && fraction <= share.max)) {
      throw Error(fmt::format("{} weigh {:.3g} kg, {:.3g} % of the body's {:.1f} kg; in a human "
                              "body they are {:.0f}..{:.0f} %",
                              segment_names[i], masses_kg[i], 100 * fraction, mass, 100 * share.min,
                              100 * share.max),
                  {.file = source, .key = "masses"},
                  "check the segment masses (kg, in the order arms, head_and_torso, upper_legs, "
                  "lower_legs, feet)");
    }
  }
  for (size_t j = 0; j < patterns.size(); ++j) {
    for (size_t k = 0; k < patterns[j].size(); ++k) {
      if (std::abs(patterns[j][k]) > kMaxPatternMPerS2) {
        throw Error(fmt::format("movement pattern '{}' is {:.4g} m/s^2 at {:.3f} s; no body part "
                                "accelerates beyond {:.0f} m/s^2 relative to its neighbour",
                                pattern_names.at(j), patterns[j][k], time_s[k], kMaxPatternMPerS2),
                    {.file = source, .key = pattern_names.at(j)},
                    "give relative accelerations in m/s^2; smooth the landmarks more");
      }
    }
  }
  const double contact_s = takeoff_s - touchdown_s;
  if (!(contact_s >= kMinContactS - 1e-9 && contact_s <= kMaxContactS)) {
    throw Error(fmt::format("the board contact lasts {:.3f} s (touchdown {:.3f} s, take-off {:.3f} "
                            "s); a diver's lasts {}..{} s",
                            contact_s, touchdown_s, takeoff_s, kMinContactS, kMaxContactS),
                {.file = source, .key = "phase"},
                "mark every row of the board contact as contact, from touchdown to take-off");
  }
  for (size_t i = 0; i < n; ++i) {
    const auto at = [&](const std::vector<double>& s) { return s.empty() ? 0.0 : s.front(); };
    if (std::abs(at(y_m[i])) > kMaxHeightFromBoardM) {
      throw Error(fmt::format("{} starts {} m from the board; a segment of a diver on a "
                              "springboard is within 10 m",
                              segment_names.at(i), at(y_m[i])),
                  {.file = source, .key = "touchdown_y_m"}, "give heights in metres");
    }
    if (std::abs(at(vy_m_per_s[i])) > kMaxSegmentSpeedMPerS) {
      throw Error(fmt::format("{} moves at {} m/s; a diver moves slower than 20 m/s",
                              segment_names.at(i), at(vy_m_per_s[i])),
                  {.file = source, .key = "touchdown_vy_m_per_s"}, "give velocities in m/s");
    }
  }
}

Performance PerformanceFromKinematics(const kinematics::Kinematics& k) {
  const size_t n = k.time_s.size();
  const auto& feet = k.segments[kBodySegmentCount - 1];
  // The stretch around the contact where every series the simulator uses is known.
  auto known = [&](size_t i) {
    bool ok = std::isfinite(k.toe_y.y_m[i]) && std::isfinite(k.toe_y.vy_m_per_s[i]) &&
              std::isfinite(k.toe_y.ay_m_per_s2[i]);
    for (int b = 0; b < kBodySegmentCount; ++b) {
      ok = ok && std::isfinite(k.segments[b].y_m[i]) &&
           std::isfinite(k.segments[b].vy_m_per_s[i]) &&
           std::isfinite(k.segments[b].ay_m_per_s2[i]);
    }
    for (const auto& pattern : k.movement_patterns) ok = ok && std::isfinite(pattern[i]);
    return ok;
  };
  const int start = std::max(0, k.phases.contact_start().index);
  const int end = std::max(start, k.phases.takeoff.index);
  for (int i = start; i <= end && i < static_cast<int>(n); ++i) {
    if (!known(static_cast<size_t>(i))) {
      throw Error(fmt::format("the body is not known at {:.3f} s (frame {}), during the board "
                              "contact: the simulation needs the whole contact",
                              k.time_s[static_cast<size_t>(i)], k.frame[static_cast<size_t>(i)]),
                  {.file = k.source, .frame = k.frame[static_cast<size_t>(i)]},
                  "the pose was lost on the board; check the digitising of those frames");
    }
  }
  // Beyond the contact, the stretch also stops at a frame no diver's body
  // could be in (the limits Performance::Check applies): a markerless reading
  // of the first frames of a video can be wild (a fresh detection of a
  // small, moving body), and those hurdle frames are better left out than
  // failing the simulation of a good contact.
  // (So does a frame whose patterns no body makes: markers going under
  // the water at the entry.)
  auto possible = [&](size_t i) {
    for (int s = 0; s < kBodySegmentCount; ++s)
      if (std::abs(k.segments[s].y_m[i]) > kMaxHeightFromBoardM ||
          std::abs(k.segments[s].vy_m_per_s[i]) > kMaxSegmentSpeedMPerS)
        return false;
    for (const auto& pattern : k.movement_patterns)
      if (std::abs(pattern[i]) > kMaxPatternMPerS2) return false;
    return true;
  };
  size_t a = static_cast<size_t>(start), b = static_cast<size_t>(end);
  while (a > 0 && known(a - 1) && possible(a - 1)) --a;
  while (b + 1 < n && known(b + 1) && possible(b + 1)) ++b;
  Performance p;
  p.source = k.source;
  auto slice = [&](const std::vector<double>& v) {
    return std::vector<double>(v.begin() + static_cast<long>(a),
                               v.begin() + static_cast<long>(b) + 1);
  };
  for (int s = 0; s < kBodySegmentCount; ++s) {
    p.segment_names.emplace_back(BodySegmentName(static_cast<BodySegment>(s)));
    p.masses_kg.push_back(k.masses_used_kg[s]);
    p.y_m.push_back(slice(k.segments[s].y_m));
    p.vy_m_per_s.push_back(slice(k.segments[s].vy_m_per_s));
  }
  for (int j = 0; j < kinematics::kMovementPatternCount; ++j) {
    p.pattern_names.emplace_back(
        kinematics::MovementPatternName(static_cast<kinematics::MovementPattern>(j)));
    p.patterns.push_back(slice(k.movement_patterns[j]));
  }
  p.time_s = slice(k.time_s);
  p.standing = k.phases.approach == kinematics::Approach::kStanding;
  p.hurdle_start_s = std::max(k.phases.hurdle_start.time_s, p.time_s.front());
  p.touchdown_s = k.phases.contact_start().time_s;
  p.takeoff_s = k.phases.takeoff.time_s;
  for (size_t i = a; i <= b; ++i) {
    p.feet_over_toes_m.push_back(feet.y_m[i] - k.toe_y.y_m[i]);
    p.feet_over_toes_vy_m_per_s.push_back(feet.vy_m_per_s[i] - k.toe_y.vy_m_per_s[i]);
    p.feet_over_toes_ay_m_per_s2.push_back(feet.ay_m_per_s2[i] - k.toe_y.ay_m_per_s2[i]);
  }
  if (p.standing && !k.board_tip_y_m.empty()) {
    p.board_y_at_start_m = kinematics::InterpolateAt(k.time_s, k.board_tip_y_m, p.touchdown_s);
  }
  p.feet_height_m = kinematics::InterpolateAt(p.time_s, p.feet_over_toes_m, p.touchdown_s);
  p.Check();
  return p;
}

Performance LoadPerformance(const std::filesystem::path& dir) {
  const auto kin = ReadCsv(dir / "kinematics.csv");
  auto read_json = [&](const char* name) {
    return LoadJson(dir / name, "kinematics output file",
                    "give the output folder of `divelab kinematics`");
  };
  const auto events = read_json("events.json");
  const auto params = read_json("parameters.json");
  Performance p;
  p.source = dir.string();
  std::vector<std::pair<std::string, std::vector<double>>> read;  // for the error's key
  auto column = [&](const std::string& name) {
    const auto c = kin.Column(name);
    if (!c) {
      throw Error(fmt::format("missing column '{}'", name),
                  {.file = (dir / "kinematics.csv").string(), .line = kin.header_line});
    }
    // Empty cells (frames without a pose, at a markerless clip's ends) are
    // NaN here; the rows the simulation needs must have none (below).
    std::vector<double> v;
    for (size_t r = 0; r < kin.rows.size(); ++r) {
      const auto x = ParseCsvNumber(kin, r, *c);
      v.push_back(x ? *x : std::numeric_limits<double>::quiet_NaN());
    }
    read.emplace_back(name, v);
    return v;
  };
  p.time_s = column("time_s");
  try {
    for (int b = 0; b < kBodySegmentCount; ++b) {
      const std::string s(BodySegmentName(static_cast<BodySegment>(b)));
      p.segment_names.push_back(s);
      p.masses_kg.push_back(params.at("segment_masses").at(s).at("used_kg").get<double>());
      p.y_m.push_back(column(s + "_y_m"));
      p.vy_m_per_s.push_back(column(s + "_vy_m_per_s"));
    }
    for (int j = 0; j < kinematics::kMovementPatternCount; ++j) {
      const std::string name(
          kinematics::MovementPatternName(static_cast<kinematics::MovementPattern>(j)));
      p.pattern_names.push_back(name);
      p.patterns.push_back(column(name + "_rel_ay_m_per_s2"));
    }
    p.hurdle_start_s = events.at("hurdle_start").at("time_s").get<double>();
    p.standing =
        events.contains("approach") && events.at("approach").get<std::string>() == "standing";
    p.touchdown_s = events.at(p.standing ? "press_start" : "touchdown").at("time_s").get<double>();
    p.takeoff_s = events.at("takeoff").at("time_s").get<double>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("events.json / parameters.json lack a field: ") + e.what(),
                {.file = dir.string()}, "re-run `divelab kinematics` to regenerate the folder");
  }
  const auto toe = column("toe_y_m"), toe_v = column("toe_vy_m_per_s"),
             toe_a = column("toe_ay_m_per_s2"), feet_a = column("feet_ay_m_per_s2");
  for (size_t i = 0; i < p.time_s.size(); ++i) {
    p.feet_over_toes_m.push_back(p.y_m.back()[i] - toe[i]);
    p.feet_over_toes_vy_m_per_s.push_back(p.vy_m_per_s.back()[i] - toe_v[i]);
    p.feet_over_toes_ay_m_per_s2.push_back(feet_a[i] - toe_a[i]);
  }
  // The rows every column fills around the board contact: a markerless
  // clip's first and last frames may have no pose (empty cells), which the
  // simulation does not need; a gap inside the hurdle or the contact it does.
  auto complete = [&](size_t r) {
    if (!std::isfinite(p.time_s[r]) || !std::isfinite(p.feet_over_toes_ay_m_per_s2[r]) ||
        !std::isfinite(p.feet_over_toes_vy_m_per_s[r]) || !std::isfinite(p.feet_over_toes_m[r]))
      return false;
    for (size_t b = 0; b < p.y_m.size(); ++b)
      if (!std::isfinite(p.y_m[b][r]) || !std::isfinite(p.vy_m_per_s[b][r])) return false;
    for (const auto& pattern : p.patterns)
      if (!std::isfinite(pattern[r])) return false;
    return true;
  };
  size_t from = 0, to = p.time_s.size();
  while (from < to && !(std::isfinite(p.time_s[from]) && p.time_s[from] >= p.hurdle_start_s))
    ++from;
  while (to > from && !(std::isfinite(p.time_s[to - 1]) && p.time_s[to - 1] <= p.takeoff_s)) --to;
  for (size_t r = from; r < to; ++r) {
    if (complete(r)) continue;
    std::string name;
    for (const auto& [column_name, values] : read) {
      if (!std::isfinite(values[r])) {
        name = column_name;
        break;
      }
    }
    throw Error(fmt::format("empty cell at {:.3f} s, between the hurdle's start and the take-off, "
                            "which the simulation needs",
                            p.time_s[r]),
                {.file = kin.source, .line = kin.line_numbers[r], .key = name},
                "re-run `divelab kinematics`: its outputs fill every frame the body was fitted in");
  }
  // Widened to the complete rows on either side (the patterns beyond the
  // contact serve shifted timings).
  while (from > 0 && complete(from - 1)) --from;
  while (to < p.time_s.size() && complete(to)) ++to;
  auto keep = [&](std::vector<double>& v) {
    v = std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(from),
                            v.begin() + static_cast<std::ptrdiff_t>(to));
  };
  keep(p.time_s);
  for (auto& v : p.y_m) keep(v);
  for (auto& v : p.vy_m_per_s) keep(v);
  for (auto& v : p.patterns) keep(v);
  keep(p.feet_over_toes_m);
  keep(p.feet_over_toes_vy_m_per_s);
  keep(p.feet_over_toes_ay_m_per_s2);
  p.feet_height_m = kinematics::InterpolateAt(p.time_s, p.feet_over_toes_m, p.touchdown_s);
  p.Check();
  return p;
}

void PatternFileState::Check(size_t n) const {
  if (touchdown_y_m.size() != n || touchdown_vy_m_per_s.size() != n) {
    throw Error(fmt::format("a movement-pattern file needs the touchdown state of all {} segments "
                            "(arms, head_and_torso, upper_legs, lower_legs, feet)",
                            n),
                {.key = "performance.touchdown_y_m"},
                "set performance.touchdown_y_m and performance.touchdown_vy_m_per_s, or give a "
                "`divelab kinematics` output folder instead");
  }
  if (!masses_kg.empty() && masses_kg.size() != n) {
    throw Error(fmt::format("needs {} masses", n), {.key = "performance.masses_kg"});
  }
  CheckRanges();
}

void PatternFileState::CheckRanges() const {
  for (double m : masses_kg) RequireRange(m, 0.1, 150, "performance.masses_kg", "kg");
  for (double y : touchdown_y_m) RequireRange(y, -1, 3, "performance.touchdown_y_m", "m");
  for (double v : touchdown_vy_m_per_s) {
    // Touchdown: the diver lands on the board, so every segment moves down or barely up.
    RequireRange(v, -10, 0.5, "performance.touchdown_vy_m_per_s", "m/s (landing: negative)");
  }
  RequireRange(feet_height_m, 0, 0.3, "performance.feet_height_m", "m");
}

PatternFileState ReadPatternFileState(const ConfigSection& root) {
  const ConfigSection p = root.Section("performance");
  PatternFileState s;
  s.masses_kg = p.GetDoubleList("masses_kg", {});
  s.touchdown_y_m = p.GetDoubleList("touchdown_y_m", {});
  s.touchdown_vy_m_per_s = p.GetDoubleList("touchdown_vy_m_per_s", {});
  s.feet_height_m = p.GetDouble("feet_height_m", s.feet_height_m);
  s.CheckRanges();
  return s;
}

Performance LoadPerformanceFromPatterns(const std::filesystem::path& path,
                                        const PatternFileState& state) {
  const CsvTable table = ReadCsv(path);
  Performance p;
  p.source = path.string();
  const auto time_col = table.Column("time_s");
  const auto phase_col = table.Column("phase");
  if (!time_col || !phase_col) {
    throw Error("a movement-pattern file needs columns time_s and phase",
                {.file = p.source, .line = table.header_line});
  }
  std::vector<size_t> cols;
  for (int j = 0; j < kinematics::kMovementPatternCount; ++j) {
    const std::string name(
        kinematics::MovementPatternName(static_cast<kinematics::MovementPattern>(j)));
    const auto c = table.Column(name + "_m_per_s2");
    if (!c) {
      throw Error(fmt::format("missing column '{}_m_per_s2'", name),
                  {.file = p.source, .line = table.header_line});
    }
    cols.push_back(*c);
    p.pattern_names.push_back(name);
  }
  p.patterns.resize(cols.size());
  int first_contact = -1, last_contact = -1;
  for (size_t r = 0; r < table.rows.size(); ++r) {
    const auto t = ParseCsvNumber(table, r, *time_col);
    if (!t || (!p.time_s.empty() && !(*t > p.time_s.back()))) {
      throw Error("time_s must be present and increasing",
                  {.file = p.source, .line = table.line_numbers[r], .key = "time_s"});
    }
    p.time_s.push_back(*t);
    for (size_t j = 0; j < cols.size(); ++j) {
      const auto v = ParseCsvNumber(table, r, cols[j]);
      if (!v) {
        throw Error(
            "empty cell",
            {.file = p.source, .line = table.line_numbers[r], .key = table.header[cols[j]]});
      }
      p.patterns[j].push_back(*v);
    }
    if (table.rows[r][*phase_col] == "contact") {
      if (first_contact < 0) first_contact = static_cast<int>(r);
      last_contact = static_cast<int>(r);
    }
  }
  if (first_contact < 0) {
    throw Error("no row has phase 'contact': touchdown and take-off are unknown",
                {.file = p.source, .key = "phase"});
  }
  p.touchdown_s = p.time_s[first_contact];
  p.takeoff_s = p.time_s[last_contact];
  p.hurdle_start_s = p.time_s.front();
  for (int b = 0; b < kBodySegmentCount; ++b) {
    p.segment_names.emplace_back(BodySegmentName(static_cast<BodySegment>(b)));
  }
  state.Check(p.segment_names.size());
  p.masses_kg = state.masses_kg;
  if (p.masses_kg.empty()) {
    // "# segment masses used (kg): arms=7.0 head_and_torso=40.46 ..."
    std::ifstream in(path);
    std::string line;
    int line_no = 0;
    while (std::getline(in, line) && line.rfind("#", 0) == 0) {
      ++line_no;
      for (const auto& name : p.segment_names) {
        const auto at = line.find(" " + name + "=");
        if (at == std::string::npos) continue;
        const char* begin = line.data() + at + name.size() + 2;
        const char* end = line.data() + line.size();
        double mass = 0;
        const auto [ptr, ec] = std::from_chars(begin, end, mass);
        if (ec != std::errc() || (ptr != end && *ptr != ' ') || !(mass > 0 && mass < 200)) {
          throw Error(fmt::format("the mass of {} is not a number of kg in (0, 200): '{}'", name,
                                  std::string(begin, std::find(begin, end, ' '))),
                      {.file = p.source, .line = line_no, .key = name},
                      "write it as name=kg, e.g. arms=7.0, or set performance.masses_kg");
        }
        p.masses_kg.push_back(mass);
      }
    }
    if (p.masses_kg.size() != p.segment_names.size()) {
      throw Error("the file gives no segment masses", {.file = p.source},
                  "set performance.masses_kg");
    }
  }
  // Relative motion from the patterns, integrated both ways from touchdown.
  const size_t n = p.segment_names.size(), m = p.time_s.size();
  p.y_m.assign(n, std::vector<double>(m, 0.0));
  p.vy_m_per_s.assign(n, std::vector<double>(m, 0.0));
  for (size_t i = 0; i < n; ++i) {
    p.y_m[i][first_contact] = state.touchdown_y_m[i];
    p.vy_m_per_s[i][first_contact] = state.touchdown_vy_m_per_s[i];
  }
  auto accel = [&](size_t i, size_t k) {  // segment i relative to the lowest
    double a = 0;
    for (size_t j = i; j + 1 < n; ++j) a += p.patterns[j][k];
    return a;
  };
  const double g = kinematics::kGravity_m_per_s2;
  for (int dir : {+1, -1}) {
    for (long k = first_contact + dir; k >= 0 && k < static_cast<long>(m); k += dir) {
      const size_t a = static_cast<size_t>(k - dir), b = static_cast<size_t>(k);
      const double dt = p.time_s[b] - p.time_s[a];
      for (size_t i = 0; i < n; ++i) {
        // The lowest segment falls freely (only the relative motion matters
        // for the simulator's initial states; the CG state is taken at touchdown).
        const double aa = (i + 1 < n ? accel(i, a) : 0.0) - g;
        const double ab = (i + 1 < n ? accel(i, b) : 0.0) - g;
        p.vy_m_per_s[i][b] = p.vy_m_per_s[i][a] + 0.5 * (aa + ab) * dt;
        p.y_m[i][b] = p.y_m[i][a] + 0.5 * (p.vy_m_per_s[i][a] + p.vy_m_per_s[i][b]) * dt;
      }
    }
  }
  p.feet_height_m = state.feet_height_m;
  p.Check();
  return p;
}

}  // namespace divelab::simulate
