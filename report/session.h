// The session report: every dive of a batch in one table and one page, with
// the trends across the session per athlete and dive, the faults concluded
// most often, and a link to each dive's report. Read from the batch folder
// (session.json, each dive's batch.json and summary.json); changes nothing.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

namespace divelab::report {

struct SessionFiles {
  std::filesystem::path html, csv;
};

/// The session's data as the page and the CSV show it (rows in manifest
/// order; no clock times, so the same analyses give the same bytes).
nlohmann::ordered_json LoadSessionData(const std::filesystem::path& batch_dir);

/// Writes session.csv and session.html (self-contained, like report.html)
/// into `batch_dir`, each atomically.
SessionFiles WriteSessionReport(const std::filesystem::path& batch_dir);

/// The session as the served page polls it: LoadSessionData's, plus
/// `latest` (the dive analysed last, by its summary.json's time: its
/// headline numbers as the report prints them, and its advice; null before
/// the first), `columns` (the table's number columns and their decimals) and
/// `generation` (an opaque text that changes whenever anything else does).
nlohmann::ordered_json LoadLiveSessionData(const std::filesystem::path& batch_dir);

/// session.html as `divelab serve` serves it: the same page with the latest
/// dive large at its top and a script that polls `.divelab/live.json` beside
/// the page and redraws it. The assets are read once, when it is made (a
/// model error when they are missing).
class LiveSessionPage {
 public:
  LiveSessionPage();
  ~LiveSessionPage();
  /// The page for LoadLiveSessionData's `live_data`.
  std::string Render(const nlohmann::ordered_json& live_data) const;

 private:
  struct Assets;
  std::unique_ptr<const Assets> assets_;
};

}  // namespace divelab::report
