#include "synth/scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "capture/apriltag.h"
#include "capture/calibration.h"
#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/run_yaml.h"

namespace divelab::synth {

namespace {

using Poly = std::vector<cv::Point2d>;  // plane metres
constexpr double kPi = std::numbers::pi;
constexpr double kWaterY_m = -1.0;  // a 1 m springboard
constexpr double kBoardLength_m = 4.88;
constexpr double kFulcrumFromTip_m = 2.9;
constexpr double kBoardThickness_m = 0.06;

// The board's top surface: the tip deflection spread over the overhang like
// a cantilever under an end load; behind the fulcrum it stays put.
double BoardShape(double x) {
  if (x <= -kFulcrumFromTip_m) return 0.0;
  const double u = (x + kFulcrumFromTip_m) / kFulcrumFromTip_m;
  return u * u * (3 - u) / 2;
}
double BoardSlope(double x) {
  if (x <= -kFulcrumFromTip_m) return 0.0;
  const double u = (x + kFulcrumFromTip_m) / kFulcrumFromTip_m;
  return (6 * u - 3 * u * u) / 2 / kFulcrumFromTip_m;
}

// Splits long edges so that a distorting lens bends them.
Poly Densify(const Poly& p, double step_m = 0.02) {
  Poly out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const cv::Point2d a = p[i], b = p[(i + 1) % p.size()];
    const int n = std::max(1, static_cast<int>(std::ceil(cv::norm(b - a) / step_m)));
    for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  return out;
}

Poly Circle(const cv::Point2d& c, double r, int n = 28) {
  Poly out;
  for (int k = 0; k < n; ++k) {
    out.emplace_back(c.x + r * std::cos(2 * kPi * k / n), c.y + r * std::sin(2 * kPi * k / n));
  }
  return out;
}

Poly Rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

// A limb tapering from `w0` wide at p to `w1` at q, rounded at both ends.
Poly Tapered(const cv::Point2d& p, const cv::Point2d& q, double w0, double w1) {
  const cv::Point2d d = q - p;
  const double a = cv::norm(d) > 1e-9 ? std::atan2(d.y, d.x) : 0.0;
  Poly out;
  for (int k = 0; k <= 10; ++k) {  // around q
    const double t = a - kPi / 2 + kPi * k / 10;
    out.emplace_back(q.x + w1 / 2 * std::cos(t), q.y + w1 / 2 * std::sin(t));
  }
  for (int k = 0; k <= 10; ++k) {  // around p
    const double t = a + kPi / 2 + kPi * k / 10;
    out.emplace_back(p.x + w0 / 2 * std::cos(t), p.y + w0 / 2 * std::sin(t));
  }
  return out;
}

// A limb of one width from p to q, rounded at both ends.
Poly Capsule(const cv::Point2d& p, const cv::Point2d& q, double width) {
  return Tapered(p, q, width, width);
}

// An ellipse with semi-axes `a_front` along `front` and `a_up` across it,
// between angles `from` and `to` (rad from `front` toward `up`).
Poly EllipseArc(const cv::Point2d& c, const cv::Point2d& front, const cv::Point2d& up,
                double a_front, double a_up, double from = 0, double to = 2 * kPi, int n = 32) {
  Poly out;
  for (int k = 0; k <= n; ++k) {
    const double t = from + (to - from) * k / n;
    out.push_back(c + front * (a_front * std::cos(t)) + up * (a_up * std::sin(t)));
  }
  return out;
}

cv::Point2d Unit(const cv::Point2d& v) {
  const double n = cv::norm(v);
  return n > 1e-9 ? v * (1 / n) : cv::Point2d(0, 1);
}

class Painter {
 public:
  Painter(cv::Mat3b& image, const CameraModel& camera) : image_(image), camera_(camera) {}

  void Fill(const Poly& plane, const cv::Scalar& bgr) {
    std::vector<cv::Point> px;
    for (const auto& p : Densify(plane)) {
      const cv::Point2d q = camera_.Project(p);
      px.emplace_back(cvRound(q.x * 16), cvRound(q.y * 16));
    }
    const std::vector<std::vector<cv::Point>> polys = {px};
    cv::fillPoly(image_, polys, bgr, cv::LINE_AA, 4);
  }

