#include "report/session.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <map>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/data_path.h"
#include "core/error.h"
#include "core/input_file.h"
#include "pipeline/batch.h"
#include "report/report.h"
#include "report/report_internal.h"

namespace divelab::report {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// A JSON file of the batch folder; nullopt where there is none. A damaged
// one (cut short by a full disk, edited by hand) is an error naming the file
// and where the parser stopped, not a file that is silently not there.
std::optional<Json> ReadJson(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    return Json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("{} is damaged ({})", file.filename().string(), e.what()),
                {.file = file.string()});
  }
}

std::string Text(const Json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}

// "at 2:05.3": a take-off's time in the recording, as a video player shows it.
std::string RecordingTime(double s) {
  const double tenths = std::round(s * 10) / 10;
  return fmt::format("at {}:{:04.1f}", static_cast<long>(tenths) / 60,
                     tenths - 60.0 * static_cast<double>(static_cast<long>(tenths) / 60));
}

std::string Cell(const Json& v, int digits) {
  if (!v.is_number()) return "–";
  return fmt::format("{:.{}f}", v.get<double>(), digits);
}

}  // namespace

Json LoadSessionData(const fs::path& dir) {
  const pipeline::Session session = pipeline::ReadSessionJson(dir);
  Json rows = Json::array();
  std::map<std::string, Json> faults;
  std::map<std::pair<std::string, std::string>, size_t> groups;
  Json group_list = Json::array();
  int index = 0, done = 0, failed = 0, pending = 0;
  for (const pipeline::SessionEntry& e : session.entries) {
    ++index;
    const std::string& id = e.id;
    Json row{{"index", index},
             {"id", id},
             {"video", e.video.string()},
             {"athlete", e.athlete},
             {"dive", e.dive_code},
             {"date", e.date},
             {"notes", e.notes}};
    // A dive cut from a long recording (`divelab practice`): when, in it.
    row["recording_takeoff_s"] = e.window ? Json(e.window->takeoff_s) : Json(nullptr);
    // One dive's damaged record fails that dive's row only; the rest of the
    // session is still reported.
    std::optional<Json> record;
    std::optional<DiveSummary> summary;
    std::string damaged;
    try {
      record = ReadJson(dir / id / "batch.json");
      if (record) {
        if (const auto j = ReadJson(dir / id / "summary.json"))
          summary = DiveSummary::FromJson(*j, (dir / id / "summary.json").string());
      }
    } catch (const Error& e) {
      damaged = e.what();
      record.reset(), summary.reset();
    }
    const std::string status = !damaged.empty() ? "failed"
                               : record         ? Text(*record, "status")
                                                : "not analysed";
    row["status"] = status;
    row["stage"] = record ? Text(*record, "stage") : !damaged.empty() ? "report" : "";
    row["error_kind"] = record ? Text(*record, "error_kind") : !damaged.empty() ? "input" : "";
    row["message"] = record ? Text(*record, "message")
                     : !damaged.empty()
                         ? fmt::format(
                               "{}; delete {}/batch.json and run `divelab batch` "
                               "again with the same --out: it analyses that video again",
                               damaged, id)
                         : "";
    Json metrics = Json::object();
    row["final_conclusion"] = "";
    row["report"] = fs::exists(dir / id / "report.html") ? id + "/report.html" : "";
    if (status == "done" && summary) {
      ++done;
      const DiveSummary& s = *summary;
      if (row["athlete"] == "") row["athlete"] = s.athlete.value_or("");
      if (row["dive"] == "" && s.dive) row["dive"] = s.dive->code.value_or("");
      if (row["date"] == "") row["date"] = s.date.value_or("");
      for (const MetricDef* m : SessionMetrics()) {
        const auto v = m->Of(s);
        metrics[std::string(m->key)] = v ? JsonNumber(v->value) : Json(nullptr);
      }
      if (s.advice) {
        row["final_conclusion"] = s.advice->final_conclusion_text.value_or("");
        for (const auto& c : s.advice->conclusions) {
          if (c.id.empty()) continue;
          Json& f = faults[c.id];
          if (f.is_null())
            f = Json{{"id", c.id}, {"text", c.text}, {"count", 0}, {"dives", Json::array()}};
          f["count"] = f["count"].get<int>() + 1;
          f["dives"].push_back(id);
        }
      }
      const auto key =
          std::make_pair(row["athlete"].get<std::string>(), row["dive"].get<std::string>());
      if (!groups.contains(key)) {
        groups[key] = group_list.size();
        group_list.push_back({{"athlete", key.first}, {"dive", key.second}});
      }
      row["group"] = groups[key];
    } else if (status == "failed") {
      ++failed;
    } else {
      ++pending;
    }
    row["metrics"] = metrics;
    rows.push_back(row);
  }
  Json fault_list = Json::array();
  for (auto& [id, f] : faults) fault_list.push_back(f);
  std::stable_sort(fault_list.begin(), fault_list.end(), [](const Json& a, const Json& b) {
    return a["count"].get<int>() > b["count"].get<int>();
  });
  // One series per athlete and dive, over the session's order.
  Json charts = Json::array();
  Json x = Json::array();
  for (int i = 1; i <= index; ++i) x.push_back(i);
  for (const MetricDef* metric : SessionMetrics()) {
    const MetricDef& m = *metric;
    if (!m.trends) continue;
    const std::string key(m.key);
    Json series = Json::array();
    for (size_t g = 0; g < group_list.size(); ++g) {
      Json values = Json::array();
      for (const auto& r : rows) {
        values.push_back(r.contains("group") && r["group"] == g ? r["metrics"][key]
                                                                : Json(nullptr));
      }
      const auto& grp = group_list[g];
      std::string label = grp["athlete"].get<std::string>().empty()
                              ? "(no athlete)"
                              : grp["athlete"].get<std::string>();
      label += " · " + (grp["dive"].get<std::string>().empty() ? std::string("(dive unknown)")
                                                               : grp["dive"].get<std::string>());
      series.push_back({{"label", label}, {"values", values}});
    }
    charts.push_back({{"id", key},
                      {"title", std::string(m.label)},
                      {"unit", std::string(m.unit)},
                      {"x", x},
                      {"series", series}});
  }
  return Json{{"source", session.source.string()},
              {"counts",
               {{"videos", index}, {"done", done}, {"failed", failed}, {"not_analysed", pending}}},
              {"rows", rows},
              {"groups", group_list},
              {"faults", fault_list},
              {"charts", charts}};
}

