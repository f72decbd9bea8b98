#include "digitize/import.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"
#include "core/input_file.h"
#include "core/numeric.h"

namespace divelab::digitize {

namespace {

const Eigen::Vector3d kMissing(kNaN, kNaN, kNaN);

std::vector<std::string> Split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, sep)) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    std::size_t b = 0;
    while (b < cell.size() && cell[b] == ' ') ++b;
    out.push_back(cell.substr(b));
  }
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

// `ends_cut`, when given, is set when the last line has no line break: an
// export cut off mid-row (a full disk, a copy stopped early) looks like that.
std::vector<std::string> Lines(const std::filesystem::path& path, bool* ends_cut = nullptr) {
  // Lines end in LF, CRLF or (old Mac exports) a lone CR.
  const std::string text = ReadInputFile(path, "landmark file", "check the path");
  if (ends_cut != nullptr) *ends_cut = !text.empty() && text.back() != '\n' && text.back() != '\r';
  std::vector<std::string> lines;
  std::string line;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n' || c == '\r') {
      lines.push_back(line);
      line.clear();
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
    } else {
      line += c;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

double Number(const std::string& cell, const std::string& file, int line, const std::string& what) {
  if (cell.empty()) return kNaN;
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str() || *end != '\0' || std::isnan(v)) {
    throw Error(fmt::format("`{}` is not a number ({})", cell, what), {.file = file, .line = line},
                "cells hold numbers; leave a cell empty for a missing value");
  }
  return v;
}

// A frame number cell: whole, 0..kMaxFrame (a blank or huge cell must not
// reach the cast to long).
long FrameNumber(const std::string& cell, const std::string& file, int line,
                 const std::string& what) {
  const auto frame = AsFrameNumber(Number(cell, file, line, what));
  if (!frame) {
    throw Error(fmt::format("{} must be a whole number in 0..{}, got '{}'", what, kMaxFrame, cell),
                {.file = file, .line = line, .key = what}, "number the frames from 0");
  }
  return *frame;
}

// A time column's values must fit the unit its header names: the median
// step between rows is a frame interval (kShortestFrameIntervalS ..
// kLongestFrameIntervalS). Milliseconds under a "(s)" header step by 10 "s"
// at 100 fps; seconds under "(ms)" by 10 us of a millisecond.
void CheckKinoveaTimeUnit(const std::vector<double>& time_s, bool header_seconds,
                          const std::string& file, int header_line) {
  const double step_s = MedianFrameInterval(time_s);
  if (!std::isfinite(step_s) ||
      (step_s >= kShortestFrameIntervalS && step_s <= kLongestFrameIntervalS))
    return;
  const char* unit = header_seconds ? "s" : "ms";
  const char* likely = header_seconds ? "milliseconds" : "seconds";
  throw Error(fmt::format("the times step by {:g} {} per row, which is no camera's frame interval "
                          "(the header says {}): are they in {}?",
                          header_seconds ? step_s : step_s * 1000, unit, unit, likely),
              {.file = file, .line = header_line, .key = "Time"},
              fmt::format("name the time column's unit as the values are: `Time ({})`",
                          header_seconds ? "ms" : "s"));
}

}  // namespace

ImportFormat ParseImportFormat(const std::string& name) {
  if (name == "trc") return ImportFormat::kTrc;
  if (name == "dlc") return ImportFormat::kDeepLabCut;
  if (name == "kinovea") return ImportFormat::kKinovea;
  if (name == "csv") return ImportFormat::kCsv;
  throw Error(fmt::format("unknown import format `{}`", name), {.key = "--format"},
              "use trc, dlc, kinovea or csv");
}

void ImportOptions::Check() const {
  if (!(plane_forward.norm() > 0)) throw Error("must not be zero", {.key = "import.plane.forward"});
  if (!(plane_up.norm() > 0)) throw Error("must not be zero", {.key = "import.plane.up"});
  if (std::abs(plane_forward.normalized().dot(plane_up.normalized())) > 0.99) {
    throw Error("forward and up are (nearly) parallel", {.key = "import.plane.up"});
  }
  if (frame_rate_hz < 0) throw Error("must be >= 0", {.key = "import.frame_rate_hz"});
  if (!(min_confidence >= 0 && min_confidence <= 1)) {
    throw Error("must be in [0, 1]", {.key = "import.min_confidence"});
  }
  if (!units.empty() && units != "m" && units != "cm" && units != "mm" && units != "px") {
    throw Error(fmt::format("unknown unit `{}`", units), {.key = "import.units"},
                "use m, cm, mm or px (or leave it out)");
  }
}