  // Draws a tag exactly: every pixel is supersampled 4 x 4 through the
  // inverse of the camera, so edges are anti-aliased and a distorting lens
  // bends the tag as it bends everything else.
  void Tag(const cv::Mat& pattern, int width_at_border, const cv::Point2d& centre, double size_m,
           double rotation_rad, bool water_right) {
    const double cell = size_m / width_at_border;
    const double half = pattern.cols * cell / 2;
    const double sx = water_right ? 1.0 : -1.0;
    const double c = std::cos(rotation_rad), s = std::sin(rotation_rad);
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const auto& corner : Poly{{-half, -half}, {half, -half}, {half, half}, {-half, half}}) {
      const cv::Point2d p =
          centre + cv::Point2d(c * corner.x - s * corner.y, s * corner.x + c * corner.y);
      const cv::Point2d q = camera_.Project(p);
      x0 = std::min(x0, q.x), y0 = std::min(y0, q.y), x1 = std::max(x1, q.x),
      y1 = std::max(y1, q.y);
    }
    const int ix0 = std::max(0, static_cast<int>(std::floor(x0)) - 2);
    const int iy0 = std::max(0, static_cast<int>(std::floor(y0)) - 2);
    const int ix1 = std::min(image_.cols - 1, static_cast<int>(std::ceil(x1)) + 2);
    const int iy1 = std::min(image_.rows - 1, static_cast<int>(std::ceil(y1)) + 2);
    if (ix1 < ix0 || iy1 < iy0) return;
    constexpr int kSub = 4;
    std::vector<cv::Point2d> samples;
    for (int y = iy0; y <= iy1; ++y) {
      for (int x = ix0; x <= ix1; ++x) {
        for (int j = 0; j < kSub; ++j) {
          for (int i = 0; i < kSub; ++i) {
            samples.emplace_back(x + (i + 0.5) / kSub - 0.5, y + (j + 0.5) / kSub - 0.5);
          }
        }
      }
    }
    const auto plane = camera_.Unproject(samples);
    std::size_t k = 0;
    for (int y = iy0; y <= iy1; ++y) {
      for (int x = ix0; x <= ix1; ++x) {
        int covered = 0;
        double sum = 0;
        for (int n = 0; n < kSub * kSub; ++n, ++k) {
          const cv::Point2d d = plane[k] - centre;
          const double lx = sx * (c * d.x + s * d.y), ly = -(-s * d.x + c * d.y);
          const int col = static_cast<int>(std::floor((lx + half) / cell));
          const int row = static_cast<int>(std::floor((ly + half) / cell));
          if (col < 0 || row < 0 || col >= pattern.cols || row >= pattern.rows) continue;
          ++covered;
          sum += pattern.at<uint8_t>(row, col);
        }
        if (covered == 0) continue;
        const double a = static_cast<double>(covered) / (kSub * kSub);
        const double v = sum / covered;
        cv::Vec3b& px = image_(y, x);
        for (int ch = 0; ch < 3; ++ch) {
          px[ch] = cv::saturate_cast<uint8_t>((1 - a) * px[ch] + a * v);
        }
      }
    }
  }

