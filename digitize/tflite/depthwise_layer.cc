#include "digitize/tflite/depthwise_layer.h"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <mutex>
#include <opencv2/core/utility.hpp>
#include <vector>

#include "digitize/tflite/convolution_window.h"
#include "digitize/tflite/target_clones.h"

// GCC turns a loop of copies into a call to memcpy per row, the very call
// CopyRows is there to avoid.
#if defined(__GNUC__) && !defined(__clang__)
#define DIVELAB_NO_MEMCPY_IDIOM __attribute__((optimize("no-tree-loop-distribute-patterns")))
#else
#define DIVELAB_NO_MEMCPY_IDIOM
#endif

namespace divelab::digitize {
namespace {

// Depthwise convolution as a custom OpenCV DNN layer. OpenCV 4.6's grouped
// convolution runs the BlazePose models' 5x5 depthwise layers on small, deep
// feature maps at about 1.5 GMAC/s (measured with LastRunMsByLayerType), a
// third of the whole model's time; this plane-by-plane kernel (see forward)
// fuses bias, padding and the clamp of the activation.
class DepthwiseConvolution final : public cv::dnn::Layer, ConvolutionWindow {
 public:
  explicit DepthwiseConvolution(const cv::dnn::LayerParams& params)
      : cv::dnn::Layer(params),
        ConvolutionWindow(params, params.get<int>("kernel_h"), params.get<int>("kernel_w")) {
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
    // The zero-padded input plane is split into its stride_h x stride_w phases
    // (for a stride of 1, the padded plane itself). Output (y, x) then reads
    // phase (r % sh, c % sw) of tap row r and column c at (y + r / sh,
    // x + c / sw): a stride-1 correlation, so every tap is a contiguous read.
    // Outputs are computed over the phases' whole width wq, a flat run of
    // ho * wq values (the columns past wo are thrown away), which keeps every
    // vector full on the models' small planes (8x8, 16x16) as on large ones.
    const int wq = (wp + stride_w_ - 1) / stride_w_;
    const int phases = stride_h_ * stride_w_;
    const int flat = (ho * wq + kLanes - 1) / kLanes * kLanes;
    std::vector<std::ptrdiff_t> offset(taps);
    std::ptrdiff_t reach = 0;
    for (int ky = 0; ky < kernel_h_; ++ky)
      for (int kx = 0; kx < kernel_w_; ++kx) {
        const int r = ky * dilation_h_, col = kx * dilation_w_;
        offset[ky * kernel_w_ + kx] =
            static_cast<std::ptrdiff_t>((r / stride_h_) * wq + col / stride_w_);
        reach = std::max(reach, offset[ky * kernel_w_ + kx]);
      }
    // Each phase holds its rows and what the flat run reads past them.
    const int hq = (hp + stride_h_ - 1) / stride_h_;
    const std::size_t phase_size = static_cast<std::size_t>(
        std::max<std::ptrdiff_t>(flat + reach, static_cast<std::ptrdiff_t>(hq) * wq));
    for (int ky = 0; ky < kernel_h_; ++ky)
      for (int kx = 0; kx < kernel_w_; ++kx) {
        const int r = ky * dilation_h_, col = kx * dilation_w_;
        offset[ky * kernel_w_ + kx] += static_cast<std::ptrdiff_t>(
            ((r % stride_h_) * stride_w_ + col % stride_w_) * phase_size);
      }
    // A few stripes per thread, not OpenCV's default of one per plane: each
    // stripe sets up its buffers, which cost more than a small plane's sums.
    const double stripes = std::min(n * c, 4 * std::max(1, cv::getNumThreads()));
    cv::parallel_for_(
        cv::Range(0, n * c),
        [&](const cv::Range& range) {
          // The padding is never written, so it stays zero for the whole range.
          std::vector<float> planes(phase_size * phases, 0.0f);
          std::vector<float> result(static_cast<std::size_t>(flat));
          for (int plane = range.start; plane < range.end; ++plane) {
            const float* src = in.ptr<float>() + static_cast<std::size_t>(plane) * h * w;
            if (phases == 1) {
              CopyRows(src, w, planes.data() + static_cast<std::size_t>(pad_t_) * wq + pad_l_, wq,
                       h, w);
            } else {
              for (int y = 0; y < h; ++y) {
                const int yy = y + pad_t_;
                float* row = planes.data() + (yy % stride_h_) * stride_w_ * phase_size +
                             static_cast<std::size_t>(yy / stride_h_) * wq;
                const float* s = src + static_cast<std::size_t>(y) * w;
                if (stride_w_ == 1) {
                  std::copy(s, s + w, row + pad_l_);
                } else if (stride_w_ == 2) {
                  // even input columns land in the phase of pad_l's parity
                  Split(s, w, row + (pad_l_ % 2) * phase_size + pad_l_ / 2,
                        row + ((pad_l_ + 1) % 2) * phase_size + (pad_l_ + 1) / 2);
                } else {
                  for (int px = 0; px < stride_w_; ++px) {
                    // the first input column of this phase, and where it lands
                    const int x0 = ((px - pad_l_) % stride_w_ + stride_w_) % stride_w_;
                    float* d = row + px * phase_size + (x0 + pad_l_) / stride_w_;
                    for (int x = x0; x < w; x += stride_w_) *d++ = s[x];
                  }
                }
              }
            }
            const int channel = plane % c, image = plane / c;
            for (int m = 0; m < multiplier_; ++m) {
              const int oc = channel * multiplier_ + m;
              Correlate(planes.data(), offset.data(), weights + static_cast<std::size_t>(oc) * taps,
                        taps, bias != nullptr ? bias[oc] : 0.0f, low_, high_, result.data(), flat);
              CopyRows(result.data(), wq,
                       out.ptr<float>() +
                           (static_cast<std::size_t>(image) * c * multiplier_ + oc) * ho * wo,
                       wo, ho, wo);
            }
          }
        },
        stripes);
  }

