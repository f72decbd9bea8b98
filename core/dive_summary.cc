#include "core/dive_summary.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>

#include "core/error.h"
#include "core/numeric.h"

namespace divelab {
namespace {

using Json = nlohmann::ordered_json;

using S = DiveSummary;
using K = FieldKind;
using Sec = SummarySection;

// The rise is v^2 / 2g: its sd is the take-off velocity's share, v dv / g
// (the apex and the take-off height share the take-off's position).
std::optional<Measured> FlightRise(const DiveSummary& s) {
  if (!s.apex_height_m || !s.takeoff_y_m) return std::nullopt;
  const double sd = s.takeoff_vy_m_per_s
                        ? std::abs(s.takeoff_vy_m_per_s->value) * s.takeoff_vy_m_per_s->sd / 9.81
                        : kNaN;
  return Measured{s.apex_height_m->value - s.takeoff_y_m->value, sd};
}

// What a human diver can make (issue "Hardening II"): wide ranges, meant to
// catch a misread track, wrong units or a model gone wrong, never a good or
// a poor dive. Each is documented in the README's plausibility table.
// A hurdle's board contact lasts 0.3..0.6 s; a standing press, with its arm
// swing, up to about 2 s; under 0.1 s the board has not bent.
PlausibleRange ContactTime(const DiverContext& d) { return {0.1, d.standing ? 2.0 : 1.0}; }
// The angular momentum about the CG normalised by m h^2 stays below about
// 0.6 /s even for the fastest multiple somersaults (a 60 kg, 1.65 m diver's
// reverse 3 1/2 tuck is about 0.35); with the tallest divers' 2 m for h.
PlausibleRange AngularMomentum(const DiverContext& d) {
  const double most = 0.6 * d.body_mass_kg * 2.0 * 2.0;
  return {-most, most};
}

// The catalogue, in summary.json's order. Labels are written once, here, for
// every table that shows them.
const std::array kCatalogue = {
    MetricDef{.key = "takeoff_y_m",
              .sd_key = "takeoff_y_m_sd",
              .label = "Take-off CG height above the board",
              .unit = "m",
              .digits = 2,
              .number = &S::takeoff_y_m,
              .plausible = {0.3, 2.0}},
    MetricDef{.key = "takeoff_vy_m_per_s",
              .sd_key = "takeoff_vy_m_per_s_sd",
              .label = "Take-off velocity, vertical",
              .unit = "m/s",
              .digits = 2,
              .number = &S::takeoff_vy_m_per_s,
              .plausible = {0.0, 8.0}},
    MetricDef{.key = "takeoff_vx_m_per_s",
              .sd_key = "takeoff_vx_m_per_s_sd",
              .label = "Take-off velocity, horizontal",
              .unit = "m/s",
              .digits = 2,
              .number = &S::takeoff_vx_m_per_s,
              .plausible = {-3.0, 3.0}},
    MetricDef{.key = "apex_height_m",
              .sd_key = "apex_height_m_sd",
              .label = "Flight height (CG apex above the board)",
              .unit = "m",
              .digits = 2,
              .number = &S::apex_height_m,
              .plausible = {0.3, 5.0}},
    MetricDef{.key = "apex_time_s",
              .label = "Apex time",
              .unit = "s",
              .digits = 3,
              .number = &S::apex_time_s},
    MetricDef{.key = "flight_frames_used",
              .label = "Flight frames used by the fit",
              .digits = 0,
              .kind = K::kCount,
              .number = &S::flight_frames_used},
    MetricDef{.key = "flight_frames",
              .label = "Flight frames",
              .digits = 0,
              .kind = K::kCount,
              .number = &S::flight_frames},
    MetricDef{.key = "fitted_gravity_m_per_s2",
              .sd_key = "fitted_gravity_m_per_s2_sd",
              .label = "Gravity the flight falls with",
              .unit = "m/s²",
              .digits = 2,
              .number = &S::fitted_gravity_m_per_s2},
    MetricDef{.key = "touchdown_vy_m_per_s",
              .sd_key = "touchdown_vy_m_per_s_sd",
              .label = "Touchdown velocity, vertical",
              .unit = "m/s",
              .digits = 2,
              .trends = true,
              .number = &S::touchdown_vy_m_per_s,
              .plausible = {-8.0, 0.0}},
    MetricDef{.key = "hurdle_apex_height_m",
              .sd_key = "hurdle_apex_height_m_sd",
              .label = "Hurdle height (CG apex)",
              .unit = "m",
              .digits = 2,
              .number = &S::hurdle_apex_height_m,
              .plausible = {0.3, 3.0}},
    MetricDef{.key = "contact_time_s",
              .sd_key = "contact_time_s_sd",
              .label = "Board contact time",
              .unit = "s",
              .digits = 3,
              .trends = true,
              .number = &S::contact_time_s,
              .plausible_for = &ContactTime},
    MetricDef{.key = "board_depression_m",
              .sd_key = "board_depression_m_sd",
              .label = "Board depression",
              .unit = "m",
              .digits = 3,
              .number = &S::board_depression_m,
              .plausible = {-0.02, 1.0}},
    MetricDef{.key = "flight_time_s",
              .sd_key = "flight_time_s_sd",
              .label = "Flight time (take-off to landing)",
              .unit = "s",
              .digits = 3,
              .number = &S::flight_time_s,
              .plausible = {0.05, 1.5}},
    MetricDef{.key = "flight_time_rise_m",
              .sd_key = "flight_time_rise_m_sd",
              .label = "CG rise from the flight time (g T²/8)",
              .unit = "m",
              .digits = 2,
              .trends = true,
              .number = &S::flight_time_rise_m,
              .plausible = {0.0, 1.5}},
    MetricDef{.key = "landing_cg_offset_m",
              .sd_key = "landing_cg_offset_m_sd",
              .label = "CG at the landing above its take-off height",
              .unit = "m",
              .digits = 2,
              .number = &S::landing_cg_offset_m,
              .plausible = {-0.8, 0.5}},
    MetricDef{.key = "entry_time_s",
              .label = "Entry time",
              .unit = "s",
              .digits = 3,
              .number = &S::entry_time_s},
    MetricDef{.key = "entry_distance_m",
              .sd_key = "entry_distance_m_sd",
              .label = "Entry distance from the board tip",
              .unit = "m",
              .digits = 2,
              .trends = true,
              .number = &S::entry_distance_m,
              .plausible = {-0.3, 6.0}},
    MetricDef{.key = "entry_predicted", .kind = K::kFlag, .flag = &S::entry_predicted},
    MetricDef{.key = "entry_point", .kind = K::kText, .text = &S::entry_point},
    MetricDef{.key = "entry_body_angle_deg",
              .label = "Body angle at the entry",
              .unit = "°",
              .digits = 0,
              .number = &S::entry_body_angle_deg},
    MetricDef{.key = "angular_momentum_kg_m2_per_s",
              .sd_key = "angular_momentum_kg_m2_per_s_sd",
              .label = "Angular momentum about the CG",
              .unit = "kg m²/s",
              .digits = 1,
              .number = &S::angular_momentum_kg_m2_per_s,
              .plausible_for = &AngularMomentum},
    MetricDef{.key = "angular_momentum_flight_spread",
              .label = "Spread of the angular momentum in flight (robust, relative)",
              .digits = 2,
              .number = &S::angular_momentum_flight_spread},
    MetricDef{.key = "somersault_rate_deg_per_s",
              .label = "Somersault rate in flight",
              .unit = "°/s",
              .digits = 0,
              .number = &S::somersault_rate_deg_per_s,
              .plausible = {-1800.0, 1800.0}},
    MetricDef{.key = "takeoff_vy_m_per_s",
              .label = "Simulated take-off velocity, vertical",
              .unit = "m/s",
              .digits = 2,
              .section = Sec::kSimulation,
              .number = &S::simulated_takeoff_vy_m_per_s,
              .plausible = {0.0, 8.0}},
    MetricDef{.key = "takeoff_y_m",
              .label = "Simulated take-off CG height",
              .unit = "m",
              .digits = 3,
              .section = Sec::kSimulation,
              .number = &S::simulated_takeoff_y_m},
    MetricDef{.key = "height_m",
              .label = "Simulated flight height (CG apex)",
              .unit = "m",
              .digits = 3,
              .section = Sec::kSimulation,
              .number = &S::simulated_height_m,
              .plausible = {0.3, 6.0}},
    MetricDef{.key = "max_depression_m",
              .label = "Simulated board depression",
              .unit = "m",
              .digits = 3,
              .section = Sec::kSimulation,
              .number = &S::simulated_max_depression_m,
              .plausible = {-1.0, 0.0}},
    MetricDef{.key = "takeoff_s",
              .label = "Simulated take-off time",
              .unit = "s",
              .digits = 3,
              .section = Sec::kSimulation,
              .number = &S::simulated_takeoff_s},
    MetricDef{.key = "takeoff_vy_error",
              .label = "Simulated take-off velocity against the video's (relative)",
              .digits = 3,
              .section = Sec::kSimulation,
              .number = &S::simulation_vy_error},
    MetricDef{.key = "takeoff_time_error_s",
              .label = "Simulated take-off time against the video's",
              .unit = "s",
              .digits = 3,
              .section = Sec::kSimulation,
              .number = &S::simulation_time_error_s},
    MetricDef{.key = "max_depression_error",
              .label = "Simulated board depression against the tracked tip's (relative)",
              .digits = 3,
              .section = Sec::kSimulation,
              .number = &S::simulation_depression_error},
    MetricDef{.key = "executed_height_m",
              .label = "Flight height simulated with the dive's own timing",
              .unit = "m",
              .digits = 3,
              .section = Sec::kOptimisation,
              .number = &S::executed_height_m,
              .plausible = {0.3, 6.0}},
    MetricDef{.key = "optimised_height_m",
              .label = "Flight height simulated with the best timing",
              .unit = "m",
              .digits = 3,
              .section = Sec::kOptimisation,
              .number = &S::optimised_height_m,
              .plausible = {0.3, 6.0}},
    MetricDef{.key = "height_gain_m",
              .sd_key = "height_gain_m_sd",
              .label = "Height better timing would add",
              .unit = "m",
              .digits = 3,
              .section = Sec::kOptimisation,
              .number = &S::height_gain_m,
              .plausible = {0.0, 0.3}},
    MetricDef{.key = "flight_rise_m",
              .label = "CG rise in flight",
              .unit = "m",
              .digits = 2,
              .trends = true,
              .section = Sec::kDerived,
              .derive = &FlightRise,
              .plausible = {0.0, 3.0},
              .derived_from = "apex_height_m"},
};

const MetricDef* Find(std::string_view path) {
  for (const auto& m : kCatalogue) {
    const std::string_view sec = SectionKey(m.section);
    if (sec.empty() ? path == m.key
                    : path.size() == sec.size() + 1 + m.key.size() && path.starts_with(sec) &&
                          path[sec.size()] == '.' && path.ends_with(m.key))
      return &m;
  }
  return nullptr;
}

// Fixed digits for what a diver can do; a value far outside that (a
// hostile input's 1e300) in exponent form rather than in 300 digits.
std::string FormatValue(double x, int digits) {
  return std::abs(x) < 1e6 ? fmt::format("{:.{}f}", x, digits) : fmt::format("{:.4g}", x);
}

const MetricDef* P(std::string_view path) {
  const MetricDef* m = Find(path);
  if (m == nullptr) throw InternalError(fmt::format("no metric {} in the catalogue", path));
  return m;
}

// A table: catalogue entries in the table's order.
std::vector<const MetricDef*> Table(std::initializer_list<std::string_view> keys) {
  std::vector<const MetricDef*> t;
  for (const auto key : keys) t.push_back(P(key));
  return t;
}

constexpr auto kRecordKeys = std::to_array<std::string_view>({
    "divelab_version",
    "video",
    "athlete",
    "date",
    "video_sha256",
    "board_key",
    "scale",
    "scale.source",
    "scale.m_per_px",
    "scale.m_per_px_sd",
    "scale.board_tip",
    "stages",
    "stages.*",
    "stages.*.status",
    "stages.*.detail",
    "stages.*.seconds",
    "dive",
    "dive.code",
    "dive.name",
    "dive.surface",
    "dive.approach",
    "dive.aerial_position",
    "dive.aerial_position_matches_code",
    "dive.recognised",
    "dive.recognised.direction",
    "dive.recognised.group_name",
    "dive.recognised.faces_water",
    "dive.recognised.direction_confidence",
    "dive.recognised.somersaults",
    "dive.recognised.somersaults_measured",
    "dive.recognised.somersaults_confidence",
    "dive.recognised.at_entry",
    "dive.recognised.position",
    "dive.recognised.position_confidence",
    "dive.recognised.approach",
    "dive.recognised.description",
    "dive.recognised.direction_matches_code",
    "dive.recognised.somersaults_matches_code",
    "events",
    "events.method",
    "events.*",
    "events.*.time_s",
    "events.*.frame",
    "events.*.observed",
    "events.event_time_sd_s",
    "landmarks",
    "landmarks.lost_frames",
    "landmarks.substituted_samples",
    "landmarks.substituted_by_landmark",
    "simulation",
    "simulation.check",
    "simulation.check.reproduces",
    "simulation.check.sentence",
    "optimisation",
    "optimisation.shifts_s",
    "optimisation.advice",
    "advice",
    "advice.status",
    "advice.final_conclusion",
    "advice.final_conclusion_text",
    "advice.modules",
    "advice.conclusions",
    "advice.conclusions[].id",
    "advice.conclusions[].text",
    "advice.conclusions[].rule",
    "advice.conclusions[].final",
    "advice.answers_from_video",
    "advice.open_questions",
    "advice.open_questions[].id",
    "advice.open_questions[].text",
    "advice.deciding_questions",
    "advice.deciding_questions[].id",
    "advice.deciding_questions[].text",
    "advice.deciding_questions[].if_yes",
    "advice.deciding_questions[].if_yes_text",
    "advice.deciding_questions[].if_no",
    "advice.deciding_questions[].if_no_text",
    "advice.deciding_questions[].video_leans",
    "advice.deciding_questions[].video_confidence",
    "history",
    "history.store",
    "history.board",
    "history.earlier_dives",
    "history.earlier_flights",
    "history.earlier_hurdles",
    "history.min_dives",
    "warnings",
    "withheld",
    "withheld[].key",
    "withheld[].value",
    "withheld[].min",
    "withheld[].max",
    "advice.conclusions[].rests_on",
    "landmarks.substituted_by_landmark.*",
});

constexpr std::array<std::string_view, 6> kEventNames = {
    "touchdown", "press_start", "max_depression", "takeoff", "entry", "landing"};

// The events in kEventNames' order (const or not, as the events are).
template <typename Events>
auto* EventOf(Events& e, size_t i) {
  decltype(&e.touchdown) all[] = {&e.touchdown, &e.press_start, &e.max_depression,
                                  &e.takeoff,   &e.entry,       &e.landing};
  return all[i];
}

// A JSON number as a double; `fallback` for null, a missing key or a non-number.
double NumberOr(const Json& j, std::string_view key, double fallback = kNaN) {
  const auto it = j.find(std::string(key));
  return it != j.end() && it->is_number() ? it->get<double>() : fallback;
}

Json OptionalText(const std::optional<std::string>& t) { return t ? Json(*t) : Json(nullptr); }

std::optional<std::string> TextOrNull(const Json& j, const char* key) {
  if (!j.contains(key) || j[key].is_null()) return std::nullopt;
  return j[key].get<std::string>();
}

void WriteField(Json& out, const MetricDef& m, const DiveSummary& s) {
  switch (m.kind) {
    case K::kNumber:
    case K::kCount: {
      const auto& v = s.*m.number;
      if (!v) return;
      if (m.kind == K::kCount && std::isfinite(v->value))
        out[std::string(m.key)] = static_cast<long>(v->value);
      else
        out[std::string(m.key)] = JsonNumber(v->value);
      if (!m.sd_key.empty()) out[std::string(m.sd_key)] = JsonNumber(v->sd);
      return;
    }
    case K::kFlag:
      if (const auto& v = s.*m.flag) out[std::string(m.key)] = *v;
      return;
    case K::kText:
      if (const auto& v = s.*m.text) out[std::string(m.key)] = *v;
      return;
  }
}

void ReadField(const Json& in, const MetricDef& m, DiveSummary& s) {
  const std::string key(m.key);
  if (!in.contains(key)) return;
  switch (m.kind) {
    case K::kNumber:
    case K::kCount:
      s.*m.number = Measured{NumberOr(in, m.key), m.sd_key.empty() ? kNaN : NumberOr(in, m.sd_key)};
      return;
    case K::kFlag:
      s.*m.flag = in[key].get<bool>();
      return;
    case K::kText:
      s.*m.text = in[key].get<std::string>();
      return;
  }
}

// The section's numbers, where the summary has any.
void WriteSection(Json& out, SummarySection section, const DiveSummary& s, Json extra = nullptr) {
  Json obj = Json::object();
  for (const auto& m : kCatalogue)
    if (m.section == section) WriteField(obj, m, s);
  if (obj.empty()) return;
  if (!extra.is_null())
    for (auto& [k, v] : extra.items()) obj[k] = v;
  out[std::string(SectionKey(section))] = obj;
}

}  // namespace

Json JsonNumber(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

std::string_view StageOutcomeName(StageOutcome o) {
  switch (o) {
    case StageOutcome::kComputed:
      return "computed";
    case StageOutcome::kReused:
      return "reused";
    case StageOutcome::kSkipped:
      return "skipped";
    case StageOutcome::kFailed:
      return "failed";
  }
  return "?";
}

StageOutcome ParseStageOutcome(std::string_view name, std::string_view where) {
  for (auto o : {StageOutcome::kComputed, StageOutcome::kReused, StageOutcome::kSkipped,
                 StageOutcome::kFailed})
    if (StageOutcomeName(o) == name) return o;
  throw Error(fmt::format("unknown stage status '{}' (computed, reused, skipped, failed)", name),
              {.file = std::string(where)});
}

std::string_view SectionKey(SummarySection s) {
  switch (s) {
    case SummarySection::kSimulation:
      return "simulation";
    case SummarySection::kOptimisation:
      return "optimisation";
    case SummarySection::kTop:
    case SummarySection::kDerived:
      return "";
  }
  return "";
}

std::optional<Measured> MetricDef::Of(const DiveSummary& s) const {
  if (derive != nullptr) return derive(s);
  if (number != nullptr) return s.*number;
  return std::nullopt;
}

std::string MetricDef::Format(const DiveSummary& s, bool plain) const {
  const auto v = Of(s);
  if (!v || !std::isfinite(v->value)) return plain ? "-" : "–";
  std::string text = FormatValue(v->value, digits);
  if (std::isfinite(v->sd)) text += (plain ? " +- " : " ± ") + FormatValue(v->sd, digits + 1);
  std::string u(unit);
  if (plain) {
    // A terminal may not show the superscript or the degree sign.
    if (const auto p = u.find("²"); p != std::string::npos) u.replace(p, 2, "^2");
    if (const auto p = u.find("°"); p != std::string::npos) u.replace(p, 2, "deg");
  }
  return u.empty() ? text : text + " " + u;
}

std::span<const MetricDef> MetricCatalogue() { return kCatalogue; }

std::string MetricPath(const MetricDef& m) {
  const std::string_view sec = SectionKey(m.section);
  return sec.empty() ? std::string(m.key) : fmt::format("{}.{}", sec, m.key);
}

std::vector<WithheldNumber> ImplausibleNumbers(const DiveSummary& s, const DiverContext& diver) {
  std::vector<WithheldNumber> out;
  for (const auto& m : kCatalogue) {
    if (m.kind != K::kNumber) continue;
    const auto v = m.Of(s);
    const PlausibleRange r = m.PlausibleFor(diver);
    if (!v || r.Holds(v->value)) continue;
    out.push_back({MetricPath(m), v->value, r.min, r.max});
  }
  return out;
}

std::string WithheldSentence(const WithheldNumber& w) {
  const MetricDef& m = *P(w.key);
  const std::string unit = m.unit.empty() ? "" : " " + std::string(m.unit);
  auto bound = [&](double x) { return FormatValue(x, m.digits); };
  std::string label(m.label);
  if (!label.empty())
    label[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(label[0])));
  return fmt::format(
      "the {} ({}{}) is outside what a diver can make ({} to {}{}): it is "
      "withheld, with the advice that rests on it",
      label, bound(w.value), unit, bound(w.min), bound(w.max), unit);
}

bool IsWithheld(const std::vector<WithheldNumber>& numbers, std::string_view key) {
  return std::any_of(numbers.begin(), numbers.end(),
                     [&](const WithheldNumber& w) { return w.key == key; });
}

std::vector<std::string> WithheldPaths(const std::vector<WithheldNumber>& numbers) {
  std::vector<std::string> paths;
  for (const auto& w : numbers) {
    paths.push_back(w.key);
    if (const std::string_view from = P(w.key)->derived_from; !from.empty())
      paths.emplace_back(from);
  }
  return paths;
}

void WidenForScale(DiveSummary& s, double relative_sd) {
  if (!(relative_sd > 0)) return;
  for (const auto& m : kCatalogue) {
    if (m.number == nullptr || m.kind != FieldKind::kNumber || m.sd_key.empty()) continue;
    // Lengths and their rates scale with metres per pixel, an angular
    // momentum (kg m^2/s) with its square; times and angles do not, nor
    // g T^2 / 8, a length from the clock alone.
    const int power = m.number == &DiveSummary::flight_time_rise_m           ? 0
                      : m.unit == "m" || m.unit == "m/s" || m.unit == "m/s²" ? 1
                      : m.unit == "kg m²/s"                                  ? 2
                                                                             : 0;
    auto& number = s.*m.number;
    if (power == 0 || !number || !std::isfinite(number->value)) continue;
    const double from_scale = power * relative_sd * std::abs(number->value);
    number->sd = std::isfinite(number->sd) ? std::hypot(number->sd, from_scale) : from_scale;
  }
}

void Withhold(DiveSummary& s, const std::vector<WithheldNumber>& numbers) {
  for (const auto& path : WithheldPaths(numbers)) {
    const MetricDef& m = *P(path);
    if (m.number != nullptr && (s.*m.number).has_value())
      s.*m.number = Measured{};  // NaN value and sd: null in summary.json
  }
  for (const auto& w : numbers)
    if (!IsWithheld(s.withheld, w.key)) s.withheld.push_back(w);
}

const MetricDef& Metric(std::string_view key) { return *P(key); }

const MetricDef* FindMetric(std::string_view key) { return Find(key); }

const MetricDef& MetricOf(std::optional<Measured> DiveSummary::*field) {
  for (const auto& m : kCatalogue)
    if (m.number == field) return m;
  throw InternalError("a DiveSummary field without a catalogue entry");
}

DiveSummary DiveSummary::Load(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in)
    throw Error("cannot read " + file.string(), {.file = file.string()},
                "give the folder of a finished analysis (it holds summary.json)");
  Json j;
  try {
    j = Json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("summary.json is damaged ({})", e.what()), {.file = file.string()},
                "analyse the video again: the file was cut short or edited");
  }
  return FromJson(j, file.string());
}