 private:
  cv::Mat3b& image_;
  const CameraModel& camera_;
};

// The diver drawn as a person rather than as capsules (scene.figure: human):
// a face in profile (eye, brow, nose, mouth, ear, hair), a shaped trunk in a
// one-piece swimsuit, tapered limbs with a calf, kneecaps and shoulder caps,
// hands with a thumb and feet with a heel. Pose models' person detectors key
// on the face and the head-shoulder outline, which a capsule figure lacks.
// Every part hangs on the same 16 landmarks, so the ground truth is the
// capsule figure's. `facing` is +1 for a diver who faces +x at the start
// (the motion's own frame), -1 when the motion is mirrored to face the board.
struct HumanColours {
  cv::Scalar skin, skin_far, suit, suit_far;
};

template <typename Markers>
void DrawHumanDiver(Painter& p, const std::array<cv::Point2d, kLandmarkCount>& lm, double facing,
                    const HumanColours& c, const Markers& markers) {
  using L = Landmark;
  auto P = [&](L l) { return lm[static_cast<std::size_t>(Index(l))]; };
  auto shade = [](const cv::Scalar& s, double f) { return s * f; };
  // Each part over a slightly larger copy of itself a shade darker: the
  // outline that separates a near limb from the trunk of the same colour.
  constexpr double kEdge = 0.012;
  auto limb = [&](const cv::Point2d& a, const cv::Point2d& b, double w0, double w1,
                  const cv::Scalar& colour) {
    p.Fill(Tapered(a, b, w0 + kEdge, w1 + kEdge), shade(colour, 0.7));
    p.Fill(Tapered(a, b, w0, w1), colour);
  };
  auto arm = [&](L shoulder, L elbow, L wrist, L fingertip, const cv::Scalar& colour) {
    const cv::Point2d s = P(shoulder), e = P(elbow), w = P(wrist), f = P(fingertip);
    limb(s, e, 0.105, 0.075, colour);
    limb(e, w, 0.08, 0.055, colour);
    const cv::Point2d d = f - w, across = Unit({d.y, -d.x}) * facing;
    const cv::Point2d knuckles = w + d * 0.55;
    limb(w + d * 0.2, w + d * 0.45 + across * 0.03, 0.024, 0.02, colour);  // thumb
    limb(w, knuckles, 0.055, 0.075, colour);
    limb(knuckles, f, 0.07, 0.035, colour);
    p.Fill(Circle(s, 0.06), colour);  // the shoulder's cap
  };
  auto leg = [&](L knee, L ankle, L toe, const cv::Scalar& colour, const cv::Scalar& suit) {
    const cv::Point2d h = P(L::kHipR), k = P(knee), a = P(ankle), t = P(toe);
    limb(h, k, 0.17, 0.11, colour);
    const cv::Point2d calf = k + (a - k) * 0.3;
    limb(k, calf, 0.105, 0.12, colour);
    limb(calf, a, 0.12, 0.07, colour);
    p.Fill(Circle(k, 0.055), colour);  // the kneecap over the joint
    // The heel lies behind the ankle on the sole's side: away from the shank.
    const cv::Point2d along = Unit(t - a), shank = k - a;
    const cv::Point2d sole = Unit(-(shank - along * shank.dot(along)));
    const cv::Point2d heel = a + sole * 0.035 - along * 0.03;
    limb(heel, t, 0.07, 0.04, colour);
    limb(a, heel, 0.07, 0.065, colour);
    // The suit's leg opening over the top of the thigh.
    p.Fill(Tapered(h, h + (k - h) * 0.22, 0.2, 0.18), suit);
  };

  const cv::Point2d hip = P(L::kHipR), shoulder = P(L::kShoulderR), ear = P(L::kEarR);
  const cv::Point2d up = Unit(shoulder - hip), front = cv::Point2d(up.y, -up.x) * facing;
  const double length = cv::norm(shoulder - hip);
  // The trunk's side view: front (belly, chest) and back (buttocks, lumbar
  // curve, shoulder blades) as (distance along the trunk from the hip joint,
  // offset toward the front), in metres.
  using Profile = std::vector<std::pair<double, double>>;
  auto profile = [&](const Profile& points, double grow) {
    Poly out;
    for (const auto& [along, out_front] : points) {
      const double o = out_front + (out_front >= 0 ? grow : -grow);
      out.push_back(hip + up * along + front * o);
    }
    return out;
  };
  const double l = length;
  // Front from the groin to the chest, then (the suit's top edge) across.
  const Profile belly = {{-0.10, 0.07}, {0.0, 0.10}, {0.25 * l, 0.09}, {0.5 * l, 0.095}};
  // The back from the waist down to the buttocks and under them.
  const Profile lower_back = {{0.6 * l, -0.09}, {0.4 * l, -0.075}, {0.2 * l, -0.10},
                              {0.02, -0.14},    {-0.08, -0.12},    {-0.13, -0.04}};
  auto joined = [](std::initializer_list<const Profile*> parts) {
    Profile out;
    for (const Profile* p : parts) out.insert(out.end(), p->begin(), p->end());
    return out;
  };
  const Profile chest_and_shoulders = {{0.75 * l, 0.115}, {0.9 * l, 0.10},   {l + 0.02, 0.07},
                                       {l + 0.06, 0.03},  {l + 0.07, -0.04}, {l + 0.04, -0.09},
                                       {0.85 * l, -0.11}};
  const Profile suit_top = {{0.72 * l, 0.115}, {0.8 * l, -0.11}};
  const Profile whole = joined({&belly, &chest_and_shoulders, &lower_back});
  auto trunk = [&](double grow) { return profile(whole, grow); };
  const Poly swimsuit = profile(joined({&belly, &suit_top, &lower_back}), 0.002);

  // Far side first, then the trunk and head, then the near side.
  arm(L::kShoulderL, L::kElbowL, L::kWristL, L::kFingertipL, c.skin_far);
  leg(L::kKneeL, L::kAnkleL, L::kToeL, c.skin_far, c.suit_far);
  markers({L::kShoulderL, L::kElbowL, L::kWristL, L::kFingertipL, L::kKneeL, L::kAnkleL, L::kToeL});
  p.Fill(trunk(kEdge / 2), shade(c.skin, 0.7));
  p.Fill(trunk(0), c.skin);
  p.Fill(swimsuit, c.suit);
  // The suit's straps over the shoulder.
  p.Fill(Tapered(hip + up * (0.76 * l) + front * 0.09, shoulder + up * 0.06 - front * 0.01, 0.03,
                 0.03),
         c.suit);
  p.Fill(
      Tapered(hip + up * (0.8 * l) - front * 0.09, shoulder + up * 0.06 - front * 0.03, 0.03, 0.03),
      c.suit);

  // The head: its own up is from the shoulder to the ear.
  const cv::Point2d head_up = Unit(ear - shoulder);
  const cv::Point2d face = cv::Point2d(head_up.y, -head_up.x) * facing;
  const cv::Point2d centre = ear + face * 0.015 + head_up * 0.025;
  limb(shoulder + up * 0.04 - front * 0.01, centre - head_up * 0.07, 0.11, 0.1, c.skin);  // neck
  p.Fill(EllipseArc(centre, face, head_up, 0.1 + kEdge / 2, 0.115 + kEdge / 2), shade(c.skin, 0.7));
  p.Fill(EllipseArc(centre, face, head_up, 0.1, 0.115), c.skin);
  auto at = [&](double f, double u) { return centre + face * f + head_up * u; };
  p.Fill({at(0.06, -0.06), at(0.09, -0.085), at(0.07, -0.115), at(0.0, -0.12)}, c.skin);  // chin
  p.Fill({at(0.09, 0.025), at(0.128, -0.015), at(0.095, -0.04)}, c.skin);                 // nose
  const cv::Scalar hair(30, 45, 70), dark(40, 40, 50), lips(80, 80, 160), white(235, 240, 240);
  Poly cap = EllipseArc(centre, face, head_up, 0.107, 0.122, 0.35 * kPi, 1.4 * kPi, 24);
  const Poly inner = EllipseArc(centre, face, head_up, 0.075, 0.085, 1.3 * kPi, 0.45 * kPi, 24);
  cap.insert(cap.end(), inner.begin(), inner.end());
  p.Fill(cap, hair);
  p.Fill(EllipseArc(at(0.066, 0.018), face, head_up, 0.016, 0.009), white);  // eye
  p.Fill(Circle(at(0.075, 0.018), 0.0065, 12), dark);
  p.Fill(Tapered(at(0.05, 0.042), at(0.09, 0.04), 0.009, 0.007), hair);  // brow
  p.Fill(Tapered(at(0.082, -0.062), at(0.105, -0.058), 0.009, 0.007), lips);
  p.Fill(EllipseArc(ear, face, head_up, 0.02, 0.032), shade(c.skin, 0.8));  // ear
  p.Fill(EllipseArc(ear, face, head_up, 0.009, 0.018), shade(c.skin, 0.6));

  leg(L::kKneeR, L::kAnkleR, L::kToeR, c.skin, c.suit);
  arm(L::kShoulderR, L::kElbowR, L::kWristR, L::kFingertipR, c.skin);
  markers({L::kEarR, L::kShoulderR, L::kElbowR, L::kWristR, L::kFingertipR, L::kHipR, L::kKneeR,
           L::kAnkleR, L::kToeR});
}

// Linear interpolation of the dive's samples at any time (for motion blur).
struct DiveAt {
  const LandmarkDive& dive;
  std::array<cv::Point2d, kLandmarkCount> landmarks;
  double board_y = 0;
  void Set(double t) {
    const auto& ts = dive.track.time_s;
    std::size_t i =
        static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin());
    i = std::clamp<std::size_t>(i, 1, ts.size() - 1);
    const double u = std::clamp((t - ts[i - 1]) / (ts[i] - ts[i - 1]), 0.0, 1.0);
    for (int l = 0; l < kLandmarkCount; ++l) {
      landmarks[static_cast<std::size_t>(l)] = {
          dive.track.x_m[l][i - 1] + u * (dive.track.x_m[l][i] - dive.track.x_m[l][i - 1]),
          dive.track.y_m[l][i - 1] + u * (dive.track.y_m[l][i] - dive.track.y_m[l][i - 1])};
    }
    const auto& b = dive.truth.board_y_m;
    board_y = b[i - 1] + u * (b[i] - b[i - 1]);
  }
};