ImportOptions ReadImportOptions(const ConfigSection& root) {
  const ConfigSection s = root.Section("import");
  ImportOptions o;
  auto vec3 = [&](const ConfigSection& sec, const char* key, const Eigen::Vector3d& def) {
    const auto v = sec.GetDoubleList(key, {def.x(), def.y(), def.z()});
    if (v.size() != 3) throw Error("needs three values [x, y, z]", {.key = sec.Path(key)});
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  const ConfigSection plane = s.Section("plane");
  o.plane_origin = vec3(plane, "origin", o.plane_origin);
  o.plane_forward = vec3(plane, "forward", o.plane_forward);
  o.plane_up = vec3(plane, "up", o.plane_up);
  o.frame_rate_hz = s.GetDouble("frame_rate_hz", o.frame_rate_hz);
  o.min_confidence = s.GetDouble("min_confidence", o.min_confidence);
  o.units = s.GetString("units", o.units);
  o.Check();
  return o;
}

const std::vector<Eigen::Vector3d>* PointData::Find(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return &points[i];
  }
  return nullptr;
}

PointData ReadTrc(const std::filesystem::path& path) {
  // OpenSim's marker format: a file-type line, a line of keys and one of
  // values (DataRate ... Units ...), the marker names (one per three
  // columns after Frame# and Time), the X/Y/Z sub-header, then the data.
  bool ends_cut = false;
  const auto lines = Lines(path, &ends_cut);
  const std::string file = path.string();
  if (lines.size() < 6 || lines[0].rfind("PathFileType", 0) != 0) {
    throw Error("not a TRC file (no PathFileType header)", {.file = file, .line = 1},
                "export the markers from OpenSim / Pose2Sim as .trc");
  }
  PointData d;
  d.source = file;
  d.three_d = true;
  const auto keys = Split(lines[1], '\t'), values = Split(lines[2], '\t');
  for (std::size_t i = 0; i < keys.size() && i < values.size(); ++i) {
    if (keys[i] == "Units") {
      if (values[i] == "mm") {
        d.to_metres = 0.001;
      } else if (values[i] == "cm") {
        d.to_metres = 0.01;
      } else if (values[i] != "m") {
        throw Error(fmt::format("unknown units `{}`", values[i]), {.file = file, .line = 3},
                    "TRC units are m, cm or mm");
      }
    }
  }
  const auto header = Split(lines[3], '\t');
  if (header.size() < 3 || header[0] != "Frame#") {
    throw Error("the marker-name line must start with Frame# and Time", {.file = file, .line = 4});
  }
  for (std::size_t c = 2; c < header.size(); c += 3) {
    if (header[c].empty()) continue;
    if (std::find(d.names.begin(), d.names.end(), header[c]) != d.names.end()) {
      throw Error(fmt::format("marker `{}` is named twice", header[c]),
                  {.file = file, .line = 4, .key = header[c]},
                  "give each marker its own name in the exporting program");
    }
    d.names.push_back(header[c]);
  }
  d.points.assign(d.names.size(), {});
  d.confidence.assign(d.names.size(), {});
  const std::size_t full_row = 2 + 3 * d.names.size();
  for (std::size_t li = 5; li < lines.size(); ++li) {
    if (lines[li].find_first_not_of(" \t") == std::string::npos) continue;
    const int line = static_cast<int>(li) + 1;
    const auto cells = Split(lines[li], '\t');
    if (cells.size() < 2)
      throw Error("a data row needs Frame# and Time", {.file = file, .line = line});
    // A row may leave its last markers out (not seen), but not half a marker;
    // and a short last row without a line break is a file cut off.
    const bool last = li + 1 == lines.size();
    if (cells.size() < full_row && ((cells.size() - 2) % 3 != 0 || (last && ends_cut))) {
      throw Error(fmt::format("the row has {} values where the header's {} markers need {}: the "
                              "file is cut off or damaged",
                              cells.size(), d.names.size(), full_row),
                  {.file = file, .line = line},
                  "export the markers again, or delete the incomplete last row");
    }
    d.frame.push_back(FrameNumber(cells[0], file, line, "Frame#"));
    d.time_s.push_back(Number(cells[1], file, line, "Time"));
    for (std::size_t m = 0; m < d.names.size(); ++m) {
      Eigen::Vector3d p = kMissing;
      const std::size_t c = 2 + 3 * m;
      if (c + 2 < cells.size()) {
        p = {Number(cells[c], file, line, d.names[m] + " X"),
             Number(cells[c + 1], file, line, d.names[m] + " Y"),
             Number(cells[c + 2], file, line, d.names[m] + " Z")};
      }
      d.points[m].push_back(p);
      d.confidence[m].push_back(std::isfinite(p.x()) ? 1.0 : 0.0);
    }
  }
  if (d.time_s.empty()) throw Error("the TRC file has no data rows", {.file = file});
  return d;
}

