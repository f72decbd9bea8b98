// The dive summary (summary.json) as one typed struct, and the metric
// catalogue: every number a dive's summary holds, with its key, its sd's key,
// the label, unit and digits a person reads it with, and where it is shown.
// Summarise (pipeline/) fills a DiveSummary; the report, the session report,
// the terminal printer, the athlete store and the batch read it through the
// struct and the catalogue, so a new number is added here, once.
#pragma once

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/dive_code.h"

namespace divelab {

/// A JSON number, or null for NaN and infinities (JSON has neither).
nlohmann::ordered_json JsonNumber(double v);

/// What became of a stage in a run.
enum class StageOutcome { kComputed, kReused, kSkipped, kFailed };
std::string_view StageOutcomeName(StageOutcome o);
/// Throws divelab::Error (naming `where`) for an unknown name.
StageOutcome ParseStageOutcome(std::string_view name, std::string_view where);

/// A measured number and its standard deviation (NaN: not known).
struct Measured {
  double value = std::numeric_limits<double>::quiet_NaN();
  double sd = std::numeric_limits<double>::quiet_NaN();
};

/// One stage's line of summary.json: what happened to it and how long it took.
struct StageRecord {
  std::string stage;  // its name (calibrate, digitize, ...)
  StageOutcome outcome = StageOutcome::kComputed;
  std::string detail;  // the stage's one-line result, why it was skipped, or its error
  double seconds = 0;
};

/// A dive event in the summary (time, frame, whether the recording shows it).
struct SummaryEvent {
  double time_s = std::numeric_limits<double>::quiet_NaN();
  long frame = -1;
  bool observed = false;
};

/// A number withheld because it lies outside what a human diver can make
/// (the catalogue's plausible range): recorded, with its range, in
/// summary.json's `withheld`, and written as null where it belongs.
struct WithheldNumber {
  std::string key;  // the catalogue path ("contact_time_s", "optimisation.height_gain_m")
  double value = std::numeric_limits<double>::quiet_NaN();
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
};

/// Everything summary.json holds. An absent std::optional is a key that is
/// not written (the stage that measures it did not run or found nothing).
struct DiveSummary {
  std::string divelab_version;
  std::string video;  // absolute path
  std::optional<std::string> athlete;
  std::optional<std::string> date;
  std::string video_sha256;
  std::string board_key;
  std::vector<StageRecord> stages;
  /// Where the metres came from (with a calibration): "tags" or "gravity"
  /// (the flight's fall), metres per pixel at the picture's centre and its
  /// sd (0 for tags: their reprojection is the check), the board tip's source.
  struct Scale {
    std::string source;
    double m_per_px = 0, m_per_px_sd = 0;
    std::string board_tip;
  };
  std::optional<Scale> scale;

  /// The dive: what the config named it, and (with kinematics) what the video shows.
  struct Dive {
    std::optional<std::string> code, name;
    bool measured = false;  // the fields below are present
    std::string approach, aerial_position;
    std::optional<bool> aerial_position_matches_code;
    /// The dive as the video shows it.
    std::optional<DiveRecognition> recognised;
    /// What the diver took off from: "springboard" or "floor" (dive.surface).
    std::string surface = "springboard";
  };
  std::optional<Dive> dive;

  struct Events {
    std::string method;
    SummaryEvent touchdown, press_start, max_depression, takeoff, entry, landing;
    double event_time_sd_s = 0;
  };
  std::optional<Events> events;

  // The measured numbers (see the catalogue for their meaning and units).
  std::optional<Measured> takeoff_y_m, takeoff_vy_m_per_s, takeoff_vx_m_per_s, apex_height_m,
      apex_time_s, flight_frames_used, flight_frames, fitted_gravity_m_per_s2;
  std::optional<Measured> touchdown_vy_m_per_s, hurdle_apex_height_m;
  std::optional<Measured> contact_time_s, board_depression_m;
  // A dry-land jump: the flight's time (landing minus take-off), the rise
  // it gives (g T^2 / 8) and the CG's height at the landing above the
  // take-off's (what g T^2 / 8 assumes zero).
  std::optional<Measured> flight_time_s, flight_time_rise_m, landing_cg_offset_m;
  std::optional<Measured> entry_time_s, entry_distance_m;
  std::optional<bool> entry_predicted;
  std::optional<std::string> entry_point;
  std::optional<Measured> entry_body_angle_deg;
  std::optional<Measured> angular_momentum_kg_m2_per_s, angular_momentum_flight_spread,
      somersault_rate_deg_per_s;

