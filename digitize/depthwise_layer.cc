#include "digitize/depthwise_layer.h"

#include <algorithm>
#include <array>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <vector>

#include "digitize/target_clones.h"

namespace divelab::digitize {
namespace {

// Depthwise convolution as a custom OpenCV DNN layer. OpenCV 4.6's grouped
// convolution runs the BlazePose models' 5x5 depthwise layers on small, deep
// feature maps at about 1.5 GMAC/s (measured with LastRunMsByLayerType), a
// third of the whole model's time; this plane-by-plane kernel vectorises
// along image rows and fuses bias, padding and the clamp of the activation.
class DepthwiseConvolution final : public cv::dnn::Layer {
 public:
  explicit DepthwiseConvolution(const cv::dnn::LayerParams& params) : cv::dnn::Layer(params) {
    kernel_h_ = params.get<int>("kernel_h");
    kernel_w_ = params.get<int>("kernel_w");
    stride_h_ = params.get<int>("stride_h");
    stride_w_ = params.get<int>("stride_w");
    dilation_h_ = params.get<int>("dilation_h");
    dilation_w_ = params.get<int>("dilation_w");
    pad_t_ = params.get<int>("pad_t"), pad_b_ = params.get<int>("pad_b");
    pad_l_ = params.get<int>("pad_l"), pad_r_ = params.get<int>("pad_r");
    multiplier_ = params.get<int>("multiplier");
    low_ = params.get<float>("activation_min");
    high_ = params.get<float>("activation_max");
  }

  static cv::Ptr<cv::dnn::Layer> Create(cv::dnn::LayerParams& params) {
    return cv::makePtr<DepthwiseConvolution>(params);
  }

  bool getMemoryShapes(const std::vector<cv::dnn::MatShape>& inputs, int,
                       std::vector<cv::dnn::MatShape>& outputs,
                       std::vector<cv::dnn::MatShape>&) const override {
    const cv::dnn::MatShape& in = inputs.at(0);
    outputs.assign(1, {in[0], in[1] * multiplier_, OutH(in[2]), OutW(in[3])});
    return false;
  }

  void forward(cv::InputArrayOfArrays inputs_arr, cv::OutputArrayOfArrays outputs_arr,
               cv::OutputArrayOfArrays) override {
    std::vector<cv::Mat> inputs, outputs;
    inputs_arr.getMatVector(inputs);
    outputs_arr.getMatVector(outputs);
    const cv::Mat& in = inputs[0];
    cv::Mat& out = outputs[0];
    const int n = in.size[0], c = in.size[1], h = in.size[2], w = in.size[3];
    const int ho = out.size[2], wo = out.size[3];
    const int hp = h + pad_t_ + pad_b_, wp = w + pad_l_ + pad_r_;
    const float* weights = blobs[0].ptr<float>();
    const float* bias = blobs.size() > 1 ? blobs[1].ptr<float>() : nullptr;
    const int taps = kernel_h_ * kernel_w_;
    if (multiplier_ == 1 && h * w <= kSmallPlane) {
      // Blocks of kBlock channels, interleaved so that each tap is one vector
      // multiply-add across channels: the models' deep layers have small
      // planes (8x8, 16x16) where vectorising along a row would not fill a vector.
      const int blocks = (c + kBlock - 1) / kBlock;
      cv::parallel_for_(cv::Range(0, n * blocks), [&](const cv::Range& range) {
        std::vector<float> padded(static_cast<std::size_t>(hp) * wp * kBlock);
        std::vector<float> result(static_cast<std::size_t>(ho) * wo * kBlock);
        std::array<float, kBlock> b{}, lo{}, hi{};
        std::vector<float> k(static_cast<std::size_t>(taps) * kBlock);
        for (int job = range.start; job < range.end; ++job) {
          const int image = job / blocks, c0 = (job % blocks) * kBlock,
                    count = std::min(kBlock, c - c0);
          std::fill(padded.begin(), padded.end(), 0.0f);
          std::fill(k.begin(), k.end(), 0.0f);
          for (int j = 0; j < count; ++j) {
            const float* src =
                in.ptr<float>() + (static_cast<std::size_t>(image) * c + c0 + j) * h * w;
            for (int y = 0; y < h; ++y)
              for (int x = 0; x < w; ++x)
                padded[(static_cast<std::size_t>(y + pad_t_) * wp + x + pad_l_) * kBlock + j] =
                    src[y * w + x];
            for (int t = 0; t < taps; ++t)
              k[t * kBlock + j] = weights[static_cast<std::size_t>(c0 + j) * taps + t];
            b[j] = bias != nullptr ? bias[c0 + j] : 0.0f;
          }
          lo.fill(low_), hi.fill(high_);
          DepthwiseBlock(padded.data(), wp, k.data(), kernel_h_, kernel_w_, stride_h_, stride_w_,
                         dilation_h_, dilation_w_, b.data(), lo.data(), hi.data(), result.data(),
                         ho, wo);
          for (int j = 0; j < count; ++j) {
            float* dst =
                out.ptr<float>() + (static_cast<std::size_t>(image) * c + c0 + j) * ho * wo;
            for (int i = 0; i < ho * wo; ++i)
              dst[i] = result[static_cast<std::size_t>(i) * kBlock + j];
          }
        }
      });
      return;
    }
    cv::parallel_for_(cv::Range(0, n * c), [&](const cv::Range& range) {
      std::vector<float> padded(static_cast<std::size_t>(hp) * wp, 0.0f);
      for (int plane = range.start; plane < range.end; ++plane) {
        const float* src = in.ptr<float>() + static_cast<std::size_t>(plane) * h * w;
        for (int y = 0; y < h; ++y)
          std::copy(src + y * w, src + (y + 1) * w, padded.data() + (y + pad_t_) * wp + pad_l_);
        const int channel = plane % c, image = plane / c;
        for (int m = 0; m < multiplier_; ++m) {
          const int oc = channel * multiplier_ + m;
          float* dst =
              out.ptr<float>() + (static_cast<std::size_t>(image) * c * multiplier_ + oc) * ho * wo;
          DepthwisePlane(padded.data(), wp, weights + static_cast<std::size_t>(oc) * taps,
                         kernel_h_, kernel_w_, stride_h_, stride_w_, dilation_h_, dilation_w_,
                         bias != nullptr ? bias[oc] : 0.0f, low_, high_, dst, ho, wo);
        }
      }
    });
  }

