// A TensorFlow Lite model run on OpenCV's DNN module.
//
// Debian 12 packages no TFLite runtime and OpenCV 4.6 cannot read .tflite, so
// the flatbuffer is read here (with the schema subset in
// digitize/tflite/tflite_subset.fbs and the flatbuffers verifier, because a
// model file is untrusted input) and each operator becomes an OpenCV DNN
// layer: OpenCV's graph, memory reuse and threading. Where OpenCV 4.6's own
// layer is slow for these models, divelab's is used (measured in
// bench/pose_bench): depthwise convolutions (depthwise_layer.h) and every
// other convolution as an OpenBLAS matrix product (pointwise_layer.h), which
// also adds a residual ADD that follows it; a PAD whose only reader is a
// VALID convolution becomes that convolution's padding.
//
// Supported operators: CONV_2D, DEPTHWISE_CONV_2D, ADD, PAD, RESIZE_BILINEAR,
// RESHAPE, MAX_POOL_2D, LOGISTIC, CONCATENATION, DEPTH_TO_SPACE, DEQUANTIZE
// and DENSIFY (of constants: sparse, fp16 or int8 weights become dense fp32
// at load time), with fused RELU / RELU6 / RELU_N1_TO_1 / TANH activations.
// Any other operator is an error naming it.
#pragma once

#include <opencv2/dnn.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace divelab::digitize {

/// A float tensor in TFLite's layout: row-major over `shape` (NHWC for images).
struct Tensor {
  std::vector<int> shape;
  std::vector<float> values;
};

/// Name and shape of a model input or output, as the model file gives them.
struct TensorInfo {
  std::string name;
  std::vector<int> shape;
};

/// What a loaded model is made of, for messages and tests.
struct ModelSummary {
  std::string description;
  int operator_count = 0;
  int layer_count = 0;       // OpenCV layers built (constants folded away)
  long parameter_count = 0;  // weights and biases
};

/// How the convolutions other than depthwise ones are computed: OpenCV's
/// convolution layer, or divelab's matrix-product layer by OpenBLAS (the
/// default) or by Eigen (for the benchmarks).
enum class PointwiseKernel { kOpenCv, kOpenBlas, kEigen };

struct TfliteLayer;  // one converted layer (internal)

/// One convolution of a converted network, for the benchmarks that compare
/// kernels on the model's own layers: its OpenCV layer type and parameters
/// (the weights' blobs shared with the model) and its input's NCHW shape.
struct ConvolutionLayer {
  std::string type;
  cv::dnn::LayerParams params;
  std::vector<int> input_nchw;
};

/// A TFLite model converted to an OpenCV DNN network (single input).
class TfliteModel {
 public:
  /// Reads and converts a .tflite file. Throws divelab::Error naming the file
  /// for a missing, truncated or corrupt file and for unsupported content.
  /// `outputs` picks model outputs by name (empty: all of them); operators
  /// that only feed other outputs are left out of the network.
  static TfliteModel Load(const std::filesystem::path& file,
                          const std::vector<std::string>& outputs = {},
                          PointwiseKernel pointwise = PointwiseKernel::kOpenBlas);
  /// The same from bytes in memory; `source` names them in errors.
  static TfliteModel FromBytes(const std::vector<std::uint8_t>& bytes, const std::string& source,
                               const std::vector<std::string>& outputs = {},
                               PointwiseKernel pointwise = PointwiseKernel::kOpenBlas);

  const TensorInfo& input() const { return input_; }
  /// The outputs kept, in the model's order.
  const std::vector<TensorInfo>& outputs() const { return outputs_; }
  const ModelSummary& summary() const { return summary_; }

  /// Runs the network on one input in TFLite layout (its shape must be the
  /// model's input shape); returns the outputs in the model's order and layout.
  std::vector<Tensor> Run(const Tensor& input);
  /// The same from an NCHW blob (as cv::dnn::blobFromImage makes), which saves
  /// a transposition for images.
  std::vector<Tensor> RunBlob(const cv::Mat& nchw_input);

  /// Another network with the same layers that shares this one's weights
  /// (not copied) and has buffers of its own, so that the two can run at
  /// once on two threads (two frames in flight read one copy of the
  /// weights from the caches, and the second costs no loading).
  TfliteModel Replica() const;

  /// Milliseconds the last run spent in each kind of OpenCV layer
  /// ("Convolution", "Padding", ...), for the benchmarks.
  std::map<std::string, double> LastRunMsByLayerType();
  /// The network's convolutions (divelab's depthwise and matrix-product
  /// layers and OpenCV's own), in network order.
  std::vector<ConvolutionLayer> Convolutions();

 private:
  TfliteModel() = default;
  void BuildNet();
  // The converted layers, from which the network (and a replica's) is built;
  // their parameters' blobs are headers of one copy of the weights.
  std::shared_ptr<const std::vector<TfliteLayer>> layers_;
  cv::dnn::Net net_;
  TensorInfo input_;
  std::vector<TensorInfo> outputs_;
  std::vector<std::string> output_layers_;
  ModelSummary summary_;
};

}  // namespace divelab::digitize