namespace {

// One of report/web/'s scripts, to be inlined into a page.
std::string WebScript(const std::string& name, const char* what) {
  const std::string file = "report/web/" + name;
  std::string js = ReadInputFile(DataPath(file), what, "restore report/web/ from the repository",
                                 ErrorKind::kModel);
  if (js.find("</script") != std::string::npos)
    throw ModelError(file + " contains an end tag and cannot be inlined", {},
                     "restore report/web/ from the repository");
  return js;
}

std::string SessionCsv(const Json& d) {
  std::vector<std::string> header = {"index", "id",     "video", "athlete",    "dive",
                                     "date",  "status", "stage", "error_kind", "message"};
  for (const MetricDef* m : SessionMetrics()) header.emplace_back(m->key);
  header.insert(header.end(), {"final_conclusion", "notes", "report", "recording_takeoff_s"});
  CsvWriter w(header);
  for (const auto& r : d["rows"]) {
    std::vector<std::string> cells = {std::to_string(r["index"].get<int>())};
    for (const char* k :
         {"id", "video", "athlete", "dive", "date", "status", "stage", "error_kind", "message"})
      cells.push_back(CsvField(r[k].get<std::string>()));
    for (const MetricDef* m : SessionMetrics()) {
      const std::string key(m->key);
      const Json& v = r["metrics"].contains(key) ? r["metrics"][key] : Json(nullptr);
      cells.push_back(v.is_number() ? FormatNumber(v.get<double>()) : "");
    }
    for (const char* k : {"final_conclusion", "notes", "report"})
      cells.push_back(CsvField(r[k].get<std::string>()));
    const Json& at = r["recording_takeoff_s"];
    cells.push_back(at.is_number() ? FormatNumber(at.get<double>()) : "");
    w.AddCells(cells);
  }
  return w.text();
}

// The page; `live_script` non-empty: the page `divelab serve` serves, with
// the latest dive at its top and the script that polls for new data (the
// one address it may fetch: its own server's, `connect-src 'self'`).
std::string SessionHtml(const Json& d, const ReportAssets& assets, const std::string& script,
                        const std::string& live_script = "") {
  const bool live = !live_script.empty();
  const std::string data_script = JsonForScript(d);
  const std::string csp = fmt::format(
      "default-src 'none'; script-src {} {} {}{}; style-src 'unsafe-inline'; img-src data:; "
      "{}base-uri 'none'; form-action 'none'",
      CspHash(data_script), CspHash(assets.chart_js), CspHash(script),
      live ? " " + CspHash(live_script) : "", live ? "connect-src 'self'; " : "");
  const auto& c = d["counts"];
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">";
  h += "<meta http-equiv=\"Content-Security-Policy\" content=\"" + csp + "\">";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">";
  h += "<title>Session report</title><style>" + assets.chart_css + "</style><style>" +
       assets.report_css + "</style></head>";
  h += live ? "<body data-poll-ms=\"2000\">" : "<body>";
  h += "<header><h1>Session report</h1><nav><a href=\"#trends\">Trends</a> <a "
       "href=\"#dives\">Dives</a> <a href=\"#faults\">Faults</a></nav></header><main>";
  // Filled by live.js from the data (the same data it redraws from later).
  if (live)
    h += "<p id=\"recording\" class=\"recording\" hidden></p>"
         "<section id=\"latest\" class=\"latest\" aria-live=\"polite\"></section>";
  h += "<section id=\"summary\"><p>" + EscapeHtml(d["source"].get<std::string>()) + ": " +
       fmt::format("{} videos, {} analysed, {} failed", c["videos"].get<int>(),
                   c["done"].get<int>(), c["failed"].get<int>());
  if (c["not_analysed"].get<int>() > 0)
    h += fmt::format(", {} not analysed yet", c["not_analysed"].get<int>());
  h += ".</p></section>";
  h += "<section id=\"trends\"><h2>Trends across the session</h2><p>One line per athlete and "
       "dive; the x axis is the dive's place in the session.</p>";
  for (const auto& ch : d["charts"]) {
    h += "<figure class=\"chart\" id=\"chart-" + EscapeHtml(ch["id"].get<std::string>()) +
         "\"><figcaption>" + EscapeHtml(ch["title"].get<std::string>()) + " (" +
         EscapeHtml(ch["unit"].get<std::string>()) + ")</figcaption><div class=\"plot\"></div>" +
         "</figure>";
  }
  h += "</section><section id=\"dives\"><h2>Dives</h2><table><thead><tr><th>#</th><th>video</th>"
       "<th>athlete</th><th>dive</th><th>date</th><th>status</th>";
  for (const MetricDef* m : SessionMetrics())
    h += "<th>" + EscapeHtml(std::string(m->label)) + " (" + EscapeHtml(std::string(m->unit)) +
         ")</th>";
  h += "<th>advice</th></tr></thead><tbody>";
  for (const auto& r : d["rows"]) {
    const std::string status = r["status"].get<std::string>();
    h += "<tr class=\"" + EscapeHtml(status == "done" ? "done" : "failed") + "\">";
    h += fmt::format("<td>{}</td>", r["index"].get<int>());
    const std::string id = EscapeHtml(r["id"].get<std::string>());
    const std::string link = r["report"].get<std::string>();
    h += "<td>" + (link.empty() ? id : "<a href=\"" + EscapeHtml(link) + "\">" + id + "</a>");
    if (const Json& at = r["recording_takeoff_s"]; at.is_number())
      h += " <span class=\"at\">" + RecordingTime(at.get<double>()) + "</span>";
    h += "</td>";
    for (const char* k : {"athlete", "dive", "date"})
      h += "<td>" + EscapeHtml(r[k].get<std::string>()) + "</td>";
    std::string st = EscapeHtml(status);
    if (status == "failed")
      st += " in " + EscapeHtml(r["stage"].get<std::string>()) + ": " +
            EscapeHtml(r["message"].get<std::string>());
    h += "<td>" + st + "</td>";
    for (const MetricDef* m : SessionMetrics()) {
      const std::string key(m->key);
      const Json& v = r["metrics"].contains(key) ? r["metrics"][key] : Json(nullptr);
      h += "<td class=\"num\">" + Cell(v, m->digits) + "</td>";
    }
    h += "<td>" + EscapeHtml(r["final_conclusion"].get<std::string>()) + "</td></tr>";
  }
  h += "</tbody></table></section><section id=\"faults\"><h2>Faults concluded most often</h2>";
  if (d["faults"].empty()) {
    h += "<p>No fault was concluded in this session's analysed dives.</p>";
  } else {
    h += "<table><thead><tr><th>fault</th><th>dives</th><th>which</th></tr></thead><tbody>";
    for (const auto& f : d["faults"]) {
      std::string which;
      for (const auto& id : f["dives"])
        which += (which.empty() ? "" : ", ") + EscapeHtml(id.get<std::string>());
      h += "<tr><td>" + EscapeHtml(f["text"].get<std::string>()) + "</td><td class=\"num\">" +
           std::to_string(f["count"].get<int>()) + "</td><td>" + which + "</td></tr>";
    }
    h += "</tbody></table>";
  }
  h += "</section></main><footer>";
  h += live ? "Served by divelab serve from the session folder. <span id=\"live-status\" "
              "data-state=\"not run\">Live updates need the page's script.</span> "
            : "Made by divelab from the batch folder; opens offline, loads nothing. ";
  h += "<span id=\"self-check\" data-status=\"not run\">Self-check: needs the page's "
       "script.</span></footer>";
  h += "<script type=\"application/json\" id=\"session-data\">" + data_script + "</script>";
  h += "<script>" + assets.chart_js + "</script>";
  h += "<script>" + script + "</script>";
  if (live) h += "<script>" + live_script + "</script>";
  return h + "</body></html>\n";
}

}  // namespace