std::span<const MetricDef* const> HeadlineMetrics(bool floor) {
  static const auto t =
      Table({"apex_height_m", "takeoff_vy_m_per_s", "takeoff_vx_m_per_s", "touchdown_vy_m_per_s",
             "board_depression_m", "contact_time_s", "hurdle_apex_height_m", "entry_distance_m",
             "angular_momentum_kg_m2_per_s", "somersault_rate_deg_per_s"});
  static const auto on_floor =
      Table({"flight_rise_m", "flight_time_rise_m", "flight_time_s", "landing_cg_offset_m",
             "takeoff_vy_m_per_s", "takeoff_vx_m_per_s", "apex_height_m",
             "angular_momentum_kg_m2_per_s"});
  return floor ? on_floor : t;
}

std::span<const MetricDef* const> SessionMetrics() {
  static const auto t =
      Table({"flight_rise_m", "apex_height_m", "takeoff_vy_m_per_s", "touchdown_vy_m_per_s",
             "contact_time_s", "board_depression_m", "entry_distance_m",
             "angular_momentum_kg_m2_per_s", "optimisation.height_gain_m"});
  return t;
}

std::span<const MetricDef* const> TerminalMetrics(bool floor) {
  static const auto t =
      Table({"takeoff_vy_m_per_s", "apex_height_m", "touchdown_vy_m_per_s", "board_depression_m",
             "contact_time_s", "entry_distance_m", "angular_momentum_kg_m2_per_s"});
  static const auto on_floor =
      Table({"takeoff_vy_m_per_s", "flight_rise_m", "flight_time_rise_m", "flight_time_s",
             "landing_cg_offset_m", "angular_momentum_kg_m2_per_s"});
  return floor ? on_floor : t;
}
std::span<const std::string_view> SummaryRecordKeys() { return kRecordKeys; }

