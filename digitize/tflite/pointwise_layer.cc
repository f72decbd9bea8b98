#include "digitize/tflite/pointwise_layer.h"

#include <cblas.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "digitize/tflite/convolution_window.h"
#include "digitize/tflite/target_clones.h"

namespace divelab::digitize {
namespace {

// A 1x1 convolution is the product of the weights [O x I] with the input
// [I x H*W] of each image. OpenCV 4.6 runs these through its general
// convolution (im2row blocks and its own micro-kernel) at a small fraction of
// what a tuned GEMM reaches, and they are most of the BlazePose models'
// arithmetic (bench/pose_bench, LastRunMsByLayerType). The product here is
// OpenBLAS's sgemm (Debian's pthread build: its kernels are chosen for the CPU
// at run time) or Eigen's (compiled for the baseline x86-64 Debian targets),
// both measured in bench/pose_bench. The work is spread over OpenCV's threads,
// which the frames in flight share; OpenBLAS's own threads are turned off.
//
// Any other ungrouped convolution (the models' first layer: 3x3, stride 2,
// on the RGB crop, where OpenCV reached 23 GFLOP/s) is the same product on
// the input's patches, laid out as columns (im2col) one piece of the output
// at a time, so that the piece stays in cache for the product.
class PointwiseConvolution final : public cv::dnn::Layer, ConvolutionWindow {
 public:
  // the kernel's size from the weights [O, I, KH, KW]
  explicit PointwiseConvolution(const cv::dnn::LayerParams& params)
      : cv::dnn::Layer(params),
        ConvolutionWindow(params, params.blobs.at(0).size[2], params.blobs.at(0).size[3]) {
    low_ = params.get<float>("activation_min");
    high_ = params.get<float>("activation_max");
    eigen_ = params.get<std::string>("kernel", "openblas") == "eigen";
    direct_ = kernel_h_ == 1 && kernel_w_ == 1 && stride_h_ == 1 && stride_w_ == 1 && pad_t_ == 0 &&
              pad_b_ == 0 && pad_l_ == 0 && pad_r_ == 0;
  }

  static cv::Ptr<cv::dnn::Layer> Create(cv::dnn::LayerParams& params) {
    return cv::makePtr<PointwiseConvolution>(params);
  }

  bool getMemoryShapes(const std::vector<cv::dnn::MatShape>& inputs, int,
                       std::vector<cv::dnn::MatShape>& outputs,
                       std::vector<cv::dnn::MatShape>&) const override {
    const cv::dnn::MatShape& in = inputs.at(0);
    outputs.assign(1, {in[0], blobs[0].size[0], OutH(in[2]), OutW(in[3])});
    return false;
  }

  void forward(cv::InputArrayOfArrays inputs_arr, cv::OutputArrayOfArrays outputs_arr,
               cv::OutputArrayOfArrays) override {
    std::vector<cv::Mat> inputs, outputs;
    inputs_arr.getMatVector(inputs);
    outputs_arr.getMatVector(outputs);
    const cv::Mat& in = inputs[0];
    cv::Mat& out = outputs[0];
    const int n = in.size[0], in_c = in.size[1], h = in.size[2], w = in.size[3];
    const int wo = out.size[3], pixels = out.size[2] * wo, in_pixels = h * w;
    const int out_c = blobs[0].size[0];
    const int depth = in_c * kernel_h_ * kernel_w_;  // weights [O x depth], rows (i, ky, kx)
    const float* weights = blobs[0].ptr<float>();
    const float* bias = blobs.size() > 1 ? blobs[1].ptr<float>() : nullptr;
    // a second input: a residual to add before the clamp (the loader's ADD fusion)
    const float* residual = inputs.size() > 1 ? inputs[1].ptr<float>() : nullptr;
    // Work is cut into a fixed grid (not one piece per thread), so the sums,
    // and the landmarks, are the same for any number of threads. Wide maps
    // are cut along the pixels; small deep ones along the output channels.
    const int column_blocks = std::max(1, pixels / kColumns);
    const int row_blocks = column_blocks > 1 ? 1 : std::max(1, out_c / kRows);
    const int jobs = n * column_blocks * row_blocks;
    cv::parallel_for_(cv::Range(0, jobs), [&](const cv::Range& range) {
      std::vector<float> columns;
      for (int job = range.start; job < range.end; ++job) {
        const int image = job / (column_blocks * row_blocks);
        const int part = job % (column_blocks * row_blocks);
        const int cb = part % column_blocks, rb = part / column_blocks;
        const int c0 = static_cast<int>(static_cast<long>(pixels) * cb / column_blocks);
        const int c1 = static_cast<int>(static_cast<long>(pixels) * (cb + 1) / column_blocks);
        const int r0 = static_cast<int>(static_cast<long>(out_c) * rb / row_blocks);
        const int r1 = static_cast<int>(static_cast<long>(out_c) * (rb + 1) / row_blocks);
        const float* x = in.ptr<float>() + static_cast<std::size_t>(image) * in_c * in_pixels;
        int x_stride = pixels;
        if (direct_) {
          x += c0;
        } else {
          columns.resize(static_cast<std::size_t>(depth) * (c1 - c0));
          Patches(x, in_c, h, w, wo, c0, c1, columns.data());
          x = columns.data(), x_stride = c1 - c0;
        }
        const std::size_t at = (static_cast<std::size_t>(image) * out_c + r0) * pixels + c0;
        float* y = out.ptr<float>() + at;
        Product(weights + static_cast<std::size_t>(r0) * depth, r1 - r0, depth, x, x_stride,
                c1 - c0, y, pixels);
        for (int r = r0; r < r1; ++r) {
          const std::size_t row = static_cast<std::size_t>(r - r0) * pixels;
          const float b = bias != nullptr ? bias[r] : 0.0f;
          if (residual != nullptr)
            BiasResidualAndClamp(y + row, residual + at + row, c1 - c0, b, low_, high_);
          else
            BiasAndClamp(y + row, c1 - c0, b, low_, high_);
        }
      }
    });
  }

