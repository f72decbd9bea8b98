// divelab's convolution kernels against XNNPACK's (Debian's libxnnpack-dev, a
// February 2022 snapshot) on the BlazePose models' own layers: every
// depthwise convolution of a model, and every other convolution (the 1x1
// products and the stem), each run once per iteration with its own shapes,
// strides, padding and clamp, on one thread as each of the pose backend's two
// frames in flight does. divelab's run as the single-layer OpenCV networks
// the TFLite loader builds (NCHW); XNNPACK's as its convolution operators
// (NHWC, its own layout; the weights random, which does not change its
// time). The pose network's other layers (pads, adds, resizes, the heads)
// are not in either.
//   build/bench/convolution_bench --benchmark_repetitions=3
// Names: BM_Divelab or BM_Xnnpack / the model / depthwise or
// other_convolutions; counters: the layers and their multiply-adds a second.
#include <benchmark/benchmark.h>
#include <pthreadpool.h>
#include <xnnpack.h>

#include <cmath>
#include <memory>
#include <opencv2/core/utility.hpp>
#include <opencv2/dnn.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/data_path.h"
#include "digitize/pose.h"
#include "digitize/tflite/depthwise_layer.h"
#include "digitize/tflite/pointwise_layer.h"
#include "digitize/tflite/tflite_model.h"