  struct Landmarks {
    long lost_frames = 0;
    long substituted_samples = 0;
    std::vector<std::pair<std::string, long>> substituted_by_landmark;  // landmark, samples
  };
  std::optional<Landmarks> landmarks;

  // The simulated take-off (section "simulation").
  std::optional<Measured> simulated_takeoff_vy_m_per_s, simulated_takeoff_y_m, simulated_height_m,
      simulated_max_depression_m, simulated_takeoff_s;
  // The simulation against the video (simulation.check): the take-off
  // velocity's and the depression's relative errors, the take-off time's.
  std::optional<Measured> simulation_vy_error, simulation_time_error_s, simulation_depression_error;
  struct SimulationCheck {
    bool reproduces = false;
    std::string sentence;  // in plain words, for the report and the terminal
  };
  std::optional<SimulationCheck> simulation_check;
  // The timing optimisation (section "optimisation").
  std::optional<Measured> executed_height_m, optimised_height_m, height_gain_m;
  std::vector<double> optimised_shifts_s;
  /// The best timing in a coach's words ("Start the knee extension 0.01 s
  /// earlier: +2.7 cm of flight height."); empty without an optimisation.
  std::string timing_advice;

  struct Conclusion {
    std::string id, text, rule;
    bool final = false;
    /// The catalogue numbers the video's answers behind it were taken from.
    std::vector<std::string> rests_on;
  };
  struct Question {
    std::string id, text;
  };
  /// An open question whose answer alone would change the final conclusion:
  /// where yes and no would lead (empty id: no conclusion).
  struct DecidingQuestion {
    std::string id, text;
    std::string if_yes, if_yes_text, if_no, if_no_text;
    /// The video's answer too unsure to be used ("yes"/"no"; "" none), and its confidence.
    std::string video_leans;
    double video_confidence = 0;
  };
  struct Advice {
    std::string status;
    std::optional<std::string> final_conclusion, final_conclusion_text;
    std::vector<std::string> modules;
    std::vector<Conclusion> conclusions;
    int answers_from_video = 0;
    std::vector<Question> open_questions;
    std::vector<DecidingQuestion> deciding_questions;
  };
  std::optional<Advice> advice;

  struct History {
    std::string store, board;
    long earlier_dives = 0, earlier_flights = 0, earlier_hurdles = 0, min_dives = 0;
  };
  std::optional<History> history;

  std::vector<std::string> warnings;
  /// The numbers outside a diver's range (their value here is unknown).
  std::vector<WithheldNumber> withheld;

  /// summary.json's object, its keys in the catalogue's order.
  nlohmann::ordered_json ToJson() const;
  /// Reads summary.json's object; throws divelab::Error naming `where` for
  /// a key of the wrong type (keys it does not know are ignored).
  static DiveSummary FromJson(const nlohmann::ordered_json& j, const std::string& where);
  /// Reads a summary.json file; throws divelab::Error naming it when it is
  /// missing, damaged or not a summary.
  static DiveSummary Load(const std::filesystem::path& file);

  /// The stage's record; null when the summary has none.
  const StageRecord* Stage(std::string_view name) const;
  /// A dry-land jump (dive.surface: floor).
  bool OnFloor() const { return dive && dive->surface == "floor"; }
};

/// Where a number sits in summary.json.
enum class SummarySection {
  kTop,           // a key of the summary object itself
  kSimulation,    // "simulation"
  kOptimisation,  // "optimisation"
  kDerived,       // not stored: worked out from the others (shown in the session, stored per dive)
};
std::string_view SectionKey(SummarySection s);  // "" for kTop and kDerived

/// How a catalogue entry's value is written.
enum class FieldKind { kNumber, kCount, kFlag, kText };

/// What a number's plausible range depends on.
struct DiverContext {
  bool standing = false;  // a standing (press) take-off, not a hurdle
  double body_mass_kg = 70;
};

/// The values a human diver's dive can give, in the metric's units.
struct PlausibleRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool Holds(double v) const { return !std::isfinite(v) || (v >= min && v <= max); }
};

