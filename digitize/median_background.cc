#include "digitize/median_background.h"

#include <opencv2/core.hpp>

#include <algorithm>

#include "core/error.h"

namespace divelab::digitize {

cv::Mat PerPixelMedian(const std::vector<cv::Mat>& pictures, const std::vector<cv::Mat>& valid,
                       int min_valid, cv::Mat* seen) {
  if (pictures.empty()) throw InternalError("a median of no pictures");
  if (!valid.empty() && valid.size() != pictures.size())
    throw InternalError("a mask for each picture");
  const cv::Size size = pictures[0].size();
  const int channels = pictures[0].channels();
  for (const auto& p : pictures) {
    if (p.size() != size || p.type() != pictures[0].type() || p.depth() != CV_8U ||
        !p.isContinuous())
      throw InternalError("the median's pictures differ in size or type");
  }
  cv::Mat median(size, pictures[0].type(), cv::Scalar::all(0));
  if (seen != nullptr) *seen = cv::Mat(size, CV_8U, cv::Scalar(0));
  std::vector<unsigned char> values;
  values.reserve(pictures.size());
  std::vector<const cv::Mat*> use;
  use.reserve(pictures.size());
  const int pixels = size.area();
  for (int i = 0; i < pixels; ++i) {
    use.clear();
    for (std::size_t s = 0; s < pictures.size(); ++s) {
      if (valid.empty() || valid[s].data[i] != 0) use.push_back(&pictures[s]);
    }
    if (static_cast<int>(use.size()) < min_valid) continue;
    if (seen != nullptr) seen->data[i] = 255;
    for (int c = 0; c < channels; ++c) {
      values.clear();
      for (const cv::Mat* p : use) values.push_back(p->data[i * channels + c]);
      std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2),
                       values.end());
      median.data[i * channels + c] = values[values.size() / 2];
    }
  }
  return median;
}

cv::Mat ColourDifference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff, out;
  cv::absdiff(a, b, diff);
  if (diff.channels() == 1) return diff;
  std::vector<cv::Mat> channels;
  cv::split(diff, channels);
  cv::max(channels[0], channels[1], out);
  for (std::size_t c = 2; c < channels.size(); ++c) cv::max(out, channels[c], out);
  return out;
}

}  // namespace divelab::digitize
