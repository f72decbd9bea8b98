// A 1x1 convolution layer for OpenCV's DNN module as a matrix product (bias
// and a clamping activation fused), used by the TFLite loader.
//
// Layer parameters: activation_min/max, kernel ("openblas" or "eigen");
// blobs: weights [O, I, 1, 1] and optionally the bias [1, O].
#pragma once

#include <opencv2/dnn.hpp>

namespace divelab::digitize {

/// The layer type name to give cv::dnn::Net::addLayer.
inline constexpr const char* kPointwiseLayer = "DivelabPointwiseConvolution";

/// Registers the layer type with OpenCV (once per process; safe to repeat).
void RegisterPointwiseLayer();

}  // namespace divelab::digitize
