// The TFLite loader, operator by operator: tiny models built here with the
// generated flatbuffers API, run through OpenCV, compared with plain loops
// written from TensorFlow's definitions of each operator.
#include "digitize/tflite/tflite_model.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>

#include "core/error.h"
#include "tflite_subset_generated.h"

namespace divelab::digitize {
namespace {

namespace tfl = divelab::tflite;

// Builds a one-subgraph model: tensor 0 is the input; constants carry data.
class ModelBuilder {
 public:
  ModelBuilder() { buffers_.push_back(tfl::CreateBufferDirect(fbb_)); }  // buffer 0: empty

  int Activation(const std::vector<int>& shape, tfl::TensorType type = tfl::TensorType::FLOAT32) {
    return AddTensor(shape, type, 0);
  }
  int Constant(const std::vector<int>& shape, const std::vector<float>& values) {
    std::vector<std::uint8_t> bytes(values.size() * 4);
    std::memcpy(bytes.data(), values.data(), bytes.size());
    return AddTensor(shape, tfl::TensorType::FLOAT32, AddBuffer(bytes));
  }
  int ConstantInt(const std::vector<int>& shape, const std::vector<int>& values) {
    std::vector<std::uint8_t> bytes(values.size() * 4);
    std::memcpy(bytes.data(), values.data(), bytes.size());
    return AddTensor(shape, tfl::TensorType::INT32, AddBuffer(bytes));
  }
  int ConstantHalf(const std::vector<int>& shape, const std::vector<float>& values) {
    cv::Mat full(1, static_cast<int>(values.size()), CV_32F, const_cast<float*>(values.data())),
        half;
    full.convertTo(half, CV_16F);
    std::vector<std::uint8_t> bytes(half.data, half.data + values.size() * 2);
    return AddTensor(shape, tfl::TensorType::FLOAT16, AddBuffer(bytes));
  }

  // A sparse fp16 constant of shape [o, 1, 1, i] as TFLite's converter
  // writes sparse weights: the first three levels dense, the last compressed
  // (CSR) over blocks of `block` values (block 1: single values; above 1, a
  // dense block level after it). Indices as uint8 or, `wide`, int32.
  int SparseHalf(const std::vector<int>& shape, const std::vector<float>& dense, int block,
                 bool wide, int shift_indices_by = 0) {
    const int o = shape[0], in = shape[3], blocks = in / block;
    std::vector<int> segments{0}, indices;
    std::vector<float> kept;
    for (int r = 0; r < o; ++r) {
      for (int b = 0; b < blocks; ++b) {
        bool any = false;
        for (int k = 0; k < block; ++k) any = any || dense[r * in + b * block + k] != 0;
        if (!any) continue;
        indices.push_back(b + shift_indices_by);
        for (int k = 0; k < block; ++k) kept.push_back(dense[r * in + b * block + k]);
      }
      segments.push_back(static_cast<int>(indices.size()));
    }
    auto vector = [&](const std::vector<int>& v)
        -> std::pair<tfl::SparseIndexVector, flatbuffers::Offset<void>> {
      if (wide)
        return {tfl::SparseIndexVector::Int32Vector,
                tfl::CreateInt32VectorDirect(fbb_, &v).Union()};
      const std::vector<std::uint8_t> narrow(v.begin(), v.end());
      return {tfl::SparseIndexVector::Uint8Vector,
              tfl::CreateUint8VectorDirect(fbb_, &narrow).Union()};
    };
    std::vector<flatbuffers::Offset<tfl::DimensionMetadata>> dims;
    for (int size : {o, 1, 1})
      dims.push_back(tfl::CreateDimensionMetadata(fbb_, tfl::DimensionType::DENSE, size));
    const auto [st, so] = vector(segments);
    const auto [it, io] = vector(indices);
    dims.push_back(
        tfl::CreateDimensionMetadata(fbb_, tfl::DimensionType::SPARSE_CSR, 0, st, so, it, io));
    std::vector<int> order{0, 1, 2, 3}, block_map;
    if (block > 1) {
      dims.push_back(tfl::CreateDimensionMetadata(fbb_, tfl::DimensionType::DENSE, block));
      order.push_back(4);
      block_map.push_back(3);
    }
    const auto sparsity = tfl::CreateSparsityParametersDirect(fbb_, &order, &block_map, &dims);
    cv::Mat full(1, static_cast<int>(kept.size()), CV_32F, kept.data()), half;
    full.convertTo(half, CV_16F);
    const std::vector<std::uint8_t> bytes(half.data, half.data + kept.size() * 2);
    const int buffer = AddBuffer(bytes);
    const std::string name = "t" + std::to_string(tensors_.size());
    tensors_.push_back(tfl::CreateTensorDirect(fbb_, &shape, tfl::TensorType::FLOAT16,
                                               static_cast<std::uint32_t>(buffer), name.c_str(), 0,
                                               sparsity));
    return static_cast<int>(tensors_.size()) - 1;
  }

  void Op(tfl::BuiltinOperator code, const std::vector<int>& in, const std::vector<int>& out,
          tfl::BuiltinOptions type = tfl::BuiltinOptions::NONE,
          flatbuffers::Offset<void> options = 0) {
    int index = -1;
    for (std::size_t i = 0; i < codes_.size(); ++i)
      if (codes_[i] == code) index = static_cast<int>(i);
    if (index < 0) {
      index = static_cast<int>(codes_.size());
      codes_.push_back(code);
      const int c = static_cast<int>(code);
      opcodes_.push_back(
          tfl::CreateOperatorCode(fbb_, static_cast<std::int8_t>(std::min(c, 127)), 0, 1, code));
    }
    ops_.push_back(tfl::CreateOperatorDirect(fbb_, static_cast<std::uint32_t>(index), &in, &out,
                                             type, options));
  }

  flatbuffers::FlatBufferBuilder& fbb() { return fbb_; }

  std::vector<std::uint8_t> Finish(const std::vector<int>& outputs) {
    const std::vector<int> inputs{0};
    std::vector<flatbuffers::Offset<tfl::SubGraph>> graphs{
        tfl::CreateSubGraphDirect(fbb_, &tensors_, &inputs, &outputs, &ops_, "main")};
    tfl::FinishModelBuffer(fbb_,
                           tfl::CreateModelDirect(fbb_, 3, &opcodes_, &graphs, "test", &buffers_));
    return {fbb_.GetBufferPointer(), fbb_.GetBufferPointer() + fbb_.GetSize()};
  }