// The plate under the board is rigid: it turns with the board's slope.
double BoardTagRotation(const SceneOptions& o, double tip_y) {
  return std::atan(tip_y * BoardSlope(o.board_tag_x_m));
}
cv::Point2d BoardTagCentre(const SceneOptions& o, double tip_y) {
  const double x = o.board_tag_x_m, a = BoardTagRotation(o, tip_y);
  return {x + std::sin(a) * o.board_tag_drop_m,
          tip_y * BoardShape(x) - std::cos(a) * o.board_tag_drop_m};
}

}  // namespace

void SceneOptions::Check() const {
  camera.Check();
  if (codec != "h264" && codec != "mjpg")
    throw Error("must be h264 or mjpg", {.key = "scene.codec"});
  if (sensor_noise_sd < 0) throw Error("must be >= 0", {.key = "scene.sensor_noise_sd"});
  if (exposure_s < 0 || exposure_s > 0.05)
    throw Error("must be in [0, 0.05] s", {.key = "scene.exposure_s"});
  if (blur_samples < 1 || blur_samples > 16)
    throw Error("must be 1..16", {.key = "scene.blur_samples"});
  if (!(brightness > 0 && brightness <= 1.5))
    throw Error("must be in (0, 1.5]", {.key = "scene.brightness"});
  for (const auto& t : tags) {
    if (!(t.size_m > 0)) throw Error("must be > 0", {.key = "scene.tags.size_m"});
  }
  if (!(bystander_from_s >= 0)) throw Error("must be >= 0 s", {.key = "scene.bystander_from_s"});
  if (!(std::abs(deck_person_x_m) <= 20))
    throw Error("must be within 20 m of the tip", {.key = "scene.deck_person_x_m"});
}

SceneOptions ReadSceneOptions(const ConfigSection& root) {
  const ConfigSection v = root.Section("scene");
  SceneOptions o;
  auto& c = o.camera;
  c.width = v.GetInt("width", c.width);
  c.height = v.GetInt("height", c.height);
  c.focal_px = v.GetDouble("focal_px", c.focal_px);
  c.distance_m = v.GetDouble("distance_m", c.distance_m);
  c.aim_x_m = v.GetDouble("aim_x_m", c.aim_x_m);
  c.aim_y_m = v.GetDouble("aim_y_m", c.aim_y_m);
  c.tilt_deg = v.GetDouble("tilt_deg", c.tilt_deg);
  c.pan_deg = v.GetDouble("pan_deg", c.pan_deg);
  c.roll_deg = v.GetDouble("roll_deg", c.roll_deg);
  c.distortion = v.GetDoubleList("distortion", {});
  c.water_right = v.GetEnum("water_side", c.water_right, {{true, "right"}, {false, "left"}});
  o.codec = v.GetEnum("codec", o.codec, {"h264", "mjpg"});
  o.sensor_noise_sd = v.GetDouble("sensor_noise_sd", o.sensor_noise_sd);
  o.exposure_s = v.GetDouble("exposure_s", o.exposure_s);
  o.blur_samples = v.GetInt("blur_samples", o.blur_samples);
  o.brightness = v.GetDouble("brightness", o.brightness);
  o.markers = v.GetBool("markers", o.markers);
  o.bystander = v.GetBool("bystander", o.bystander);
  o.bystander_from_s = v.GetDouble("bystander_from_s", o.bystander_from_s);
  o.deck_person = v.GetBool("deck_person", o.deck_person);
  o.deck_person_x_m = v.GetDouble("deck_person_x_m", o.deck_person_x_m);
  o.occluder = v.GetBool("occluder", o.occluder);
  o.figure = v.GetEnum("figure", o.figure, {"capsule", "human"});
  o.seed = static_cast<uint64_t>(v.GetInt("seed", static_cast<int>(o.seed)));
  const ConfigSection t = v.Section("tags");
  o.family = t.GetString("family", o.family);
  const double pole_x = t.GetDouble("pole_x_m", 1.6);
  const double size = t.GetDouble("size_m", 0.15);
  const auto ids = t.GetDoubleList("ids", {0, 1, 2, 3});
  const auto heights = t.GetDoubleList("heights_m", {-0.5, 0.0, 0.5, 1.0});
  if (ids.size() != heights.size()) {
    throw Error("needs as many heights as ids", {.key = "scene.tags.heights_m"});
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    o.tags.push_back({static_cast<int>(ids[i]), size, pole_x, heights[i]});
  }
  const auto extra = t.GetRows("extra", 4);  // [id, size_m, x_m, y_m]
  for (const auto& row : extra)
    o.tags.push_back({static_cast<int>(row[0]), row[1], row[2], row[3]});
  o.board_tag = t.GetBool("board_tag", o.board_tag);
  o.board_tag_id = t.GetInt("board_tag_id", o.board_tag_id);
  o.board_tag_size_m = t.GetDouble("board_tag_size_m", o.board_tag_size_m);
  o.Check();
  return o;
}

