// Dive phases from the feet (toes), the board tip when tracked, and the CG.
#pragma once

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
  /// before the first frame) and the value is the edge of the recording.
  bool observed = false;
};

struct PhaseOptions {
  /// Height of the toe landmark above the board surface when the foot stands
  /// on it (m): 0 for a marker at the toe tip, ~0.01-0.02 for a pose model's
  /// foot-index keypoint. Touchdown is interpolated where the toe reaches it.
  double toe_height_on_board_m = 0.0;
  /// The feet count as on the board while the lower toe is within this
  /// tolerance of its on-board height (m); it absorbs digitising noise.
  double toe_contact_height_m = 0.03;
  /// Take-off is when the contact force vanishes, i.e. when the CG acceleration
  /// comes down to free fall. The CG refinement is used only when the recoil
  /// shows an excess acceleration above this (m/s^2); otherwise the toes decide.
  double takeoff_acceleration_tolerance_m_per_s2 = 1.0;
  /// Fewest consecutive frames that count as board contact.
  int min_contact_frames = 3;
  void Check() const;  // key: phases.*
};

/// hurdle flight [hurdle_start, touchdown) -> board contact [touchdown, takeoff]
/// (with maximum depression inside) -> flight (takeoff, flight_end].
struct DivePhases {
  Event hurdle_start, touchdown, max_depression, takeoff, flight_end;
  std::string method;  // "toes+cg" or "board+cg"
  std::vector<std::string> warnings;
};

/// Detects the phases. `toe_y` is the lower of the two toes (smoothed) per
/// sample; `board_y` the smoothed board tip, empty when not tracked; `cg_ay`
/// the smoothed vertical CG acceleration, empty to use the toes alone.
///
/// Board contact is the longest run of samples with the toes on the board.
/// The toes leave the board tangentially (the board tip recoils with them), so
/// the end of that run is late. Take-off is the earliest of: the end of the
/// run; the toes rising through the board's rest level when the board is
/// tracked (the board can push only up to its equilibrium, the thesis's second
/// separation criterion); the contact force reaching zero, seen as the CG
/// acceleration falling to the free-fall value measured just after the run
/// (the first criterion).
/// Throws divelab::Error when no board contact is found.
DivePhases DetectPhases(const PhaseOptions& options, const std::vector<double>& time_s,
                        const std::vector<long>& frame, const std::vector<double>& toe_y,
                        const std::vector<double>& board_y, const std::vector<double>& cg_ay = {});

/// Name of the phase at sample k ("hurdle", "contact", "flight", "before", "after").
std::string PhaseAt(const DivePhases& phases, int k);

}  // namespace divelab::kinematics