 private:
  int AddBuffer(const std::vector<std::uint8_t>& bytes) {
    buffers_.push_back(tfl::CreateBufferDirect(fbb_, &bytes));
    return static_cast<int>(buffers_.size()) - 1;
  }
  int AddTensor(const std::vector<int>& shape, tfl::TensorType type, int buffer) {
    const std::string name = "t" + std::to_string(tensors_.size());
    tensors_.push_back(tfl::CreateTensorDirect(fbb_, &shape, type,
                                               static_cast<std::uint32_t>(buffer), name.c_str()));
    return static_cast<int>(tensors_.size()) - 1;
  }

  flatbuffers::FlatBufferBuilder fbb_;
  std::vector<flatbuffers::Offset<tfl::Buffer>> buffers_;
  std::vector<flatbuffers::Offset<tfl::Tensor>> tensors_;
  std::vector<flatbuffers::Offset<tfl::Operator>> ops_;
  std::vector<flatbuffers::Offset<tfl::OperatorCode>> opcodes_;
  std::vector<tfl::BuiltinOperator> codes_;
};

std::vector<float> Random(std::size_t n, unsigned seed, float lo = -1, float hi = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = u(rng);
  return v;
}

// NHWC element access for the reference loops.
struct Nhwc {
  const std::vector<float>& v;
  int h, w, c;
  float at(int y, int x, int k) const {
    if (y < 0 || x < 0 || y >= h || x >= w) return 0.0f;  // zero padding
    return v[(static_cast<std::size_t>(y) * w + x) * c + k];
  }
};

int SameOut(int in, int stride) { return (in + stride - 1) / stride; }
int PadBefore(int in, int kernel, int stride, int dilation) {
  const int out = SameOut(in, stride), eff = (kernel - 1) * dilation + 1;
  return std::max((out - 1) * stride + eff - in, 0) / 2;
}

// TensorFlow's conv2d / depthwise_conv2d by definition.
std::vector<float> ReferenceConvolution(const std::vector<float>& in, int h, int w, int c,
                                        const std::vector<float>& filter, int kh, int kw, int out_c,
                                        const std::vector<float>& bias, bool same, int stride,
                                        int dilation, bool depthwise, float low, float high,
                                        int* oh, int* ow) {
  *oh = same ? SameOut(h, stride) : (h - ((kh - 1) * dilation + 1)) / stride + 1;
  *ow = same ? SameOut(w, stride) : (w - ((kw - 1) * dilation + 1)) / stride + 1;
  const int pt = same ? PadBefore(h, kh, stride, dilation) : 0,
            pl = same ? PadBefore(w, kw, stride, dilation) : 0;
  const Nhwc x{in, h, w, c};
  std::vector<float> out(static_cast<std::size_t>(*oh) * *ow * out_c);
  const int multiplier = depthwise ? out_c / c : 1;
  for (int y = 0; y < *oh; ++y)
    for (int xo = 0; xo < *ow; ++xo)
      for (int o = 0; o < out_c; ++o) {
        double acc = bias.empty() ? 0.0 : bias[o];
        for (int r = 0; r < kh; ++r)
          for (int s = 0; s < kw; ++s) {
            const int iy = y * stride + r * dilation - pt, ix = xo * stride + s * dilation - pl;
            if (depthwise) {
              acc += x.at(iy, ix, o / multiplier) * filter[(r * kw + s) * out_c + o];
            } else {
              for (int i = 0; i < c; ++i)
                acc += x.at(iy, ix, i) * filter[((o * kh + r) * kw + s) * c + i];
            }
          }
        out[(static_cast<std::size_t>(y) * *ow + xo) * out_c + o] =
            std::min(std::max(static_cast<float>(acc), low), high);
      }
  return out;
}

void ExpectNear(const std::vector<float>& got, const std::vector<float>& want, float tolerance) {
  ASSERT_EQ(got.size(), want.size());
  float worst = 0;
  for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::abs(got[i] - want[i]));
  EXPECT_LE(worst, tolerance);
}

struct ConvCase {
  const char* name;
  int h, w, c, kernel, out_c, stride, dilation;
  bool same, depthwise;
  tfl::ActivationFunctionType activation;
};

class Convolution : public testing::TestWithParam<ConvCase> {};

TEST_P(Convolution, MatchesTheDefinition) {
  const ConvCase& p = GetParam();
  const int out_c = p.depthwise ? p.out_c : p.out_c;
  const std::vector<float> input = Random(static_cast<std::size_t>(p.h) * p.w * p.c, 1, -2, 2);
  const std::vector<float> filter =
      Random(static_cast<std::size_t>(p.kernel) * p.kernel * out_c * (p.depthwise ? 1 : p.c), 2);
  const std::vector<float> bias = Random(static_cast<std::size_t>(out_c), 3);
  const float low = p.activation == tfl::ActivationFunctionType::NONE ? -INFINITY : 0.0f;
  const float high = p.activation == tfl::ActivationFunctionType::RELU6 ? 6.0f : INFINITY;
  int oh = 0, ow = 0;
  const std::vector<float> want =
      ReferenceConvolution(input, p.h, p.w, p.c, filter, p.kernel, p.kernel, out_c, bias, p.same,
                           p.stride, p.dilation, p.depthwise, low, high, &oh, &ow);
  ModelBuilder b;
  const int x = b.Activation({1, p.h, p.w, p.c});
  const int f = p.depthwise ? b.Constant({1, p.kernel, p.kernel, out_c}, filter)
                            : b.Constant({out_c, p.kernel, p.kernel, p.c}, filter);
  const int bb = b.Constant({out_c}, bias);
  const int y = b.Activation({1, oh, ow, out_c});
  const auto padding = p.same ? tfl::Padding::SAME : tfl::Padding::VALID;
  if (p.depthwise) {
    auto o = tfl::CreateDepthwiseConv2DOptions(b.fbb(), padding, p.stride, p.stride, out_c / p.c,
                                               p.activation, p.dilation, p.dilation);
    b.Op(tfl::BuiltinOperator::DEPTHWISE_CONV_2D, {x, f, bb}, {y},
         tfl::BuiltinOptions::DepthwiseConv2DOptions, o.Union());
  } else {
    auto o = tfl::CreateConv2DOptions(b.fbb(), padding, p.stride, p.stride, p.activation,
                                      p.dilation, p.dilation);
    b.Op(tfl::BuiltinOperator::CONV_2D, {x, f, bb}, {y}, tfl::BuiltinOptions::Conv2DOptions,
         o.Union());
  }
  const std::vector<std::uint8_t> bytes = b.Finish({y});
  // Each way of computing 1x1 convolutions (the others do not depend on it).
  for (const PointwiseKernel kernel :
       {PointwiseKernel::kOpenCv, PointwiseKernel::kOpenBlas, PointwiseKernel::kEigen}) {
    SCOPED_TRACE(static_cast<int>(kernel));
    TfliteModel model = TfliteModel::FromBytes(bytes, "conv.tflite", {}, kernel);
    const auto out = model.Run({{1, p.h, p.w, p.c}, input});
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].shape, (std::vector<int>{1, oh, ow, out_c}));
    // float32 sums of at most 5*5*8 (or 40) products of numbers below 2 in size.
    ExpectNear(out[0].values, want, 2e-4f);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Loader, Convolution,
    testing::Values(ConvCase{"SameStride1", 7, 6, 3, 3, 4, 1, 1, true, false,
                             tfl::ActivationFunctionType::NONE},
                    // even input, stride 2: TensorFlow puts the odd padding row/column after
                    ConvCase{"SameStride2EvenInput", 8, 8, 3, 3, 5, 2, 1, true, false,
                             tfl::ActivationFunctionType::RELU6},
                    ConvCase{"SameStride2OddInput", 9, 7, 2, 3, 3, 2, 1, true, false,
                             tfl::ActivationFunctionType::RELU},
                    ConvCase{"ValidDilated", 9, 9, 2, 3, 3, 1, 2, false, false,
                             tfl::ActivationFunctionType::NONE},
                    ConvCase{"Pointwise", 5, 4, 8, 1, 6, 1, 1, true, false,
                             tfl::ActivationFunctionType::RELU6},
                    // a map cut into pieces of pixels (600 = 2 x 300), no activation
                    ConvCase{"PointwiseWideMap", 20, 30, 5, 1, 7, 1, 1, false, false,
                             tfl::ActivationFunctionType::NONE},
                    // a small deep map cut into pieces of output channels (70 = 2 x 35)
                    ConvCase{"PointwiseDeepSmallMap", 4, 4, 40, 1, 70, 1, 1, true, false,
                             tfl::ActivationFunctionType::RELU},
                    // stride 2: not a plain matrix product; OpenCV's convolution
                    ConvCase{"PointwiseStride2", 6, 6, 4, 1, 3, 2, 1, true, false,
                             tfl::ActivationFunctionType::RELU6},
                    ConvCase{"TwoByTwoValid", 4, 4, 3, 2, 2, 1, 1, false, false,
                             tfl::ActivationFunctionType::NONE},
                    // the models' first layer: the product on the patches, in pieces of
                    // 256 output pixels that begin and end inside a row (575 = 25 x 23)
                    ConvCase{"Conv3x3Stride2InPieces", 50, 46, 3, 3, 8, 2, 1, true, false,
                             tfl::ActivationFunctionType::RELU6},
                    ConvCase{"Conv3x3Stride1InPieces", 30, 31, 2, 3, 5, 1, 1, true, false,
                             tfl::ActivationFunctionType::NONE},
                    // the models' small deep planes: outputs of several rows in one vector
                    ConvCase{"Depthwise5x5Small", 8, 8, 20, 5, 20, 1, 1, true, true,
                             tfl::ActivationFunctionType::RELU6},
                    ConvCase{"Depthwise5x5Tiny", 2, 2, 5, 5, 5, 1, 1, true, true,
                             tfl::ActivationFunctionType::RELU6},
                    ConvCase{"Depthwise3x3Large", 40, 36, 3, 3, 3, 1, 1, true, true,
                             tfl::ActivationFunctionType::NONE},
                    // stride 2 on a large plane, split into phases; SAME pads 70 by 1
                    // and 2, so the even columns go to the odd phase
                    ConvCase{"Depthwise5x5Stride2OddPad", 37, 70, 3, 5, 3, 2, 1, true, true,
                             tfl::ActivationFunctionType::RELU6},
                    ConvCase{"DepthwiseStride2EvenInput", 16, 16, 17, 3, 17, 2, 1, true, true,
                             tfl::ActivationFunctionType::RELU6},
                    ConvCase{"DepthwiseValidStride2", 33, 34, 2, 3, 2, 2, 1, false, true,
                             tfl::ActivationFunctionType::RELU6},
                    ConvCase{"DepthwiseMultiplier2", 6, 6, 3, 3, 6, 1, 1, true, true,
                             tfl::ActivationFunctionType::NONE},
                    ConvCase{"DepthwiseDilated", 12, 12, 18, 3, 18, 1, 2, true, true,
                             tfl::ActivationFunctionType::NONE}),
    [](const testing::TestParamInfo<ConvCase>& info) { return std::string(info.param.name); });