SceneTruth RenderScene(const SceneOptions& o, LandmarkDive& dive, const LandmarkDiveOptions& motion,
                       const std::filesystem::path& video_path) {
  o.Check();
  if (motion.time_jitter_s != 0) {
    throw Error("a rendered video has evenly spaced frames", {.key = "camera.time_jitter_s"},
                "set camera.time_jitter_s to 0 for a scene");
  }
  const CameraModel camera(o.camera);
  const capture::TagFamily family(o.family);
  const int width = o.camera.width, height = o.camera.height;
  const double fps = motion.sample_rate_hz;

  // The static background, drawn once.
  cv::Mat3b background(height, width);
  for (int y = 0; y < height; ++y) {
    const double u = static_cast<double>(y) / height;
    background.row(y).setTo(cv::Vec3b(static_cast<uint8_t>(200 - 40 * u),
                                      static_cast<uint8_t>(195 - 30 * u),
                                      static_cast<uint8_t>(185 - 25 * u)));
  }
  {
    cv::Mat noise(height, width, CV_8UC3);
    cv::RNG rng(o.seed);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(6));
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
    cv::Mat3b textured;
    cv::add(background, noise, textured);
    background = textured;
    Painter p(background, camera);
    p.Fill(Rect(-30, kWaterY_m - 8, 30, kWaterY_m), cv::Scalar(150, 110, 40));  // water
    for (int k = 0; k < 6; ++k) {
      const double y = kWaterY_m - 0.15 - 0.35 * k;
      p.Fill(Rect(-30, y - 0.02, 30, y), cv::Scalar(170, 130, 60));
    }
    p.Fill(Rect(-30, kWaterY_m - 0.02, 30, kWaterY_m + 0.02),
           cv::Scalar(210, 200, 190));  // deck edge
    p.Fill(Rect(-kBoardLength_m - 1.5, kWaterY_m, -kBoardLength_m + 0.8, -0.35),
           cv::Scalar(120, 125, 130));  // stand
    p.Fill({{-kFulcrumFromTip_m - 0.25, kWaterY_m},
            {-kFulcrumFromTip_m + 0.25, kWaterY_m},
            {-kFulcrumFromTip_m + 0.05, -kBoardThickness_m},
            {-kFulcrumFromTip_m - 0.05, -kBoardThickness_m}},
           cv::Scalar(90, 95, 100));  // fulcrum
  }
  // The pole, its tags and the towel stand in the plane of the dive, in front
  // of anyone walking behind: drawn once into a layer laid over each frame.
  cv::Mat3b foreground = background.clone();
  {
    Painter p(foreground, camera);
    if (!o.tags.empty()) {
      const double pole_x = o.tags.front().x_m;
      p.Fill(Rect(pole_x - 0.03, kWaterY_m, pole_x + 0.03, 2.4), cv::Scalar(60, 60, 60));
    }
    for (const auto& t : o.tags) {
      p.Tag(family.Pattern(t.id), family.width_at_border(), {t.x_m, t.y_m}, t.size_m, 0.0,
            o.camera.water_right);
    }
    if (o.occluder && o.tags.size() > 1) {
      // A towel hung over the right part of the second tag.
      const auto& t = o.tags[1];
      p.Fill(Rect(t.x_m + 0.1 * t.size_m, t.y_m - 0.7 * t.size_m, t.x_m + 0.9 * t.size_m,
                  t.y_m + 0.75 * t.size_m),
             cv::Scalar(70, 140, 190));
    }
  }
  // The water hides what is below its surface: a diver going in is drawn
  // behind three quarters of water.
  cv::Mat water_mask;
  {
    cv::Mat3b w(height, width, cv::Vec3b(0, 0, 0));
    Painter p(w, camera);
    p.Fill(Rect(-30, kWaterY_m - 8, 30, kWaterY_m), cv::Scalar(255, 255, 255));
    cv::cvtColor(w, water_mask, cv::COLOR_BGR2GRAY);
    water_mask = water_mask > 127;
  }
  cv::Mat3b blended(height, width);
  cv::Mat foreground_mask;
  {
    cv::Mat diff;
    cv::absdiff(foreground, background, diff);
    cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
    foreground_mask = diff > 0;
  }

  SceneTruth truth;
  truth.plane_to_pixel = camera.plane_to_pixel();
  truth.scale_m_per_px = camera.ScaleAtCentre();
  for (const auto& t : o.tags) truth.tags.push_back({t.id, {}});
  if (o.board_tag) truth.tags.push_back({o.board_tag_id, {}});

  const int fourcc = o.codec == "h264" ? cv::VideoWriter::fourcc('a', 'v', 'c', '1')
                                       : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  // Unique: two renders into one folder must not write one temporary file.
  const auto tmp = TemporarySibling(video_path).string();
  // A failed render leaves no half-written video behind.
  struct RemoveOnFailure {
    std::string path;
    bool done = false;
    ~RemoveOnFailure() {
      if (!done) std::filesystem::remove(path);
    }
  } guard{tmp};
  EnsureDirectory(video_path.parent_path());
  cv::VideoWriter writer(tmp, cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height));
  if (!writer.isOpened()) {
    throw Error(fmt::format("cannot write a {} video", o.codec), {.file = video_path.string()},
                "check that OpenCV was built with FFmpeg (libopencv-videoio)");
  }
  const cv::Mat board_pattern = o.board_tag ? family.Pattern(o.board_tag_id) : cv::Mat();
  const cv::Scalar skin(120, 160, 210), skin_far(90, 125, 170), suit(110, 45, 30),
      suit_far(85, 35, 25);
  DiveAt at{dive, {}, 0};
  auto& track = dive.track;
  for (int l = 0; l < kLandmarkCount; ++l) {
    track.x_px[l].assign(track.size(), 0.0);
    track.y_px[l].assign(track.size(), 0.0);
  }
  cv::Mat3f accumulator(height, width);
  cv::Mat3b frame(height, width);
  for (std::size_t i = 0; i < track.size(); ++i) {
    const double t = track.time_s[i];
    accumulator.setTo(cv::Scalar::all(0));
    const int samples = o.exposure_s > 0 ? o.blur_samples : 1;
    for (int k = 0; k < samples; ++k) {
      const double ts = samples == 1 ? t : t + o.exposure_s * ((k + 0.5) / samples - 0.5);
      at.Set(ts);
      background.copyTo(frame);
      Painter p(frame, camera);
      // People on the deck behind the board: the same figure walking (legs
      // swinging at `phase`) or standing.
      auto person = [&](double bx, double phase, double stride, double spread) {
        const cv::Point2d hip(bx, kWaterY_m + 0.85), neck(bx, kWaterY_m + 1.45);
        const cv::Scalar grey(95, 100, 110);
        for (double side : {-1.0, 1.0}) {
          const cv::Point2d foot(bx + side * (stride * std::sin(phase) + spread), kWaterY_m + 0.03);
          p.Fill(Capsule(hip, foot, 0.13), grey);
        }
        p.Fill(Capsule(hip, neck, 0.3), cv::Scalar(60, 90, 140));
        p.Fill(Circle({bx, kWaterY_m + 1.6}, 0.1), grey);
      };
      const double since = ts - track.time_s.front() - o.bystander_from_s;
      if (o.bystander && since >= 0) {
        // Someone walking along the deck from the water side.
        person(3.5 - 1.3 * since, 2 * kPi * 1.8 * ts, 0.25, 0);
      }
      if (o.deck_person) person(o.deck_person_x_m, 0, 0, 0.12);
      foreground.copyTo(frame, foreground_mask);
      // The board, deflected, and the plate with its tag under the tip.
      Poly board;
      for (int s = 0; s <= 40; ++s) {
        const double x = -kBoardLength_m + kBoardLength_m * s / 40.0;
        board.emplace_back(x, at.board_y * BoardShape(x));
      }
      for (int s = 40; s >= 0; --s) {
        const double x = -kBoardLength_m + kBoardLength_m * s / 40.0;
        board.emplace_back(x, at.board_y * BoardShape(x) - kBoardThickness_m);
      }
      p.Fill(board, cv::Scalar(225, 235, 240));
      if (o.board_tag) {
        const cv::Point2d c = BoardTagCentre(o, at.board_y);
        const double rot = BoardTagRotation(o, at.board_y);
        const double half = o.board_tag_size_m * 0.65;
        Poly plate = {{-half, -half}, {half, -half}, {half, half + 0.05}, {-half, half + 0.05}};
        for (auto& q : plate) {
          q = c + cv::Point2d(std::cos(rot) * q.x - std::sin(rot) * q.y,
                              std::sin(rot) * q.x + std::cos(rot) * q.y);
        }
        p.Fill(plate, cv::Scalar(245, 245, 245));
        p.Tag(board_pattern, family.width_at_border(), c, o.board_tag_size_m, rot,
              o.camera.water_right);
      }
      // The diver: far limbs, trunk and head, near limbs.
      using L = Landmark;
      auto P = [&](L l) { return at.landmarks[static_cast<std::size_t>(Index(l))]; };
      auto limbs = [&](L hip_or_shoulder, L knee, L ankle, L toe, const cv::Scalar& colour,
                       std::array<double, 3> widths) {
        p.Fill(Capsule(P(hip_or_shoulder), P(knee), widths[0]), colour);
        p.Fill(Capsule(P(knee), P(ankle), widths[1]), colour);
        p.Fill(Capsule(P(ankle), P(toe), widths[2]), colour);
      };
      // Markers sit on the skin of their own side: the far (left) side's are
      // drawn with it and hidden where the near side covers them.
      auto markers = [&](std::initializer_list<L> which) {
        if (!o.markers) return;
        for (L l : which) {
          cv::Mat hsv(1, 1, CV_8UC3,
                      cv::Scalar(static_cast<uint8_t>(Index(l) * 180 / kLandmarkCount), 255, 255));
          cv::Mat bgr;
          cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
          const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
          p.Fill(Circle(P(l), 0.025, 16), cv::Scalar(c[0], c[1], c[2]));
        }
      };
      if (o.figure == "human") {
        DrawHumanDiver(p, at.landmarks, motion.faces_board ? -1.0 : 1.0,
                       {skin, skin_far, suit, suit_far}, markers);
      } else {
        limbs(L::kShoulderL, L::kElbowL, L::kWristL, L::kFingertipL, skin_far,
              {0.09, 0.075, 0.055});
        limbs(L::kHipR, L::kKneeL, L::kAnkleL, L::kToeL, skin_far, {0.16, 0.11, 0.07});
        p.Fill(Capsule(P(L::kHipR), P(L::kKneeL) * 0.3 + P(L::kHipR) * 0.7, 0.17), suit_far);
        markers({L::kShoulderL, L::kElbowL, L::kWristL, L::kFingertipL, L::kKneeL, L::kAnkleL,
                 L::kToeL});
        p.Fill(Capsule(P(L::kHipR), P(L::kShoulderR), 0.30), suit);
        p.Fill(Capsule(P(L::kShoulderR), P(L::kEarR), 0.10), skin);
        p.Fill(Circle(P(L::kEarR), 0.11), skin);
        limbs(L::kHipR, L::kKneeR, L::kAnkleR, L::kToeR, skin, {0.16, 0.11, 0.07});
        p.Fill(Capsule(P(L::kHipR), P(L::kKneeR) * 0.3 + P(L::kHipR) * 0.7, 0.17), suit);
        limbs(L::kShoulderR, L::kElbowR, L::kWristR, L::kFingertipR, skin, {0.09, 0.075, 0.055});
        markers({L::kEarR, L::kShoulderR, L::kElbowR, L::kWristR, L::kFingertipR, L::kHipR,
                 L::kKneeR, L::kAnkleR, L::kToeR});
      }
      cv::addWeighted(frame, 0.25, background, 0.75, 0.0, blended);
      blended.copyTo(frame, water_mask);
      cv::accumulate(frame, accumulator);
    }
    cv::Mat3f image = accumulator * (o.brightness / samples);
    if (o.sensor_noise_sd > 0) {
      cv::Mat3f noise(height, width);
      cv::RNG rng(o.seed * 1000003ULL + i);
      rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(o.sensor_noise_sd));
      image += noise;
    }
    image.convertTo(frame, CV_8UC3);
    writer.write(frame);

    // Ground truth of this frame.
    for (int l = 0; l < kLandmarkCount; ++l) {
      const cv::Point2d q = camera.Project({track.x_m[l][i], track.y_m[l][i]});
      track.x_px[l][i] = q.x;
      track.y_px[l][i] = q.y;
    }
    for (std::size_t k = 0; k < o.tags.size(); ++k) {
      const auto corners = capture::TargetCorners({o.tags[k].x_m, o.tags[k].y_m}, o.tags[k].size_m,
                                                  0.0, o.camera.water_right);
      std::array<cv::Point2d, 4> px;
      for (std::size_t c = 0; c < 4; ++c) px[c] = camera.Project(corners[c]);
      truth.tags[k].corners_px.push_back(px);
    }
    if (o.board_tag) {
      const double board_y = dive.truth.board_y_m[i];
      const cv::Point2d c = BoardTagCentre(o, board_y);
      truth.board_tag_centre_m.push_back(c);
      const double rot = BoardTagRotation(o, board_y) * 180 / kPi;
      const auto corners = capture::TargetCorners(c, o.board_tag_size_m, rot, o.camera.water_right);
      std::array<cv::Point2d, 4> px;
      for (std::size_t q = 0; q < 4; ++q) px[q] = camera.Project(corners[q]);
      truth.tags.back().corners_px.push_back(px);
    }
  }
  writer.release();
  MoveIntoPlace(tmp, video_path);
  guard.done = true;
  return truth;
}