const StageRecord* DiveSummary::Stage(std::string_view name) const {
  for (const auto& st : stages)
    if (st.stage == name) return &st;
  return nullptr;
}

Json DiveSummary::ToJson() const {
  Json s;
  s["divelab_version"] = divelab_version;
  s["video"] = video;
  s["athlete"] = OptionalText(athlete);
  s["date"] = OptionalText(date);
  s["video_sha256"] = video_sha256;
  s["board_key"] = board_key;
  if (scale) {
    s["scale"] = {{"source", scale->source},
                  {"m_per_px", scale->m_per_px},
                  {"m_per_px_sd", scale->m_per_px_sd},
                  {"board_tip", scale->board_tip}};
  }
  Json st = Json::object();
  for (const auto& r : stages)
    st[r.stage] = {{"status", std::string(StageOutcomeName(r.outcome))},
                   {"detail", r.detail},
                   {"seconds", r.seconds}};
  s["stages"] = st;
  if (dive) {
    Json d = {{"code", OptionalText(dive->code)}, {"name", OptionalText(dive->name)}};
    if (dive->measured) {
      d["surface"] = dive->surface;
      d["approach"] = dive->approach;
      d["aerial_position"] = dive->aerial_position;
      d["aerial_position_matches_code"] = dive->aerial_position_matches_code
                                              ? Json(*dive->aerial_position_matches_code)
                                              : Json(nullptr);
    }
    if (dive->recognised) {
      const auto& r = *dive->recognised;
      auto optional_bool = [](const std::optional<bool>& b) {
        return b ? Json(*b) : Json(nullptr);
      };
      d["recognised"] = {{"direction", r.direction},
                         {"group_name", DirectionName(r.direction)},
                         {"faces_water", r.faces_water},
                         {"direction_confidence", r.direction_confidence},
                         {"somersaults", 0.5 * r.half_somersaults},
                         {"somersaults_measured", r.somersaults_measured},
                         {"somersaults_confidence", r.somersaults_confidence},
                         {"at_entry", r.at_entry},
                         {"position", r.position},
                         {"position_confidence", r.position_confidence},
                         {"approach", r.approach},
                         {"description", r.description},
                         {"direction_matches_code", optional_bool(r.direction_matches_code)},
                         {"somersaults_matches_code", optional_bool(r.somersaults_matches_code)}};
    }
    s["dive"] = d;
  }
  if (events) {
    Json e = {{"method", events->method}};
    for (size_t i = 0; i < kEventNames.size(); ++i) {
      const SummaryEvent& x = *EventOf(*events, i);
      e[std::string(kEventNames[i])] = {
          {"time_s", JsonNumber(x.time_s)}, {"frame", x.frame}, {"observed", x.observed}};
    }
    e["event_time_sd_s"] = events->event_time_sd_s;
    s["events"] = e;
  }
  for (const auto& m : kCatalogue)
    if (m.section == SummarySection::kTop) WriteField(s, m, *this);
  if (landmarks) {
    Json per = Json::object();
    for (const auto& [name, n] : landmarks->substituted_by_landmark) per[name] = n;
    s["landmarks"] = {{"lost_frames", landmarks->lost_frames},
                      {"substituted_samples", landmarks->substituted_samples},
                      {"substituted_by_landmark", per}};
  }
  WriteSection(s, SummarySection::kSimulation, *this,
               simulation_check ? Json{{"check",
                                        {{"reproduces", simulation_check->reproduces},
                                         {"sentence", simulation_check->sentence}}}}
                                : Json(nullptr));
  Json optimisation{{"shifts_s", optimised_shifts_s}};
  if (!timing_advice.empty()) optimisation["advice"] = timing_advice;
  WriteSection(s, SummarySection::kOptimisation, *this, optimisation);
  if (advice) {
    Json conclusions = Json::array();
    for (const auto& c : advice->conclusions)
      conclusions.push_back({{"id", c.id},
                             {"text", c.text},
                             {"rule", c.rule},
                             {"final", c.final},
                             {"rests_on", c.rests_on}});
    Json open = Json::array();
    for (const auto& q : advice->open_questions) open.push_back({{"id", q.id}, {"text", q.text}});
    Json deciding = Json::array();
    auto id_or_null = [](const std::string& id) { return id.empty() ? Json(nullptr) : Json(id); };
    for (const auto& q : advice->deciding_questions)
      deciding.push_back(
          {{"id", q.id},
           {"text", q.text},
           {"if_yes", id_or_null(q.if_yes)},
           {"if_yes_text", id_or_null(q.if_yes_text)},
           {"if_no", id_or_null(q.if_no)},
           {"if_no_text", id_or_null(q.if_no_text)},
           {"video_leans", id_or_null(q.video_leans)},
           {"video_confidence", q.video_leans.empty() ? Json(nullptr) : Json(q.video_confidence)}});
    s["advice"] = {{"status", advice->status},
                   {"final_conclusion", OptionalText(advice->final_conclusion)},
                   {"final_conclusion_text", OptionalText(advice->final_conclusion_text)},
                   {"modules", advice->modules},
                   {"conclusions", conclusions},
                   {"answers_from_video", advice->answers_from_video},
                   {"open_questions", open},
                   {"deciding_questions", deciding}};
  }
  if (history) {
    s["history"] = {{"store", history->store},
                    {"board", history->board},
                    {"earlier_dives", history->earlier_dives},
                    {"earlier_flights", history->earlier_flights},
                    {"earlier_hurdles", history->earlier_hurdles},
                    {"min_dives", history->min_dives}};
  }
  s["warnings"] = warnings;
  Json held = Json::array();
  for (const auto& w : withheld)
    held.push_back({{"key", w.key},
                    {"value", JsonNumber(w.value)},
                    {"min", JsonNumber(w.min)},
                    {"max", JsonNumber(w.max)}});
  s["withheld"] = held;
  return s;
}

