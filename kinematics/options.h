// The kinematics stage's options: the athlete, the anthropometric table, the
// landmark input, the smoothing, phases, flight fit, estimation, rotation and
// the entry; their reader (the config's sections) and their checks.
#pragma once

#include <optional>
#include <string>

#include "core/body.h"
#include "core/config.h"
#include "core/dive_code.h"
#include "kinematics/body_model_fit.h"
#include "kinematics/estimation.h"
#include "kinematics/flight.h"
#include "kinematics/landmark_quality.h"
#include "kinematics/phases.h"
#include "kinematics/rotation.h"
#include "kinematics/segment_model.h"
#include "kinematics/smoothing.h"

namespace divelab::kinematics {

struct AthleteOptions {
  /// Who dives (for the report and the athlete's history; "" unknown).
  std::string name;
  double body_mass_kg = 70.0;
  /// Standing height (m); 0: unknown. With it and no calibration targets,
  /// the body's proportions give a scale (calibration.scale: stature).
  double height_m = 0.0;
  Sex sex = Sex::kMale;
  Facing facing = Facing::kAuto;
  void Check() const;  // key: athlete.*
};

/// The water and the dive, for the entry and the expected rotation.
struct EntryOptions {
  /// Height of the board's top surface at rest above the water (m; 1 or 3 for
  /// springboards; config key board.height_above_water_m, 0 there). NaN =
  /// unknown: the flight then ends with the recording or a landing on the board.
  double board_height_above_water_m = std::numeric_limits<double>::quiet_NaN();
  void Check() const;  // key: board.height_above_water_m
};

/// How the landmarks become kinematics (config key smoothing.method).
enum class LandmarkSmoothing {
  /// The body model for tracks with confidences below 1 (a pose model's, or
  /// an import that says how sure it is); the spline for clean markers.
  kAuto,
  kModel,        // the body-model fit (smoothing.model.*)
  kSpline,       // each coordinate on its own: the quintic spline
  kButterworth,  // each coordinate on its own: the Butterworth filter
};

struct KinematicsOptions {
  AthleteOptions athlete;
  AnthropometricOptions anthropometrics;
  InputOptions input;
  /// The per-coordinate smoother (also the body model's starting guess and
  /// the board tip's smoother: the spline unless smoothing.method is butterworth).
  SmoothingOptions smoothing;
  LandmarkSmoothing landmark_smoothing = LandmarkSmoothing::kAuto;
  BodyModelOptions body_model;
  PhaseOptions phases;
  FlightOptions flight;
  EstimationOptions estimation;
  RotationOptions rotation;
  EntryOptions entry;
  /// The board at the contact point as the simulation models it (lumped
  /// stiffness and effective mass; set from board.* by the pipeline, 0:
  /// unknown): the body model's contact-force prior.
  double contact_board_stiffness_n_per_m = 0, contact_board_effective_mass_kg = 0;
  /// The dive performed (--dive or dive.code), when known: its group sets the
  /// approach (back and inward dives start standing) unless phases.approach
  /// says otherwise, and the head-first or feet-first entry.
  std::optional<DiveCode> dive;
  /// The day of the dive, YYYY-MM-DD (dive.date; "" unknown).
  std::string dive_date;
  void Check() const;
};

/// Reads the options from the config sections athlete, anthropometrics, input,
/// smoothing, phases, flight, estimation, rotation, board.height_above_water_m
/// and dive, and validates them.
KinematicsOptions ReadKinematicsOptions(const ConfigSection& root);

}  // namespace divelab::kinematics
