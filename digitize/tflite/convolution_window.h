// ConvolutionWindow: the window geometry (kernel, stride, dilation, pads of
// any symmetry) that divelab's DNN layers read from their LayerParams, and
// the output size it gives; shared by depthwise_layer.cc and
// pointwise_layer.cc; internal.
#pragma once

#include <opencv2/dnn.hpp>

namespace divelab::digitize {

struct ConvolutionWindow {
  /// Stride and dilation default to 1 and the pads to 0 (a plain 1x1).
  ConvolutionWindow(const cv::dnn::LayerParams& params, int kernel_h, int kernel_w)
      : kernel_h_(kernel_h),
        kernel_w_(kernel_w),
        stride_h_(params.get<int>("stride_h", 1)),
        stride_w_(params.get<int>("stride_w", 1)),
        dilation_h_(params.get<int>("dilation_h", 1)),
        dilation_w_(params.get<int>("dilation_w", 1)),
        pad_t_(params.get<int>("pad_t", 0)),
        pad_b_(params.get<int>("pad_b", 0)),
        pad_l_(params.get<int>("pad_l", 0)),
        pad_r_(params.get<int>("pad_r", 0)) {}

  /// Output rows and columns for an input of h rows and w columns.
  int OutH(int h) const {
    return (h + pad_t_ + pad_b_ - ((kernel_h_ - 1) * dilation_h_ + 1)) / stride_h_ + 1;
  }
  int OutW(int w) const {
    return (w + pad_l_ + pad_r_ - ((kernel_w_ - 1) * dilation_w_ + 1)) / stride_w_ + 1;
  }

  int kernel_h_, kernel_w_, stride_h_, stride_w_, dilation_h_, dilation_w_;
  int pad_t_, pad_b_, pad_l_, pad_r_;
};

}  // namespace divelab::digitize
