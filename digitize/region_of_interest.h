// The crop of a frame the landmark model runs on: shared by the pose backend
// and the person detector that finds it.
#pragma once

#include <opencv2/core.hpp>

namespace divelab::digitize {

/// A square crop of the image, rotated: centre and side in pixels
/// (continuous coordinates, OpenCV convention: pixel centres at integers),
/// rotation in radians (0 = upright; positive turns the crop's up toward +x).
struct RegionOfInterest {
  cv::Point2d centre_px;
  double side_px = 0;
  double rotation_rad = 0;
};

}  // namespace divelab::digitize
