// A depthwise convolution layer for OpenCV's DNN module (bias, zero padding
// of any symmetry and a clamping activation fused), used by the TFLite loader.
//
// Layer parameters: kernel_h/w, stride_h/w, dilation_h/w, pad_t/b/l/r,
// multiplier (output channels per input channel), activation_min/max; blobs:
// weights [C * multiplier, 1, kh, kw] and optionally the bias [1, C * multiplier].
#pragma once

#include <opencv2/dnn.hpp>

namespace divelab::digitize {

/// The layer type name to give cv::dnn::Net::addLayer.
inline constexpr const char* kDepthwiseLayer = "DivelabDepthwiseConvolution";

/// Registers the layer type with OpenCV (once per process; safe to repeat).
void RegisterDepthwiseLayer();

}  // namespace divelab::digitize
