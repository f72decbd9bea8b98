// report.html: rendered here, not in the browser, so that the page reads
// without its script (and prints); the script only draws the charts, links
// evidence to times and checks the page against summary.json. Every text
// that comes from a file, a config or a user passes through EscapeHtml.
#include <openssl/evp.h>

#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/dive_summary.h"
#include "report/report.h"
#include "report/report_internal.h"

namespace divelab::report {
using Json = nlohmann::ordered_json;

std::string EscapeHtml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string JsonForScript(const Json& value) {
  // Inside <script type="application/json"> only "</script" and "<!--" can
  // end or confuse the element; escaping every <, > and & as \u00XX (valid
  // JSON inside strings, the only place they can occur) rules both out.
  const std::string text = value.dump(-1, ' ', false, Json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    if (c == '<')
      out += "\\u003c";
    else if (c == '>')
      out += "\\u003e";
    else if (c == '&')
      out += "\\u0026";
    else
      out += c;
  }
  return out;
}

namespace {

std::string E(const Json& j) {
  if (j.is_null()) return "";
  if (j.is_string()) return EscapeHtml(j.get<std::string>());
  return EscapeHtml(j.dump());
}

std::string Num(const Json& j, int digits) {
  if (!j.is_number()) return "–";
  const double v = j.get<double>();
  if (!std::isfinite(v)) return "–";
  return fmt::format("{:.{}f}", v, digits);
}

std::string Summary(const Json& d) {
  const Json& s = d["summary"];
  std::string h = "<section id=\"summary\"><h2>Summary</h2><dl class=\"facts\">";
  auto fact = [&](const char* label, const std::string& value_html) {
    h += fmt::format("<dt>{}</dt><dd>{}</dd>", label, value_html.empty() ? "–" : value_html);
  };
  fact("Athlete", E(s.value("athlete", Json())));
  const Json dive = s.value("dive", Json::object());
  std::string dive_text = E(dive.value("code", Json()));
  if (dive.contains("name") && !dive["name"].is_null()) dive_text += " · " + E(dive["name"]);
  fact("Dive", dive_text);
  if (dive.contains("approach")) fact("Take-off", E(dive["approach"]) + " (from the video)");
  if (dive.contains("aerial_position")) {
    std::string pos = E(dive["aerial_position"]);
    if (dive.value("aerial_position_matches_code", Json()).is_boolean())
      pos += dive["aerial_position_matches_code"].get<bool>() ? " — as the dive code says"
                                                              : " — not the dive code's position";
    fact("Position in the air", pos);
  }
  if (dive.contains("recognised") && dive["recognised"].is_object()) {
    const Json& r = dive["recognised"];
    auto number = [&](const char* key) {
      return r.value(key, Json()).is_number() ? r[key].get<double>() : 0.0;
    };
    std::string shown = E(r.value("description", Json())) +
                        fmt::format(
                            " ({:.2f} somersaults; confidence: somersaults {:.2f}, "
                            "direction {:.2f}, position {:.2f})",
                            number("somersaults_measured"), number("somersaults_confidence"),
                            number("direction_confidence"), number("position_confidence"));
    if (r.value("direction_matches_code", Json()) == Json(false) ||
        r.value("somersaults_matches_code", Json()) == Json(false))
      shown += " — not what the dive code says";
    else if (dive.value("code", Json()).is_string())
      shown += " — as the dive code says";
    fact("The video shows", shown);
  }
  const Json& b = d["board"];
  std::string board = E(b.value("file", Json()));
  if (b.contains("model")) board += " · model " + E(b["model"]);
  if (b.contains("fulcrum")) board += " · fulcrum " + E(b["fulcrum"]);
  if (b.contains("contact_m")) board += " · contact " + E(b["contact_m"]) + " m from the tip";
  if (b.contains("height_above_water_m") && b["height_above_water_m"] != "0")
    board += " · " + E(b["height_above_water_m"]) + " m above the water";
  fact("Board", board);
  fact("Date", E(s.value("date", Json())));
  fact("Video", E(s.value("video", Json())));
  h += "</dl>";

  h += "<table class=\"headline\"><thead><tr><th>Quantity</th><th>Value</th><th>± (1 sd)</th>"
       "<th>Unit</th></tr></thead><tbody>";
  for (const auto& row : d["headline"]) {
    const int digits = row["digits"].get<int>();
    const bool has = row["value"].is_number();
    h += fmt::format("<tr><th scope=\"row\">{}{}</th>", E(row["label"]),
                     row.contains("note") ? " <span class=\"note\">(" + E(row["note"]) + ")</span>"
                                          : std::string());
    if (has)
      h += fmt::format("<td class=\"num\" data-key=\"{}\" data-digits=\"{}\">{}</td>",
                       E(row["key"]), digits, Num(row["value"], digits));
    else
      h += "<td class=\"num missing\">not measured</td>";
    h += fmt::format("<td class=\"num sd\">{}</td><td>{}</td></tr>",
                     row["sd"].is_number() ? Num(row["sd"], digits + 1) : "", E(row["unit"]));
  }
  h += "</tbody></table>";
  if (d.contains("optimisation") && d["optimisation"].contains("height_gain_m"))
    h += fmt::format(
        "<p class=\"gain\">Better timing of the take-off actions could add "
        "<strong>{} cm</strong> of flight height on the simulated board (see "
        "<a href=\"#timing\">Timing</a>).{}</p>",
        Num(Json(100 * d["optimisation"]["height_gain_m"].get<double>()), 1),
        d["optimisation"].contains("advice") && d["optimisation"]["advice"].is_string()
            ? " " + E(d["optimisation"]["advice"].get<std::string>())
            : std::string());
  if (!d["warnings_plain"].empty()) {
    h += "<div class=\"warnings\"><h3>Before trusting the numbers</h3><ul>";
    for (const auto& w : d["warnings_plain"]) h += "<li>" + E(w) + "</li>";
    h += "</ul></div>";
  }
  if (!d["warnings"].empty()) {
    h += fmt::format(
        "<details class=\"all-warnings\"><summary>Every warning of the stages "
        "({})</summary><ul>",
        d["warnings"].size());
    for (const auto& w : d["warnings"]) h += "<li>" + E(w) + "</li>";
    h += "</ul></details>";
  }
  return h + "</section>";
}

std::string KeyFrames(const std::vector<KeyFrame>& frames) {
  std::string h = "<section id=\"key-frames\"><h2>Key frames</h2>";
  if (frames.empty()) {
    return h +
           "<p class=\"missing\">No key frames: the video was not available when the report "
           "was made (give it with --video).</p></section>";
  }
  h += "<p class=\"legend\">Skeleton coloured by confidence (green sure, red unsure); orange "
       "squares: points filled over a short gap; grey crosses: hidden far-side points taken "
       "from the near side; the white disc is the centre of mass; numbers are the near side's "
       "joint angles (°).</p><div class=\"frames\">";
  for (const auto& f : frames) {
    h += fmt::format(
        "<figure class=\"key-frame\" id=\"frame-{}\" data-time=\"{:.6f}\" data-frame=\"{}\">"
        "<img alt=\"{} (frame {})\" src=\"data:image/jpeg;base64,{}\"><figcaption>{} · "
        "t = {:.3f} s · frame {} · <a href=\"#plots\" data-goto-time=\"{:.6f}\">on the "
        "plots</a></figcaption></figure>",
        EscapeHtml(f.event), f.time_s, f.frame, EscapeHtml(f.label), f.frame, Base64(f.jpeg),
        EscapeHtml(f.label), f.time_s, f.frame, f.time_s);
  }
  return h + "</div></section>";
}

std::string ChartFigure(const Json& c) {
  const std::string note =
      c.contains("note") ? "<p class=\"legend\">" + E(c["note"]) + "</p>" : std::string();
  return fmt::format(
      "<figure class=\"chart\" id=\"chart-{0}\" data-chart=\"{0}\"><figcaption>{1}</figcaption>"
      "{2}<div class=\"plot\"></div></figure>",
      E(c["id"]), E(c["title"]), note);
}

std::string Plots(const Json& d) {
  std::string h =
      "<section id=\"plots\"><h2>Plots</h2><p class=\"legend\">Phases shaded; drag "
      "across a plot to zoom, double-click to zoom out; the values under the cursor "
      "show in each plot's legend.</p>";
  if (d["charts"].empty()) h += "<p class=\"missing\">No kinematics in this analysis.</p>";
  for (const auto& c : d["charts"])
    if (c["id"] != "timing") h += ChartFigure(c);
  return h + "</section>";
}

std::string Timing(const Json& d) {
  std::string h = "<section id=\"timing\"><h2>Timing</h2>";
  const Json& o = d["optimisation"];
  if (o.is_null()) {
    return h +
           "<p class=\"missing\">The timing optimisation was not run (--no-optimise, or the "
           "simulation failed).</p></section>";
  }
  h += fmt::format(
      "<p>Each movement pattern (arm swing, hip, knee, ankle) shifted in time on the simulated "
      "board, in steps of {} s, up to {} steps each way; the take-off state and the flight "
      "height of each timing, as ratios of the executed one (the form of the 1989 study's "
      "Tables 2-3 and 2-4).</p>",
      Num(o["step_s"], 3), E(o["steps_each_way"]));
  h += "<table class=\"timing\"><thead><tr><th>Timing</th><th>arm swing (s)</th><th>hip (s)</th>"
       "<th>knee (s)</th><th>ankle (s)</th><th>take-off CG y (m)</th><th>take-off vy "
       "(m/s)</th><th>height (m)</th><th>y ratio</th><th>vy ratio</th><th>height ratio</th>"
       "</tr></thead><tbody>";
  for (const auto& r : o["rows"]) {
    const std::string kind = r["kind"].get<std::string>();
    std::string name = E(r["name"]);
    if (name == "arm_swing") name = "arm swing";
    if (kind == "alone" && name != "whole sequence") name += " shifted alone";
    h += fmt::format("<tr class=\"{}\"><th scope=\"row\">{}</th>", EscapeHtml(kind), name);
    for (const char* p : {"arm_swing", "hip", "knee", "ankle"})
      h += "<td class=\"num\">" +
           (r["shifts_s"].contains(p) ? fmt::format("{:+.3f}", r["shifts_s"][p].get<double>())
                                      : std::string("–")) +
           "</td>";
    h += fmt::format(
        "<td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td "
        "class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td></tr>",
        Num(r["takeoff_y_m"], 3), Num(r["takeoff_vy_m_per_s"], 3), Num(r["height_m"], 3),
        Num(r["y_ratio"], 4), Num(r["vy_ratio"], 4), Num(r["height_ratio"], 4));
  }
  h += "</tbody></table><p class=\"legend\">A negative shift starts the action earlier.</p>";
  for (const auto& c : d["charts"])
    if (c["id"] == "timing") h += ChartFigure(c);
  return h + "</section>";
}

// A link from evidence to the key frame nearest its frame, or to the plots at its time.
std::string EvidenceLink(const Json& ev, const Json& events) {
  if (!ev.contains("time_s") || !ev["time_s"].is_number()) return "";
  const double t = ev["time_s"].get<double>();
  std::string target;
  double best = 0.06;  // a key frame within this of the evidence's time (s) is its picture
  for (const auto& e : events)
    if (std::abs(e["time_s"].get<double>() - t) < best) {
      best = std::abs(e["time_s"].get<double>() - t);
      target = e["id"].get<std::string>();
    }
  std::string h = fmt::format("<a href=\"#plots\" data-goto-time=\"{:.6f}\">t = {:.3f} s", t, t);
  if (ev.contains("frame")) h += ", frame " + E(ev["frame"]);
  h += "</a>";
  if (!target.empty())
    h += fmt::format(" · <a href=\"#frame-{}\">key frame</a>", EscapeHtml(target));
  return h;
}

std::string Advice(const Json& d) {
  std::string h = "<section id=\"advice\"><h2>Advice</h2>";
  const Json& a = d["advice"];
  if (a.is_null()) return h + "<p class=\"missing\">The consultation was not run.</p></section>";
  const Json& conclusions = a.value("conclusions", Json::array());
  if (conclusions.empty()) h += "<p>The rule base reached no conclusion from what is known.</p>";
  for (const auto& c : conclusions) {
    h += fmt::format(
        "<article class=\"conclusion{}\"><h3>{}</h3><p class=\"rule\">rule {} · "
        "module {}</p>",
        c.value("final", false) ? " final" : "", E(c["text"]), E(c.value("rule", Json())),
        E(c.value("module", Json())));
    for (const auto& adv : c.value("advice", Json::array()))
      h += "<p class=\"advice-text\">" + E(adv["text"]) + "</p>";
    // The measured numbers the video's answers behind it came from.
    const Json& summary_advice = d["summary"].value("advice", Json::object());
    for (const auto& sc : summary_advice.value("conclusions", Json::array())) {
      if (sc.value("id", "") != c.value("id", "") || sc.value("rests_on", Json::array()).empty())
        continue;
      std::vector<std::string> labels;
      for (const auto& key : sc["rests_on"]) {
        // A key this divelab does not know (a summary from another version)
        // is shown as it is.
        const std::string k = key.is_string() ? key.get<std::string>() : key.dump();
        const MetricDef* m = FindMetric(k);
        labels.push_back(EscapeHtml(m != nullptr && !m->label.empty() ? std::string(m->label) : k));
      }
      h += "<p class=\"rests-on\">Rests on these numbers from the video: " +
           fmt::format("{}", fmt::join(labels, "; ")) + ".</p>";
      break;
    }
    h += "</article>";
  }
  // The answers the video gave, with their evidence.
  std::map<std::string, std::string> question_text;
  const Json texts = d.value("question_texts", Json::object());
  for (const auto& [id, text] : texts.items()) question_text[id] = text.get<std::string>();
  for (const auto& f : a.value("facts", Json::array()))
    question_text[f.value("id", "")] = f.value("text", "");
  const Json& obs = d["observations"];
  if (obs.is_object() && obs.contains("observations") && !obs["observations"].empty()) {
    h += "<h3>Answered from the video</h3><table class=\"evidence\"><thead><tr><th>Question</th>"
         "<th>Answer</th><th>Measured</th><th>Value</th><th>Threshold</th><th>When</th>"
         "<th>Confidence</th></tr></thead><tbody>";
    for (const auto& o : obs["observations"]) {
      const std::string fact = o.value("fact", "");
      const Json ev = o.value("evidence", Json::object());
      const auto qt = question_text.find(fact);
      h += fmt::format(
          "<tr id=\"evidence-{}\"><td>{}</td><td>{}</td><td>{}</td><td class=\"num\">{}</td><td "
          "class=\"num\">{}</td><td>{}</td><td class=\"num\">{}</td></tr>",
          EscapeHtml(fact), EscapeHtml(qt != question_text.end() ? qt->second : fact),
          E(o.value("value", Json())), E(ev.value("metric", Json())),
          Num(ev.value("value", Json()), 3), Num(ev.value("threshold", Json()), 3),
          EvidenceLink(ev, d["events"]), Num(o.value("confidence", Json()), 2));
    }
    h += "</tbody></table>";
  }
  const Json& s = d["summary"];
  if (s.contains("advice") && s["advice"].contains("deciding_questions") &&
      !s["advice"]["deciding_questions"].empty()) {
    const Json& deciding = s["advice"]["deciding_questions"];
    h += "<h3>What would decide the advice</h3><p>Each of these, answered alone, changes the "
         "conclusion above";
    if (deciding.size() > 3)
      h += fmt::format(" (the first three of {}; all are in summary.json)", deciding.size());
    h += ":</p><ul class=\"deciding\">";
    auto outcome = [](const Json& text) {
      return text.is_string() ? E(text) : std::string("no conclusion");
    };
    for (size_t i = 0; i < std::min<size_t>(deciding.size(), 3); ++i) {
      const Json& q = deciding[i];
      const Json leans = q.value("video_leans", Json());
      const std::string video =
          leans.is_string() ? fmt::format(" (the video leans {}, confidence {}: too unsure to use)",
                                          E(leans), Num(q.value("video_confidence", Json()), 2))
                            : "";
      h += fmt::format("<li><code>{}</code> {}{}<br>yes: {}; no: {}</li>", E(q.value("id", Json())),
                       E(q.value("text", Json())), video, outcome(q.value("if_yes_text", Json())),
                       outcome(q.value("if_no_text", Json())));
    }
    h += "</ul>";
  }
  if (s.contains("advice") && s["advice"].contains("open_questions") &&
      !s["advice"]["open_questions"].empty()) {
    h += "<h3>Open questions</h3><p>The video cannot tell these; answer them in an answers file "
         "(--answers) or at the terminal (--interactive) and re-run the advice:</p><ul "
         "class=\"open\">";
    for (const auto& q : s["advice"]["open_questions"])
      h += fmt::format("<li><code>{}</code> {}</li>", E(q.value("id", Json())),
                       E(q.value("text", Json())));
    h += "</ul>";
  }
  if (obs.is_object() && obs.contains("not_measured") && !obs["not_measured"].empty()) {
    h += "<details><summary>Why the video could not answer the others</summary><ul>";
    for (const auto& [fact, why] : obs["not_measured"].items())
      h += fmt::format("<li><code>{}</code>: {}</li>", EscapeHtml(fact), E(why));
    h += "</ul></details>";
  }
  if (!d["glossary"].empty()) {
    h += "<h3>Terms used in the advice</h3><div class=\"glossary\">";
    for (const auto& g : d["glossary"]) {
      h += fmt::format("<article class=\"term\" id=\"term-{}\"><h4>{}</h4><p>{}</p>", E(g["id"]),
                       E(g.value("term", Json())), E(g.value("text", Json())));
      // The SVG is built here from shipped angles, its texts escaped there.
      if (g.contains("illustration_svg") && g["illustration_svg"].is_string())
        h += "<div class=\"ideal\">" + g["illustration_svg"].get<std::string>() + "</div>";
      h += "</article>";
    }
    h += "</div>";
  }
  return h + "</section>";
}

std::string Run(const Json& d) {
  const Json& r = d["run"];
  std::string h = "<section id=\"run\"><h2>Run</h2><dl class=\"facts\">";
  h += "<dt>divelab</dt><dd>" + E(r["divelab_version"]) + "</dd>";
  h += "<dt>Video</dt><dd>" + E(r["video"]) + "<br><code>sha256 " + E(r["video_sha256"]) +
       "</code></dd></dl>";
  h += "<table class=\"stages\"><thead><tr><th>Stage</th><th>Status</th><th>Time (s)</th>"
       "<th>Detail</th></tr></thead><tbody>";
  for (const auto& [name, st] : r["stage_status"].items())
    h += fmt::format("<tr><td>{}</td><td>{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
                     EscapeHtml(name), E(st.value("status", Json())),
                     Num(st.value("seconds", Json()), 2), E(st.value("detail", Json())));
  h += "</tbody></table><details><summary>Input and output files with their SHA-256</summary>"
       "<table class=\"hashes\"><tbody>";
  for (const auto& st : r["stages"]) {
    for (const char* part : {"inputs", "files"})
      for (const auto& [file, hash] : st[part].items())
        h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td><code>{}</code></td></tr>",
                         E(st["stage"]), part, EscapeHtml(file), E(hash));
  }
  h += "</tbody></table></details>";
  h += "<details><summary>The configuration used (run.yaml)</summary><pre class=\"config\">" +
       E(r["config_yaml"]) + "</pre></details>";
  return h + "</section>";
}

}  // namespace

