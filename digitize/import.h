// Landmarks digitised elsewhere: OpenSim / Pose2Sim TRC (3-D, projected onto
// the plane of the dive), DeepLabCut CSV, Kinovea CSV export, and divelab's
// own landmark CSV. A mapping file says how the file's point names make our
// 16 landmarks (a name, a mean of names, a point along two names, or a hip
// joint centre from pelvis markers).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "capture/calibration.h"
#include "core/config.h"
#include "core/landmark_track.h"

namespace divelab::digitize {

enum class ImportFormat { kTrc, kDeepLabCut, kKinovea, kCsv };
/// "trc", "dlc", "kinovea", "csv"; throws for anything else.
ImportFormat ParseImportFormat(const std::string& name);

/// Options of the import (config section `import`).
struct ImportOptions {
  /// The plane of the dive in a 3-D file's coordinates (its own units):
  /// the origin (the board tip at rest), the direction toward the water and up.
  Eigen::Vector3d plane_origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d plane_forward = Eigen::Vector3d::UnitX();
  Eigen::Vector3d plane_up = Eigen::Vector3d::UnitY();
  /// Frame rate for files without times (DeepLabCut), Hz.
  double frame_rate_hz = 0;
  /// Confidence below which a point counts as missing (DeepLabCut likelihood).
  double min_confidence = 0.2;
  /// The unit of coordinate columns whose header names none (Kinovea): m,
  /// cm, mm or px; empty: such a column is an error (metres are not assumed).
  std::string units;
  void Check() const;  // error keys: import.*
};
ImportOptions ReadImportOptions(const ConfigSection& root);

/// The points of a file, as read (3-D; z = 0 for 2-D files). NaN = missing.
struct PointData {
  std::string source;
  bool three_d = false;
  bool pixels = false;     // 2-D image coordinates (need a calibration)
  double to_metres = 1.0;  // unit scale of the coordinates
  std::vector<double> time_s;
  std::vector<long> frame;
  std::vector<std::string> names;
  std::vector<std::vector<Eigen::Vector3d>> points;  // [name][sample]
  std::vector<std::vector<double>> confidence;       // [name][sample]
  const std::vector<Eigen::Vector3d>* Find(const std::string& name) const;
};

/// Readers; each throws divelab::Error with file and line on a malformed file.
PointData ReadTrc(const std::filesystem::path& path);
PointData ReadDeepLabCut(const std::filesystem::path& path, const ImportOptions& options);
PointData ReadKinovea(const std::filesystem::path& path, const ImportOptions& options = {});

/// How one landmark is made from the file's points.
struct PointExpression {
  enum class Kind { kName, kMean, kAlong, kHarringtonHip };
  Kind kind = Kind::kName;
  std::vector<std::string> names;
  double fraction = 0;  // kAlong: names[0] + fraction * (names[1] - names[0])
  bool right = true;    // kHarringtonHip
  int line = -1;
};

/// A mapping file: landmark -> expression, for all 16 landmarks.
struct Mapping {
  std::string source;
  std::map<Landmark, PointExpression> landmarks;
};
/// Reads a mapping YAML (`landmarks:` map); errors name the file and line.
Mapping LoadMapping(const std::filesystem::path& path);

/// Builds the landmark track: evaluates the mapping (errors name the points
/// the file lacks), projects 3-D points onto the plane, converts pixels with
/// `calibration` (required for pixel files).
LandmarkTrack ApplyMapping(const PointData& data, const Mapping& mapping,
                           const ImportOptions& options,
                           const capture::CalibrationResult* calibration);

/// Reads any supported file into a landmark track.
LandmarkTrack ImportLandmarks(const std::filesystem::path& path, ImportFormat format,
                              const std::filesystem::path& mapping_path,
                              const ImportOptions& options,
                              const capture::CalibrationResult* calibration);

}  // namespace divelab::digitize
