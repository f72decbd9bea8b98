// The athlete store: each analysed dive's key numbers, by athlete, dive code
// and board, so that the questions relative to a diver's usual performance can
// be answered against the diver's own earlier dives.
//
// A folder of per-athlete JSON files (<slug>-<hash>.json), not a database: the
// writes come from one analysis or one batch at a time (a lock file orders
// them), a file a coach can read, diff, back up and mend, and one athlete's
// corrupt file never hides the others. Each file is replaced atomically; a
// file that does not parse is an error naming it and is never reset.
#pragma once

#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "advise/observations.h"
#include "core/config.h"
#include "core/dive_summary.h"

namespace divelab::pipeline {

/// Config section `history`.
struct HistoryOptions {
  /// Use (and add to) the athlete store when an athlete is named.
  bool use = true;
  /// The store's folder ("" = $XDG_DATA_HOME/divelab/athletes, or
  /// ~/.local/share/divelab/athletes).
  std::filesystem::path store;
  /// Fewest earlier dives that make the diver's "usual".
  int min_dives = 2;
  /// lacks_flight_height: TRUE below this fraction of the usual flight rise.
  double flight_fraction_of_usual = 0.9;
  /// hurdle_height_usual: TRUE from the usual drop less max(1 sd, this).
  double hurdle_tolerance_m = 0.03;
  void Check() const;  // keys history.*
};
HistoryOptions ReadHistoryOptions(const ConfigSection& root,
                                  const std::filesystem::path& config_dir);
/// The store folder `options` name (the XDG default when none).
std::filesystem::path StoreFolder(const HistoryOptions& options);

/// One analysed dive in the store.
struct AthleteDive {
  std::string video_sha256;  // the key: re-analysing a video replaces its entry
  std::string video;
  std::string analysis;  // the analysis folder
  std::string session;   // the batch's session ("" for a single analysis)
  std::string athlete, dive_code, board, date;
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double flight_rise_m = kNaN;  // apex - take-off CG height
  double apex_height_m = kNaN;
  double takeoff_vy_m_per_s = kNaN;
  double touchdown_vy_m_per_s = kNaN;
  double hurdle_drop_m = kNaN;  // v_td^2 / 2g
  double contact_time_s = kNaN;
  double entry_distance_m = kNaN;

  nlohmann::ordered_json ToJson() const;
  /// Throws divelab::Error (input) naming `where` for a wrong field.
  static AthleteDive FromJson(const nlohmann::json& j, const std::string& where);
};

/// The board a dive's numbers are comparable on: the board file's name and,
/// when known, its height above the water.
std::string BoardKey(const std::string& board_file, double height_above_water_m);

/// The store's entry for an analysis (summary.json's numbers and board_key).
AthleteDive DiveFromSummary(const DiveSummary& summary, const std::filesystem::path& analysis_dir,
                            const std::string& session);

/// The athlete store in one folder.
class AthleteStore {
 public:
  explicit AthleteStore(std::filesystem::path folder) : folder_(std::move(folder)) {}
  const std::filesystem::path& folder() const { return folder_; }

  /// The file of `athlete`'s dives.
  std::filesystem::path FileOf(const std::string& athlete) const;
  /// `athlete`'s dives (none for a new athlete). Throws divelab::Error
  /// (input, naming the file) for a file that is not a store file.
  std::vector<AthleteDive> Dives(const std::string& athlete) const;
  /// Adds or replaces (same video) dives, under the store's lock; each
  /// athlete's file is rewritten atomically, its dives in a fixed order.
  void Record(const std::vector<AthleteDive>& dives) const;

  /// The earlier dives comparable with `dive`: the same athlete, dive code and
  /// board; not the same video nor the same session; not dated after it.
  advise::DiverHistory HistoryFor(const AthleteDive& dive, const HistoryOptions& options) const;

 private:
  std::filesystem::path folder_;
};

}  // namespace divelab::pipeline