PointData ReadDeepLabCut(const std::filesystem::path& path, const ImportOptions& options) {
  // Three header rows (scorer, bodyparts, coords = x, y, likelihood), then
  // one row per frame starting with the frame index; image pixels.
  const auto lines = Lines(path);
  const std::string file = path.string();
  if (lines.size() < 4) throw Error("not a DeepLabCut CSV (too few lines)", {.file = file});
  const auto parts = Split(lines[1], ','), coords = Split(lines[2], ',');
  if (parts.empty() || parts[0] != "bodyparts" || coords.empty() || coords[0] != "coords") {
    throw Error("not a DeepLabCut CSV: the second and third rows must be `bodyparts` and `coords`",
                {.file = file, .line = 2}, "export the predictions as CSV from DeepLabCut");
  }
  if (!(options.frame_rate_hz > 0)) {
    throw Error("a DeepLabCut file has no times", {.key = "import.frame_rate_hz"},
                "set import.frame_rate_hz to the video's frame rate");
  }
  PointData d;
  d.source = file;
  d.pixels = true;
  std::vector<std::array<int, 3>> cols;  // x, y, likelihood columns per name
  for (std::size_t c = 1; c < parts.size(); ++c) {
    auto it = std::find(d.names.begin(), d.names.end(), parts[c]);
    std::size_t k = static_cast<std::size_t>(it - d.names.begin());
    if (it == d.names.end()) {
      d.names.push_back(parts[c]);
      cols.push_back({-1, -1, -1});
    }
    const std::string& what = c < coords.size() ? coords[c] : "";
    const int slot = what == "x" ? 0 : what == "y" ? 1 : what == "likelihood" ? 2 : -1;
    if (slot < 0) {
      throw Error(fmt::format("unknown coordinate `{}` in column {}", what, c + 1),
                  {.file = file, .line = 3});
    }
    int& column = cols[k][static_cast<std::size_t>(slot)];
    if (column >= 0) {
      throw Error(fmt::format("`{}` {} is given twice (columns {} and {})", parts[c], what,
                              column + 1, c + 1),
                  {.file = file, .line = 2, .key = parts[c]},
                  "give each body part its own name in DeepLabCut's config");
    }
    column = static_cast<int>(c);
  }
  d.points.assign(d.names.size(), {});
  d.confidence.assign(d.names.size(), {});
  for (std::size_t li = 3; li < lines.size(); ++li) {
    if (lines[li].empty()) continue;
    const int line = static_cast<int>(li) + 1;
    const auto cells = Split(lines[li], ',');
    const long frame = FrameNumber(cells[0], file, line, "frame index");
    d.frame.push_back(frame);
    d.time_s.push_back(static_cast<double>(frame) / options.frame_rate_hz);
    for (std::size_t k = 0; k < d.names.size(); ++k) {
      auto cell = [&](int c) -> double {
        return c >= 0 && static_cast<std::size_t>(c) < cells.size()
                   ? Number(cells[static_cast<std::size_t>(c)], file, line, d.names[k])
                   : kNaN;
      };
      const double x = cell(cols[k][0]), y = cell(cols[k][1]);
      const double l = cols[k][2] >= 0 ? cell(cols[k][2]) : 1.0;
      const bool ok = std::isfinite(x) && std::isfinite(y) && l >= options.min_confidence;
      d.points[k].push_back(ok ? Eigen::Vector3d(x, y, 0) : kMissing);
      d.confidence[k].push_back(ok ? l : 0.0);
    }
  }
  return d;
}