namespace {

using namespace divelab;

const char* kModels[] = {"lite", "full", "heavy"};

std::vector<digitize::ConvolutionLayer> Layers(int model, bool depthwise) {
  digitize::RegisterDepthwiseLayer();
  digitize::RegisterPointwiseLayer();
  auto m = digitize::TfliteModel::Load(
      DataPath("models") / (std::string("pose_landmark_") + kModels[model] + ".tflite"));
  std::vector<digitize::ConvolutionLayer> out;
  for (auto& c : m.Convolutions())
    if ((c.type == digitize::kDepthwiseLayer) == depthwise) out.push_back(c);
  return out;
}

// A layer's output rows and columns, from its input, kernel, padding and
// strides (as both kernels compute them).
cv::Size OutputSize(const digitize::ConvolutionLayer& c) {
  const auto& p = c.params;
  const cv::Mat& w = p.blobs.at(0);  // [O, I / group, KH, KW]
  const int kh = p.get<int>("dilation_h", 1) * (w.size[2] - 1) + 1;
  const int kw = p.get<int>("dilation_w", 1) * (w.size[3] - 1) + 1;
  const int h = c.input_nchw[2] + p.get<int>("pad_t", 0) + p.get<int>("pad_b", 0);
  const int wd = c.input_nchw[3] + p.get<int>("pad_l", 0) + p.get<int>("pad_r", 0);
  return {(wd - kw) / p.get<int>("stride_w", 1) + 1, (h - kh) / p.get<int>("stride_h", 1) + 1};
}

// The multiply-adds of one layer (for the counter).
double MultiplyAdds(const digitize::ConvolutionLayer& c) {
  const cv::Size out = OutputSize(c);
  return static_cast<double>(c.params.blobs.at(0).total()) * out.area();
}

void BM_DivelabConvolutions(benchmark::State& state,
                            const std::vector<digitize::ConvolutionLayer>& layers) {
  cv::setNumThreads(1);
  std::vector<cv::dnn::Net> nets;
  std::mt19937 rng(1);
  std::normal_distribution<float> value(0.0f, 1.0f);
  for (const auto& c : layers) {
    cv::dnn::Net net;
    cv::dnn::LayerParams p = c.params;
    net.addLayerToPrev("conv", c.type, p);
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    cv::Mat in(c.input_nchw, CV_32F);
    for (auto it = in.begin<float>(); it != in.end<float>(); ++it) *it = value(rng);
    net.setInput(in);
    net.forward();  // allocations out of the timing
    nets.push_back(net);
  }
  for (auto _ : state) {
    for (auto& net : nets) benchmark::DoNotOptimize(net.forward());
  }
}

void BM_XnnpackConvolutions(benchmark::State& state,
                            const std::vector<digitize::ConvolutionLayer>& layers) {
  if (xnn_initialize(nullptr) != xnn_status_success) {
    state.SkipWithError("xnn_initialize failed");
    return;
  }
  struct Op {
    xnn_operator_t op = nullptr;
    std::vector<float> input, output, kernel, bias;
  };
  std::vector<Op> ops(layers.size());
  std::mt19937 rng(1);
  std::normal_distribution<float> value(0.0f, 0.1f);
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const auto& c = layers[i];
    const auto& p = c.params;
    const cv::Mat& w = p.blobs.at(0);  // [O, I / group, KH, KW]
    const int out_c = w.size[0], per_group = w.size[1], kh = w.size[2], kw = w.size[3];
    const int in_c = c.input_nchw[1], h = c.input_nchw[2], wd = c.input_nchw[3];
    const bool depthwise = c.type == digitize::kDepthwiseLayer;
    const int groups = depthwise ? in_c : 1;
    Op& o = ops[i];
    o.kernel.resize(w.total());
    for (float& k : o.kernel) k = value(rng);
    o.bias.assign(static_cast<std::size_t>(out_c), 0.0f);
    o.input.resize(static_cast<std::size_t>(in_c) * h * wd);
    for (float& x : o.input) x = value(rng);
    const int sh = p.get<int>("stride_h", 1), sw = p.get<int>("stride_w", 1);
    o.output.resize(static_cast<std::size_t>(out_c) *
                    static_cast<std::size_t>(OutputSize(c).area()));
    const xnn_status created = xnn_create_convolution2d_nhwc_f32(
        p.get<int>("pad_t", 0), p.get<int>("pad_r", 0), p.get<int>("pad_b", 0),
        p.get<int>("pad_l", 0), kh, kw, sh, sw, p.get<int>("dilation_h", 1),
        p.get<int>("dilation_w", 1), groups, depthwise ? 1 : per_group,
        depthwise ? out_c / in_c : out_c, in_c, out_c, o.kernel.data(), o.bias.data(),
        p.get<float>("activation_min", -INFINITY), p.get<float>("activation_max", INFINITY),
        depthwise ? XNN_FLAG_DEPTHWISE_CONVOLUTION : 0, &o.op);
    if (created != xnn_status_success ||
        xnn_setup_convolution2d_nhwc_f32(o.op, 1, h, wd, o.input.data(), o.output.data(),
                                         nullptr) != xnn_status_success) {
      state.SkipWithError("an XNNPACK convolution could not be made for a layer");
      return;
    }
  }
  for (auto _ : state) {
    for (auto& o : ops) xnn_run_operator(o.op, nullptr);
    benchmark::ClobberMemory();
  }
  for (auto& o : ops) xnn_delete_operator(o.op);
}

void Register() {
  for (int model = 0; model < 3; ++model) {
    for (const bool depthwise : {true, false}) {
      auto layers =
          std::make_shared<std::vector<digitize::ConvolutionLayer>>(Layers(model, depthwise));
      double madds = 0;
      for (const auto& c : *layers) madds += MultiplyAdds(c);
      const std::string name =
          std::string(kModels[model]) + (depthwise ? "/depthwise" : "/other_convolutions");
      auto counters = [layers, madds](benchmark::State& state) {
        state.counters["layers"] = static_cast<double>(layers->size());
        state.counters["GMAC/s"] =
            benchmark::Counter(madds * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
      };
      benchmark::RegisterBenchmark(("BM_Divelab/" + name).c_str(), [layers, counters](
                                                                       benchmark::State& state) {
        BM_DivelabConvolutions(state, *layers);
        counters(state);
      })->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("BM_Xnnpack/" + name).c_str(), [layers, counters](
                                                                       benchmark::State& state) {
        BM_XnnpackConvolutions(state, *layers);
        counters(state);
      })->Unit(benchmark::kMillisecond);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Register();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