 private:
  static constexpr int kColumns = 256;  // pixels per piece of a wide map
  static constexpr int kRows = 32;      // output channels per piece of a small map

  // Columns [depth x (c1 - c0)] of output pixels c0..c1 (row-major over the
  // output map of width wo): row (i, ky, kx) holds what tap (ky, kx) of input
  // channel i reads for each pixel, zero in the padding.
  void Patches(const float* x, int in_c, int h, int w, int wo, int c0, int c1,
               float* columns) const {
    const int count = c1 - c0;
    for (int i = 0; i < in_c; ++i)
      for (int ky = 0; ky < kernel_h_; ++ky)
        for (int kx = 0; kx < kernel_w_; ++kx) {
          float* row =
              columns + static_cast<std::size_t>((i * kernel_h_ + ky) * kernel_w_ + kx) * count;
          // input column of output column ox: ox * sw + shift
          const int shift = kx * dilation_w_ - pad_l_;
          // output columns whose input column lies inside the picture
          const int first = shift >= 0 ? 0 : (-shift + stride_w_ - 1) / stride_w_;
          const int last = w - 1 - shift >= 0 ? (w - 1 - shift) / stride_w_ : -1;
          for (int p = c0; p < c1;) {
            const int oy = p / wo, ox0 = p % wo, ox1 = std::min(wo, ox0 + (c1 - p));
            float* d = row + (p - c0);
            const int iy = oy * stride_h_ + ky * dilation_h_ - pad_t_;
            if (iy < 0 || iy >= h) {
              std::fill(d, d + (ox1 - ox0), 0.0f);
            } else {
              const float* src = x + (static_cast<std::size_t>(i) * h + iy) * w;
              const int a = std::clamp(first, ox0, ox1),
                        b = std::max(a, std::clamp(last + 1, ox0, ox1));
              std::fill(d, d + (a - ox0), 0.0f);
              Gather(src + a * stride_w_ + shift, stride_w_, b - a, d + (a - ox0));
              std::fill(d + (b - ox0), d + (ox1 - ox0), 0.0f);
            }
            p += ox1 - ox0;
          }
        }
  }

  // dst[j] = src[j * stride]: vector shuffles for stride 2 in the clones.
  DIVELAB_TARGET_CLONES static void Gather(const float* __restrict src, int stride, int n,
                                           float* __restrict dst) {
    if (stride == 1) {
      for (int j = 0; j < n; ++j) dst[j] = src[j];
    } else if (stride == 2) {
      for (int j = 0; j < n; ++j) dst[j] = src[2 * j];
    } else {
      for (int j = 0; j < n; ++j) dst[j] = src[static_cast<std::ptrdiff_t>(j) * stride];
    }
  }

  // A third of the layer's time when left to GCC at -O2 (not vectorised):
  // compiled at -O3 for the vector widths, while the row is still in cache.
  DIVELAB_TARGET_CLONES static void BiasAndClamp(float* __restrict row, int n, float bias,
                                                 float low, float high) {
    for (int i = 0; i < n; ++i) row[i] = std::min(std::max(row[i] + bias, low), high);
  }

  // The same with a residual connection's operand added (after the bias, as
  // the model adds it to the convolution's output).
  DIVELAB_TARGET_CLONES static void BiasResidualAndClamp(float* __restrict row,
                                                         const float* __restrict residual, int n,
                                                         float bias, float low, float high) {
    for (int i = 0; i < n; ++i)
      row[i] = std::min(std::max((row[i] + bias) + residual[i], low), high);
  }

  // y [rows x cols] (row stride y_stride) = w [rows x depth] * x [depth x cols]
  // (row stride x_stride).
  void Product(const float* w, int rows, int depth, const float* x, int x_stride, int cols,
               float* y, int y_stride) const {
    if (!eigen_) {
      cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, rows, cols, depth, 1.0f, w, depth, x,
                  x_stride, 0.0f, y, y_stride);
      return;
    }
    using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    using Strided = Eigen::OuterStride<>;
    const Eigen::Map<const Matrix> a(w, rows, depth);
    const Eigen::Map<const Matrix, 0, Strided> b(x, depth, cols, Strided(x_stride));
    Eigen::Map<Matrix, 0, Strided> c(y, rows, cols, Strided(y_stride));
    c.noalias() = a * b;
  }

  bool direct_;
  float low_, high_;
  bool eigen_;
};

}  // namespace

// OpenCV finds layer types in a process-wide factory; registering ours once
// is the only way to use a custom layer, and it never changes afterwards.
void RegisterPointwiseLayer() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Process-wide, like the registration: OpenBLAS threads of its own would
    // compete with OpenCV's for the same cores.
    openblas_set_num_threads(1);
    cv::dnn::LayerFactory::registerLayer(kPointwiseLayer, PointwiseConvolution::Create);
  });
}

}  // namespace divelab::digitize
