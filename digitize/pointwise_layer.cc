#include "digitize/pointwise_layer.h"

#include <cblas.h>

#include <Eigen/Core>
#include <algorithm>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <string>
#include <vector>

#include "digitize/target_clones.h"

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
class PointwiseConvolution final : public cv::dnn::Layer {
 public:
  explicit PointwiseConvolution(const cv::dnn::LayerParams& params) : cv::dnn::Layer(params) {
    low_ = params.get<float>("activation_min");
    high_ = params.get<float>("activation_max");
    eigen_ = params.get<std::string>("kernel", "openblas") == "eigen";
  }

  static cv::Ptr<cv::dnn::Layer> Create(cv::dnn::LayerParams& params) {
    return cv::makePtr<PointwiseConvolution>(params);
  }

  bool getMemoryShapes(const std::vector<cv::dnn::MatShape>& inputs, int,
                       std::vector<cv::dnn::MatShape>& outputs,
                       std::vector<cv::dnn::MatShape>&) const override {
    const cv::dnn::MatShape& in = inputs.at(0);
    outputs.assign(1, {in[0], blobs[0].size[0], in[2], in[3]});
    return false;
  }

  void forward(cv::InputArrayOfArrays inputs_arr, cv::OutputArrayOfArrays outputs_arr,
               cv::OutputArrayOfArrays) override {
    std::vector<cv::Mat> inputs, outputs;
    inputs_arr.getMatVector(inputs);
    outputs_arr.getMatVector(outputs);
    const cv::Mat& in = inputs[0];
    cv::Mat& out = outputs[0];
    const int n = in.size[0], in_c = in.size[1], pixels = in.size[2] * in.size[3];
    const int out_c = blobs[0].size[0];
    const float* weights = blobs[0].ptr<float>();
    const float* bias = blobs.size() > 1 ? blobs[1].ptr<float>() : nullptr;
    // Work is cut into a fixed grid (not one piece per thread), so the sums,
    // and the landmarks, are the same for any number of threads. Wide maps
    // are cut along the pixels; small deep ones along the output channels.
    const int column_blocks = std::max(1, pixels / kColumns);
    const int row_blocks = column_blocks > 1 ? 1 : std::max(1, out_c / kRows);
    const int jobs = n * column_blocks * row_blocks;
    cv::parallel_for_(cv::Range(0, jobs), [&](const cv::Range& range) {
      for (int job = range.start; job < range.end; ++job) {
        const int image = job / (column_blocks * row_blocks);
        const int part = job % (column_blocks * row_blocks);
        const int cb = part % column_blocks, rb = part / column_blocks;
        const int c0 = static_cast<int>(static_cast<long>(pixels) * cb / column_blocks);
        const int c1 = static_cast<int>(static_cast<long>(pixels) * (cb + 1) / column_blocks);
        const int r0 = static_cast<int>(static_cast<long>(out_c) * rb / row_blocks);
        const int r1 = static_cast<int>(static_cast<long>(out_c) * (rb + 1) / row_blocks);
        const float* x = in.ptr<float>() + static_cast<std::size_t>(image) * in_c * pixels + c0;
        float* y = out.ptr<float>() + (static_cast<std::size_t>(image) * out_c + r0) * pixels + c0;
        Product(weights + static_cast<std::size_t>(r0) * in_c, r1 - r0, in_c, x, pixels, c1 - c0,
                y);
        for (int r = r0; r < r1; ++r)
          BiasAndClamp(y + static_cast<std::size_t>(r - r0) * pixels, c1 - c0,
                       bias != nullptr ? bias[r] : 0.0f, low_, high_);
      }
    });
  }

 private:
  static constexpr int kColumns = 256;  // pixels per piece of a wide map
  static constexpr int kRows = 32;      // output channels per piece of a small map

  // A third of the layer's time when left to GCC at -O2 (not vectorised):
  // compiled at -O3 for the vector widths, while the row is still in cache.
  DIVELAB_TARGET_CLONES static void BiasAndClamp(float* __restrict row, int n, float bias,
                                                 float low, float high) {
    for (int i = 0; i < n; ++i) row[i] = std::min(std::max(row[i] + bias, low), high);
  }

  // y [rows x cols] (row stride `stride`) = w [rows x depth] * x [depth x cols]
  // (row stride `stride`).
  void Product(const float* w, int rows, int depth, const float* x, int stride, int cols,
               float* y) const {
    if (!eigen_) {
      cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, rows, cols, depth, 1.0f, w, depth, x,
                  stride, 0.0f, y, stride);
      return;
    }
    using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    using Strided = Eigen::OuterStride<>;
    const Eigen::Map<const Matrix> a(w, rows, depth);
    const Eigen::Map<const Matrix, 0, Strided> b(x, depth, cols, Strided(stride));
    Eigen::Map<Matrix, 0, Strided> c(y, rows, cols, Strided(stride));
    c.noalias() = a * b;
  }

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