void WriteSceneTruth(const std::filesystem::path& dir, const LandmarkDive& dive,
                     const LandmarkDiveOptions& motion, const SceneOptions& scene,
                     const SceneTruth& truth, const std::string& effective_config_yaml) {
  const CameraModel camera(scene.camera);
  const kinematics::SegmentModel model = TrueSegmentModel(motion);
  // The five model segments and the CG per frame.
  std::vector<std::string> header = {"frame", "time_s", "phase"};
  for (int b = 0; b < kBodySegmentCount; ++b) {
    const std::string n(BodySegmentName(static_cast<BodySegment>(b)));
    for (const char* s : {"_x_m", "_y_m", "_x_px", "_y_px"}) header.push_back(n + s);
  }
  for (const char* s :
       {"cg_x_m", "cg_y_m", "cg_x_px", "cg_y_px", "trunk_angle_deg", "board_tip_y_m"}) {
    header.push_back(s);
  }
  CsvWriter w(header);
  const auto& track = dive.track;
  for (std::size_t i = 0; i < track.size(); ++i) {
    std::vector<std::string> row = {std::to_string(track.frame[i]), FormatNumber(track.time_s[i]),
                                    dive.truth.phase[i]};
    auto add_point = [&](const Eigen::Vector2d& m) {
      const cv::Point2d px = camera.Project({m.x(), m.y()});
      for (double v : {m.x(), m.y(), px.x, px.y}) row.push_back(FormatNumber(v));
    };
    Eigen::Matrix<double, kLandmarkCount, 2> lm;
    for (int l = 0; l < kLandmarkCount; ++l) lm.row(l) << track.x_m[l][i], track.y_m[l][i];
    for (int b = 0; b < kBodySegmentCount; ++b)
      add_point((model.body_segment_weights().row(b) * lm).transpose());
    add_point((model.cg_weights() * lm).transpose());
    row.push_back(FormatNumber(dive.truth.trunk_angle_deg[i]));
    row.push_back(FormatNumber(dive.truth.board_y_m[i]));
    w.AddCells(row);
  }
  nlohmann::ordered_json tags = nlohmann::ordered_json::array();
  for (const auto& t : scene.tags)
    tags.push_back({{"id", t.id}, {"size_m", t.size_m}, {"x_m", t.x_m}, {"y_m", t.y_m}});
  nlohmann::ordered_json h = nlohmann::ordered_json::array();
  for (int r = 0; r < 3; ++r)
    h.push_back(
        {truth.plane_to_pixel(r, 0), truth.plane_to_pixel(r, 1), truth.plane_to_pixel(r, 2)});
  const auto& dt = dive.truth;
  // The entry: the first landmark to reach the water after the apex.
  nlohmann::ordered_json entry = nullptr;
  {
    const double apex_t = dt.takeoff_s + dt.takeoff_cg_vy_m_per_s / 9.81;
    for (std::size_t i = 1; i < track.size() && entry.is_null(); ++i) {
      if (track.time_s[i] <= apex_t) continue;
      for (int l = 0; l < kLandmarkCount; ++l) {
        const double y0 = track.y_m[l][i - 1], y1 = track.y_m[l][i];
        if (y0 > kWaterY_m && y1 <= kWaterY_m) {
          const double u = (y0 - kWaterY_m) / (y0 - y1);
          entry = {
              {"time_s", track.time_s[i - 1] + u * (track.time_s[i] - track.time_s[i - 1])},
              {"distance_m", track.x_m[l][i - 1] + u * (track.x_m[l][i] - track.x_m[l][i - 1])},
              {"point", std::string(LandmarkName(static_cast<Landmark>(l)))},
              {"water_y_m", kWaterY_m}};
          break;
        }
      }
    }
  }
  const char* position = motion.flight_position == FlightPosition::kPike     ? "pike"
                         : motion.flight_position == FlightPosition::kTuck   ? "tuck"
                         : motion.flight_position == FlightPosition::kLayout ? "straight"
                                                                             : "hold";
  nlohmann::ordered_json json = TruthJson(dt);
  json["approach"] = dt.standing ? "standing" : "hurdle";
  json["aerial_position"] = position;
  json["entry"] = entry;
  json["takeoff_angular_momentum_kg_m2_per_s"] = motion.takeoff_angular_momentum_kg_m2_per_s;
  json["camera"] = {
      {"width", scene.camera.width},       {"height", scene.camera.height},
      {"focal_px", scene.camera.focal_px}, {"distortion", scene.camera.distortion},
      {"plane_to_undistorted_pixel", h},   {"scale_m_per_px_at_centre", truth.scale_m_per_px}};
  json["tags"] = tags;
  json["frame_rate_hz"] = motion.sample_rate_hz;
  json["frames"] = track.size();
  // A calibration section for the drawn tags, ready for `divelab calibrate`.
  std::string calib = fmt::format(
      "# calibration for the tags drawn in this scene (divelab synth)\ncalibration:\n  family: "
      "{}\n  "
      "water_side: {}\n  tags:\n",
      scene.family, scene.camera.water_right ? "right" : "left");
  for (const auto& t : scene.tags) {
    calib += fmt::format("    - {{id: {}, size_m: {}, x_m: {}, y_m: {}}}\n", t.id, t.size_m, t.x_m,
                         t.y_m);
  }
  if (scene.board_tag) {
    calib += fmt::format("  board_tags:\n    - {{id: {}, size_m: {}, tip_offset_m: [{}, {}]}}\n",
                         scene.board_tag_id, scene.board_tag_size_m, -scene.board_tag_x_m,
                         scene.board_tag_drop_m);
  }
  if (const capture::Intrinsics lens = camera.Lens(); lens.valid()) {
    calib += fmt::format("  intrinsics: {{fx: {}, fy: {}, cx: {}, cy: {}, distortion: [{}]}}\n",
                         lens.fx, lens.fy, lens.cx, lens.cy, fmt::join(lens.distortion, ", "));
  }
  EnsureDirectory(dir);
  WriteFileAtomically(dir / "landmarks.csv",
                      "# synthetic scene made by `divelab synth` (see README)\n" +
                          kinematics::LandmarkCsvText(track));
  WriteFileAtomically(dir / "segments.csv", w.text());
  WriteFileAtomically(dir / "truth.json", json.dump(2) + "\n");
  WriteFileAtomically(dir / "calibration.yaml", calib);
  WriteRunYaml(dir, effective_config_yaml);
}

}  // namespace divelab::synth