Json LoadLiveSessionData(const fs::path& dir) {
  Json d = LoadSessionData(dir);
  // The dive analysed last: the newest summary.json of a finished dive.
  std::optional<fs::file_time_type> newest;
  const Json* latest_row = nullptr;
  for (const Json& r : d["rows"]) {
    if (r["status"] != "done") continue;
    std::error_code ec;
    const auto t = fs::last_write_time(dir / r["id"].get<std::string>() / "summary.json", ec);
    if (ec || (newest && t < *newest)) continue;
    newest = t, latest_row = &r;
  }
  Json latest = nullptr;
  if (latest_row != nullptr) {
    const Json& r = *latest_row;
    const std::string id = r["id"].get<std::string>();
    try {
      const DiveSummary s = DiveSummary::Load(dir / id / "summary.json");
      Json numbers = Json::array();
      for (const MetricDef* m : HeadlineMetrics(s.OnFloor())) {
        if (!m->Of(s)) continue;
        numbers.push_back({{"key", std::string(m->key)},
                           {"label", std::string(m->label)},
                           {"text", m->Format(s)}});
      }
      std::string advice;
      if (s.advice && s.advice->final_conclusion_text) {
        advice = *s.advice->final_conclusion_text;
      } else if (s.advice) {
        advice = fmt::format(
            "No conclusion yet: {} question(s) the video could not answer; the report asks them.",
            s.advice->open_questions.size());
      } else {
        advice = "No advice: the consultation did not run (see the report).";
      }
      latest = {{"id", id},          {"index", r["index"]},          {"athlete", r["athlete"]},
                {"dive", r["dive"]}, {"report", r["report"]},        {"numbers", numbers},
                {"advice", advice},  {"warnings", s.warnings.size()}};
    } catch (const Error&) {
      // Rewritten or damaged since the table read it: its row says so on
      // the next poll; the panel waits for a readable one.
    }
  }
  d["latest"] = latest;
  Json columns = Json::array();
  for (const MetricDef* m : SessionMetrics())
    columns.push_back({{"key", std::string(m->key)}, {"digits", m->digits}});
  d["columns"] = columns;
  d["generation"] = CspHash(d.dump());
  // A live practice's recording (session.json's practice.live): outside the
  // generation, since it changes with every segment and redraws nothing else.
  d["recording"] = nullptr;
  try {
    std::ifstream in(dir / "session.json");
    const Json session = Json::parse(in);
    const Json* takes = nullptr;
    if (session.contains("practice") && session["practice"].is_object() &&
        session["practice"].contains("live"))
      takes = &session["practice"]["live"]["takes"];
    if (takes != nullptr && takes->is_array() && !takes->empty()) {
      const Json& t = takes->back();
      d["recording"] = {{"take", t.value("take", 0)},
                        {"recorded_s", t.value("duration_s", 0.0)},
                        {"ended_because", t.value("ended_because", std::string{})},
                        {"dives", session["entries"].size()}};
    }
  } catch (const std::exception&) {
    // Being rewritten: the next poll reads it.
  }
  return d;
}

struct LiveSessionPage::Assets {
  ReportAssets report = LoadReportAssets();
  std::string session_js = WebScript("session.js", "session report script");
  std::string live_js = WebScript("live.js", "live session script");
};

LiveSessionPage::LiveSessionPage() : assets_(std::make_unique<const Assets>()) {}
LiveSessionPage::~LiveSessionPage() = default;

std::string LiveSessionPage::Render(const Json& live_data) const {
  return SessionHtml(live_data, assets_->report, assets_->session_js, assets_->live_js);
}

SessionFiles WriteSessionReport(const fs::path& dir) {
  const Json d = LoadSessionData(dir);
  const ReportAssets assets = LoadReportAssets();
  const std::string script = WebScript("session.js", "session report script");
  SessionFiles files{dir / "session.html", dir / "session.csv"};
  WriteFileAtomically(files.csv, SessionCsv(d));
  WriteFileAtomically(files.html, SessionHtml(d, assets, script));
  return files;
}

}  // namespace divelab::report