PointData ReadKinovea(const std::filesystem::path& path, const ImportOptions& options) {
  // Kinovea's spreadsheet export of trajectories, as a CSV: a header row with
  // a time column (`Time`, `Time (ms)` or `Time (s)`) and two columns per
  // point, `<name>/X` and `<name>/Y` (also `<name> X`), the units in the
  // header's parentheses: px, or a calibrated unit (m, cm, mm). Comment lines
  // start with '#'.
  const auto lines = Lines(path);
  const std::string file = path.string();
  std::size_t h = 0;
  while (h < lines.size() && (lines[h].empty() || lines[h][0] == '#')) ++h;
  if (h == lines.size()) throw Error("empty Kinovea export", {.file = file});
  const char sep =
      lines[h].find(';') != std::string::npos && lines[h].find(',') == std::string::npos ? ';'
                                                                                         : ',';
  const auto header = Split(lines[h], sep);
  if (header.empty() || header[0].rfind("Time", 0) != 0) {
    throw Error("the first column of a Kinovea export must be the time",
                {.file = file, .line = static_cast<int>(h) + 1},
                "export the trajectories to a spreadsheet (CSV) from Kinovea");
  }
  const bool seconds = header[0].find("(s)") != std::string::npos;
  const double time_scale = seconds ? 1.0 : 0.001;
  PointData d;
  d.source = file;
  std::vector<std::pair<int, int>> cols;
  std::string file_unit;  // the coordinates' one unit
  const int header_line = static_cast<int>(h) + 1;
  for (std::size_t c = 1; c < header.size(); ++c) {
    std::string name = header[c];
    std::string unit;
    if (const auto open = name.find('('); open != std::string::npos) {
      unit = name.substr(open + 1, name.find(')', open) - open - 1);
      name = name.substr(0, open);
      while (!name.empty() && name.back() == ' ') name.pop_back();
    }
    if (name.size() < 3) continue;
    const char axis = static_cast<char>(std::toupper(static_cast<unsigned char>(name.back())));
    const char gap = name[name.size() - 2];
    if ((axis != 'X' && axis != 'Y') || (gap != '/' && gap != ' ' && gap != '.' && gap != '_')) {
      throw Error(fmt::format("column `{}` is not <point>/X or <point>/Y", header[c]),
                  {.file = file, .line = static_cast<int>(h) + 1});
    }
    name = name.substr(0, name.size() - 2);
    if (unit.empty()) {
      // Metres are not assumed: a pixel or centimetre export read as metres
      // gives a body 100 times its size with no error.
      if (options.units.empty()) {
        throw Error(fmt::format("column `{}` does not say its unit", header[c]),
                    {.file = file, .line = header_line, .key = header[c]},
                    "export with units in the header (Kinovea writes `(px)`, `(m)`, ...), or "
                    "set import.units to m, cm, mm or px");
      }
      unit = options.units;
    }
    if (!file_unit.empty() && unit != file_unit) {
      throw Error(fmt::format("column `{}` is in {} where the earlier columns are in {}", header[c],
                              unit, file_unit),
                  {.file = file, .line = header_line, .key = header[c]},
                  "export every trajectory in one unit");
    }
    file_unit = unit;
    if (unit == "m") {
      d.to_metres = 1.0;
    } else if (unit == "cm") {
      d.to_metres = 0.01;
    } else if (unit == "mm") {
      d.to_metres = 0.001;
    } else if (unit == "px" || unit == "pixels") {
      d.pixels = true;
    } else if (!unit.empty()) {
      throw Error(fmt::format("unknown unit `{}` in column `{}`", unit, header[c]),
                  {.file = file, .line = static_cast<int>(h) + 1, .key = header[c]},
                  "Kinovea units divelab reads: px, m, cm, mm (calibrate the video in Kinovea "
                  "in one of them, or export pixels and pass --calibration)");
    }
    auto it = std::find(d.names.begin(), d.names.end(), name);
    if (it == d.names.end()) {
      d.names.push_back(name);
      cols.emplace_back(-1, -1);
      it = d.names.end() - 1;
    }
    auto& slot = cols[static_cast<std::size_t>(it - d.names.begin())];
    int& column = axis == 'X' ? slot.first : slot.second;
    if (column >= 0) {
      throw Error(
          fmt::format("`{}` {} is given twice (columns {} and {})", name, axis, column + 1, c + 1),
          {.file = file, .line = header_line, .key = header[c]},
          "give each trajectory its own name in Kinovea");
    }
    column = static_cast<int>(c);
  }
  d.points.assign(d.names.size(), {});
  d.confidence.assign(d.names.size(), {});
  long frame = 0;
  for (std::size_t li = h + 1; li < lines.size(); ++li) {
    if (lines[li].empty() || lines[li][0] == '#') continue;
    const int line = static_cast<int>(li) + 1;
    const auto cells = Split(lines[li], sep);
    d.time_s.push_back(Number(cells[0], file, line, "time") * time_scale);
    d.frame.push_back(frame++);
    for (std::size_t k = 0; k < d.names.size(); ++k) {
      auto cell = [&](int c) {
        return c > 0 && static_cast<std::size_t>(c) < cells.size()
                   ? Number(cells[static_cast<std::size_t>(c)], file, line, d.names[k])
                   : kNaN;
      };
      const double x = cell(cols[k].first), y = cell(cols[k].second);
      const bool ok = std::isfinite(x) && std::isfinite(y);
      // Calibrated Kinovea coordinates have y up already; pixels have y down
      // and are converted with the calibration.
      d.points[k].push_back(ok ? Eigen::Vector3d(x, y, 0) : kMissing);
      d.confidence[k].push_back(ok ? 1.0 : 0.0);
    }
  }
  CheckKinoveaTimeUnit(d.time_s, seconds, file, header_line);
  return d;
}