 private:
  static constexpr int kBlock = 16;
  // Up to this many pixels per plane the interleaved blocks stay in cache and
  // win; larger planes fill vectors along their rows.
  static constexpr int kSmallPlane = 32 * 32;

  // kBlock interleaved channels: every tap is a multiply-add of kBlock lanes.
  DIVELAB_TARGET_CLONES static void DepthwiseBlock(
      const float* __restrict padded, int wp, const float* __restrict kernel, int kh, int kw,
      int sh, int sw, int dh, int dw, const float* __restrict bias, const float* __restrict low,
      const float* __restrict high, float* __restrict out, int ho, int wo) {
    for (int y = 0; y < ho; ++y) {
      for (int x = 0; x < wo; ++x) {
        float acc[kBlock];
        for (int j = 0; j < kBlock; ++j) acc[j] = bias[j];
        for (int ky = 0; ky < kh; ++ky) {
          const float* line =
              padded + (static_cast<std::size_t>(y * sh + ky * dh) * wp + x * sw) * kBlock;
          for (int kx = 0; kx < kw; ++kx) {
            const float* s = line + kx * dw * kBlock;
            const float* k = kernel + (ky * kw + kx) * kBlock;
            for (int j = 0; j < kBlock; ++j) acc[j] += k[j] * s[j];
          }
        }
        float* o = out + (static_cast<std::size_t>(y) * wo + x) * kBlock;
        for (int j = 0; j < kBlock; ++j) o[j] = std::min(std::max(acc[j], low[j]), high[j]);
      }
    }
  }

  int OutH(int h) const {
    return (h + pad_t_ + pad_b_ - ((kernel_h_ - 1) * dilation_h_ + 1)) / stride_h_ + 1;
  }
  int OutW(int w) const {
    return (w + pad_l_ + pad_r_ - ((kernel_w_ - 1) * dilation_w_ + 1)) / stride_w_ + 1;
  }

  // One output plane from one zero-padded input plane. Compiled for AVX-512,
  // AVX2 and the baseline, chosen at load time, because Debian builds for
  // plain x86-64 and this loop is where the vector width pays.
  DIVELAB_TARGET_CLONES static void DepthwisePlane(const float* __restrict padded, int wp,
                                                   const float* __restrict kernel, int kh, int kw,
                                                   int sh, int sw, int dh, int dw, float bias,
                                                   float low, float high, float* __restrict out,
                                                   int ho, int wo) {
    for (int y = 0; y < ho; ++y) {
      float* __restrict row = out + static_cast<std::size_t>(y) * wo;
      for (int x = 0; x < wo; ++x) row[x] = bias;
      for (int ky = 0; ky < kh; ++ky) {
        const float* line = padded + static_cast<std::size_t>(y * sh + ky * dh) * wp;
        for (int kx = 0; kx < kw; ++kx) {
          const float k = kernel[ky * kw + kx];
          const float* __restrict s = line + kx * dw;
          if (sw == 1) {
            for (int x = 0; x < wo; ++x) row[x] += k * s[x];
          } else {
            for (int x = 0; x < wo; ++x) row[x] += k * s[x * sw];
          }
        }
      }
      for (int x = 0; x < wo; ++x) row[x] = std::min(std::max(row[x], low), high);
    }
  }

  int kernel_h_, kernel_w_, stride_h_, stride_w_, dilation_h_, dilation_w_;
  int pad_t_, pad_b_, pad_l_, pad_r_, multiplier_;
  float low_, high_;
};

}  // namespace

// OpenCV finds layer types in a process-wide factory; registering ours once
// is the only way to use a custom layer, and it never changes afterwards.
void RegisterDepthwiseLayer() {
  static std::once_flag once;
  std::call_once(once, [] {
    cv::dnn::LayerFactory::registerLayer(kDepthwiseLayer, DepthwiseConvolution::Create);
  });
}

}  // namespace divelab::digitize
