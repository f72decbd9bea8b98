// RAII wrappers over libapriltag: a tag family and a detector.
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <memory>
#include <string>
#include <vector>

struct apriltag_family;
struct apriltag_detector;

namespace divelab::capture {

/// The family names TagFamily accepts.
std::vector<std::string> KnownTagFamilies();

/// A tag family of libapriltag (tag36h11, tag25h9, tag16h5, tagStandard41h12, ...).
class TagFamily {
 public:
  /// Throws divelab::Error naming the supported families for an unknown name.
  explicit TagFamily(const std::string& name);
  ~TagFamily();
  TagFamily(const TagFamily&) = delete;
  TagFamily& operator=(const TagFamily&) = delete;

  const std::string& name() const { return name_; }
  int code_count() const;
  /// Cells across the black border (the tag's nominal size).
  int width_at_border() const;
  /// Cells across the whole pattern, including the outer white ring.
  int total_width() const;
  /// The tag's bit pattern from the family definition: total_width x
  /// total_width cells, 255 = white, 0 = black, rows top to bottom.
  cv::Mat Pattern(int id) const;
  apriltag_family* raw() const { return family_; }

 private:
  std::string name_;
  apriltag_family* family_ = nullptr;
  void (*destroy_)(apriltag_family*) = nullptr;
};

/// One detected tag. Corners in pixels, in libapriltag's order: in the tag's
/// own upright frame bottom-left, bottom-right, top-right, top-left.
struct TagDetection {
  int id = -1;
  std::array<cv::Point2d, 4> corners;
  cv::Point2d centre;
  double decision_margin = 0;
  int hamming = 0;
};

/// Detector settings (config section `calibration.detector`).
struct DetectorOptions {
  double quad_decimate = 1.0;  // >1 is faster, less accurate
  double quad_sigma = 0.0;     // Gaussian blur before quad detection
  int threads = 1;
  bool refine_edges = true;
  double min_decision_margin = 20.0;  // weaker detections are dropped
  int max_hamming = 1;                // bit errors accepted
  void Check() const;
};

/// A libapriltag detector for one family.
class TagDetector {
 public:
  TagDetector(const TagFamily& family, const DetectorOptions& options);
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;

  /// Detects tags in an 8-bit grey or BGR image, sorted by id.
  std::vector<TagDetection> Detect(const cv::Mat& image) const;

 private:
  apriltag_detector* detector_ = nullptr;
  DetectorOptions options_;
};

}  // namespace divelab::capture
