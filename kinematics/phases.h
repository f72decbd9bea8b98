// Dive phases from the board tip when it is tracked, else from the feet
// (toes), refined with the CG.
#pragma once

#include <limits>
#include <string>
#include <vector>

namespace divelab::kinematics {

/// One event: its time (interpolated between frames where it falls between
/// them), the frame index of the video and the sample index in the track.
struct Event {
  double time_s = 0;
  long frame = -1;
  int index = -1;
  /// false when the event lies outside the recording (e.g. the hurdle started
  /// before the first frame) and the value is the edge of the recording, or
  /// when it does not apply (a standing take-off has no touchdown).
  bool observed = false;
};

/// How the diver gets onto the board before the take-off.
enum class Approach {
  kAuto,      // decide from the recording
  kHurdle,    // a hurdle flight lands on the board (forward and reverse dives)
  kStanding,  // a standing press on the board's end (back and inward dives, standing dives)
};
const char* ApproachName(Approach approach);

/// What the diver takes off from (config key dive.surface).
enum class Surface {
  kSpringboard,
  kFloor,  // dry land: a rigid floor at y = 0, a standing start, a landing on it
};
const char* SurfaceName(Surface surface);

struct PhaseOptions {
  /// Set from dive.surface. On the floor there is no board: the phases come
  /// from the toes and the CG alone, the flight is the longest time in the
  /// air after a stretch on the floor, and it ends in a landing.
  Surface surface = Surface::kSpringboard;
  /// Height of the toe landmark above the board surface when the foot stands
  /// on it (m): 0 for a marker at the toe tip, ~0.01-0.02 for a pose model's
  /// foot-index keypoint. Touchdown is interpolated where the toe reaches it.
  double toe_height_on_board_m = 0.0;
  /// The feet count as on the board while the lower toe is within this
  /// tolerance of its on-board height (m); it absorbs digitising noise.
  /// Used only when the board tip is not tracked.
  double toe_contact_height_m = 0.03;
  /// Take-off is when the contact force vanishes, i.e. when the CG acceleration
  /// comes down to free fall. The CG refinement is used only when the recoil
  /// shows an excess acceleration above this (m/s^2); otherwise the feet or
  /// the board decide.
  double takeoff_acceleration_tolerance_m_per_s2 = 1.0;
  /// Fewest consecutive frames that count as board contact.
  int min_contact_frames = 3;
  /// With a tracked tip: the board must go at least this far below its rest
  /// level (m) for a press; shallower, the phases come from the toes.
  double min_board_depression_m = 0.05;
  /// With a tracked tip: the board counts as unloaded while within this of
  /// its rest level (m). The tip's tracking noise (a board tag: ~4 mm) must be
  /// well inside it.
  double board_rest_tolerance_m = 0.015;
  /// With a tracked tip: the diver leaves the board when the tip rises through
  /// its rest level plus this (m). A board of effective mass m_b and stiffness
  /// k can no longer keep up with a diver in free fall above m_b g / k (about
  /// 2 cm for the thesis's board); 0 takes the rest level itself (the
  /// thesis's second separation criterion). Negative: from the board model
  /// (the pipeline sets m_b g / k of the configured board; alone, 0).
  double board_takeoff_lift_m = -1.0;
  /// Without a tracked tip: toes more than this far beyond the tip (m, along
  /// x toward the water) are not on the board. 0 disables the check.
  double max_toe_beyond_tip_m = 0.25;
  /// Without a tracked tip: the deepest the toes can go on a loaded board (m
  /// below the tip's rest level); lower toes are in the water, not on the board.
  double max_board_depression_m = 0.6;
  /// hurdle, standing or auto (see Approach). A dive code sets it: back and
  /// inward dives are standing.
  Approach approach = Approach::kAuto;
  void Check() const;  // key: phases.*
};

/// hurdle flight [hurdle_start, touchdown) -> board contact [touchdown, takeoff]
/// (with maximum depression inside) -> flight (takeoff, flight_end].
/// A standing take-off: standing [start, press_start) -> the final press
/// [press_start, takeoff] -> flight.
struct DivePhases {
  Approach approach = Approach::kHurdle;  // as found (never kAuto)
  Event hurdle_start, touchdown, press_start, max_depression, takeoff, flight_end;
  /// Water contact (the first body point reaching the water), when the board
  /// height is known; `entry_predicted` when it was extrapolated from the
  /// flight because the water line or the body was not in view.
  Event entry;
  bool entry_predicted = false;
  /// On the floor: the toes back down on it after the flight (interpolated
  /// to where they reach their height on the floor); not observed when the
  /// recording ends in the air.
  Event landing;
  std::string method;  // "toes", "toes+cg", "board" or "board+cg"
  std::vector<std::string> warnings;
  /// The start of the contact that ends in the take-off: touchdown, or the
  /// start of the final press of a standing take-off.
  const Event& contact_start() const {
    return approach == Approach::kStanding ? press_start : touchdown;
  }
};

/// The signals the phases are found from; every vector has one value per
/// sample (NaN where unknown). Optional signals are empty when not available.
struct PhaseInputs {
  std::vector<double> time_s;
  std::vector<long> frame;
  std::vector<double> toe_y_m;        // the lower of the two toes, smoothed
  std::vector<double> toe_x_m;        // its horizontal position (optional)
  std::vector<double> board_y_m;      // the smoothed board tip (optional)
  std::vector<double> board_raw_y_m;  // the tip as measured (optional; refines touchdown)
  std::vector<double> cg_y_m, cg_vy_m_per_s, cg_ay_m_per_s2;  // smoothed CG (optional)
};

/// Detects the phases.
///
/// With a tracked tip that goes down by at least min_board_depression_m, the
/// board decides: maximum depression is its lowest point; touchdown is where
/// the unloaded board starts to go down (a quadratic through the first loaded
/// samples, back to the rest level); a standing take-off is recognised by a
/// board that is loaded from the start (no unloaded stretch before the
/// press), its press start being the last top of the board before the
/// lowest point; take-off is where the tip rises through its rest level (plus
/// board_takeoff_lift_m), refined by the CG's return to free fall when the CG
/// agrees within a frame and a half.
///
/// On the floor (options.surface), the flight is the longest run of samples
/// with the toes off the floor that follows at least min_contact_frames on
/// it; the contact is that run on the floor, and the landing the first
/// sample on the floor after the flight.
///
/// Without a board, board contact is the longest run of samples with the toes
/// on the board (within toe_contact_height_m above it, not below the deepest
/// board depression, not far beyond the tip). Take-off is the earliest of the
/// end of the run and the CG's return to free fall.
/// Throws divelab::Error when no board contact is found.
DivePhases DetectPhases(const PhaseOptions& options, const PhaseInputs& inputs);

/// Name of the phase at sample k: "before", "hurdle", "standing", "contact",
/// "flight", "after" (after the flight end or the entry).
std::string PhaseAt(const DivePhases& phases, int k);

}  // namespace divelab::kinematics