DiveSummary DiveSummary::FromJson(const Json& j, const std::string& where) {
  DiveSummary s;
  try {
    if (!j.is_object()) throw Error("summary.json is not a JSON object", {.file = where});
    s.divelab_version = j.value("divelab_version", "");
    s.video = j.value("video", "");
    s.athlete = TextOrNull(j, "athlete");
    s.date = TextOrNull(j, "date");
    s.video_sha256 = j.value("video_sha256", "");
    s.board_key = j.value("board_key", "");
    if (j.contains("scale") && j["scale"].is_object()) {
      const Json& c = j["scale"];
      s.scale = DiveSummary::Scale{c.value("source", ""), c.value("m_per_px", 0.0),
                                   c.value("m_per_px_sd", 0.0), c.value("board_tip", "")};
    }
    if (j.contains("stages"))
      for (const auto& [name, r] : j["stages"].items())
        s.stages.push_back({name, ParseStageOutcome(r.value("status", ""), where),
                            r.value("detail", ""), r.value("seconds", 0.0)});
    if (j.contains("dive")) {
      const Json& d = j["dive"];
      Dive dv;
      dv.code = TextOrNull(d, "code");
      dv.name = TextOrNull(d, "name");
      dv.measured = d.contains("approach");
      dv.surface = d.value("surface", "springboard");
      dv.approach = d.value("approach", "");
      dv.aerial_position = d.value("aerial_position", "");
      if (d.contains("aerial_position_matches_code") &&
          d["aerial_position_matches_code"].is_boolean())
        dv.aerial_position_matches_code = d["aerial_position_matches_code"].get<bool>();
      if (d.contains("recognised") && d["recognised"].is_object()) {
        const Json& r = d["recognised"];
        DiveRecognition rc;
        rc.valid = true;
        rc.direction = r.value("direction", 0);
        rc.faces_water = r.value("faces_water", true);
        rc.direction_confidence = r.value("direction_confidence", 0.0);
        rc.half_somersaults = static_cast<int>(std::lround(2 * r.value("somersaults", 0.0)));
        rc.somersaults_measured = r.value("somersaults_measured", 0.0);
        rc.somersaults_confidence = r.value("somersaults_confidence", 0.0);
        rc.at_entry = r.value("at_entry", false);
        rc.position = r.value("position", "");
        rc.position_confidence = r.value("position_confidence", 0.0);
        rc.approach = r.value("approach", "");
        rc.description = r.value("description", "");
        for (auto [key, field] :
             {std::pair{"direction_matches_code", &rc.direction_matches_code},
              std::pair{"somersaults_matches_code", &rc.somersaults_matches_code}})
          if (r.contains(key) && r[key].is_boolean()) *field = r[key].get<bool>();
        dv.recognised = rc;
      }
      s.dive = dv;
    }
    if (j.contains("events")) {
      const Json& e = j["events"];
      Events ev;
      ev.method = e.value("method", "");
      for (size_t i = 0; i < kEventNames.size(); ++i) {
        const std::string name(kEventNames[i]);
        if (!e.contains(name)) continue;
        SummaryEvent& x = *EventOf(ev, i);
        x.time_s = NumberOr(e[name], "time_s");
        x.frame = e[name].value("frame", -1L);
        x.observed = e[name].value("observed", false);
      }
      ev.event_time_sd_s = NumberOr(e, "event_time_sd_s", 0.0);
      s.events = ev;
    }
    for (const auto& m : kCatalogue) {
      if (m.section == SummarySection::kTop) ReadField(j, m, s);
      const std::string sec(SectionKey(m.section));
      if (!sec.empty() && j.contains(sec)) ReadField(j[sec], m, s);
    }
    if (j.contains("simulation") && j["simulation"].contains("check")) {
      const Json& c = j["simulation"]["check"];
      s.simulation_check = SimulationCheck{c.value("reproduces", false), c.value("sentence", "")};
    }
    if (j.contains("optimisation") && j["optimisation"].contains("shifts_s"))
      s.optimised_shifts_s = j["optimisation"]["shifts_s"].get<std::vector<double>>();
    if (j.contains("optimisation") && j["optimisation"].contains("advice") &&
        j["optimisation"]["advice"].is_string())
      s.timing_advice = j["optimisation"]["advice"].get<std::string>();
    if (j.contains("landmarks")) {
      const Json& l = j["landmarks"];
      Landmarks lm;
      lm.lost_frames = l.value("lost_frames", 0L);
      lm.substituted_samples = l.value("substituted_samples", 0L);
      if (l.contains("substituted_by_landmark"))
        for (const auto& [name, n] : l["substituted_by_landmark"].items())
          lm.substituted_by_landmark.emplace_back(name, n.get<long>());
      s.landmarks = lm;
    }
    if (j.contains("advice")) {
      const Json& a = j["advice"];
      Advice ad;
      ad.status = a.value("status", "");
      ad.final_conclusion = TextOrNull(a, "final_conclusion");
      ad.final_conclusion_text = TextOrNull(a, "final_conclusion_text");
      if (a.contains("modules")) ad.modules = a["modules"].get<std::vector<std::string>>();
      if (a.contains("conclusions"))
        for (const auto& c : a["conclusions"])
          ad.conclusions.push_back(
              {c.value("id", ""), c.value("text", ""), c.value("rule", ""), c.value("final", false),
               c.contains("rests_on") ? c["rests_on"].get<std::vector<std::string>>()
                                      : std::vector<std::string>{}});
      ad.answers_from_video = a.value("answers_from_video", 0);
      if (a.contains("open_questions"))
        for (const auto& q : a["open_questions"])
          ad.open_questions.push_back({q.value("id", ""), q.value("text", "")});
      if (a.contains("deciding_questions"))
        for (const auto& q : a["deciding_questions"]) {
          auto text = [&](const char* key) {
            return q.contains(key) && q[key].is_string() ? q[key].get<std::string>()
                                                         : std::string();
          };
          ad.deciding_questions.push_back(
              {text("id"), text("text"), text("if_yes"), text("if_yes_text"), text("if_no"),
               text("if_no_text"), text("video_leans"),
               q.contains("video_confidence") && q["video_confidence"].is_number()
                   ? q["video_confidence"].get<double>()
                   : 0.0});
        }
      s.advice = ad;
    }
    if (j.contains("history")) {
      const Json& h = j["history"];
      s.history = History{h.value("store", ""),           h.value("board", ""),
                          h.value("earlier_dives", 0L),   h.value("earlier_flights", 0L),
                          h.value("earlier_hurdles", 0L), h.value("min_dives", 0L)};
    }
    if (j.contains("warnings")) s.warnings = j["warnings"].get<std::vector<std::string>>();
    if (j.contains("withheld"))
      for (const auto& w : j["withheld"]) {
        const std::string key = w.value("key", "");
        // The report words each one from its catalogue entry.
        if (Find(key) == nullptr || Find(key)->kind != K::kNumber)
          throw Error(
              fmt::format("summary.json: `{}` in `withheld` is no number of the catalogue", key),
              {.file = where, .key = "withheld"},
              "analyse the video again: the file is not one divelab wrote");
        s.withheld.push_back({key, NumberOr(w, "value"),
                              NumberOr(w, "min", -std::numeric_limits<double>::infinity()),
                              NumberOr(w, "max", std::numeric_limits<double>::infinity())});
      }
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("summary.json: {}", e.what()), {.file = where},
                "analyse the video again: the file is not one divelab wrote");
  }
  return s;
}

}  // namespace divelab
