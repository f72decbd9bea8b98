// Observations: the knowledge base's questions answered from the video's
// kinematics (design: docs/observation-bindings.md).
//
// Each binding ties a question to a metric (an angle, a distance, a time), the
// moment it is taken (take-off, maximum depression, the aerial position, the
// entry, ...) and a threshold under which the fact is true. Thresholds are
// config keys (advise.observations.<fact>.<name>), each documented with its
// unit and source: the thesis's numbers where it gives them, coaching
// estimates (marked as such) elsewhere. Every observation carries its
// evidence (metric, value, threshold, time, frame) and a confidence that
// falls as the value nears the threshold (measured against the metric's
// uncertainty) and as the landmarks' confidence falls; a question whose
// observation is below advise.min_observation_confidence stays open.
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "advise/answers.h"
#include "core/config.h"
#include "core/dive_code.h"
#include "kinematics/kinematics.h"

namespace divelab::advise {

/// One threshold of a binding.
struct ThresholdSpec {
  std::string key;          // under advise.observations, e.g. "takeoff_knees_bent.knee_deg"
  double value = 0;         // the default
  double min = 0, max = 0;  // the plausible range a config may set
  std::string unit;         // deg, m, s, m/s, fraction
  std::string source;       // "thesis ...", "FINA ...", "estimate"
  std::string meaning;      // what the fact's answer is TRUE for
};

/// Every threshold the bindings use, in the order of configs/default.yaml.
const std::vector<ThresholdSpec>& ObservationThresholds();

/// The thresholds in effect (config section advise.observations).
struct ObservationOptions {
  std::map<std::string, double> thresholds;  // key -> value; every ThresholdSpec key
  ObservationOptions();                      // the defaults
  double at(const std::string& key) const;
  void Check() const;  // each within its plausible range; key: advise.observations.*
};
ObservationOptions ReadObservationOptions(const ConfigSection& root);

/// The diver's own earlier dives of the same dive code on the same board (from
/// the athlete store), for the questions that are relative to the diver's
/// usual performance ("lacks flight height", "as high as the usual hurdle").
struct DiverHistory {
  std::string athlete;
  std::string dive_code;  // "" = dives of unknown code, compared with each other
  std::string board;
  /// Per earlier dive; NaN where that dive did not show it.
  std::vector<double> flight_rise_m;  // CG rise from take-off to the apex
  std::vector<double> hurdle_drop_m;  // CG drop from the hurdle's apex to touchdown, v_td^2/2g
  /// Fewest earlier dives that make a "usual" (history.min_dives).
  int min_dives = 2;
  /// lacks_flight_height: TRUE below this fraction of the median rise.
  double flight_fraction_of_usual = 0.9;
  /// hurdle_height_usual: TRUE from the mean drop less max(1 sd, this).
  double hurdle_tolerance_m = 0.03;
};

/// The observations one analysed dive gives.
class VideoObservations : public ObservationSource {
 public:
  /// Measures every binding on `k`. `dive` (when known) answers the position
  /// questions and the number of somersaults exactly. `options` are used as
  /// they are (ReadObservationOptions checks a config's).
  /// With `history` (an athlete is named), the questions relative to the
  /// diver's usual performance are answered against it, and left open while it
  /// has fewer than min_dives dives; without it, lacks_flight_height falls
  /// back on a fixed take-off velocity.
  static VideoObservations Measure(const ObservationOptions& options,
                                   const kinematics::Kinematics& k,
                                   const DiverHistory* history = nullptr);

  /// Drops the observations whose metric rests on a withheld number (a
  /// catalogue path of summary.json, outside what a diver can make): their
  /// questions are then open, with the reason in not_measured().
  void WithholdResting(const std::vector<std::string>& withheld_metrics);
  /// The summary.json numbers (catalogue paths) an observation of `fact`
  /// is measured from; empty for facts read from joint angles and positions
  /// the catalogue does not hold.
  static const std::vector<std::string>& MetricsBehind(std::string_view fact);

  std::optional<Observation> Find(std::string_view fact) const override;
  const std::vector<Observation>& all() const { return observations_; }
  /// Facts with a binding that this recording could not measure, and why
  /// (the approach not in view, no kickout, the entry not seen, ...).
  const std::map<std::string, std::string>& not_measured() const { return not_measured_; }
  /// The facts this source has a binding for (measured or not).
  static const std::vector<std::string>& BoundFacts();

  /// {"observations": [...], "not_measured": {...}} in the format of
  /// JsonObservations (so `divelab advise --observations` reads it back).
  nlohmann::json ToJson() const;

 private:
  std::vector<Observation> observations_;
  std::map<std::string, std::string> not_measured_;
  friend class ObservationBuilder;
};

}  // namespace divelab::advise
