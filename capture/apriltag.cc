#include "capture/apriltag.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagStandard41h12.h>
#include <fmt/format.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace divelab::capture {

namespace {
struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};
constexpr FamilyEntry kFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
};
}  // namespace

std::vector<std::string> KnownTagFamilies() {
  std::vector<std::string> names;
  for (const auto& f : kFamilies) names.emplace_back(f.name);
  return names;
}

TagFamily::TagFamily(const std::string& name) : name_(name) {
  for (const auto& f : kFamilies) {
    if (name == f.name) {
      family_ = f.create();
      destroy_ = f.destroy;
      return;
    }
  }
  std::string names;
  for (const auto& f : kFamilies) names += (names.empty() ? "" : ", ") + std::string(f.name);
  throw Error(fmt::format("unknown AprilTag family `{}`", name), {.key = "calibration.family"},
              "use one of: " + names);
}

TagFamily::~TagFamily() {
  if (family_ != nullptr) destroy_(family_);
}

int TagFamily::code_count() const { return static_cast<int>(family_->ncodes); }
int TagFamily::width_at_border() const { return family_->width_at_border; }
int TagFamily::total_width() const { return family_->total_width; }

cv::Mat TagFamily::Pattern(int id) const {
  if (id < 0 || id >= code_count()) {
    throw Error(fmt::format("tag id {} is outside family {} (0..{})", id, name_, code_count() - 1));
  }
  image_u8_t* im = apriltag_to_image(family_, id);
  cv::Mat pattern(im->height, im->width, CV_8U);
  for (int y = 0; y < im->height; ++y) {
    for (int x = 0; x < im->width; ++x) pattern.at<uint8_t>(y, x) = im->buf[y * im->stride + x];
  }
  image_u8_destroy(im);
  return pattern;
}

void DetectorOptions::Check() const {
  // Every value goes to libapriltag, which checks none of them (a decimation
  // of 360 on 720p video crashes inside it).
  RequireRange(quad_decimate, 1, 8, "calibration.detector.quad_decimate");
  RequireRange(quad_sigma, 0, 10, "calibration.detector.quad_sigma", "px");
  RequireRange(threads, 1, 64, "calibration.detector.threads");
  RequireRange(min_decision_margin, 0, 1000, "calibration.detector.min_decision_margin");
  if (max_hamming < 0 || max_hamming > 3) {
    throw Error("must be 0..3", {.key = "calibration.detector.max_hamming"});
  }
}

TagDetector::TagDetector(const TagFamily& family, const DetectorOptions& options)
    : options_(options) {
  options_.Check();
  detector_ = apriltag_detector_create();
  // The detector keeps a pointer to the family; both are owned by the caller's scope.
  apriltag_detector_add_family_bits(detector_, family.raw(), options_.max_hamming);
  detector_->quad_decimate = static_cast<float>(options_.quad_decimate);
  detector_->quad_sigma = static_cast<float>(options_.quad_sigma);
  detector_->nthreads = options_.threads;
  detector_->refine_edges = options_.refine_edges;
}

TagDetector::~TagDetector() {
  if (detector_ != nullptr) apriltag_detector_destroy(detector_);
}

std::vector<TagDetection> TagDetector::Detect(const cv::Mat& image) const {
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image.isContinuous() ? image : image.clone();
  }
  if (grey.type() != CV_8U) throw Error("tag detection needs an 8-bit image");
  image_u8_t im{grey.cols, grey.rows, static_cast<int32_t>(grey.step), grey.data};
  zarray_t* found = apriltag_detector_detect(detector_, &im);
  std::vector<TagDetection> out;
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* d = nullptr;
    zarray_get(found, i, &d);
    if (d->decision_margin < options_.min_decision_margin) continue;
    TagDetection t;
    t.id = d->id;
    t.hamming = d->hamming;
    t.decision_margin = d->decision_margin;
    // libapriltag's coordinates put a pixel's centre at +0.5; OpenCV's (and
    // ours) at the integer. Measured on rendered tags: the shift is 0.5 px.
    t.centre = {d->c[0] - 0.5, d->c[1] - 0.5};
    for (int k = 0; k < 4; ++k) {
      t.corners[static_cast<std::size_t>(k)] = {d->p[k][0] - 0.5, d->p[k][1] - 0.5};
    }
    out.push_back(t);
  }
  apriltag_detections_destroy(found);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

}  // namespace divelab::capture