 private:
  static constexpr int kLanes = 16;  // one AVX-512 vector; two AVX2 ones
  static constexpr int kAccumulators = 4;
  static constexpr int kGroup = kLanes * kAccumulators;

  // out[i] = clamp(bias + sum_t k[t] * planes[offset[t] + i]) for i < n (a
  // multiple of kLanes). Four accumulators stay in registers over all taps:
  // one load and one multiply-add per tap and vector, with four independent
  // chains to hide the multiply-add's latency; the last vectors of the run
  // one at a time (an 8x8 plane's run is 6 vectors, not 8).
  DIVELAB_TARGET_CLONES static void Correlate(const float* __restrict planes,
                                              const std::ptrdiff_t* __restrict offset,
                                              const float* __restrict k, int taps, float bias,
                                              float low, float high, float* __restrict out, int n) {
    int i = 0;
    for (; i + kGroup <= n; i += kGroup)
      Vectors<kAccumulators>(planes + i, offset, k, taps, bias, low, high, out + i);
    for (; i < n; i += kLanes) Vectors<1>(planes + i, offset, k, taps, bias, low, high, out + i);
  }

  // `count` vectors of the run from out[0]. Written with GCC's vector types,
  // which become AVX-512, AVX2 or SSE instructions in each clone it is
  // inlined into.
  template <int count>
  __attribute__((always_inline)) static inline void Vectors(const float* __restrict planes,
                                                            const std::ptrdiff_t* __restrict offset,
                                                            const float* __restrict k, int taps,
                                                            float bias, float low, float high,
                                                            float* __restrict out) {
    using Vector = float __attribute__((vector_size(kLanes * sizeof(float))));
    // Reads and writes start at any column: memcpy, which the compilers turn
    // into unaligned vector moves (a vector type of reduced alignment is not
    // honoured by clang).
    Vector a[count];
    for (int j = 0; j < count; ++j) a[j] = Vector{} + bias;
    for (int t = 0; t < taps; ++t) {
      const float* s = planes + offset[t];
      const Vector kv = Vector{} + k[t];
      for (int j = 0; j < count; ++j) {
        Vector v;
        std::memcpy(&v, s + j * kLanes, sizeof v);
        a[j] += kv * v;
      }
    }
    const Vector lo = Vector{} + low, hi = Vector{} + high;
    for (int j = 0; j < count; ++j) {
      a[j] = a[j] < lo ? lo : a[j];
      a[j] = a[j] > hi ? hi : a[j];
      std::memcpy(out + j * kLanes, &a[j], sizeof a[j]);
    }
  }

  // rows x cols floats from src (row stride src_stride) to dst (dst_stride):
  // a plane into its padded copy, or the run's valid columns out. Inline
  // vector moves, where a call to memmove per row of an 8x8 plane cost more
  // than the plane's sums.
  DIVELAB_TARGET_CLONES DIVELAB_NO_MEMCPY_IDIOM static void CopyRows(const float* __restrict src,
                                                                     int src_stride,
                                                                     float* __restrict dst,
                                                                     int dst_stride, int rows,
                                                                     int cols) {
    for (int y = 0; y < rows; ++y) {
      const float* s = src + static_cast<std::size_t>(y) * src_stride;
      float* d = dst + static_cast<std::size_t>(y) * dst_stride;
      int x = 0;
      // fixed-size copies: single vector moves, no call
      for (; x + kLanes <= cols; x += kLanes) std::memcpy(d + x, s + x, kLanes * sizeof(float));
      for (; x + kLanes / 2 <= cols; x += kLanes / 2)
        std::memcpy(d + x, s + x, kLanes / 2 * sizeof(float));
      for (; x < cols; ++x) d[x] = s[x];
    }
  }

  // even[i] = s[2i], odd[i] = s[2i + 1]: the stride-2 layers' rows, split
  // with vector shuffles in the clones (element by element it took longer
  // than the layer's arithmetic).
  DIVELAB_TARGET_CLONES static void Split(const float* __restrict s, int n, float* __restrict even,
                                          float* __restrict odd) {
    for (int i = 0; i < n / 2; ++i) even[i] = s[2 * i], odd[i] = s[2 * i + 1];
    if (n % 2 == 1) even[n / 2] = s[n - 1];
  }

  int multiplier_;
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