// 'sha256-…' of a script, for the page's Content-Security-Policy: only the
// scripts written here run, even if some text escaped its escaping.
std::string CspHash(std::string_view script) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_Digest(script.data(), script.size(), digest, &n, EVP_sha256(), nullptr);
  return "'sha256-" + Base64({reinterpret_cast<const char*>(digest), n}) + "'";
}

std::string RenderReportHtml(const Json& data, const std::vector<KeyFrame>& key_frames,
                             const ReportAssets& assets) {
  const Json& s = data["summary"];
  const Json dive = s.value("dive", Json::object());
  std::string title = "Dive report";
  if (dive.contains("code") && dive["code"].is_string())
    title += " · " + dive["code"].get<std::string>();
  if (s.contains("athlete") && s["athlete"].is_string())
    title += " · " + s["athlete"].get<std::string>();
  const std::string data_script = JsonForScript(data);
  const std::string csp = fmt::format(
      "default-src 'none'; script-src {} {} {}; style-src 'unsafe-inline'; img-src data:; "
      "base-uri 'none'; form-action 'none'",
      CspHash(data_script), CspHash(assets.chart_js), CspHash(assets.report_js));
  std::string h;
  h.reserve(1 << 20);
  h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">";
  h += "<meta http-equiv=\"Content-Security-Policy\" content=\"" + csp + "\">";
  h += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">";
  h +=
      "<meta name=\"generator\" content=\"divelab " + E(s.value("divelab_version", Json())) + "\">";
  h += "<title>" + EscapeHtml(title) + "</title>";
  h += "<style>" + assets.chart_css + "</style><style>" + assets.report_css +
       "</style></head><body>";
  h += "<header><h1>" + EscapeHtml(title) +
       "</h1><nav><a href=\"#summary\">Summary</a> "
       "<a href=\"#key-frames\">Key frames</a> <a href=\"#plots\">Plots</a> <a "
       "href=\"#timing\">Timing</a> <a href=\"#advice\">Advice</a> <a href=\"#run\">Run</a>"
       "</nav></header><main>";
  h += Summary(data);
  h += KeyFrames(key_frames);
  h += Plots(data);
  h += Timing(data);
  h += Advice(data);
  h += Run(data);
  h += "</main><footer>Made by divelab from the analysis folder; opens offline, loads nothing. "
       "<span id=\"self-check\" data-status=\"not run\">Self-check: needs the page's script."
       "</span></footer>";
  // The data, the charting library and the page's script, each hashed into the CSP above.
  h += "<script type=\"application/json\" id=\"report-data\">" + data_script + "</script>";
  h += "<script>" + assets.chart_js + "</script>";
  h += "<script>" + assets.report_js + "</script>";
  h += "</body></html>\n";
  return h;
}

}  // namespace divelab::report