/// One entry of the metric catalogue.
struct MetricDef {
  std::string_view key;     // its JSON key in its section
  std::string_view sd_key;  // the key of its sd ("" when it has none)
  std::string_view label;   // as a person reads it, capitalised ("" for fields no table shows)
  std::string_view unit;    // as shown ("m", "m/s", "kg m²/s"; "" for none)
  int digits = 2;           // decimals shown (the sd gets one more)
  bool trends = false;      // charted across a session
  SummarySection section = SummarySection::kTop;
  FieldKind kind = FieldKind::kNumber;
  std::optional<Measured> DiveSummary::*number = nullptr;           // kNumber, kCount
  std::optional<bool> DiveSummary::*flag = nullptr;                 // kFlag
  std::optional<std::string> DiveSummary::*text = nullptr;          // kText
  std::optional<Measured> (*derive)(const DiveSummary&) = nullptr;  // kDerived
  /// The range a diver's value lies in (the default: any value is possible);
  /// `plausible_for`, when set, works it out for the diver instead.
  PlausibleRange plausible;
  PlausibleRange (*plausible_for)(const DiverContext&) = nullptr;
  /// For a derived number: the stored one withheld when it is implausible
  /// (the flight rise withholds the apex it is worked out from).
  std::string_view derived_from;

  /// The value (and sd) a summary holds for a number; nullopt when absent.
  std::optional<Measured> Of(const DiveSummary& s) const;
  /// The plausible range for this diver.
  PlausibleRange PlausibleFor(const DiverContext& diver) const {
    return plausible_for != nullptr ? plausible_for(diver) : plausible;
  }
  /// "1.23 ± 0.02 m", "–" when absent (`plain`: ASCII "+-" and units).
  std::string Format(const DiveSummary& s, bool plain = false) const;
};

/// The catalogue: every scalar of summary.json and the derived numbers, in
/// summary.json's order.
std::span<const MetricDef> MetricCatalogue();
/// The entry of a key ("contact_time_s", "simulation.height_m"); throws
/// divelab::InternalError for a key it does not hold.
const MetricDef& Metric(std::string_view key);
/// The entry of a key path, or null when the catalogue has none (for keys
/// read from a file).
const MetricDef* FindMetric(std::string_view key);
/// The entry of a DiveSummary field (`MetricOf(&DiveSummary::apex_height_m).key`).
const MetricDef& MetricOf(std::optional<Measured> DiveSummary::*field);

/// The headline table of a dive's report, in its order; a dry-land jump's
/// (`floor`) has the flight's rise two ways and no board.
std::span<const MetricDef* const> HeadlineMetrics(bool floor = false);
/// The numbers a session compares, in session.csv's column order.
std::span<const MetricDef* const> SessionMetrics();
/// The numbers `divelab analyze` prints at the end, in order (`floor`: a
/// dry-land jump's).
std::span<const MetricDef* const> TerminalMetrics(bool floor = false);

/// The numbers of `s` outside their plausible ranges, in catalogue order.
std::vector<WithheldNumber> ImplausibleNumbers(const DiveSummary& s, const DiverContext& diver);
/// Its key path ("optimisation.height_gain_m").
std::string MetricPath(const MetricDef& m);
/// A coach's sentence: what the number was, the range it should lie in,
/// and that it and what rests on it are withheld.
std::string WithheldSentence(const WithheldNumber& w);
/// Makes each withheld number unknown in `s` (its value and sd NaN: null in
/// summary.json) and records it in s.withheld (once per key).
/// Widens the sd of every length (m, m/s, m/s²; not g T²/8, the flight
/// time's) by the scale's relative sd,
/// and of an angular momentum by twice it: a scale known to 5 % (the
/// athlete's stature) makes a take-off velocity known to no better. Tags'
/// scales have no sd of their own (their reprojection is the check).
void WidenForScale(DiveSummary& s, double relative_sd);

void Withhold(DiveSummary& s, const std::vector<WithheldNumber>& numbers);
/// Whether `numbers` holds `key`.
bool IsWithheld(const std::vector<WithheldNumber>& numbers, std::string_view key);
/// The key paths the withheld numbers make unknown: each key, and for a
/// derived number the stored one it is worked out from.
std::vector<std::string> WithheldPaths(const std::vector<WithheldNumber>& numbers);

/// Every key path of summary.json that is not a catalogue number: the
/// record's structure ("stages.*.status", "advice.conclusions[].id"), for
/// the test that keeps the catalogue whole and for the README.
std::span<const std::string_view> SummaryRecordKeys();

}  // namespace divelab