// TensorFlow's resize_bilinear: the three ways of placing the source samples.
std::vector<float> ReferenceResize(const std::vector<float>& in, int h, int w, int c, int oh,
                                   int ow, bool align, bool half) {
  const Nhwc x{in, h, w, c};
  std::vector<float> out(static_cast<std::size_t>(oh) * ow * c);
  auto source = [&](int o, int in_size, int out_size) {
    const double scale =
        align && out_size > 1 ? (in_size - 1.0) / (out_size - 1.0) : double(in_size) / out_size;
    return half ? (o + 0.5) * scale - 0.5 : o * scale;
  };
  for (int y = 0; y < oh; ++y)
    for (int xo = 0; xo < ow; ++xo) {
      const double sy = source(y, h, oh), sx = source(xo, w, ow);
      const int y0 = std::clamp(static_cast<int>(std::floor(sy)), 0, h - 1),
                y1 = std::min(y0 + 1, h - 1);
      const int x0 = std::clamp(static_cast<int>(std::floor(sx)), 0, w - 1),
                x1 = std::min(x0 + 1, w - 1);
      const double fy = std::clamp(sy - std::floor(sy), 0.0, 1.0) * (sy >= 0),
                   fx = std::clamp(sx - std::floor(sx), 0.0, 1.0) * (sx >= 0);
      for (int k = 0; k < c; ++k) {
        const double top = x.at(y0, x0, k) * (1 - fx) + x.at(y0, x1, k) * fx;
        const double bottom = x.at(y1, x0, k) * (1 - fx) + x.at(y1, x1, k) * fx;
        out[(static_cast<std::size_t>(y) * ow + xo) * c + k] =
            static_cast<float>(top * (1 - fy) + bottom * fy);
      }
    }
  return out;
}

class ResizeBilinear : public testing::TestWithParam<std::pair<bool, bool>> {};