Mapping LoadMapping(const std::filesystem::path& path) {
  const std::string file = path.string();
  const YAML::Node root =
      LoadYaml(path, "mapping file", "the shipped mappings are in configs/mappings/",
               {.allow_null_values = false});
  const YAML::Node lm = root["landmarks"];
  if (!lm || !lm.IsMap()) {
    throw Error("a mapping file has a `landmarks:` map from our 16 landmarks to the file's points",
                {.file = file}, "see configs/mappings/");
  }
  // A misspelt key would be ignored and its landmark made some other way
  // (or, at the root, the file taken for a different one).
  auto only_keys = [&](const YAML::Node& map, std::initializer_list<std::string_view> known,
                       const std::string& where) {
    for (const auto& kv : map) {
      const std::string key = YamlAs<std::string>(kv.first, where + "'s keys", file);
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        throw Error(fmt::format("unknown key `{}` in {}", key, where),
                    {.file = file, .line = kv.first.Mark().line + 1, .key = key},
                    fmt::format("{} takes: {}", where, fmt::join(known, ", ")));
      }
    }
  };
  only_keys(root, {"landmarks"}, "a mapping file");
  Mapping m;
  m.source = file;
  for (const auto& kv : lm) {
    const std::string key = kv.first.as<std::string>();
    const int line = kv.first.Mark().line + 1;
    const auto landmark = LandmarkFromName(key);
    if (!landmark) {
      throw Error(
          fmt::format("`{}` is not one of our landmarks", key), {.file = file, .line = line},
          "landmarks: ear_r, shoulder_r, elbow_r, wrist_r, fingertip_r, shoulder_l, elbow_l, "
          "wrist_l, fingertip_l, hip_r, knee_r, ankle_r, toe_r, knee_l, ankle_l, toe_l");
    }
    PointExpression e;
    e.line = line;
    const YAML::Node v = kv.second;
    auto names = [&](const YAML::Node& list, std::size_t min) {
      if (!list.IsSequence() || list.size() < min) {
        throw Error(fmt::format("`{}` needs a list of at least {} point names", key, min),
                    {.file = file, .line = line});
      }
      std::vector<std::string> out;
      for (const auto& n : list)
        out.push_back(YamlAs<std::string>(n, "`" + key + "`'s point names", file));
      return out;
    };
    if (v.IsScalar()) {
      e.kind = PointExpression::Kind::kName;
      e.names = {YamlAs<std::string>(v, "`" + key + "`", file)};
    } else if (v.IsMap() && v["mean"]) {
      only_keys(v, {"mean"}, "`" + key + "`");
      e.kind = PointExpression::Kind::kMean;
      e.names = names(v["mean"], 1);
    } else if (v.IsMap() && v["along"]) {
      only_keys(v, {"along"}, "`" + key + "`");
      e.kind = PointExpression::Kind::kAlong;
      const auto list = v["along"];
      if (!list.IsSequence() || list.size() != 3) {
        throw Error(fmt::format("`{}`: along takes [from, to, fraction]", key),
                    {.file = file, .line = line});
      }
      e.names = {YamlAs<std::string>(list[0], "`" + key + "`'s first point", file),
                 YamlAs<std::string>(list[1], "`" + key + "`'s second point", file)};
      e.fraction = YamlAs<double>(list[2], "`" + key + "`'s fraction", file);
    } else if (v.IsMap() && v["harrington_hip"]) {
      only_keys(v, {"harrington_hip", "markers"}, "`" + key + "`");
      e.kind = PointExpression::Kind::kHarringtonHip;
      const std::string side = YamlAs<std::string>(v["harrington_hip"], "harrington_hip", file);
      if (side != "right" && side != "left") {
        throw Error("harrington_hip is right or left", {.file = file, .line = line});
      }
      e.right = side == "right";
      const YAML::Node markers = v["markers"];
      e.names =
          markers ? names(markers, 4) : std::vector<std::string>{"RASI", "LASI", "RPSI", "LPSI"};
      if (e.names.size() != 4)
        throw Error("harrington_hip markers: [RASI, LASI, RPSI, LPSI]",
                    {.file = file, .line = line});
    } else {
      throw Error(fmt::format("`{}`: a point name, {{mean: [...]}}, {{along: [a, b, f]}} or "
                              "{{harrington_hip: right|left}}",
                              key),
                  {.file = file, .line = line});
    }
    m.landmarks[*landmark] = e;
  }
  std::vector<std::string> missing;
  for (int l = 0; l < kLandmarkCount; ++l) {
    if (!m.landmarks.count(static_cast<Landmark>(l)))
      missing.emplace_back(LandmarkName(static_cast<Landmark>(l)));
  }
  if (!missing.empty()) {
    throw Error(fmt::format("the mapping does not say how to make {}", fmt::join(missing, ", ")),
                {.file = file}, "every one of the 16 landmarks needs an entry");
  }
  return m;
}

