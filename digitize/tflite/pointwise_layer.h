// An ungrouped convolution layer for OpenCV's DNN module as a matrix product
// (a 1x1 with stride 1 directly, any other on its input's patches), with the
// bias, padding of any symmetry, an optional residual and a clamping
// activation fused; used by the TFLite loader.
//
// Layer parameters: activation_min/max, kernel ("openblas" or "eigen"),
// stride_h/w, dilation_h/w, pad_t/b/l/r (all optional for a plain 1x1);
// blobs: weights [O, I, KH, KW] and optionally the bias [1, O]. A second
// input, of the output's shape, is added before the clamp.
#pragma once

#include <opencv2/dnn.hpp>

namespace divelab::digitize {

/// The layer type name to give cv::dnn::Net::addLayer.
inline constexpr const char* kPointwiseLayer = "DivelabPointwiseConvolution";

/// Registers the layer type with OpenCV (once per process; safe to repeat).
void RegisterPointwiseLayer();

}  // namespace divelab::digitize