TEST_P(ResizeBilinear, MatchesTheDefinition) {
  const auto [align, half] = GetParam();
  const int h = 4, w = 5, c = 3, oh = 8, ow = 11;
  const std::vector<float> input = Random(static_cast<std::size_t>(h) * w * c, 4);
  ModelBuilder b;
  const int x = b.Activation({1, h, w, c});
  const int size = b.ConstantInt({2}, {oh, ow});
  const int y = b.Activation({1, oh, ow, c});
  auto o = tfl::CreateResizeBilinearOptions(b.fbb(), align, half);
  b.Op(tfl::BuiltinOperator::RESIZE_BILINEAR, {x, size}, {y},
       tfl::BuiltinOptions::ResizeBilinearOptions, o.Union());
  TfliteModel model = TfliteModel::FromBytes(b.Finish({y}), "resize.tflite");
  ExpectNear(model.Run({{1, h, w, c}, input})[0].values,
             ReferenceResize(input, h, w, c, oh, ow, align, half), 1e-5f);
}

// (align_corners, half_pixel_centers): the BlazePose models use (false, true).
INSTANTIATE_TEST_SUITE_P(Loader, ResizeBilinear,
                         testing::Values(std::pair{false, true}, std::pair{true, false},
                                         std::pair{false, false}),
                         [](const auto& info) {
                           return std::string(info.param.first    ? "AlignCorners"
                                              : info.param.second ? "HalfPixelCentres"
                                                                  : "Plain");
                         });

// A PAD in front of a VALID convolution becomes the convolution's own
// padding (no copy of the map) where the convolution is its only reader, and
// stays a layer of its own otherwise; the numbers are the same either way.
struct PadThenConvCase {
  const char* name;
  bool depthwise;
  std::array<int, 4> pads;  // top, bottom, left, right
  bool also_an_output;      // the padded map is read twice: no fusion
  int layers_saved;
  int h = 9, w = 8;  // above 32 x 32: the depthwise layer's row-vectorised kernel
};

class PadThenConvolution : public testing::TestWithParam<PadThenConvCase> {};

TEST_P(PadThenConvolution, MatchesPaddingThenConvolving) {
  const PadThenConvCase& p = GetParam();
  const int h = p.h, w = p.w, c = 6, k = p.depthwise ? 5 : 3, out_c = p.depthwise ? c : 4,
            stride = 2;
  const std::vector<float> input = Random(static_cast<std::size_t>(h) * w * c, 11, -2, 2);
  const std::vector<float> filter =
      Random(static_cast<std::size_t>(k) * k * out_c * (p.depthwise ? 1 : c), 12);
  const std::vector<float> bias = Random(static_cast<std::size_t>(out_c), 13);
  const int ph = h + p.pads[0] + p.pads[1], pw = w + p.pads[2] + p.pads[3];
  std::vector<float> padded(static_cast<std::size_t>(ph) * pw * c, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int i = 0; i < c; ++i)
        padded[((static_cast<std::size_t>(y) + p.pads[0]) * pw + x + p.pads[2]) * c + i] =
            input[(static_cast<std::size_t>(y) * w + x) * c + i];
  int oh = 0, ow = 0;
  const std::vector<float> want =
      ReferenceConvolution(padded, ph, pw, c, filter, k, k, out_c, bias, /*same=*/false, stride, 1,
                           p.depthwise, 0.0f, 6.0f, &oh, &ow);

  ModelBuilder b;
  const int x = b.Activation({1, h, w, c});
  const int amounts =
      b.ConstantInt({4, 2}, {0, 0, p.pads[0], p.pads[1], p.pads[2], p.pads[3], 0, 0});
  const int xp = b.Activation({1, ph, pw, c});
  b.Op(tfl::BuiltinOperator::PAD, {x, amounts}, {xp}, tfl::BuiltinOptions::PadOptions,
       tfl::CreatePadOptions(b.fbb()).Union());
  const int f =
      p.depthwise ? b.Constant({1, k, k, out_c}, filter) : b.Constant({out_c, k, k, c}, filter);
  const int bb = b.Constant({out_c}, bias);
  const int y = b.Activation({1, oh, ow, out_c});
  const auto relu6 = tfl::ActivationFunctionType::RELU6;
  if (p.depthwise) {
    auto o = tfl::CreateDepthwiseConv2DOptions(b.fbb(), tfl::Padding::VALID, stride, stride, 1,
                                               relu6, 1, 1);
    b.Op(tfl::BuiltinOperator::DEPTHWISE_CONV_2D, {xp, f, bb}, {y},
         tfl::BuiltinOptions::DepthwiseConv2DOptions, o.Union());
  } else {
    auto o = tfl::CreateConv2DOptions(b.fbb(), tfl::Padding::VALID, stride, stride, relu6, 1, 1);
    b.Op(tfl::BuiltinOperator::CONV_2D, {xp, f, bb}, {y}, tfl::BuiltinOptions::Conv2DOptions,
         o.Union());
  }
  const std::vector<int> outputs = p.also_an_output ? std::vector<int>{y, xp} : std::vector<int>{y};
  TfliteModel model = TfliteModel::FromBytes(b.Finish(outputs), "padconv.tflite");
  const auto out = model.Run({{1, h, w, c}, input});
  ASSERT_EQ(out.size(), outputs.size());
  EXPECT_EQ(out[0].shape, (std::vector<int>{1, oh, ow, out_c}));
  ExpectNear(out[0].values, want, 2e-4f);
  if (p.also_an_output) ExpectNear(out[1].values, padded, 0.0f);
  // The convolution alone (its activation inside), or a padding layer too.
  EXPECT_EQ(model.summary().layer_count, 2 - p.layers_saved);
}