namespace {

// The hip joint centre from the pelvis markers (Harrington et al. 2007):
// in the pelvis frame (origin mid-ASIS, x anterior, y superior, z right),
// x = -0.24 PD - 9.9 mm, y = -0.30 PW - 10.9 mm, z = +-(0.33 PW + 7.3 mm),
// PW the ASIS distance, PD the mid-ASIS to mid-PSIS depth.
Eigen::Vector3d HarringtonHip(const Eigen::Vector3d& rasi, const Eigen::Vector3d& lasi,
                              const Eigen::Vector3d& rpsi, const Eigen::Vector3d& lpsi, bool right,
                              double mm /* one millimetre in the file's units */) {
  const Eigen::Vector3d mid_asis = 0.5 * (rasi + lasi), mid_psis = 0.5 * (rpsi + lpsi);
  const Eigen::Vector3d z = (rasi - lasi).normalized();
  Eigen::Vector3d x = mid_asis - mid_psis;
  x = (x - x.dot(z) * z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  const double pw = (rasi - lasi).norm(), pd = (mid_asis - mid_psis).dot(x);
  const double hx = -0.24 * pd - 9.9 * mm, hy = -0.30 * pw - 10.9 * mm;
  const double hz = (right ? 1.0 : -1.0) * (0.33 * pw + 7.3 * mm);
  return mid_asis + hx * x + hy * y + hz * z;
}

}  // namespace

LandmarkTrack ApplyMapping(const PointData& data, const Mapping& mapping,
                           const ImportOptions& options,
                           const capture::CalibrationResult* calibration) {
  options.Check();
  // Every point the mapping names must be in the file.
  std::vector<std::string> absent;
  for (const auto& [lm, e] : mapping.landmarks) {
    for (const auto& n : e.names) {
      if (!data.Find(n) && std::find(absent.begin(), absent.end(), n) == absent.end())
        absent.push_back(n);
    }
  }
  if (!absent.empty()) {
    throw Error(fmt::format("the mapping {} names points that {} does not have: {}", mapping.source,
                            data.source, fmt::join(absent, ", ")),
                {.file = mapping.source},
                fmt::format("the file has: {}", fmt::join(data.names, ", ")));
  }
  if (data.pixels && calibration == nullptr) {
    throw Error("the file is in image pixels: it needs a calibration", {.file = data.source},
                "pass --calibration calibration.json (from `divelab calibrate`)");
  }
  const Eigen::Vector3d f = options.plane_forward.normalized();
  const Eigen::Vector3d u = (options.plane_up - options.plane_up.dot(f) * f).normalized();
  const double mm = 0.001 / data.to_metres;
  LandmarkTrack track;
  track.source = data.source;
  track.time_s = data.time_s;
  track.frame = data.frame;
  const std::size_t n = data.time_s.size();
  for (int l = 0; l < kLandmarkCount; ++l) {
    const PointExpression& e = mapping.landmarks.at(static_cast<Landmark>(l));
    auto& xm = track.x_m[l];
    auto& ym = track.y_m[l];
    auto& conf = track.confidence[l];
    xm.assign(n, kNaN);
    ym.assign(n, kNaN);
    conf.assign(n, 0.0);
    if (data.pixels) {
      track.x_px[l].assign(n, kNaN);
      track.y_px[l].assign(n, kNaN);
    }
    for (std::size_t i = 0; i < n; ++i) {
      auto at = [&](const std::string& name) { return (*data.Find(name))[i]; };
      double c = 1.0;
      for (const auto& name : e.names) {
        const auto& cs = data.confidence[static_cast<std::size_t>(
            std::find(data.names.begin(), data.names.end(), name) - data.names.begin())];
        c = std::min(c, cs[i]);
      }
      Eigen::Vector3d p = kMissing;
      switch (e.kind) {
        case PointExpression::Kind::kName:
          p = at(e.names[0]);
          break;
        case PointExpression::Kind::kMean: {
          p = Eigen::Vector3d::Zero();
          for (const auto& name : e.names) p += at(name);
          p /= static_cast<double>(e.names.size());
          break;
        }
        case PointExpression::Kind::kAlong:
          p = at(e.names[0]) + e.fraction * (at(e.names[1]) - at(e.names[0]));
          break;
        case PointExpression::Kind::kHarringtonHip:
          if (!data.three_d) {
            throw Error("harrington_hip needs 3-D markers (a TRC file)",
                        {.file = mapping.source, .line = e.line});
          }
          p = HarringtonHip(at(e.names[0]), at(e.names[1]), at(e.names[2]), at(e.names[3]), e.right,
                            mm);
          break;
      }
      if (!p.allFinite()) continue;
      if (data.three_d) {
        const Eigen::Vector3d q = p - options.plane_origin;
        xm[i] = q.dot(f) * data.to_metres;
        ym[i] = q.dot(u) * data.to_metres;
      } else if (data.pixels) {
        track.x_px[l][i] = p.x();
        track.y_px[l][i] = p.y();
        const cv::Point2d m = calibration->PixelToPlane({p.x(), p.y()}, data.frame[i]);
        xm[i] = m.x;
        ym[i] = m.y;
      } else {
        xm[i] = p.x() * data.to_metres;
        ym[i] = p.y() * data.to_metres;
      }
      conf[i] = c;
    }
  }
  CheckTrack(track);
  return track;
}

LandmarkTrack ImportLandmarks(const std::filesystem::path& path, ImportFormat format,
                              const std::filesystem::path& mapping_path,
                              const ImportOptions& options,
                              const capture::CalibrationResult* calibration) {
  if (format == ImportFormat::kCsv) {
    // divelab's own CSV is already our 16 landmarks in the plane.
    return ReadLandmarkCsv(path);
  }
  if (!std::filesystem::exists(path))
    throw Error("file not found", {.file = path.string()}, "check the path");
  const Mapping mapping = LoadMapping(mapping_path);
  PointData data = format == ImportFormat::kTrc          ? ReadTrc(path)
                   : format == ImportFormat::kDeepLabCut ? ReadDeepLabCut(path, options)
                                                         : ReadKinovea(path, options);
  return ApplyMapping(data, mapping, options, calibration);
}

}  // namespace divelab::digitize
