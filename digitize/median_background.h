// A scene's background as the per-pixel median of pictures sampled over a
// clip: a diver who passes through a pixel in fewer than half of them is
// not in it. OpenCV has no median over a stack of images (its background
// subtractors model a continuous stream from one fixed view, which a
// panning camera does not give), hence this small helper.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

namespace divelab::digitize {

/// The per-pixel, per-channel median of same-sized 8-bit pictures. With
/// `valid` (one 8-bit mask per picture, non-zero where it sees the pixel),
/// only the pictures that see a pixel count; a pixel seen by fewer than
/// `min_valid` is left 0 and cleared in `*seen` (when given).
cv::Mat PerPixelMedian(const std::vector<cv::Mat>& pictures, const std::vector<cv::Mat>& valid = {},
                       int min_valid = 3, cv::Mat* seen = nullptr);

/// The largest of the three channels' absolute differences (0..255, 8 bit):
/// a body differs from the water or the wall in colour more than in grey.
cv::Mat ColourDifference(const cv::Mat& a, const cv::Mat& b);

}  // namespace divelab::digitize
