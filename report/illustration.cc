// The glossary's ideal positions, drawn as stick figures from joint angles
// (report/data/illustrations.yaml), one SVG per illustration id.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "core/data_path.h"
#include "core/error.h"
#include "core/input_file.h"
#include "core/numeric.h"
#include "report/report.h"

namespace divelab::report {
namespace {

// Segment lengths as fractions of standing height (Drillis & Contini's
// proportions, rounded): enough for a drawing, not used for any number.
constexpr double kTrunk = 0.30, kNeck = 0.05, kHeadRadius = 0.065, kUpperArm = 0.186,
                 kForearm = 0.146, kHand = 0.108, kThigh = 0.245, kShank = 0.246, kFoot = 0.13;

struct Limbs {
  double shoulder = 0, elbow = 180, hip = 180, knee = 180, ankle = 90;
};

struct Pose {
  std::string caption;
  bool board = false;
  double trunk = 0, head = 0;
  Limbs near, far;
};

double Angle(const YAML::Node& n, const char* key, double fallback, const std::string& where) {
  if (!n[key]) return fallback;
  const double v = n[key].as<double>();
  if (!std::isfinite(v) || v < -360 || v > 360)
    throw Error(fmt::format("`{}` must be an angle in degrees", key), {.file = where, .key = key});
  return v;
}

Limbs ReadLimbs(const YAML::Node& n, const Limbs& fallback, const std::string& where) {
  Limbs l = fallback;
  if (!n) return l;
  l.shoulder = Angle(n, "shoulder_deg", l.shoulder, where);
  l.elbow = Angle(n, "elbow_deg", l.elbow, where);
  l.hip = Angle(n, "hip_deg", l.hip, where);
  l.knee = Angle(n, "knee_deg", l.knee, where);
  l.ankle = Angle(n, "ankle_deg", l.ankle, where);
  return l;
}

std::map<std::string, Pose> LoadPoses() {
  const auto path = DataPath("report/data/illustrations.yaml");
  const YAML::Node root =
      LoadYaml(path, "illustrations file", "restore it from the repository", YamlRules{});
  std::map<std::string, Pose> poses;
  const std::string where = path.string();
  try {
    for (const auto& item : root["illustrations"]) {
      const auto id = item.first.as<std::string>();
      const YAML::Node n = item.second;
      Pose p;
      p.caption = n["caption"] ? n["caption"].as<std::string>() : id;
      p.board = n["ground"] && n["ground"].as<std::string>() == "board";
      p.trunk = Angle(n, "trunk_deg", 0, where);
      p.head = Angle(n, "head_deg", 0, where);
      p.near = ReadLimbs(n["near"], Limbs{}, where);
      p.far = ReadLimbs(n["far"], p.near, where);
      poses[id] = p;
    }
  } catch (const YAML::Exception& e) {
    throw Error(std::string("malformed illustrations file: ") + e.what(), {.file = where},
                "restore it from the repository");
  }
  return poses;
}

const std::map<std::string, Pose>& Poses() {
  // Loaded once: the file is shipped data, read-only.
  static const std::map<std::string, Pose> poses = LoadPoses();
  return poses;
}

struct P {
  double x, y;
};
// A direction as an angle from straight up, positive toward the front (+x).
P Step(P from, double angle_deg, double length) {
  const double a = angle_deg * kRadiansPerDegree;
  return {from.x + length * std::sin(a), from.y + length * std::cos(a)};
}

struct Chain {
  P shoulder, elbow, wrist, fingertip, knee, ankle, toe;
};

Chain Limb(P hip, P shoulder, double trunk, const Limbs& l) {
  Chain c;
  c.shoulder = shoulder;
  const double arm = trunk + 180 - l.shoulder;
  c.elbow = Step(shoulder, arm, kUpperArm);
  const double forearm = arm - (180 - l.elbow);
  c.wrist = Step(c.elbow, forearm, kForearm);
  c.fingertip = Step(c.wrist, forearm, kHand);
  const double thigh = trunk + l.hip;
  c.knee = Step(hip, thigh, kThigh);
  const double shank = thigh + (180 - l.knee);
  c.ankle = Step(c.knee, shank, kShank);
  c.toe = Step(c.ankle, shank - 180 + l.ankle, kFoot);
  return c;
}

}  // namespace

std::vector<std::string> IllustrationIds() {
  std::vector<std::string> ids;
  for (const auto& [id, pose] : Poses()) ids.push_back(id);
  return ids;
}

std::optional<std::string> IllustrationSvg(const std::string& id) {
  const auto it = Poses().find(id);
  if (it == Poses().end()) return std::nullopt;
  const Pose& p = it->second;
  const P hip{0, 0};
  const P shoulder = Step(hip, p.trunk, kTrunk);
  const P neck_top = Step(shoulder, p.trunk + p.head, kNeck);
  const P head = Step(neck_top, p.trunk + p.head, kHeadRadius);
  const Chain near = Limb(hip, shoulder, p.trunk, p.near);
  const Chain far = Limb(hip, shoulder, p.trunk, p.far);
  std::vector<P> all = {hip,       shoulder,   head,     near.elbow, near.wrist, near.fingertip,
                        near.knee, near.ankle, near.toe, far.elbow,  far.wrist,  far.fingertip,
                        far.knee,  far.ankle,  far.toe};
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const auto& q : all) {
    x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y), y1 = std::max(y1, q.y);
  }
  x0 -= kHeadRadius + 0.05, x1 += kHeadRadius + 0.05, y0 -= 0.08, y1 += kHeadRadius + 0.05;
  // SVG's y runs down: draw at (x, -y).
  auto pt = [](P q) { return fmt::format("{:.4f},{:.4f}", q.x, -q.y); };
  auto line = [&](std::initializer_list<P> pts, const char* cls) {
    std::string s = fmt::format("<polyline class=\"{}\" points=\"", cls);
    for (const auto& q : pts) s += pt(q) + " ";
    return s + "\"/>";
  };
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"illustration\" viewBox=\"{:.4f} {:.4f} "
      "{:.4f} {:.4f}\" role=\"img\" data-illustration=\"{}\"><title>{}</title>",
      x0, -y1, x1 - x0, y1 - y0, EscapeHtml(id), EscapeHtml(p.caption));
  if (p.board) {
    const double floor = std::min({near.toe.y, far.toe.y, near.ankle.y, far.ankle.y}) - 0.01;
    svg += fmt::format(
        "<rect class=\"board\" x=\"{:.4f}\" y=\"{:.4f}\" width=\"{:.4f}\" "
        "height=\"0.03\"/>",
        x0, -floor, x1 - x0);
  }
  svg += line({far.shoulder, far.elbow, far.wrist, far.fingertip}, "far");
  svg += line({hip, far.knee, far.ankle, far.toe}, "far");
  svg += line({hip, shoulder, neck_top}, "near");
  svg += fmt::format("<circle class=\"head\" cx=\"{:.4f}\" cy=\"{:.4f}\" r=\"{:.4f}\"/>", head.x,
                     -head.y, kHeadRadius);
  svg += line({hip, near.knee, near.ankle, near.toe}, "near");
  svg += line({near.shoulder, near.elbow, near.wrist, near.fingertip}, "near");
  svg += "</svg>";
  return svg;
}

}  // namespace divelab::report