INSTANTIATE_TEST_SUITE_P(
    Loader, PadThenConvolution,
    testing::Values(PadThenConvCase{"DepthwiseSymmetric", true, {2, 2, 2, 2}, false, 1},
                    PadThenConvCase{"DepthwiseUneven", true, {1, 2, 0, 3}, false, 1},
                    PadThenConvCase{"DepthwiseLargeMap", true, {2, 2, 2, 2}, false, 1, 40, 36},
                    PadThenConvCase{"ConvolutionSymmetric", false, {1, 1, 1, 1}, false, 1},
                    // (OpenCV's convolution pads evenly only; the product takes any pads)
                    PadThenConvCase{"ConvolutionUneven", false, {0, 1, 0, 1}, false, 1},
                    PadThenConvCase{"PaddedMapAlsoAnOutput", true, {1, 1, 1, 1}, true, 0}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Loader, PadAddsZerosOnEverySideAndChannel) {
  const int h = 3, w = 2, c = 2;
  const std::vector<float> input = Random(static_cast<std::size_t>(h) * w * c, 5);
  const std::vector<int> pads{0, 0, 1, 2, 0, 1, 0, 3};  // (before, after) for N, H, W, C
  ModelBuilder b;
  const int x = b.Activation({1, h, w, c});
  const int amounts = b.ConstantInt({4, 2}, pads);
  const int y = b.Activation({1, h + 3, w + 1, c + 3});
  b.Op(tfl::BuiltinOperator::PAD, {x, amounts}, {y}, tfl::BuiltinOptions::PadOptions,
       tfl::CreatePadOptions(b.fbb()).Union());
  TfliteModel model = TfliteModel::FromBytes(b.Finish({y}), "pad.tflite");
  const auto out = model.Run({{1, h, w, c}, input})[0];
  std::vector<float> want(static_cast<std::size_t>(h + 3) * (w + 1) * (c + 3), 0.0f);
  for (int yy = 0; yy < h; ++yy)
    for (int xx = 0; xx < w; ++xx)
      for (int k = 0; k < c; ++k)
        want[((yy + 1) * (w + 1) + xx) * (c + 3) + k] = input[(yy * w + xx) * c + k];
  ExpectNear(out.values, want, 0.0f);
}

TEST(Loader, MaxPoolRoundsTheOutputSizeDown) {
  const int h = 5, w = 7, c = 3;
  const std::vector<float> input =
      Random(static_cast<std::size_t>(h) * w * c, 6, -3, -1);  // all negative
  ModelBuilder b;
  const int x = b.Activation({1, h, w, c});
  const int y = b.Activation({1, 2, 3, c});  // VALID, 2x2, stride 2: floor((5-2)/2)+1 = 2, 3
  auto o = tfl::CreatePool2DOptions(b.fbb(), tfl::Padding::VALID, 2, 2, 2, 2);
  b.Op(tfl::BuiltinOperator::MAX_POOL_2D, {x}, {y}, tfl::BuiltinOptions::Pool2DOptions, o.Union());
  const int z = b.Activation({1, 3, 4, c});  // SAME, 3x3, stride 2 on the input again
  auto o2 = tfl::CreatePool2DOptions(b.fbb(), tfl::Padding::SAME, 2, 2, 3, 3);
  b.Op(tfl::BuiltinOperator::MAX_POOL_2D, {x}, {z}, tfl::BuiltinOptions::Pool2DOptions, o2.Union());
  TfliteModel model = TfliteModel::FromBytes(b.Finish({y, z}), "pool.tflite");
  const auto out = model.Run({{1, h, w, c}, input});
  auto reference = [&](int k, int s, int pt, int pl, int oh, int ow) {
    std::vector<float> r;
    for (int yy = 0; yy < oh; ++yy)
      for (int xx = 0; xx < ow; ++xx)
        for (int ch = 0; ch < c; ++ch) {
          float m = -INFINITY;  // padding never wins: the inputs are all negative
          for (int i = 0; i < k; ++i)
            for (int j = 0; j < k; ++j) {
              const int iy = yy * s + i - pt, ix = xx * s + j - pl;
              if (iy >= 0 && ix >= 0 && iy < h && ix < w)
                m = std::max(m, input[(iy * w + ix) * c + ch]);
            }
          r.push_back(m);
        }
    return r;
  };
  ExpectNear(out[0].values, reference(2, 2, 0, 0, 2, 3), 0.0f);
  ExpectNear(out[1].values, reference(3, 2, PadBefore(h, 3, 2, 1), PadBefore(w, 3, 2, 1), 3, 4),
             0.0f);
}

// A residual connection, ADD(1x1 convolution without activation, earlier
// map), is done by the product layer (the ADD's activation its clamp): the
// numbers are the ADD's, with one layer fewer. Not where the convolution's
// output is read by anything else, or where the other operand is computed
// after the convolution (only the second convolution's ADD then fuses).
struct ResidualCase {
  const char* name;
  bool also_an_output;  // the convolution's output is a model output too
  bool second_branch;   // the other operand: a second convolution made after the first
  int layers;           // OpenCV layers built
};

class ResidualAdd : public testing::TestWithParam<ResidualCase> {};

TEST_P(ResidualAdd, MatchesConvolvingThenAdding) {
  const ResidualCase& p = GetParam();
  const int h = 17, w = 19, c = 5;  // 323 pixels: a piece of 323 columns
  const std::vector<float> input = Random(static_cast<std::size_t>(h) * w * c, 21, -2, 2);
  const std::vector<float> f1 = Random(static_cast<std::size_t>(c) * c, 22);
  const std::vector<float> f2 = Random(static_cast<std::size_t>(c) * c, 23);
  const std::vector<float> bias = Random(static_cast<std::size_t>(c), 24);
  const float inf = INFINITY;
  int oh = 0, ow = 0;
  const std::vector<float> y1 = ReferenceConvolution(input, h, w, c, f1, 1, 1, c, bias, true, 1, 1,
                                                     false, -inf, inf, &oh, &ow);
  const std::vector<float> y2 = ReferenceConvolution(input, h, w, c, f2, 1, 1, c, bias, true, 1, 1,
                                                     false, -inf, inf, &oh, &ow);
  const std::vector<float>& other = p.second_branch ? y2 : input;
  std::vector<float> want(y1.size());
  for (std::size_t i = 0; i < want.size(); ++i)
    want[i] = std::min(std::max(y1[i] + other[i], 0.0f), 6.0f);

  ModelBuilder b;
  const int x = b.Activation({1, h, w, c});
  const int bb = b.Constant({c}, bias);
  auto conv = [&](const std::vector<float>& filter) {
    const int f = b.Constant({c, 1, 1, c}, filter);
    const int y = b.Activation({1, h, w, c});
    b.Op(tfl::BuiltinOperator::CONV_2D, {x, f, bb}, {y}, tfl::BuiltinOptions::Conv2DOptions,
         tfl::CreateConv2DOptions(b.fbb(), tfl::Padding::SAME, 1, 1,
                                  tfl::ActivationFunctionType::NONE, 1, 1)
             .Union());
    return y;
  };
  const int first = conv(f1);
  const int second = p.second_branch ? conv(f2) : x;
  const int sum = b.Activation({1, h, w, c});
  b.Op(tfl::BuiltinOperator::ADD, {first, second}, {sum}, tfl::BuiltinOptions::AddOptions,
       tfl::CreateAddOptions(b.fbb(), tfl::ActivationFunctionType::RELU6).Union());
  const std::vector<int> outputs =
      p.also_an_output ? std::vector<int>{sum, first} : std::vector<int>{sum};
  TfliteModel model = TfliteModel::FromBytes(b.Finish(outputs), "residual.tflite");
  const auto out = model.Run({{1, h, w, c}, input});
  ASSERT_EQ(out.size(), outputs.size());
  ExpectNear(out[0].values, want, 1e-5f);
  if (p.also_an_output) ExpectNear(out[1].values, y1, 1e-5f);
  EXPECT_EQ(model.summary().layer_count, p.layers);
}

INSTANTIATE_TEST_SUITE_P(Loader, ResidualAdd,
                         testing::Values(ResidualCase{"Fused", false, false, 1},
                                         ResidualCase{"ConvolutionAlsoAnOutput", true, false, 3},
                                         ResidualCase{"SecondBranchFuses", false, true, 2}),
                         [](const auto& info) { return std::string(info.param.name); });

// A replica (a second frame in flight) shares the weights and gives the
// same numbers as the model it came from, also while both run at once.
TEST(Loader, AReplicaGivesTheSameNumbersRunningAlongside) {
  const int h = 24, w = 20, c = 4, out_c = 6;
  const std::vector<float> filter = Random(static_cast<std::size_t>(3) * 3 * out_c * c, 31);
  const std::vector<float> dw = Random(static_cast<std::size_t>(5) * 5 * out_c, 32);
  const std::vector<float> bias = Random(static_cast<std::size_t>(out_c), 33);
  ModelBuilder b;
  const int x = b.Activation({1, h, w, c});
  const int f = b.Constant({out_c, 3, 3, c}, filter);
  const int bb = b.Constant({out_c}, bias);
  const int y = b.Activation({1, h / 2, w / 2, out_c});
  b.Op(tfl::BuiltinOperator::CONV_2D, {x, f, bb}, {y}, tfl::BuiltinOptions::Conv2DOptions,
       tfl::CreateConv2DOptions(b.fbb(), tfl::Padding::SAME, 2, 2,
                                tfl::ActivationFunctionType::RELU6, 1, 1)
           .Union());
  const int k = b.Constant({1, 5, 5, out_c}, dw);
  const int z = b.Activation({1, h / 2, w / 2, out_c});
  b.Op(tfl::BuiltinOperator::DEPTHWISE_CONV_2D, {y, k, bb}, {z},
       tfl::BuiltinOptions::DepthwiseConv2DOptions,
       tfl::CreateDepthwiseConv2DOptions(b.fbb(), tfl::Padding::SAME, 1, 1, 1,
                                         tfl::ActivationFunctionType::NONE, 1, 1)
           .Union());
  TfliteModel model = TfliteModel::FromBytes(b.Finish({z}), "replica.tflite");
  TfliteModel replica = model.Replica();
  EXPECT_EQ(replica.summary().layer_count, model.summary().layer_count);
  EXPECT_EQ(replica.outputs()[0].shape, model.outputs()[0].shape);
  std::vector<std::vector<float>> inputs, want;
  for (int i = 0; i < 4; ++i) {
    inputs.push_back(Random(static_cast<std::size_t>(h) * w * c, 40 + i, -2, 2));
    want.push_back(model.Run({{1, h, w, c}, inputs.back()})[0].values);
  }
  std::vector<std::vector<float>> from_model(4), from_replica(4);
  std::thread other([&] {
    for (int i = 0; i < 4; ++i) from_replica[i] = replica.Run({{1, h, w, c}, inputs[i]})[0].values;
  });
  for (int i = 0; i < 4; ++i) from_model[i] = model.Run({{1, h, w, c}, inputs[i]})[0].values;
  other.join();
  for (int i = 0; i < 4; ++i) {
    ExpectNear(from_model[i], want[i], 0.0f);
    ExpectNear(from_replica[i], want[i], 0.0f);
  }
}

TEST(Loader, AddLogisticAndReshapeKeepTfliteLayout) {
  const int h = 2, w = 3, c = 4;
  const std::vector<float> a = Random(static_cast<std::size_t>(h) * w * c, 7, -8, 8);
  const std::vector<float> k = Random(static_cast<std::size_t>(h) * w * c, 8);
  ModelBuilder b;
  const int x = b.Activation({1, h, w, c});
  const int constant = b.Constant({1, h, w, c}, k);
  const int sum = b.Activation({1, h, w, c});
  b.Op(tfl::BuiltinOperator::ADD, {x, constant}, {sum}, tfl::BuiltinOptions::AddOptions,
       tfl::CreateAddOptions(b.fbb(), tfl::ActivationFunctionType::RELU6).Union());
  const int twice = b.Activation({1, h, w, c});
  b.Op(tfl::BuiltinOperator::ADD, {x, x}, {twice});
  const int sig = b.Activation({1, h, w, c});
  b.Op(tfl::BuiltinOperator::LOGISTIC, {twice}, {sig});
  const int flat = b.Activation({1, h * w * c});
  b.Op(tfl::BuiltinOperator::RESHAPE, {sig}, {flat});
  const int turned = b.Activation({1, 4, 3, 2});  // row-major NHWC order again
  b.Op(tfl::BuiltinOperator::RESHAPE, {sig}, {turned});
  TfliteModel model = TfliteModel::FromBytes(b.Finish({sum, flat, turned}), "misc.tflite");
  const auto out = model.Run({{1, h, w, c}, a});
  std::vector<float> want_sum(a.size()), want_sig(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    want_sum[i] = std::min(std::max(a[i] + k[i], 0.0f), 6.0f);
    want_sig[i] = 1.0f / (1.0f + std::exp(-2.0f * a[i]));
  }
  ExpectNear(out[0].values, want_sum, 1e-6f);
  ExpectNear(out[1].values, want_sig, 1e-6f);
  EXPECT_EQ(out[2].shape, (std::vector<int>{1, 4, 3, 2}));
  ExpectNear(out[2].values, want_sig, 1e-6f);
}

TEST(Loader, HalfPrecisionWeightsAreDequantizedAtLoad) {
  const int h = 4, w = 4, c = 3, o = 2;
  const std::vector<float> input = Random(static_cast<std::size_t>(h) * w * c, 9);
  const std::vector<float> filter = Random(static_cast<std::size_t>(o) * c, 10);
  // the reference uses the weights as fp16 stores them
  cv::Mat f32(1, static_cast<int>(filter.size()), CV_32F, const_cast<float*>(filter.data())), f16,
      back;
  f32.convertTo(f16, CV_16F);
  f16.convertTo(back, CV_32F);
  const std::vector<float> rounded(back.begin<float>(), back.end<float>());
  ModelBuilder b;
  const int x = b.Activation({1, h, w, c});
  const int half = b.ConstantHalf({o, 1, 1, c}, filter);
  const int full = b.Activation({o, 1, 1, c});
  b.Op(tfl::BuiltinOperator::DEQUANTIZE, {half}, {full});
  const int y = b.Activation({1, h, w, o});
  b.Op(tfl::BuiltinOperator::CONV_2D, {x, full, -1}, {y}, tfl::BuiltinOptions::Conv2DOptions,
       tfl::CreateConv2DOptions(b.fbb(), tfl::Padding::VALID, 1, 1).Union());
  TfliteModel model = TfliteModel::FromBytes(b.Finish({y}), "fp16.tflite");
  int oh, ow;
  const auto want = ReferenceConvolution(input, h, w, c, rounded, 1, 1, o, {}, false, 1, 1, false,
                                         -INFINITY, INFINITY, &oh, &ow);
  ExpectNear(model.Run({{1, h, w, c}, input})[0].values, want, 1e-6f);
  EXPECT_EQ(model.summary().parameter_count, o * c);
}

std::string LoadError(const std::vector<std::uint8_t>& bytes) {
  try {
    TfliteModel::FromBytes(bytes, "bad.tflite");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

class SparseWeights : public testing::TestWithParam<std::pair<int, bool>> {};

// DENSIFY then DEQUANTIZE then a 1x1 convolution, as in the person detector:
// the same numbers as the dense weights, for single values and blocks, with
// narrow and wide indices.
TEST_P(SparseWeights, DensifiedAtLoadToTheDenseWeights) {
  const auto [block, wide] = GetParam();
  const int h = 3, w = 2, c = 8, o = 5;
  const std::vector<float> input = Random(static_cast<std::size_t>(h) * w * c, 21);
  std::vector<float> filter = Random(static_cast<std::size_t>(o) * c, 22);
  // Zero most of it, whole blocks at a time, as pruning does; one row empty.
  for (int r = 0; r < o; ++r)
    for (int b = 0; b < c / block; ++b)
      if ((r * 3 + b) % 4 != 0 || r == 2)
        for (int k = 0; k < block; ++k) filter[static_cast<std::size_t>(r * c + b * block + k)] = 0;
  cv::Mat f32(1, static_cast<int>(filter.size()), CV_32F, filter.data()), f16, back;
  f32.convertTo(f16, CV_16F);
  f16.convertTo(back, CV_32F);
  const std::vector<float> rounded(back.begin<float>(), back.end<float>());
  ModelBuilder b;
  const int x = b.Activation({1, h, w, c});
  const int sparse = b.SparseHalf({o, 1, 1, c}, filter, block, wide);
  const int dense = b.Activation({o, 1, 1, c}, tfl::TensorType::FLOAT16);
  b.Op(tfl::BuiltinOperator::DENSIFY, {sparse}, {dense});
  const int full = b.Activation({o, 1, 1, c});
  b.Op(tfl::BuiltinOperator::DEQUANTIZE, {dense}, {full});
  const int y = b.Activation({1, h, w, o});
  b.Op(tfl::BuiltinOperator::CONV_2D, {x, full, -1}, {y}, tfl::BuiltinOptions::Conv2DOptions,
       tfl::CreateConv2DOptions(b.fbb(), tfl::Padding::VALID, 1, 1).Union());
  TfliteModel model = TfliteModel::FromBytes(b.Finish({y}), "sparse.tflite");
  int oh, ow;
  const auto want = ReferenceConvolution(input, h, w, c, rounded, 1, 1, o, {}, false, 1, 1, false,
                                         -INFINITY, INFINITY, &oh, &ow);
  ExpectNear(model.Run({{1, h, w, c}, input})[0].values, want, 1e-6f);
}

INSTANTIATE_TEST_SUITE_P(Loader, SparseWeights,
                         testing::Values(std::pair{1, false}, std::pair{1, true},
                                         std::pair{4, false}));

// A model file is untrusted: an index past the tensor's shape is refused
// with the tensor named, not written out of bounds.
TEST(Loader, SparseIndicesOutsideTheShapeAreANamedError) {
  ModelBuilder b;
  b.Activation({1, 1, 1, 4});
  std::vector<float> filter(8, 0.0f);
  filter[1] = filter[6] = 1;
  const int sparse = b.SparseHalf({2, 1, 1, 4}, filter, 1, true, /*shift_indices_by=*/3);
  const int dense = b.Activation({2, 1, 1, 4}, tfl::TensorType::FLOAT16);
  b.Op(tfl::BuiltinOperator::DENSIFY, {sparse}, {dense});
  const int full = b.Activation({2, 1, 1, 4});
  b.Op(tfl::BuiltinOperator::DEQUANTIZE, {dense}, {full});
  const int y = b.Activation({1, 1, 1, 2});
  b.Op(tfl::BuiltinOperator::CONV_2D, {0, full, -1}, {y}, tfl::BuiltinOptions::Conv2DOptions,
       tfl::CreateConv2DOptions(b.fbb(), tfl::Padding::VALID, 1, 1).Union());
  const std::string message = LoadError(b.Finish({y}));
  EXPECT_NE(message.find("sparse tensor 't1' has an index outside its shape"), std::string::npos)
      << message;
}

TEST(Loader, ConcatenationJoinsAlongTheTfliteAxis) {
  const int h = 2, w = 3, c = 4;
  const std::vector<float> a = Random(static_cast<std::size_t>(h) * w * c, 31, -3, 3);
  ModelBuilder b;
  const int x = b.Activation({1, h, w, c});
  const int sig = b.Activation({1, h, w, c});
  b.Op(tfl::BuiltinOperator::LOGISTIC, {x}, {sig});
  // Channels of a 4-D tensor (NCHW's axis 1 inside OpenCV).
  const int channels = b.Activation({1, h, w, 2 * c});
  b.Op(tfl::BuiltinOperator::CONCATENATION, {x, sig}, {channels},
       tfl::BuiltinOptions::ConcatenationOptions,
       tfl::CreateConcatenationOptions(b.fbb(), 3).Union());
  // Rows of 3-D tensors, as the detector joins its anchors (axis -2 = 1).
  const int rows_x = b.Activation({1, h * w, c}), rows_sig = b.Activation({1, h * w, c});
  b.Op(tfl::BuiltinOperator::RESHAPE, {x}, {rows_x});
  b.Op(tfl::BuiltinOperator::RESHAPE, {sig}, {rows_sig});
  const int rows = b.Activation({1, 2 * h * w, c});
  b.Op(tfl::BuiltinOperator::CONCATENATION, {rows_x, rows_sig}, {rows},
       tfl::BuiltinOptions::ConcatenationOptions,
       tfl::CreateConcatenationOptions(b.fbb(), -2).Union());
  TfliteModel model = TfliteModel::FromBytes(b.Finish({channels, rows}), "concat.tflite");
  const auto out = model.Run({{1, h, w, c}, a});
  std::vector<float> want_channels, want_rows(a);
  for (std::size_t p = 0; p < static_cast<std::size_t>(h * w); ++p) {
    for (int k = 0; k < c; ++k) want_channels.push_back(a[p * c + k]);
    for (int k = 0; k < c; ++k) want_channels.push_back(1 / (1 + std::exp(-a[p * c + k])));
  }
  for (float v : a) want_rows.push_back(1 / (1 + std::exp(-v)));
  ExpectNear(out[0].values, want_channels, 1e-6f);
  ExpectNear(out[1].values, want_rows, 1e-6f);
}

TEST(Loader, DepthToSpaceMovesChannelBlocksToPositions) {
  const int h = 2, w = 3, bs = 2, c = 3, depth = bs * bs * c;
  const std::vector<float> a = Random(static_cast<std::size_t>(h) * w * depth, 41);
  ModelBuilder b;
  const int x = b.Activation({1, h, w, depth});
  const int y = b.Activation({1, h * bs, w * bs, c});
  b.Op(tfl::BuiltinOperator::DEPTH_TO_SPACE, {x}, {y}, tfl::BuiltinOptions::DepthToSpaceOptions,
       tfl::CreateDepthToSpaceOptions(b.fbb(), bs).Union());
  TfliteModel model = TfliteModel::FromBytes(b.Finish({y}), "d2s.tflite");
  const auto out = model.Run({{1, h, w, depth}, a});
  // TensorFlow's definition: out[y*b + i][x*b + j][k] = in[y][x][(i*b + j)*C + k].
  std::vector<float> want(a.size());
  for (int yy = 0; yy < h; ++yy)
    for (int xx = 0; xx < w; ++xx)
      for (int i = 0; i < bs; ++i)
        for (int j = 0; j < bs; ++j)
          for (int k = 0; k < c; ++k)
            want[static_cast<std::size_t>(((yy * bs + i) * w * bs + xx * bs + j) * c + k)] =
                a[static_cast<std::size_t>((yy * w + xx) * depth + (i * bs + j) * c + k)];
  ExpectNear(out[0].values, want, 0.0f);
}

TEST(Loader, UnsupportedOperatorIsNamed) {
  ModelBuilder b;
  const int x = b.Activation({1, 2, 2, 1});
  const int y = b.Activation({1, 2, 2, 1});
  b.Op(tfl::BuiltinOperator::MUL, {x, x}, {y});
  const std::string message = LoadError(b.Finish({y}));
  EXPECT_NE(message.find("operator MUL is not supported"), std::string::npos) << message;
  EXPECT_NE(message.find("bad.tflite"), std::string::npos) << message;
}

TEST(Loader, QuantizedActivationsAreRefused) {
  ModelBuilder b;
  const int x = b.Activation({1, 2, 2, 1});
  const int y = b.Activation({1, 2, 2, 1}, tfl::TensorType::INT8);
  b.Op(tfl::BuiltinOperator::LOGISTIC, {x}, {y});
  EXPECT_NE(LoadError(b.Finish({y})).find("only float models"), std::string::npos);
}

TEST(Loader, WrongOutputShapeInTheFileIsAnError) {
  ModelBuilder b;
  const int x = b.Activation({1, 4, 4, 1});
  const int y = b.Activation({1, 3, 3, 1});  // 2x2 stride 2 VALID gives 2x2
  b.Op(tfl::BuiltinOperator::MAX_POOL_2D, {x}, {y}, tfl::BuiltinOptions::Pool2DOptions,
       tfl::CreatePool2DOptions(b.fbb(), tfl::Padding::VALID, 2, 2, 2, 2).Union());
  EXPECT_NE(LoadError(b.Finish({y})).find("gives shape [1,2,2,1] but the model says [1,3,3,1]"),
            std::string::npos);
}

TEST(Loader, TruncatedOrCorruptFilesAreRejectedWithTheSetupHint) {
  ModelBuilder b;
  const int x = b.Activation({1, 8, 8, 2});
  const int f = b.Constant({3, 3, 3, 2}, Random(54, 11));
  const int y = b.Activation({1, 8, 8, 3});
  b.Op(tfl::BuiltinOperator::CONV_2D, {x, f, -1}, {y}, tfl::BuiltinOptions::Conv2DOptions,
       tfl::CreateConv2DOptions(b.fbb(), tfl::Padding::SAME, 1, 1).Union());
  const std::vector<std::uint8_t> good = b.Finish({y});
  ASSERT_NO_THROW(TfliteModel::FromBytes(good, "good.tflite"));
  for (std::size_t keep : {good.size() / 2, good.size() - 9, std::size_t{16}, std::size_t{3}}) {
    const std::vector<std::uint8_t> cut(good.begin(), good.begin() + static_cast<long>(keep));
    const std::string message = LoadError(cut);
    EXPECT_NE(message.find("scripts/setup"), std::string::npos) << keep << ": " << message;
  }
  // Every single corrupted byte: an error or a model, never a crash (the
  // sanitizer build checks the reads).
  std::mt19937 rng(12);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> bad = good;
    bad[rng() % bad.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    try {
      TfliteModel::FromBytes(bad, "bad.tflite");
    } catch (const Error&) {
    }
  }
  EXPECT_NE(LoadError({'n', 'o', 't', ' ', 'a', ' ', 'm', 'o', 'd', 'e', 'l', '!'})
                .find("no 'TFL3' identifier"),
            std::string::npos);
}

TEST(Loader, MissingFileSaysToRunSetup) {
  try {
    TfliteModel::Load("/nonexistent/pose_landmark_full.tflite");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scripts/setup"), std::string::npos);
  }
}

}  // namespace
}  // namespace divelab::digitize
