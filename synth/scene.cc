#include "synth/scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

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
  if (floor && board_tag)
    throw Error("a floor has no board to carry a tag", {.key = "scene.tags.board_tag"},
                "set scene.tags.board_tag: false for dive.surface: floor");
  if (!(std::abs(pan_deg_per_s) <= 40))
    throw Error("must be within 40 deg/s", {.key = "scene.camera_path.pan_deg_per_s"});
  if (!(std::abs(zoom_per_s) <= 0.3))
    throw Error("must be within 0.3 a second", {.key = "scene.camera_path.zoom_per_s"});
  if (MovesTheCamera() && !camera.distortion.empty())
    throw Error("a camera path is drawn for an undistorted lens", {.key = "scene.distortion"},
                "set scene.distortion: [] with scene.camera_path");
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
  const ConfigSection path = v.Section("camera_path");
  o.pan_deg_per_s = path.GetDouble("pan_deg_per_s", o.pan_deg_per_s);
  o.zoom_per_s = path.GetDouble("zoom_per_s", o.zoom_per_s);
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
  o.floor =
      root.Section("dive").GetEnum("surface", o.floor, {{false, "springboard"}, {true, "floor"}});
  o.Check();
  return o;
}

namespace {

// What one instant of a scene shows besides the fixed scenery.
struct SceneMoment {
  std::optional<std::array<cv::Point2d, kLandmarkCount>> diver;
  bool faces_board = false;
  double board_y = 0;
  // Someone on the deck behind the board: where, the legs' swing (phase,
  // stride) or stance (spread), and how far above the deck (below: still in
  // the water, climbing out).
  struct Person {
    double x_m = 0, phase = 0, stride = 0, spread = 0, rise_m = 0;
  };
  std::vector<Person> people;
  bool Empty() const { return !diver && people.empty() && board_y == 0; }
};

// The scenery drawn once, and each frame drawn over it: the one renderer of
// a single dive's scene and of a practice.
class SceneRenderer {
 public:
  explicit SceneRenderer(const SceneOptions& o)
      : o_(o),
        camera_(o.camera),
        family_(o.family),
        width_(o.camera.width),
        height_(o.camera.height) {
    const int width = width_, height = height_;
    // The static background, drawn once.
    background_.create(height, width);
    for (int y = 0; y < height; ++y) {
      const double u = static_cast<double>(y) / height;
      background_.row(y).setTo(cv::Vec3b(static_cast<uint8_t>(200 - 40 * u),
                                         static_cast<uint8_t>(195 - 30 * u),
                                         static_cast<uint8_t>(185 - 25 * u)));
    }
    {
      cv::Mat noise(height, width, CV_8UC3);
      cv::RNG rng(o.seed);
      rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(6));
      cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
      cv::Mat3b textured;
      cv::add(background_, noise, textured);
      background_ = textured;
      Painter p(background_, camera_);
      if (o.floor) {
        // A gym: a wooden floor, a skirting board along the wall behind.
        p.Fill(Rect(-30, -8, 30, 0), cv::Scalar(95, 140, 175));
        for (int k = 0; k < 8; ++k) {
          const double y = -0.12 - 0.3 * k;
          p.Fill(Rect(-30, y - 0.015, 30, y), cv::Scalar(80, 120, 150));
        }
        p.Fill(Rect(-30, 0, 30, 0.12), cv::Scalar(200, 205, 210));
      }
    }
    if (!o.floor) {
      Painter p(background_, camera_);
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
    // The pole, its tags and the towel stand in the plane of the dive, in
    // front of anyone walking behind: drawn once into a layer laid over each
    // frame.
    foreground_ = background_.clone();
    {
      Painter p(foreground_, camera_);
      if (!o.tags.empty()) {
        const double pole_x = o.tags.front().x_m;
        p.Fill(Rect(pole_x - 0.03, o.floor ? 0.0 : kWaterY_m, pole_x + 0.03, 2.4),
               cv::Scalar(60, 60, 60));
      }
      for (const auto& t : o.tags) {
        p.Tag(family_.Pattern(t.id), family_.width_at_border(), {t.x_m, t.y_m}, t.size_m, 0.0,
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
    if (!o.floor) {
      cv::Mat3b w(height, width, cv::Vec3b(0, 0, 0));
      Painter p(w, camera_);
      p.Fill(Rect(-30, kWaterY_m - 8, 30, kWaterY_m), cv::Scalar(255, 255, 255));
      cv::cvtColor(w, water_mask_, cv::COLOR_BGR2GRAY);
      water_mask_ = water_mask_ > 127;
    }
    blended_.create(height, width);
    {
      cv::Mat diff;
      cv::absdiff(foreground_, background_, diff);
      cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
      foreground_mask_ = diff > 0;
    }
    if (o.board_tag) board_pattern_ = family_.Pattern(o.board_tag_id);
    accumulator_.create(height, width);
    image_.create(height, width);
    noise_.create(height, width);
    frame_.create(height, width);
  }

  const CameraModel& camera() const { return camera_; }

  // Frame `index` at time t: the moments over the exposure averaged, dimmed,
  // with the sensor's noise (seeded by the frame's index).
  const cv::Mat3b& Render(double t, std::size_t index,
                          const std::function<SceneMoment(double)>& moment_at) {
    const int samples = o_.exposure_s > 0 ? o_.blur_samples : 1;
    std::vector<SceneMoment> moments;
    bool idle = true;
    for (int k = 0; k < samples; ++k) {
      const double ts = samples == 1 ? t : t + o_.exposure_s * ((k + 0.5) / samples - 0.5);
      moments.push_back(moment_at(ts));
      idle = idle && moments.back().Empty();
    }
    // An empty scene (nobody, the board at rest) looks the same every time:
    // drawn once (a practice is mostly that).
    if (!idle || idle_image_.empty()) {
      accumulator_.setTo(cv::Scalar::all(0));
      for (const auto& m : moments) {
        Draw(m);
        cv::accumulate(frame_, accumulator_);
      }
      cv::multiply(accumulator_, cv::Scalar::all(o_.brightness / samples), image_);
      if (idle) image_.copyTo(idle_image_);
    } else {
      idle_image_.copyTo(image_);
    }
    if (o_.sensor_noise_sd > 0 && noise_field_.empty()) {
      rng_.state = o_.seed * 1000003ULL + index;
      rng_.fill(noise_, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(o_.sensor_noise_sd));
      image_ += noise_;
    } else if (o_.sensor_noise_sd > 0) {
      // A window of the larger noise field at an offset drawn per frame.
      cv::RNG pick(o_.seed * 1000003ULL + index);
      const int dx = pick.uniform(0, kNoiseMargin), dy = pick.uniform(0, kNoiseMargin);
      image_ += noise_field_(cv::Rect(dx, dy, width_, height_));
    }
    image_.convertTo(frame_, CV_8UC3);
    return frame_;
  }

  // From here on, each frame's noise is a window of one field drawn once,
  // at an offset drawn per frame: the same statistics per frame for a
  // fraction of the time (a long recording's frames cost mostly the noise).
  void UseNoiseField() {
    if (o_.sensor_noise_sd <= 0) return;
    noise_field_.create(height_ + kNoiseMargin, width_ + kNoiseMargin);
    cv::RNG rng(o_.seed * 7919ULL + 1);
    rng.fill(noise_field_, cv::RNG::NORMAL, cv::Scalar::all(0),
             cv::Scalar::all(o_.sensor_noise_sd));
  }

 private:
  void Draw(const SceneMoment& m) {
    background_.copyTo(frame_);
    Painter p(frame_, camera_);
    // People on the deck behind the board: the same figure walking (legs
    // swinging at `phase`) or standing.
    for (const auto& person : m.people) {
      const double bx = person.x_m, deck = (o_.floor ? 0.0 : kWaterY_m) + person.rise_m;
      const cv::Point2d hip(bx, deck + 0.85), neck(bx, deck + 1.45);
      const cv::Scalar grey(95, 100, 110);
      for (double side : {-1.0, 1.0}) {
        const cv::Point2d foot(bx + side * (person.stride * std::sin(person.phase) + person.spread),
                               deck + 0.03);
        p.Fill(Capsule(hip, foot, 0.13), grey);
      }
      p.Fill(Capsule(hip, neck, 0.3), cv::Scalar(60, 90, 140));
      p.Fill(Circle({bx, deck + 1.6}, 0.1), grey);
    }
    foreground_.copyTo(frame_, foreground_mask_);
    if (o_.floor) {
      if (m.diver) DrawDiver(p, *m.diver, m.faces_board);
      return;
    }
    // The board, deflected, and the plate with its tag under the tip.
    Poly board;
    for (int s = 0; s <= 40; ++s) {
      const double x = -kBoardLength_m + kBoardLength_m * s / 40.0;
      board.emplace_back(x, m.board_y * BoardShape(x));
    }
    for (int s = 40; s >= 0; --s) {
      const double x = -kBoardLength_m + kBoardLength_m * s / 40.0;
      board.emplace_back(x, m.board_y * BoardShape(x) - kBoardThickness_m);
    }
    p.Fill(board, cv::Scalar(225, 235, 240));
    if (o_.board_tag) {
      const cv::Point2d c = BoardTagCentre(o_, m.board_y);
      const double rot = BoardTagRotation(o_, m.board_y);
      const double half = o_.board_tag_size_m * 0.65;
      Poly plate = {{-half, -half}, {half, -half}, {half, half + 0.05}, {-half, half + 0.05}};
      for (auto& q : plate) {
        q = c + cv::Point2d(std::cos(rot) * q.x - std::sin(rot) * q.y,
                            std::sin(rot) * q.x + std::cos(rot) * q.y);
      }
      p.Fill(plate, cv::Scalar(245, 245, 245));
      p.Tag(board_pattern_, family_.width_at_border(), c, o_.board_tag_size_m, rot,
            o_.camera.water_right);
    }
    if (m.diver) DrawDiver(p, *m.diver, m.faces_board);
    cv::addWeighted(frame_, 0.25, background_, 0.75, 0.0, blended_);
    blended_.copyTo(frame_, water_mask_);
  }

  // The diver: far limbs, trunk and head, near limbs.
  void DrawDiver(Painter& p, const std::array<cv::Point2d, kLandmarkCount>& landmarks,
                 bool faces_board) {
    const cv::Scalar skin(120, 160, 210), skin_far(90, 125, 170), suit(110, 45, 30),
        suit_far(85, 35, 25);
    using L = Landmark;
    auto P = [&](L l) { return landmarks[static_cast<std::size_t>(Index(l))]; };
    auto limbs = [&](L hip_or_shoulder, L knee, L ankle, L toe, const cv::Scalar& colour,
                     std::array<double, 3> widths) {
      p.Fill(Capsule(P(hip_or_shoulder), P(knee), widths[0]), colour);
      p.Fill(Capsule(P(knee), P(ankle), widths[1]), colour);
      p.Fill(Capsule(P(ankle), P(toe), widths[2]), colour);
    };
    // Markers sit on the skin of their own side: the far (left) side's are
    // drawn with it and hidden where the near side covers them.
    auto markers = [&](std::initializer_list<L> which) {
      if (!o_.markers) return;
      for (L l : which) {
        cv::Mat hsv(1, 1, CV_8UC3,
                    cv::Scalar(static_cast<uint8_t>(Index(l) * 180 / kLandmarkCount), 255, 255));
        cv::Mat bgr;
        cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
        const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
        p.Fill(Circle(P(l), 0.025, 16), cv::Scalar(c[0], c[1], c[2]));
      }
    };
    if (o_.figure == "human") {
      DrawHumanDiver(p, landmarks, faces_board ? -1.0 : 1.0, {skin, skin_far, suit, suit_far},
                     markers);
      return;
    }
    limbs(L::kShoulderL, L::kElbowL, L::kWristL, L::kFingertipL, skin_far, {0.09, 0.075, 0.055});
    limbs(L::kHipR, L::kKneeL, L::kAnkleL, L::kToeL, skin_far, {0.16, 0.11, 0.07});
    p.Fill(Capsule(P(L::kHipR), P(L::kKneeL) * 0.3 + P(L::kHipR) * 0.7, 0.17), suit_far);
    markers(
        {L::kShoulderL, L::kElbowL, L::kWristL, L::kFingertipL, L::kKneeL, L::kAnkleL, L::kToeL});
    p.Fill(Capsule(P(L::kHipR), P(L::kShoulderR), 0.30), suit);
    p.Fill(Capsule(P(L::kShoulderR), P(L::kEarR), 0.10), skin);
    p.Fill(Circle(P(L::kEarR), 0.11), skin);
    limbs(L::kHipR, L::kKneeR, L::kAnkleR, L::kToeR, skin, {0.16, 0.11, 0.07});
    p.Fill(Capsule(P(L::kHipR), P(L::kKneeR) * 0.3 + P(L::kHipR) * 0.7, 0.17), suit);
    limbs(L::kShoulderR, L::kElbowR, L::kWristR, L::kFingertipR, skin, {0.09, 0.075, 0.055});
    markers({L::kEarR, L::kShoulderR, L::kElbowR, L::kWristR, L::kFingertipR, L::kHipR, L::kKneeR,
             L::kAnkleR, L::kToeR});
  }

  static constexpr int kNoiseMargin = 64;
  const SceneOptions& o_;
  const CameraModel camera_;
  const capture::TagFamily family_;
  const int width_, height_;
  cv::Mat3b background_, foreground_, blended_, frame_;
  cv::Mat water_mask_, foreground_mask_, board_pattern_;
  // Kept between frames: a frame allocates nothing.
  cv::Mat3f accumulator_, image_, noise_, idle_image_, noise_field_;
  cv::RNG rng_;
};

// A video written to a temporary file beside its place and moved there when
// complete: a failed render leaves no half-written video behind.
class SceneVideo {
 public:
  SceneVideo(const SceneOptions& o, double fps, const std::filesystem::path& video_path)
      : path_(video_path), tmp_(TemporarySibling(video_path)) {
    const int fourcc = o.codec == "h264" ? cv::VideoWriter::fourcc('a', 'v', 'c', '1')
                                         : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
    EnsureDirectory(video_path.parent_path());
    writer_.open(tmp_.string(), cv::CAP_FFMPEG, fourcc, fps,
                 cv::Size(o.camera.width, o.camera.height));
    if (!writer_.isOpened()) {
      throw Error(fmt::format("cannot write a {} video", o.codec), {.file = video_path.string()},
                  "check that OpenCV was built with FFmpeg (libopencv-videoio)");
    }
  }
  ~SceneVideo() {
    if (!done_) {
      writer_.release();
      std::error_code ec;
      std::filesystem::remove(tmp_, ec);
    }
  }
  void Write(const cv::Mat& frame) { writer_.write(frame); }
  void Finish() {
    writer_.release();
    MoveIntoPlace(tmp_, path_);
    done_ = true;
  }

 private:
  std::filesystem::path path_, tmp_;
  cv::VideoWriter writer_;
  bool done_ = false;
};

}  // namespace

SceneTruth RenderScene(const SceneOptions& o, LandmarkDive& dive, const LandmarkDiveOptions& motion,
                       const std::filesystem::path& video_path) {
  o.Check();
  if (motion.time_jitter_s != 0) {
    throw Error("a rendered video has evenly spaced frames", {.key = "camera.time_jitter_s"},
                "set camera.time_jitter_s to 0 for a scene");
  }
  // A moving camera: the still camera's picture drawn larger by a margin
  // that holds every frame's view, each frame cut from it through the pan
  // and zoom's homography.
  const CameraModel camera(o.camera);
  const double duration_s = dive.track.time_s.back() - dive.track.time_s.front();
  SceneOptions drawn = o;
  int margin = 0;
  if (o.MovesTheCamera()) {
    const double turn = std::abs(o.pan_deg_per_s) * duration_s * kPi / 180;
    const double widest = std::min(1.0, 1 + o.zoom_per_s * duration_s);
    margin = static_cast<int>(std::ceil(o.camera.focal_px * std::tan(turn) / widest +
                                        (1 / widest - 1) * 0.5 * o.camera.width)) +
             16;
    drawn.camera.width += 2 * margin;
    drawn.camera.height += 2 * margin;
  }
  SceneRenderer renderer(drawn);
  SceneTruth truth;
  truth.plane_to_pixel = camera.plane_to_pixel();
  truth.scale_m_per_px = camera.ScaleAtCentre();
  for (const auto& t : o.tags) truth.tags.push_back({t.id, {}});
  if (o.board_tag) truth.tags.push_back({o.board_tag_id, {}});

  SceneVideo video(o, motion.sample_rate_hz, video_path);
  DiveAt at{dive, {}, 0};
  auto& track = dive.track;
  for (int l = 0; l < kLandmarkCount; ++l) {
    track.x_px[l].assign(track.size(), 0.0);
    track.y_px[l].assign(track.size(), 0.0);
  }
  const auto moment_at = [&](double ts) {
    at.Set(ts);
    SceneMoment m{at.landmarks, motion.faces_board, at.board_y, {}};
    const double since = ts - track.time_s.front() - o.bystander_from_s;
    if (o.bystander && since >= 0) {
      // Someone walking along the deck from the water side.
      m.people.push_back({3.5 - 1.3 * since, 2 * kPi * 1.8 * ts, 0.25, 0, 0});
    }
    if (o.deck_person) m.people.push_back({o.deck_person_x_m, 0, 0, 0.12, 0});
    return m;
  };
  const cv::Matx33d k = camera.CameraMatrix(), k_inv = k.inv();
  cv::Mat moved;
  for (std::size_t i = 0; i < track.size(); ++i) {
    const cv::Mat& frame = renderer.Render(track.time_s[i], i, moment_at);
    cv::Matx33d h = cv::Matx33d::eye();
    if (o.MovesTheCamera()) {
      const double t = track.time_s[i] - track.time_s.front();
      const double a = o.pan_deg_per_s * t * kPi / 180, zoom = 1 + o.zoom_per_s * t;
      // A ray of the first frame turned by the pan (about the camera's
      // vertical axis) and seen with the focal length zoomed.
      const cv::Matx33d turn(std::cos(a), 0, -std::sin(a), 0, 1, 0, std::sin(a), 0, std::cos(a));
      const cv::Matx33d zoomed(zoom * k(0, 0), 0, k(0, 2), 0, zoom * k(1, 1), k(1, 2), 0, 0, 1);
      h = zoomed * turn * k_inv;
      const cv::Matx33d from_drawn = h * cv::Matx33d(1, 0, -margin, 0, 1, -margin, 0, 0, 1);
      cv::warpPerspective(frame, moved, from_drawn, {o.camera.width, o.camera.height},
                          cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      truth.camera_motion.push_back(h);
      video.Write(moved);
    } else {
      video.Write(frame);
    }
    const auto project = [&](const cv::Point2d& m) {
      const cv::Point2d q = camera.Project(m);
      return o.MovesTheCamera() ? capture::Apply(h, q) : q;
    };

    // Ground truth of this frame.
    for (int l = 0; l < kLandmarkCount; ++l) {
      const cv::Point2d q = project({track.x_m[l][i], track.y_m[l][i]});
      track.x_px[l][i] = q.x;
      track.y_px[l][i] = q.y;
    }
    for (std::size_t k = 0; k < o.tags.size(); ++k) {
      const auto corners = capture::TargetCorners({o.tags[k].x_m, o.tags[k].y_m}, o.tags[k].size_m,
                                                  0.0, o.camera.water_right);
      std::array<cv::Point2d, 4> px;
      for (std::size_t c = 0; c < 4; ++c) px[c] = project(corners[c]);
      truth.tags[k].corners_px.push_back(px);
    }
    if (o.board_tag) {
      const double board_y = dive.truth.board_y_m[i];
      const cv::Point2d c = BoardTagCentre(o, board_y);
      truth.board_tag_centre_m.push_back(c);
      const double rot = BoardTagRotation(o, board_y) * 180 / kPi;
      const auto corners = capture::TargetCorners(c, o.board_tag_size_m, rot, o.camera.water_right);
      std::array<cv::Point2d, 4> px;
      for (std::size_t q = 0; q < 4; ++q) px[q] = project(corners[q]);
      truth.tags.back().corners_px.push_back(px);
    }
  }
  video.Finish();
  return truth;
}

namespace {

// The entry: the first landmark to reach the water after the apex (null when
// none does within the track).
nlohmann::ordered_json EntryTruth(const LandmarkDive& dive) {
  const auto& track = dive.track;
  const auto& dt = dive.truth;
  const double apex_t = dt.takeoff_s + dt.takeoff_cg_vy_m_per_s / 9.81;
  for (std::size_t i = 1; i < track.size(); ++i) {
    if (track.time_s[i] <= apex_t) continue;
    for (int l = 0; l < kLandmarkCount; ++l) {
      const double y0 = track.y_m[l][i - 1], y1 = track.y_m[l][i];
      if (y0 > kWaterY_m && y1 <= kWaterY_m) {
        const double u = (y0 - kWaterY_m) / (y0 - y1);
        return {{"time_s", track.time_s[i - 1] + u * (track.time_s[i] - track.time_s[i - 1])},
                {"distance_m", track.x_m[l][i - 1] + u * (track.x_m[l][i] - track.x_m[l][i - 1])},
                {"point", std::string(LandmarkName(static_cast<Landmark>(l)))},
                {"water_y_m", kWaterY_m}};
      }
    }
  }
  return nullptr;
}

// A calibration section for the drawn tags, ready for `divelab calibrate`.
std::string CalibrationYaml(const SceneOptions& scene, const CameraModel& camera) {
  std::string calib = fmt::format(
      "# calibration for the tags drawn in this scene (divelab synth)\ncalibration:\n  family: "
      "{}\n  "
      "water_side: {}\n{}  tags:\n",
      scene.family, scene.camera.water_right ? "right" : "left",
      scene.MovesTheCamera() ? "  camera: registered   # the camera pans and zooms\n" : "");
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
  return calib;
}

}  // namespace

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
      cv::Point2d px = camera.Project({m.x(), m.y()});
      if (!truth.camera_motion.empty()) px = capture::Apply(truth.camera_motion[i], px);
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
  const nlohmann::ordered_json entry = EntryTruth(dive);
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
  if (!truth.camera_motion.empty()) {
    // Per frame, the first frame's pixels -> this frame's.
    nlohmann::ordered_json path = nlohmann::ordered_json::array();
    for (const auto& m : truth.camera_motion) {
      nlohmann::ordered_json rows = nlohmann::ordered_json::array();
      for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
      path.push_back(rows);
    }
    json["camera"]["pan_deg_per_s"] = scene.pan_deg_per_s;
    json["camera"]["zoom_per_s"] = scene.zoom_per_s;
    json["camera"]["first_frame_to_frame"] = path;
  }
  json["tags"] = tags;
  json["frame_rate_hz"] = motion.sample_rate_hz;
  json["frames"] = track.size();
  const std::string calib = CalibrationYaml(scene, camera);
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

namespace divelab::synth {

namespace {

// The time a dive's diver is in view: from its first sample to the end of
// its track and the second it takes to sink out of sight.
constexpr double kSinkS = 1.0;
// How fast people walk on the board and the deck (m/s), and how long a climb
// out of the water takes.
constexpr double kWalkMPerS = 1.0;
constexpr double kClimbS = 2.0;

// A standing take-off's diver walks out along the board to where the dive
// begins (the board bending under them as they pass the fulcrum), as a diver
// does; a hurdle's diver comes into the picture in the hurdle's flight.
// A dry-land practice: the jumper walks onto the mark from the left, stands,
// jumps and lands, straightens up, stands a moment and walks on out of the
// picture to the right.
constexpr double kFloorWalkIn_m = 3.0, kFloorWalkOut_m = 3.5;
constexpr double kRecoverS = 0.8, kStandAfterS = 0.7;

double WalkInS(const PracticeScript::Dive& d) {
  if (d.motion.floor) return kFloorWalkIn_m / kWalkMPerS;
  return d.motion.standing ? (d.motion.contact_x_m - (-kBoardLength_m - 0.6)) / 1.0 : 0.0;
}

double DiveEnd(const PracticeScript::Dive& d, const LandmarkDive& dive) {
  const double track_s = dive.track.time_s.back() - dive.track.time_s.front();
  if (d.motion.floor)
    return d.start_s + track_s + kRecoverS + kStandAfterS + kFloorWalkOut_m / kWalkMPerS;
  return d.start_s + track_s + kSinkS;
}

// How long a dive keeps its diver in the picture after its start, at most,
// for the check that two never overlap (before the motion is made): a dive
// 5 s; a jump its stand, at most 2 s of dip, drive and flight, its landing,
// and the walk off.
double BusyAfterStartS(const PracticeScript::Dive& d) {
  if (!d.motion.floor) return 5;
  return d.motion.stand_s + 2 + d.motion.landing_s + kRecoverS + kStandAfterS +
         kFloorWalkOut_m / kWalkMPerS;
}

using Figure = std::array<cv::Point2d, kLandmarkCount>;

Figure Shifted(Figure f, double dx_m) {
  for (auto& q : f) q.x += dx_m;
  return f;
}

// Walking: `walked_m` into a walk of `total_m` along +x from `stance`
// (standing, the toes on the floor). The body glides; the feet step, one
// swinging forward, lifted up to 10 cm, while the other stays on the floor.
// The stride grows over the first step and shrinks over the last, so that
// the walk starts and ends in the stance.
Figure Stepping(Figure f, double walked_m, double total_m) {
  constexpr double kStep_m = 0.7, kLift_m = 0.10;
  const double c = walked_m / kStep_m, n = std::floor(c), s = c - n;
  const double amplitude = std::clamp(std::min(walked_m, total_m - walked_m) / kStep_m, 0.0, 1.0);
  const bool right_swings = static_cast<long>(n) % 2 == 0;
  const double lift = amplitude * kLift_m * std::sin(kPi * s);
  for (const bool right : {true, false}) {
    const bool swings = right == right_swings;
    const double dx = amplitude * kStep_m * (swings ? s - 0.5 : 0.5 - s);
    const double dy = swings ? lift : 0.0;
    const auto at = [&](Landmark l) -> cv::Point2d& { return f[static_cast<std::size_t>(l)]; };
    // The swinging knee bends forward.
    at(right ? Landmark::kKneeR : Landmark::kKneeL) +=
        cv::Point2d(0.5 * dx + (swings ? 0.6 * lift : 0.0), 0.5 * dy);
    at(right ? Landmark::kAnkleR : Landmark::kAnkleL) += cv::Point2d(dx, dy);
    at(right ? Landmark::kToeR : Landmark::kToeL) += cv::Point2d(dx, dy);
  }
  return f;
}

// A balk's times: out to the tip, standing, back past the board's end.
struct BalkTimes {
  double walk_out_s, turn_s, end_s;
};
constexpr double kBalkFromX_m = -kBoardLength_m - 0.6, kBalkTipX_m = -0.35;
// On the floor: onto the mark from the left, and on out to the right.
BalkTimes TimesOf(const PracticeScript::Balk& b, bool floor) {
  const double in = (floor ? kFloorWalkIn_m : kBalkTipX_m - kBalkFromX_m) / kWalkMPerS;
  const double out = (floor ? kFloorWalkOut_m : kBalkTipX_m - kBalkFromX_m) / kWalkMPerS;
  return {b.start_s + in, b.start_s + in + b.stand_s, b.start_s + in + b.stand_s + out};
}
double ClimbEnd(const PracticeScript::ClimbOut& c) { return c.start_s + kClimbS + 6.0 / 1.3; }
double WalkEnd(const PracticeScript::Walk& w) {
  return w.start_s + 10.0 / std::abs(w.speed_m_per_s);
}

}  // namespace

void PracticeScript::Check() const {
  if (!(duration_s > 0 && duration_s <= 4 * 3600))
    throw ConfigError("must be in (0, 14400] s", {.key = "practice.duration_s"});
  if (!(rate_hz >= 10 && rate_hz <= 1000))
    throw ConfigError("must be in [10, 1000] Hz", {.key = "practice.rate_hz"});
  // The diver on the board: dives and balks one at a time.
  std::vector<std::pair<double, double>> board;
  for (std::size_t k = 0; k < dives.size(); ++k) {
    if (dives[k].motion.floor != floor)
      throw ConfigError(floor ? "a dry-land practice's jumps are jumps from the floor"
                              : "a jump from the floor in a practice on the springboard",
                        {.key = fmt::format("practice.dives.{}.config", k)},
                        "give every jump's config and the practice's the same dive.surface");
    const double from = dives[k].start_s - WalkInS(dives[k]);
    const double busy = BusyAfterStartS(dives[k]);
    if (!(from >= 0 && dives[k].start_s + busy <= duration_s))
      throw ConfigError(
          fmt::format("starts outside the recording (it needs {:.1f} s before its end, and a "
                      "standing take-off the walk onto its place before it)",
                      busy),
          {.key = fmt::format("practice.dives.{}.start_s", k)});
    board.emplace_back(from, dives[k].start_s + busy);
  }
  if (floor && !climb_outs.empty())
    throw ConfigError("a dry-land practice has no water to climb out of",
                      {.key = "practice.climb_outs"});
  if (floor && !balks.empty() && dives.empty())
    throw ConfigError("a dry-land practice's balk is its first jumper's: give a jump",
                      {.key = "practice.balks"});
  for (std::size_t k = 0; k < balks.size(); ++k) {
    const BalkTimes t = TimesOf(balks[k], floor);
    if (!(balks[k].start_s >= 0 && t.end_s <= duration_s && balks[k].stand_s >= 0))
      throw ConfigError("lies outside the recording",
                        {.key = fmt::format("practice.balks.{}.start_s", k)});
    board.emplace_back(balks[k].start_s, t.end_s);
  }
  std::sort(board.begin(), board.end());
  for (std::size_t k = 1; k < board.size(); ++k)
    if (board[k].first < board[k - 1].second)
      throw ConfigError(fmt::format("two people on the board at {:.1f} s: dives take 5 s, a balk "
                                    "its walks and its stand",
                                    board[k].first),
                        {.key = "practice"});
}

PracticeScript ReadPracticeScript(const ConfigSection& root,
                                  const std::filesystem::path& config_dir) {
  const ConfigSection p = root.Section("practice");
  PracticeScript s;
  s.floor =
      root.Section("dive").GetEnum("surface", s.floor, {{false, "springboard"}, {true, "floor"}});
  s.duration_s = p.GetDouble("duration_s", s.duration_s);
  s.rate_hz = p.GetDouble("rate_hz", s.rate_hz);
  for (const ConfigSection& d : p.GetMaps("dives")) {
    PracticeScript::Dive dive;
    const std::string file = d.GetString("config", "");
    if (file.empty())
      throw ConfigError("each dive needs its synth config", {.key = d.Path("config")});
    const auto path =
        std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : config_dir / file;
    // Only its motion is read (its picture is the practice's), so its other
    // sections are not checked here: `divelab synth` on it checks them.
    auto config = Config::Load(path);
    try {
      dive.motion = ReadLandmarkDiveOptions(config->Root());
    } catch (const Error& e) {
      throw Error(e.what(), {.file = path.string(), .key = e.context().key}, e.hint(), e.kind());
    }
    dive.motion.sample_rate_hz = s.rate_hz;
    dive.motion.start_time_s = 0;
    // Filmed: the picture carries the noise, not the drawn body.
    dive.motion.landmark_noise_sd_m = 0;
    dive.motion.board_noise_sd_m = 0;
    dive.motion.time_jitter_s = 0;
    // The practice's own pacing of a standing start: how long the diver
    // stands before the press or dip, and a jump's time on the floor after
    // landing before straightening up.
    dive.motion.stand_s = d.GetDouble("stand_s", dive.motion.stand_s);
    dive.motion.landing_s = d.GetDouble("landing_s", dive.motion.landing_s);
    try {
      dive.motion.Check();
    } catch (const Error& e) {
      throw ConfigError(
          e.what(),
          {.key = d.Path(e.context().key == "motion.landing_s" ? "landing_s" : "stand_s")});
    }
    dive.name = d.GetString("name", path.stem().string());
    dive.start_s = d.GetDouble("start_s", 0);
    s.dives.push_back(std::move(dive));
  }
  for (const ConfigSection& b : p.GetMaps("balks"))
    s.balks.push_back({b.GetDouble("start_s", 0), b.GetDouble("stand_s", 3)});
  for (const ConfigSection& c : p.GetMaps("climb_outs"))
    s.climb_outs.push_back({c.GetDouble("start_s", 0), c.GetDouble("x_m", 3.4)});
  for (const ConfigSection& w : p.GetMaps("walks"))
    s.walks.push_back({w.GetDouble("start_s", 0), w.GetDouble("from_x_m", 4.8),
                       w.GetDouble("speed_m_per_s", -1.3)});
  s.Check();
  return s;
}

nlohmann::ordered_json RenderPractice(const SceneOptions& o, const PracticeScript& script,
                                      const std::filesystem::path& video_path) {
  o.Check();
  script.Check();
  if (script.floor != o.floor)
    throw ConfigError("the practice and its picture disagree on the surface",
                      {.key = "dive.surface"});
  using Json = nlohmann::ordered_json;
  std::vector<LandmarkDive> dives;
  for (const auto& d : script.dives) dives.push_back(MakeLandmarkDive(d.motion));
  // The balking diver's stance: the first dive's athlete standing still on
  // the loaded board, as a standing take-off begins.
  std::array<cv::Point2d, kLandmarkCount> stance{};
  double stance_board_y = 0;
  if (!script.balks.empty()) {
    LandmarkDiveOptions standing =
        script.dives.empty() ? LandmarkDiveOptions{} : script.dives.front().motion;
    standing.standing = true;
    standing.faces_board = false;
    const LandmarkDive still = MakeLandmarkDive(standing);
    double toe_x = 0;
    for (int l = 0; l < kLandmarkCount; ++l) {
      stance[static_cast<std::size_t>(l)] = {still.track.x_m[l][0], still.track.y_m[l][0]};
      if (static_cast<Landmark>(l) == Landmark::kToeR) toe_x = still.track.x_m[l][0];
    }
    for (auto& q : stance) q.x -= toe_x;  // toes at x = 0
    stance_board_y = still.truth.board_y_m.front();
  }
  std::vector<DiveAt> at;
  for (const auto& d : dives) at.push_back({d, {}, 0});

  SceneRenderer renderer(o);
  renderer.UseNoiseField();
  SceneVideo video(o, script.rate_hz, video_path);
  const auto moment_at = [&](double t) {
    SceneMoment m;
    for (std::size_t k = 0; k < dives.size(); ++k) {
      const auto& d = script.dives[k];
      const auto& ts = dives[k].track.time_s;
      const double local = t - d.start_s + ts.front();
      if (script.floor) {
        if (t < d.start_s - WalkInS(d) || t > DiveEnd(d, dives[k])) continue;
        m.faces_board = d.motion.faces_board;
        at[k].Set(ts.front());
        const Figure first = at[k].landmarks;
        const double track_end = d.start_s + (ts.back() - ts.front());
        if (t < d.start_s) {  // walking onto the mark
          const double left = kWalkMPerS * (d.start_s - t);
          m.diver = Shifted(Stepping(first, kFloorWalkIn_m - left, kFloorWalkIn_m), -left);
          continue;
        }
        at[k].Set(std::min(local, ts.back()));
        if (t <= track_end) {
          m.diver = at[k].landmarks;
          continue;
        }
        // Landed: up from the catch into the stance where the toes are, a
        // moment standing, then on out of the picture.
        const std::size_t toe = static_cast<std::size_t>(Index(Landmark::kToeR));
        const Figure caught = at[k].landmarks;
        const Figure standing = Shifted(first, caught[toe].x - first[toe].x);
        const double u = t - track_end;
        if (u < kRecoverS) {
          const double v = u / kRecoverS, w = v * v * (3 - 2 * v);
          Figure f;
          for (std::size_t l = 0; l < f.size(); ++l) f[l] = caught[l] * (1 - w) + standing[l] * w;
          m.diver = f;
        } else {
          const double walked = kWalkMPerS * std::max(0.0, u - kRecoverS - kStandAfterS);
          m.diver = Shifted(Stepping(standing, walked, kFloorWalkOut_m), walked);
        }
        continue;
      }
      if (local < ts.front() && t >= d.start_s - WalkInS(d)) {
        // Walking out: the first sample's stance, further back.
        at[k].Set(ts.front());
        const double back = kWalkMPerS * (d.start_s - t);
        const double x = d.motion.contact_x_m - back;
        const double out = std::clamp((x + kFulcrumFromTip_m) / kFulcrumFromTip_m, 0.0, 1.0);
        const double first_board_y = dives[k].truth.board_y_m.front();
        m.board_y = first_board_y * out * out;
        auto lm = at[k].landmarks;
        for (auto& q : lm) q += cv::Point2d(-back, m.board_y * BoardShape(x) - first_board_y);
        m.diver = lm;
        m.faces_board = d.motion.faces_board;
        continue;
      }
      if (local < ts.front() || t > DiveEnd(d, dives[k])) continue;
      at[k].Set(std::min(local, ts.back()));
      auto lm = at[k].landmarks;
      if (local > ts.back()) {
        // Under the water, going down at the speed it went in, or faster.
        const std::size_t n = ts.size();
        const double vy =
            std::min(-2.0, (dives[k].truth.cg_y_m[n - 1] - dives[k].truth.cg_y_m[n - 2]) /
                               (ts[n - 1] - ts[n - 2]));
        for (auto& q : lm) q.y += vy * (local - ts.back());
      }
      m.diver = lm;
      m.faces_board = d.motion.faces_board;
      m.board_y = local <= ts.back() ? at[k].board_y : 0;
    }
    for (const auto& b : script.balks) {
      const BalkTimes bt = TimesOf(b, script.floor);
      if (t < b.start_s || t > bt.end_s) continue;
      if (script.floor) {
        // Onto the first jumper's mark, a stand, and on out without jumping.
        const double mark = script.dives.front().motion.contact_x_m;
        if (t < bt.walk_out_s) {
          const double left = kWalkMPerS * (bt.walk_out_s - t);
          m.diver = Shifted(Stepping(stance, kFloorWalkIn_m - left, kFloorWalkIn_m), mark - left);
        } else {
          const double walked = kWalkMPerS * std::max(0.0, t - bt.turn_s);
          m.diver = Shifted(Stepping(stance, walked, kFloorWalkOut_m), mark + walked);
        }
        continue;
      }
      const double x = t < bt.walk_out_s ? kBalkFromX_m + kWalkMPerS * (t - b.start_s)
                       : t < bt.turn_s   ? kBalkTipX_m
                                         : kBalkTipX_m - kWalkMPerS * (t - bt.turn_s);
      // The board bends under them as far as they stand out past the fulcrum.
      const double out =
          std::clamp((x - kBalkTipX_m + kFulcrumFromTip_m) / kFulcrumFromTip_m, 0.0, 1.0);
      m.board_y = stance_board_y * out * out;
      auto lm = stance;
      for (auto& q : lm) q += cv::Point2d(x, m.board_y * BoardShape(x) - stance_board_y);
      m.diver = lm;
    }
    for (const auto& c : script.climb_outs) {
      if (t < c.start_s || t > ClimbEnd(c)) continue;
      const double u = t - c.start_s;
      if (u < kClimbS) {
        m.people.push_back({c.x_m, 0, 0, 0.05, -1.7 * (1 - u / kClimbS)});
      } else {
        const double w = u - kClimbS;
        m.people.push_back({c.x_m + 1.3 * w, 2 * kPi * 1.8 * w, 0.25, 0, 0});
      }
    }
    for (const auto& w : script.walks) {
      if (t < w.start_s || t > WalkEnd(w)) continue;
      const double u = t - w.start_s;
      m.people.push_back({w.from_x_m + w.speed_m_per_s * u, 2 * kPi * 1.8 * u, 0.25, 0, 0});
    }
    return m;
  };
  const auto frames = static_cast<std::size_t>(std::floor(script.duration_s * script.rate_hz));
  for (std::size_t i = 0; i < frames; ++i) {
    const double t = static_cast<double>(i) / script.rate_hz;
    video.Write(renderer.Render(t, i, moment_at));
  }
  video.Finish();

  Json truth{{"frame_rate_hz", script.rate_hz},
             {"frames", frames},
             {"duration_s", static_cast<double>(frames) / script.rate_hz}};
  Json jd = Json::array();
  for (std::size_t k = 0; k < dives.size(); ++k) {
    const auto& d = script.dives[k];
    const double offset = d.start_s - dives[k].track.time_s.front();
    const auto& dt = dives[k].truth;
    if (script.floor) {
      jd.push_back({{"name", d.name},
                    {"start_s", d.start_s},
                    {"walk_in_from_s", d.start_s - WalkInS(d)},
                    {"takeoff_s", dt.takeoff_s + offset},
                    {"landing_s", dt.landing_s + offset},
                    {"end_s", DiveEnd(d, dives[k])},
                    {"takeoff_vy_m_per_s", dt.takeoff_cg_vy_m_per_s},
                    {"rise_m", dt.apex_height_m - dt.takeoff_cg_y_m},
                    {"flight_time_s", dt.landing_s - dt.takeoff_s}});
      continue;
    }
    Json entry = EntryTruth(dives[k]);
    if (!entry.is_null()) entry["time_s"] = entry["time_s"].get<double>() + offset;
    jd.push_back({{"name", d.name},
                  {"start_s", d.start_s},
                  {"walk_in_from_s", d.start_s - WalkInS(d)},
                  {"touchdown_s", dt.touchdown_s + offset},
                  {"takeoff_s", dt.takeoff_s + offset},
                  {"entry", entry},
                  {"end_s", DiveEnd(d, dives[k])},
                  {"takeoff_vy_m_per_s", dt.takeoff_cg_vy_m_per_s},
                  {"apex_height_m", dt.apex_height_m}});
  }
  truth["dives"] = jd;
  Json jb = Json::array();
  for (const auto& b : script.balks) {
    const BalkTimes bt = TimesOf(b, script.floor);
    jb.push_back({{"start_s", b.start_s},
                  {"at_tip_s", bt.walk_out_s},
                  {"turn_s", bt.turn_s},
                  {"end_s", bt.end_s}});
  }
  truth["balks"] = jb;
  Json jc = Json::array();
  for (const auto& c : script.climb_outs)
    jc.push_back({{"start_s", c.start_s}, {"x_m", c.x_m}, {"end_s", ClimbEnd(c)}});
  truth["climb_outs"] = jc;
  Json jw = Json::array();
  for (const auto& w : script.walks) jw.push_back({{"start_s", w.start_s}, {"end_s", WalkEnd(w)}});
  truth["walks"] = jw;
  return truth;
}

void WritePracticeTruth(const std::filesystem::path& dir, const SceneOptions& scene,
                        const nlohmann::ordered_json& truth,
                        const std::string& effective_config_yaml) {
  EnsureDirectory(dir);
  WriteFileAtomically(dir / "truth.json", truth.dump(2) + "\n");
  WriteFileAtomically(dir / "calibration.yaml", CalibrationYaml(scene, CameraModel(scene.camera)));
  WriteRunYaml(dir, effective_config_yaml);
}

}  // namespace divelab::synth
