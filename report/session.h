// The session report: every dive of a batch in one table and one page, with
// the trends across the session per athlete and dive, the faults concluded
// most often, and a link to each dive's report. Read from the batch folder
// (session.json, each dive's batch.json and summary.json); changes nothing.
#pragma once

#include <filesystem>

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

}  // namespace divelab::report
