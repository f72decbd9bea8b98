#include "digitize/tflite/tflite_model.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <optional>

#include "core/error.h"
#include "digitize/tflite/depthwise_layer.h"
#include "digitize/tflite/pointwise_layer.h"
#include "tflite_subset_generated.h"

namespace divelab::digitize {

// One layer of the converted network: what cv::dnn::Net::addLayer takes, and
// the layers whose first outputs are its inputs (ids in order of addition
// from 1; 0 is the network input).
struct TfliteLayer {
  std::string name, type;
  cv::dnn::LayerParams params;
  std::vector<int> inputs;
};

namespace {

namespace tfl = divelab::tflite;

constexpr const char* kModelHint =
    "run scripts/setup to fetch the BlazePose models again (it checks their SHA-256)";

// One TFLite tensor while the graph is converted: either a constant (folded
// into the layers that use it) or the output of an OpenCV layer.
struct Value {
  std::vector<int> shape;  // TFLite (NHWC) shape
  std::optional<std::vector<float>> constant;
  int layer = -1;  // producing OpenCV layer; 0 is the network input
  bool defined = false;
  // Zeros around the layer's output (top, bottom, left, right) that a PAD
  // left to its only consumer, a VALID convolution, to add (see Pad).
  std::array<int, 4> pending_pad{0, 0, 0, 0};
};

long ElementCount(const std::vector<int>& shape) {
  long n = 1;
  for (int d : shape) n *= d;
  return n;
}

std::vector<int> ToNchw(const std::vector<int>& nhwc) {
  if (nhwc.size() != 4) return nhwc;
  return {nhwc[0], nhwc[3], nhwc[1], nhwc[2]};
}

// Copies a tensor of TFLite shape `nhwc` between TFLite's NHWC order and
// OpenCV's NCHW order (either way); other ranks are the same in both.
void Relayout(const float* src, float* dst, const std::vector<int>& nhwc, bool to_nchw) {
  if (nhwc.size() != 4) {
    std::copy(src, src + ElementCount(nhwc), dst);
    return;
  }
  const int n = nhwc[0], h = nhwc[1], w = nhwc[2], c = nhwc[3];
  for (int i = 0; i < n; ++i)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int k = 0; k < c; ++k) {
          const long a = ((static_cast<long>(i) * h + y) * w + x) * c + k;  // NHWC
          const long b = ((static_cast<long>(i) * c + k) * h + y) * w + x;  // NCHW
          if (to_nchw)
            dst[b] = src[a];
          else
            dst[a] = src[b];
        }
}

std::string OperatorName(int code) {
  if (code >= static_cast<int>(tfl::BuiltinOperator::MIN) &&
      code <= static_cast<int>(tfl::BuiltinOperator::MAX)) {
    const char* name = tfl::EnumNameBuiltinOperator(static_cast<tfl::BuiltinOperator>(code));
    if (name != nullptr && name[0] != '\0') return name;
  }
  return fmt::format("builtin operator {}", code);
}

// TensorFlow's SAME padding: the output covers ceil(in / stride) positions and
// any odd padding goes after (bottom/right), unlike Caffe-style symmetric pads.
std::pair<int, int> SamePadding(int in, int kernel, int stride, int dilation) {
  const int out = (in + stride - 1) / stride;
  const int effective = (kernel - 1) * dilation + 1;
  const int total = std::max((out - 1) * stride + effective - in, 0);
  return {total / 2, total - total / 2};
}

// The clamp a fused activation applies, or nullopt where it is not a clamp.
std::optional<std::pair<float, float>> ActivationBounds(tfl::ActivationFunctionType activation) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  switch (activation) {
    case tfl::ActivationFunctionType::NONE:
      return std::pair{-inf, inf};
    case tfl::ActivationFunctionType::RELU:
      return std::pair{0.0f, inf};
    case tfl::ActivationFunctionType::RELU6:
      return std::pair{0.0f, 6.0f};
    case tfl::ActivationFunctionType::RELU_N1_TO_1:
      return std::pair{-1.0f, 1.0f};
    default:
      return std::nullopt;
  }
}

class Converter {
 public:
  Converter(const tfl::Model& model, std::string source, std::vector<TfliteLayer>& layers,
            PointwiseKernel pointwise)
      : model_(model), source_(std::move(source)), layers_(layers), pointwise_(pointwise) {}

  void Convert(const std::vector<std::string>& wanted, TensorInfo& input,
               std::vector<TensorInfo>& outputs, std::vector<std::string>& output_layers,
               ModelSummary& summary) {
    if (model_.subgraphs() == nullptr || model_.subgraphs()->size() == 0)
      Fail("it has no subgraph");
    graph_ = model_.subgraphs()->Get(0);
    if (graph_->tensors() == nullptr || graph_->operators() == nullptr ||
        graph_->inputs() == nullptr || graph_->outputs() == nullptr)
      Fail("its main subgraph lacks tensors, operators, inputs or outputs");
    values_.resize(graph_->tensors()->size());
    for (flatbuffers::uoffset_t i = 0; i < graph_->tensors()->size(); ++i)
      values_[i].shape = Shape(i);
    if (model_.description() != nullptr) summary.description = model_.description()->str();

    if (graph_->inputs()->size() != 1)
      Fail(fmt::format("it has {} inputs; only single-input models are supported",
                       graph_->inputs()->size()));
    const int in = CheckIndex(graph_->inputs()->Get(0), "subgraph input");
    if (TensorType(in) != tfl::TensorType::FLOAT32 || values_[in].shape.size() != 4)
      Fail("its input is not a 4-D float32 tensor");
    input = {TensorName(in), values_[in].shape};
    values_[in].layer = 0;
    values_[in].defined = true;

    std::vector<int> kept;
    for (flatbuffers::uoffset_t k = 0; k < graph_->outputs()->size(); ++k) {
      const int t = CheckIndex(graph_->outputs()->Get(k), "subgraph output");
      if (wanted.empty() || std::find(wanted.begin(), wanted.end(), TensorName(t)) != wanted.end())
        kept.push_back(t);
    }
    for (const std::string& name : wanted) {
      bool found = false;
      for (int t : kept) found = found || TensorName(t) == name;
      if (!found) Fail(fmt::format("it has no output named '{}'", name));
    }
    const std::vector<bool> needed = NeededOperators(kept);
    CountConsumers(needed, kept);
    for (flatbuffers::uoffset_t k = 0; k < graph_->operators()->size(); ++k) {
      op_index_ = static_cast<int>(k);
      if (needed[k]) ConvertOperator(*graph_->operators()->Get(k));
    }
    op_index_ = -1;
    summary.operator_count = static_cast<int>(graph_->operators()->size());

    for (int t : kept) {
      const Value& v = values_[t];
      if (!v.defined || v.constant || v.layer <= 0)
        Fail(fmt::format("output '{}' is not computed from the input", TensorName(t)));
      outputs.push_back({TensorName(t), v.shape});
      output_layers.push_back(layer_names_.at(v.layer));
    }
    summary.layer_count = static_cast<int>(layer_names_.size());
    summary.parameter_count = parameters_;
  }

 private:
  // The operators the kept outputs depend on (walking back from them).
  std::vector<bool> NeededOperators(const std::vector<int>& outputs) const {
    const auto& ops = *graph_->operators();
    std::vector<int> producer(values_.size(), -1);
    for (flatbuffers::uoffset_t k = 0; k < ops.size(); ++k)
      if (ops.Get(k)->outputs() != nullptr)
        for (int t : *ops.Get(k)->outputs())
          if (t >= 0 && t < static_cast<int>(values_.size())) producer[t] = static_cast<int>(k);
    std::vector<bool> needed(ops.size(), false);
    std::vector<int> stack;
    for (int t : outputs)
      if (producer[t] >= 0) stack.push_back(producer[t]);
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      if (needed[k]) continue;
      needed[k] = true;
      if (ops.Get(k)->inputs() != nullptr)
        for (int t : *ops.Get(k)->inputs())
          if (t >= 0 && t < static_cast<int>(values_.size()) && producer[t] >= 0)
            stack.push_back(producer[t]);
    }
    return needed;
  }

  // For each tensor, how many kept operators (and outputs) read it, and the
  // last one that does.
  void CountConsumers(const std::vector<bool>& needed, const std::vector<int>& outputs) {
    consumers_.assign(values_.size(), 0);
    consumer_.assign(values_.size(), -1);
    const auto& ops = *graph_->operators();
    for (flatbuffers::uoffset_t k = 0; k < ops.size(); ++k)
      if (needed[k] && ops.Get(k)->inputs() != nullptr)
        for (int t : *ops.Get(k)->inputs())
          if (t >= 0 && t < static_cast<int>(values_.size()))
            ++consumers_[t], consumer_[t] = static_cast<int>(k);
    for (int t : outputs) ++consumers_[t];
  }

  tfl::BuiltinOperator Builtin(const tfl::Operator& op) const {
    if (model_.operator_codes() == nullptr || op.opcode_index() >= model_.operator_codes()->size())
      Fail(fmt::format("operator code {} does not exist", op.opcode_index()));
    const tfl::OperatorCode& code = *model_.operator_codes()->Get(op.opcode_index());
    return static_cast<tfl::BuiltinOperator>(std::max(
        static_cast<int>(code.deprecated_builtin_code()), static_cast<int>(code.builtin_code())));
  }

  // Whether tensor t is read only by a convolution with VALID padding, as its
  // activation input: a PAD in front of it can then be the convolution's own
  // padding.
  bool OnlyFeedsValidConvolution(int t) const {
    if (consumers_[t] != 1 || consumer_[t] < 0) return false;
    const tfl::Operator& op = *graph_->operators()->Get(consumer_[t]);
    if (op.inputs() == nullptr || op.inputs()->size() < 1 || op.inputs()->Get(0) != t) return false;
    switch (Builtin(op)) {
      case tfl::BuiltinOperator::CONV_2D: {
        const auto* o = op.builtin_options_as_Conv2DOptions();
        return o != nullptr && o->padding() == tfl::Padding::VALID;
      }
      case tfl::BuiltinOperator::DEPTHWISE_CONV_2D: {
        const auto* o = op.builtin_options_as_DepthwiseConv2DOptions();
        return o != nullptr && o->padding() == tfl::Padding::VALID;
      }
      default:
        return false;
    }
  }

  // Where tensor t, the output of a convolution without activation, is read
  // only by an ADD of another activation of its shape already computed (a
  // residual connection): that ADD, and the other operand.
  struct ResidualAdd {
    int op = -1, other = -1;
    tfl::ActivationFunctionType activation = tfl::ActivationFunctionType::NONE;
  };
  std::optional<ResidualAdd> ResidualAddOf(int t) const {
    if (consumers_[t] != 1 || consumer_[t] < 0) return std::nullopt;
    const tfl::Operator& op = *graph_->operators()->Get(consumer_[t]);
    if (Builtin(op) != tfl::BuiltinOperator::ADD || op.inputs() == nullptr ||
        op.inputs()->size() != 2 || op.outputs() == nullptr || op.outputs()->size() != 1)
      return std::nullopt;
    const int a = op.inputs()->Get(0), b = op.inputs()->Get(1);
    const int other = a == t ? b : a;
    if ((a == t) == (b == t) || other < 0 || other >= static_cast<int>(values_.size()))
      return std::nullopt;
    const Value& v = values_[other];
    if (!v.defined || v.constant || v.layer < 0 || v.shape != values_[t].shape ||
        v.pending_pad != std::array<int, 4>{0, 0, 0, 0})
      return std::nullopt;
    const auto* o = op.builtin_options_as_AddOptions();
    const auto activation =
        o != nullptr ? o->fused_activation_function() : tfl::ActivationFunctionType::NONE;
    if (!ActivationBounds(activation)) return std::nullopt;
    return ResidualAdd{consumer_[t], other, activation};
  }

  [[noreturn]] void Fail(const std::string& what) const {
    std::string where = op_index_ >= 0 ? fmt::format(" (operator {})", op_index_) : "";
    throw ModelError(fmt::format("model {} cannot be used: {}{}", source_, what, where),
                     {.file = source_}, kModelHint);
  }

  int CheckIndex(int t, const char* role) const {
    if (t < 0 || t >= static_cast<int>(values_.size()))
      Fail(fmt::format("{} refers to tensor {}, which does not exist", role, t));
    return t;
  }

  const tfl::Tensor& TensorAt(int t) const {
    return *graph_->tensors()->Get(static_cast<flatbuffers::uoffset_t>(t));
  }
  tfl::TensorType TensorType(int t) const { return TensorAt(t).type(); }
  std::string TensorName(int t) const {
    return TensorAt(t).name() != nullptr ? TensorAt(t).name()->str() : fmt::format("tensor {}", t);
  }

  std::vector<int> Shape(flatbuffers::uoffset_t t) const {
    std::vector<int> shape;
    const auto* s = graph_->tensors()->Get(t)->shape();
    if (s != nullptr) shape.assign(s->begin(), s->end());
    long n = 1;
    for (int d : shape) {
      if (d <= 0 || d > (1 << 20)) Fail(fmt::format("tensor {} has dimension {}", t, d));
      n *= d;
      if (n > (1L << 31)) Fail(fmt::format("tensor {} is too large", t));
    }
    return shape;
  }

  // The bytes of a constant tensor, checked against its shape.
  const flatbuffers::Vector<std::uint8_t>* Data(int t, std::size_t element_size) const {
    const std::uint32_t b = TensorAt(t).buffer();
    if (model_.buffers() == nullptr || b >= model_.buffers()->size())
      Fail(fmt::format("tensor '{}' refers to buffer {}, which does not exist", TensorName(t), b));
    const tfl::Buffer* buffer = model_.buffers()->Get(b);
    if (buffer->offset() != 0 || buffer->size() != 0)
      Fail("it keeps weights outside the flatbuffer (models over 2 GB are not supported)");
    const auto* data = buffer->data();
    if (data == nullptr || data->size() == 0) return nullptr;
    const std::size_t expected =
        static_cast<std::size_t>(ElementCount(values_[t].shape)) * element_size;
    if (data->size() != expected)
      Fail(fmt::format("tensor '{}' holds {} bytes but its shape needs {}", TensorName(t),
                       data->size(), expected));
    return data;
  }

  static std::size_t ElementSize(tfl::TensorType type) {
    switch (type) {
      case tfl::TensorType::FLOAT32:
      case tfl::TensorType::INT32:
        return 4;
      case tfl::TensorType::FLOAT16:
        return 2;
      case tfl::TensorType::INT8:
      case tfl::TensorType::UINT8:
        return 1;
      default:
        return 0;
    }
  }

  // `n` stored values of `type` as floats (int8 / uint8 raw: DEQUANTIZE
  // applies their quantization).
  static std::vector<float> Floats(const std::uint8_t* p, long n, tfl::TensorType type) {
    std::vector<float> out(static_cast<std::size_t>(n));
    if (type == tfl::TensorType::FLOAT32) {
      std::memcpy(out.data(), p, out.size() * 4);
    } else if (type == tfl::TensorType::INT32) {
      for (long i = 0; i < n; ++i) {
        std::int32_t v;
        std::memcpy(&v, p + 4 * i, 4);
        out[i] = static_cast<float>(v);
      }
    } else if (type == tfl::TensorType::FLOAT16) {
      cv::Mat half(1, static_cast<int>(n), CV_16F);
      std::memcpy(half.data, p, out.size() * 2);
      cv::Mat full(1, static_cast<int>(n), CV_32F, out.data());
      half.convertTo(full, CV_32F);
    } else {
      for (long i = 0; i < n; ++i)
        out[i] = type == tfl::TensorType::INT8 ? static_cast<float>(static_cast<std::int8_t>(p[i]))
                                               : static_cast<float>(p[i]);
    }
    return out;
  }

  // A tensor stored in the file as float32 / float16 / int32 values, as floats.
  std::optional<std::vector<float>> StoredConstant(int t) const {
    const tfl::TensorType type = TensorType(t);
    const std::size_t size = ElementSize(type);
    if (size == 0 || TensorAt(t).sparsity() != nullptr) return std::nullopt;
    const auto* data = Data(t, size);
    if (data == nullptr) return std::nullopt;
    return Floats(data->data(), ElementCount(values_[t].shape), type);
  }

  // The positions a compressed level of a sparse tensor stores, whichever
  // integer width the file uses.
  std::vector<long> SparseIndices(tfl::SparseIndexVector type, const void* table,
                                  const char* what) const {
    std::vector<long> out;
    auto copy = [&](const auto* vector) {
      if (vector == nullptr || vector->values() == nullptr)
        Fail(fmt::format("a sparse tensor's {} are missing", what));
      out.assign(vector->values()->begin(), vector->values()->end());
    };
    switch (type) {
      case tfl::SparseIndexVector::Int32Vector:
        copy(static_cast<const tfl::Int32Vector*>(table));
        break;
      case tfl::SparseIndexVector::Uint16Vector:
        copy(static_cast<const tfl::Uint16Vector*>(table));
        break;
      case tfl::SparseIndexVector::Uint8Vector:
        copy(static_cast<const tfl::Uint8Vector*>(table));
        break;
      default:
        Fail(fmt::format("a sparse tensor's {} have an unknown type", what));
    }
    return out;
  }

  // A sparse constant made dense, following its sparsity parameters (see
  // SparsityParameters in the schema). Written here because no Debian
  // package reads TFLite's sparse format; every index is checked, since the
  // file is untrusted.
  std::vector<float> DenseFromSparse(int t) const {
    const tfl::SparsityParameters* sp = TensorAt(t).sparsity();
    if (sp == nullptr || sp->traversal_order() == nullptr || sp->dim_metadata() == nullptr)
      Fail(fmt::format("DENSIFY of tensor '{}', which has no sparsity parameters", TensorName(t)));
    const std::vector<int>& shape = values_[t].shape;
    const int rank = static_cast<int>(shape.size());
    const std::vector<int> order(sp->traversal_order()->begin(), sp->traversal_order()->end());
    std::vector<int> block_map;
    if (sp->block_map() != nullptr)
      block_map.assign(sp->block_map()->begin(), sp->block_map()->end());
    const int levels = static_cast<int>(order.size());
    if (levels != rank + static_cast<int>(block_map.size()) || levels > 8 ||
        static_cast<int>(sp->dim_metadata()->size()) != levels)
      Fail(fmt::format("tensor '{}' has sparsity parameters that do not fit its shape",
                       TensorName(t)));
    std::vector<int> seen(static_cast<std::size_t>(levels), 0);
    for (int d : order) {
      if (d < 0 || d >= levels || seen[static_cast<std::size_t>(d)]++ != 0)
        Fail(fmt::format("tensor '{}' has a traversal order that is not a permutation",
                         TensorName(t)));
    }
    // Each traversed dimension's extent: a blocked dimension counts blocks,
    // a block dimension its block size (dense, by the format's rules).
    std::vector<int> extent(static_cast<std::size_t>(levels));
    for (int d = 0; d < rank; ++d)
      extent[static_cast<std::size_t>(d)] = shape[static_cast<std::size_t>(d)];
    std::vector<int> block_size(block_map.size());
    for (int level = 0; level < levels; ++level) {
      const int d = order[static_cast<std::size_t>(level)];
      if (d < rank) continue;
      const auto* md = sp->dim_metadata()->Get(static_cast<flatbuffers::uoffset_t>(level));
      const int j = d - rank;
      const int dim = block_map[static_cast<std::size_t>(j)];
      if (md->format() != tfl::DimensionType::DENSE || dim < 0 || dim >= rank ||
          md->dense_size() < 1 || shape[static_cast<std::size_t>(dim)] % md->dense_size() != 0)
        Fail(fmt::format("tensor '{}' has a block dimension that does not fit", TensorName(t)));
      block_size[static_cast<std::size_t>(j)] = md->dense_size();
      extent[static_cast<std::size_t>(d)] = md->dense_size();
      extent[static_cast<std::size_t>(dim)] =
          shape[static_cast<std::size_t>(dim)] / md->dense_size();
    }
    const tfl::TensorType type = TensorType(t);
    const std::size_t size = ElementSize(type);
    const std::uint32_t b = TensorAt(t).buffer();
    const auto* data = model_.buffers() != nullptr && b < model_.buffers()->size()
                           ? model_.buffers()->Get(b)->data()
                           : nullptr;
    if (size == 0 || data == nullptr || data->size() % size != 0)
      Fail(fmt::format("sparse tensor '{}' has no values of a supported type", TensorName(t)));
    const std::vector<float> stored =
        Floats(data->data(), static_cast<long>(data->size() / size), type);

    std::vector<float> dense(static_cast<std::size_t>(ElementCount(shape)), 0.0f);
    std::vector<long> coords(static_cast<std::size_t>(levels), 0);
    std::vector<std::vector<long>> segments(static_cast<std::size_t>(levels)),
        indices(static_cast<std::size_t>(levels));
    for (int level = 0; level < levels; ++level) {
      const auto* md = sp->dim_metadata()->Get(static_cast<flatbuffers::uoffset_t>(level));
      if (md->format() == tfl::DimensionType::SPARSE_CSR) {
        segments[static_cast<std::size_t>(level)] =
            SparseIndices(md->array_segments_type(), md->array_segments(), "segments");
        indices[static_cast<std::size_t>(level)] =
            SparseIndices(md->array_indices_type(), md->array_indices(), "indices");
      } else if (md->dense_size() !=
                 extent[static_cast<std::size_t>(order[static_cast<std::size_t>(level)])]) {
        Fail(fmt::format("tensor '{}' has a dense level of the wrong size", TensorName(t)));
      }
    }
    long used = 0;
    // Depth-first over the levels; `position` is the parent's position in
    // its level, and at the leaves the position of the value.
    auto visit = [&](auto& self, int level, long position) -> void {
      if (level == levels) {
        if (position < 0 || position >= static_cast<long>(stored.size()))
          Fail(fmt::format("sparse tensor '{}' has fewer values than its indices", TensorName(t)));
        long linear = 0;
        for (int d = 0; d < rank; ++d) {
          long c = coords[static_cast<std::size_t>(d)];
          for (std::size_t j = 0; j < block_map.size(); ++j)
            if (block_map[j] == d)
              c = c * block_size[j] + coords[static_cast<std::size_t>(rank) + j];
          linear = linear * shape[static_cast<std::size_t>(d)] + c;
        }
        dense[static_cast<std::size_t>(linear)] = stored[static_cast<std::size_t>(position)];
        ++used;
        return;
      }
      const std::size_t l = static_cast<std::size_t>(level);
      const int d = order[l];
      const long n = extent[static_cast<std::size_t>(d)];
      if (segments[l].empty() && indices[l].empty()) {
        for (long i = 0; i < n; ++i) {
          coords[static_cast<std::size_t>(d)] = i;
          self(self, level + 1, position * n + i);
        }
        return;
      }
      if (position < 0 || position + 1 >= static_cast<long>(segments[l].size()))
        Fail(fmt::format("sparse tensor '{}' has too few segments", TensorName(t)));
      const long from = segments[l][static_cast<std::size_t>(position)],
                 to = segments[l][static_cast<std::size_t>(position) + 1];
      if (from < 0 || to < from || to > static_cast<long>(indices[l].size()))
        Fail(fmt::format("sparse tensor '{}' has segments outside its indices", TensorName(t)));
      for (long p = from; p < to; ++p) {
        const long i = indices[l][static_cast<std::size_t>(p)];
        if (i < 0 || i >= n)
          Fail(fmt::format("sparse tensor '{}' has an index outside its shape", TensorName(t)));
        coords[static_cast<std::size_t>(d)] = i;
        self(self, level + 1, p);
      }
    };
    visit(visit, 0, 0);
    if (used != static_cast<long>(stored.size()))
      Fail(fmt::format("sparse tensor '{}' holds {} values but its indices use {}", TensorName(t),
                       stored.size(), used));
    return dense;
  }

  // An operator's input: a constant (read on first use) or a layer output.
  Value& Input(const tfl::Operator& op, int i, bool optional = false) {
    if (op.inputs() == nullptr || static_cast<int>(op.inputs()->size()) <= i ||
        op.inputs()->Get(i) < 0) {
      if (optional) return empty_;
      Fail(fmt::format("input {} is missing", i));
    }
    const int t = CheckIndex(op.inputs()->Get(i), "an operator input");
    Value& v = values_[t];
    if (!v.defined) {
      v.constant = StoredConstant(t);
      if (!v.constant)
        Fail(fmt::format("tensor '{}' is used before it is computed", TensorName(t)));
      v.defined = true;
    }
    return v;
  }

  const std::vector<float>& ConstantInput(const tfl::Operator& op, int i, const char* what) {
    Value& v = Input(op, i);
    if (!v.constant) Fail(fmt::format("its {} is not a constant", what));
    return *v.constant;
  }

  // Sizes and amounts stored as numbers: whole and of sane size, checked
  // before conversion (a float beyond int's range would not convert).
  std::vector<int> ConstantInts(const tfl::Operator& op, int i, const char* what) {
    std::vector<int> out;
    for (float v : ConstantInput(op, i, what)) {
      if (!(std::abs(v) <= (1 << 20)) || v != std::floor(v))
        Fail(fmt::format("its {} hold {}", what, v));
      out.push_back(static_cast<int>(v));
    }
    return out;
  }

  // An operator's output; `constant`: folded at load time, so any element
  // type the loader reads (DENSIFY's output keeps its input's fp16 type).
  Value& Output(const tfl::Operator& op, int i = 0, bool constant = false) {
    if (op.outputs() == nullptr || static_cast<int>(op.outputs()->size()) <= i)
      Fail("an output is missing");
    const int t = CheckIndex(op.outputs()->Get(i), "an operator output");
    Value& v = values_[t];
    if (v.defined) Fail(fmt::format("tensor '{}' is written twice", TensorName(t)));
    if (!constant && TensorType(t) != tfl::TensorType::FLOAT32)
      Fail(fmt::format("tensor '{}' is {}: only float models are supported (not quantized ones)",
                       TensorName(t), tfl::EnumNameTensorType(TensorType(t))));
    v.defined = true;
    return v;
  }

  int AddLayer(const std::string& type, cv::dnn::LayerParams& params,
               const std::vector<const Value*>& inputs) {
    const std::string name = fmt::format("op{}_{}_{}", op_index_, type, layer_names_.size());
    params.name = name;
    params.type = type;
    TfliteLayer layer{name, type, params, {}};
    for (const Value* v : inputs) layer.inputs.push_back(v->layer);
    layers_.push_back(std::move(layer));
    const int id = static_cast<int>(layers_.size());
    layer_names_[id] = name;
    for (const auto& blob : params.blobs) parameters_ += static_cast<long>(blob.total());
    return id;
  }

  // Appends the fused activation to a layer and records the output.
  void Finish(Value& out, int layer, tfl::ActivationFunctionType activation) {
    Value produced;
    produced.layer = layer;
    cv::dnn::LayerParams p;
    switch (activation) {
      case tfl::ActivationFunctionType::NONE:
        break;
      case tfl::ActivationFunctionType::RELU:
        layer = AddLayer("ReLU", p, {&produced});
        break;
      case tfl::ActivationFunctionType::RELU6:
      case tfl::ActivationFunctionType::RELU_N1_TO_1: {
        const bool six = activation == tfl::ActivationFunctionType::RELU6;
        p.set("min_value", six ? 0.0f : -1.0f);
        p.set("max_value", six ? 6.0f : 1.0f);
        layer = AddLayer("ReLU6", p, {&produced});
        break;
      }
      case tfl::ActivationFunctionType::TANH:
        layer = AddLayer("TanH", p, {&produced});
        break;
      default:
        Fail(fmt::format("fused activation {} is not supported", static_cast<int>(activation)));
    }
    out.layer = layer;
  }

  void CheckShape(const Value& out, const std::vector<int>& computed, const char* op) const {
    if (out.shape != computed)
      Fail(fmt::format("{} gives shape [{}] but the model says [{}]", op, fmt::join(computed, ","),
                       fmt::join(out.shape, ",")));
  }

  void Convolution(const tfl::Operator& op, bool depthwise) {
    int stride_w = 1, stride_h = 1, dilation_w = 1, dilation_h = 1, multiplier = 1;
    tfl::Padding padding;
    tfl::ActivationFunctionType activation;
    if (depthwise) {
      const auto* o = op.builtin_options_as_DepthwiseConv2DOptions();
      if (o == nullptr) Fail("DEPTHWISE_CONV_2D has no options");
      padding = o->padding();
      stride_w = o->stride_w(), stride_h = o->stride_h();
      dilation_w = o->dilation_w_factor(), dilation_h = o->dilation_h_factor();
      multiplier = o->depth_multiplier();
      activation = o->fused_activation_function();
    } else {
      const auto* o = op.builtin_options_as_Conv2DOptions();
      if (o == nullptr) Fail("CONV_2D has no options");
      padding = o->padding();
      stride_w = o->stride_w(), stride_h = o->stride_h();
      dilation_w = o->dilation_w_factor(), dilation_h = o->dilation_h_factor();
      activation = o->fused_activation_function();
    }
    if (stride_w < 1 || stride_h < 1 || dilation_w < 1 || dilation_h < 1)
      Fail("a convolution has a stride or dilation below 1");
    Value x = Input(op, 0);  // a copy: padding may put a layer in front
    if (x.constant || x.shape.size() != 4) Fail("a convolution's input is not a 4-D activation");
    const Value& wv = Input(op, 1);
    if (!wv.constant || wv.shape.size() != 4) Fail("a convolution's filter is not a 4-D constant");
    const std::vector<float>& w = *wv.constant;
    const int in_c = x.shape[3];
    const int kh = wv.shape[1], kw = wv.shape[2];
    const int out_c = depthwise ? wv.shape[3] : wv.shape[0];
    if (depthwise ? (wv.shape[0] != 1 || out_c != in_c * std::max(multiplier, 1))
                  : wv.shape[3] != in_c)
      Fail(fmt::format("filter shape [{}] does not fit input [{}]", fmt::join(wv.shape, ","),
                       fmt::join(x.shape, ",")));

    // TFLite filters are [O, KH, KW, I] (depthwise: [1, KH, KW, C*M]); OpenCV
    // wants [O, I / group, KH, KW]. Depthwise output channel c*M + m reads
    // input channel c, which is OpenCV's grouping with group = C.
    const int per_group = depthwise ? 1 : in_c;
    cv::Mat weights(std::vector<int>{out_c, per_group, kh, kw}, CV_32F);
    float* dst = weights.ptr<float>();
    for (int o = 0; o < out_c; ++o)
      for (int i = 0; i < per_group; ++i)
        for (int r = 0; r < kh; ++r)
          for (int c = 0; c < kw; ++c)
            dst[((o * per_group + i) * kh + r) * kw + c] =
                depthwise ? w[(r * kw + c) * out_c + o] : w[((o * kh + r) * kw + c) * in_c + i];

    cv::dnn::LayerParams p;
    p.set("kernel_h", kh), p.set("kernel_w", kw);
    p.set("stride_h", stride_h), p.set("stride_w", stride_w);
    p.set("dilation_h", dilation_h), p.set("dilation_w", dilation_w);
    const auto bounds = ActivationBounds(activation);
    const bool own_kernel = depthwise && bounds.has_value();
    // Every other convolution is a matrix product (a 1x1 with stride 1
    // directly, the rest on the input's patches): PointwiseKernel::kOpenCv
    // keeps OpenCV's convolution, for comparison.
    const bool pointwise =
        !depthwise && bounds.has_value() && pointwise_ != PointwiseKernel::kOpenCv;
    if (own_kernel || pointwise) {  // pads of any symmetry, and the clamp, inside the layer
      const auto [ph, pw] =
          PadAmounts(padding, x, kh, kw, stride_h, stride_w, dilation_h, dilation_w);
      p.set("pad_t", ph.first), p.set("pad_b", ph.second);
      p.set("pad_l", pw.first), p.set("pad_r", pw.second);
      p.set("activation_min", bounds->first);
      p.set("activation_max", bounds->second);
      if (own_kernel)
        p.set("multiplier", out_c / in_c);
      else
        p.set("kernel", pointwise_ == PointwiseKernel::kEigen ? "eigen" : "openblas");
    } else {
      SetPads(p, padding, x, kh, kw, stride_h, stride_w, dilation_h, dilation_w, 0.0f);
    }
    p.set("num_output", out_c);
    p.set("group", depthwise ? in_c : 1);
    p.blobs.push_back(weights);
    const Value& b = Input(op, 2, /*optional=*/true);
    p.set("bias_term", b.defined);
    if (b.defined) {
      if (!b.constant || static_cast<int>(b.constant->size()) != out_c)
        Fail("a convolution's bias does not fit");
      p.blobs.push_back(cv::Mat(1, out_c, CV_32F, const_cast<float*>(b.constant->data())).clone());
    }
    Value& out = Output(op);
    CheckShape(out,
               {x.shape[0], OutSize(padding, x.shape[1], kh, stride_h, dilation_h),
                OutSize(padding, x.shape[2], kw, stride_w, dilation_w), out_c},
               depthwise ? "DEPTHWISE_CONV_2D" : "CONV_2D");
    if (own_kernel) {
      out.layer = AddLayer(kDepthwiseLayer, p, {&x});
    } else if (pointwise) {
      // A residual ADD after the product is added in the product's last
      // pass over its output, while that is in cache, instead of in a layer
      // of its own: the ADD's activation is then the clamp.
      const int t = op.outputs()->Get(0);
      const auto residual = activation == tfl::ActivationFunctionType::NONE
                                ? ResidualAddOf(t)
                                : std::optional<ResidualAdd>();
      if (residual) {
        const auto add_bounds = ActivationBounds(residual->activation);
        p.set("activation_min", add_bounds->first);
        p.set("activation_max", add_bounds->second);
        out.layer = AddLayer(kPointwiseLayer, p, {&x, &values_[residual->other]});
        fused_adds_[residual->op] = t;
      } else {
        out.layer = AddLayer(kPointwiseLayer, p, {&x});
      }
    } else {
      Finish(out, AddLayer("Convolution", p, {&x}), activation);
    }
  }

  static int OutSize(tfl::Padding padding, int in, int kernel, int stride, int dilation) {
    if (padding == tfl::Padding::SAME) return (in + stride - 1) / stride;
    return (in - ((kernel - 1) * dilation + 1)) / stride + 1;
  }

  // The (before, after) pads of rows and columns: SAME's, or for VALID those
  // of a PAD left to this layer (zero without one).
  std::pair<std::pair<int, int>, std::pair<int, int>> PadAmounts(tfl::Padding padding,
                                                                 const Value& x, int kh, int kw,
                                                                 int sh, int sw, int dh,
                                                                 int dw) const {
    if (padding == tfl::Padding::SAME)
      return {SamePadding(x.shape[1], kh, sh, dh), SamePadding(x.shape[2], kw, sw, dw)};
    if (padding != tfl::Padding::VALID) Fail("unknown padding type");
    return {{x.pending_pad[0], x.pending_pad[1]}, {x.pending_pad[2], x.pending_pad[3]}};
  }

  // Sets the layer's padding. OpenCV's convolution takes only symmetric pads,
  // so an asymmetric SAME padding (even input, stride 2) becomes a Padding
  // layer in front; `x` is then replaced by that layer's output. `fill` is
  // what the padded border holds (0, or the lowest float for max pooling).
  void SetPads(cv::dnn::LayerParams& p, tfl::Padding padding, Value& x, int kh, int kw, int sh,
               int sw, int dh, int dw, float fill) {
    auto [ph, pw] = PadAmounts(padding, x, kh, kw, sh, sw, dh, dw);
    x.pending_pad = {0, 0, 0, 0};
    if (ph.first != ph.second || pw.first != pw.second) {
      const int amounts[] = {0, 0, 0, 0, ph.first, ph.second, pw.first, pw.second};
      cv::dnn::LayerParams pad;
      pad.set("paddings", cv::dnn::DictValue::arrayInt(amounts, 8));
      pad.set("value", fill);
      const Value input = x;
      x.layer = AddLayer("Padding", pad, {&input});
      ph = pw = {0, 0};
    }
    p.set("pad_t", ph.first), p.set("pad_b", ph.second);
    p.set("pad_l", pw.first), p.set("pad_r", pw.second);
  }

  void Add(const tfl::Operator& op) {
    if (const auto fused = fused_adds_.find(op_index_); fused != fused_adds_.end()) {
      Value& out = Output(op);  // the product's layer already gives the sum
      CheckShape(out, values_[fused->second].shape, "ADD");
      out.layer = values_[fused->second].layer;
      return;
    }
    const auto* o = op.builtin_options_as_AddOptions();
    const Value& a = Input(op, 0);
    const Value& b = Input(op, 1);
    Value& out = Output(op);
    if (a.shape != b.shape)
      Fail(fmt::format("ADD of shapes [{}] and [{}] (broadcasting is not supported)",
                       fmt::join(a.shape, ","), fmt::join(b.shape, ",")));
    std::vector<const Value*> inputs;
    Value constant_layer;
    for (const Value* v : {&a, &b}) {
      if (!v->constant) {
        inputs.push_back(v);
        continue;
      }
      // A constant operand becomes a Const layer holding it in NCHW.
      cv::dnn::LayerParams cp;
      cp.blobs.push_back(NchwBlob(*v->constant, v->shape));
      constant_layer.layer = AddLayer("Const", cp, {});
      inputs.push_back(&constant_layer);
      if (a.constant && b.constant) Fail("ADD of two constants");
    }
    cv::dnn::LayerParams p;
    p.set("operation", "sum");
    Finish(out, AddLayer("Eltwise", p, inputs),
           o != nullptr ? o->fused_activation_function() : tfl::ActivationFunctionType::NONE);
  }

  static cv::Mat NchwBlob(const std::vector<float>& nhwc, const std::vector<int>& shape) {
    cv::Mat blob(ToNchw(shape), CV_32F);
    Relayout(nhwc.data(), blob.ptr<float>(), shape, /*to_nchw=*/true);
    return blob;
  }

  void Pad(const tfl::Operator& op) {
    const Value& x = Input(op, 0);
    if (x.constant) Fail("PAD of a constant");
    std::vector<int> amounts = ConstantInts(op, 1, "padding amounts");
    const std::size_t rank = x.shape.size();
    if (amounts.size() != 2 * rank) Fail("PAD's amounts do not fit its input");
    if (std::any_of(amounts.begin(), amounts.end(), [](int a) { return a < 0; }))
      Fail("negative padding");
    std::vector<int> shape = x.shape;
    for (std::size_t d = 0; d < rank; ++d) shape[d] += amounts[2 * d] + amounts[2 * d + 1];
    if (rank == 4) {  // NHWC pairs -> NCHW pairs
      amounts = {amounts[0], amounts[1], amounts[6], amounts[7],
                 amounts[2], amounts[3], amounts[4], amounts[5]};
    }
    Value& out = Output(op);
    CheckShape(out, shape, "PAD");
    // The models pad in front of their VALID stride-2 convolutions: a copy of
    // the whole map (a tenth of the full model's time) that the convolution
    // can do without, reading zeros for the border itself.
    if (rank == 4 && amounts[0] == 0 && amounts[1] == 0 && amounts[2] == 0 && amounts[3] == 0 &&
        x.pending_pad == std::array<int, 4>{0, 0, 0, 0} &&
        OnlyFeedsValidConvolution(op.outputs()->Get(0))) {
      out.layer = x.layer;
      out.pending_pad = {amounts[4], amounts[5], amounts[6], amounts[7]};
      return;
    }
    cv::dnn::LayerParams p;
    p.set("paddings",
          cv::dnn::DictValue::arrayInt(amounts.data(), static_cast<int>(amounts.size())));
    p.set("value", 0.0f);
    Finish(out, AddLayer("Padding", p, {&x}), tfl::ActivationFunctionType::NONE);
  }

  void ResizeBilinear(const tfl::Operator& op) {
    const auto* o = op.builtin_options_as_ResizeBilinearOptions();
    const Value& x = Input(op, 0);
    if (x.constant || x.shape.size() != 4) Fail("RESIZE_BILINEAR's input is not a 4-D activation");
    const std::vector<int> size = ConstantInts(op, 1, "output size");
    if (size.size() != 2 || size[0] < 1 || size[1] < 1)
      Fail("RESIZE_BILINEAR's size is not two positive numbers");
    const bool align_corners = o != nullptr && o->align_corners();
    const bool half_pixel = o != nullptr && o->half_pixel_centers();
    if (align_corners && half_pixel)
      Fail("RESIZE_BILINEAR with both align_corners and half_pixel_centers");
    Value& out = Output(op);
    CheckShape(out, {x.shape[0], size[0], size[1], x.shape[3]}, "RESIZE_BILINEAR");
    cv::dnn::LayerParams p;
    p.set("interpolation", "bilinear");
    p.set("height", size[0]);
    p.set("width", size[1]);
    p.set("align_corners", align_corners);
    p.set("half_pixel_centers", half_pixel);
    Finish(out, AddLayer("Resize", p, {&x}), tfl::ActivationFunctionType::NONE);
  }

  void MaxPool(const tfl::Operator& op) {
    const auto* o = op.builtin_options_as_Pool2DOptions();
    if (o == nullptr) Fail("MAX_POOL_2D has no options");
    Value x = Input(op, 0);
    if (x.constant || x.shape.size() != 4) Fail("MAX_POOL_2D's input is not a 4-D activation");
    const int kh = o->filter_height(), kw = o->filter_width(), sh = o->stride_h(),
              sw = o->stride_w();
    if (kh < 1 || kw < 1 || sh < 1 || sw < 1) Fail("MAX_POOL_2D has a filter or stride below 1");
    Value& out = Output(op);
    CheckShape(out,
               {x.shape[0], OutSize(o->padding(), x.shape[1], kh, sh, 1),
                OutSize(o->padding(), x.shape[2], kw, sw, 1), x.shape[3]},
               "MAX_POOL_2D");
    cv::dnn::LayerParams p;
    p.set("pool", "max");
    p.set("kernel_h", kh), p.set("kernel_w", kw);
    p.set("stride_h", sh), p.set("stride_w", sw);
    SetPads(p, o->padding(), x, kh, kw, sh, sw, 1, 1, std::numeric_limits<float>::lowest());
    p.set("ceil_mode", false);  // TensorFlow rounds the output size down
    Finish(out, AddLayer("Pooling", p, {&x}), o->fused_activation_function());
  }

  void Logistic(const tfl::Operator& op) {
    const Value& x = Input(op, 0);
    if (x.constant) Fail("LOGISTIC of a constant");
    Value& out = Output(op);
    CheckShape(out, x.shape, "LOGISTIC");
    cv::dnn::LayerParams p;
    Finish(out, AddLayer("Sigmoid", p, {&x}), tfl::ActivationFunctionType::NONE);
  }

  void Reshape(const tfl::Operator& op) {
    const Value& x = Input(op, 0);
    if (x.constant) Fail("RESHAPE of a constant");
    Value& out = Output(op);  // the model states the target shape
    if (ElementCount(out.shape) != ElementCount(x.shape))
      Fail("RESHAPE changes the number of elements");
    // The network holds 4-D tensors as NCHW. Where channels and positions
    // both vary, TFLite's row-major NHWC order differs from OpenCV's, so go
    // through NHWC with a permutation on either side.
    auto mixes = [](const std::vector<int>& s) {
      return s.size() == 4 && s[1] * s[2] > 1 && s[3] > 1;
    };
    Value current = x;
    cv::dnn::LayerParams p;
    if (mixes(x.shape)) {
      const int order[] = {0, 2, 3, 1};
      p.set("order", cv::dnn::DictValue::arrayInt(order, 4));
      current.layer = AddLayer("Permute", p, {&x});
    }
    const bool back = mixes(out.shape);
    std::vector<int> dims = back ? out.shape : ToNchw(out.shape);
    cv::dnn::LayerParams r;
    r.set("dim", cv::dnn::DictValue::arrayInt(dims.data(), static_cast<int>(dims.size())));
    int layer = AddLayer("Reshape", r, {&current});
    if (back) {
      Value reshaped;
      reshaped.layer = layer;
      const int order[] = {0, 3, 1, 2};
      cv::dnn::LayerParams q;
      q.set("order", cv::dnn::DictValue::arrayInt(order, 4));
      layer = AddLayer("Permute", q, {&reshaped});
    }
    Finish(out, layer, tfl::ActivationFunctionType::NONE);
  }

  void Dequantize(const tfl::Operator& op) {
    const int t =
        CheckIndex(op.inputs() != nullptr && op.inputs()->size() > 0 ? op.inputs()->Get(0) : -1,
                   "DEQUANTIZE's input");
    Value& x = Input(op, 0);
    if (!x.constant) Fail("DEQUANTIZE of a computed tensor (only constant weights are supported)");
    std::vector<float> values = *x.constant;
    const tfl::TensorType type = TensorType(t);
    if (type == tfl::TensorType::INT8 || type == tfl::TensorType::UINT8) {
      const auto* q = TensorAt(t).quantization();
      if (q == nullptr || q->scale() == nullptr || q->scale()->size() != 1)
        Fail(
            "DEQUANTIZE of an int8 tensor without a single scale (per-channel scales are not "
            "supported)");
      const float scale = q->scale()->Get(0);
      const float zero = q->zero_point() != nullptr && q->zero_point()->size() == 1
                             ? static_cast<float>(q->zero_point()->Get(0))
                             : 0.0f;
      for (float& v : values) v = scale * (v - zero);
    } else if (type != tfl::TensorType::FLOAT16 && type != tfl::TensorType::FLOAT32) {
      Fail(fmt::format("DEQUANTIZE of a {} tensor", tfl::EnumNameTensorType(type)));
    }
    Value& out = Output(op);
    CheckShape(out, x.shape, "DEQUANTIZE");
    out.constant = std::move(values);
  }

  void Densify(const tfl::Operator& op) {
    const int t =
        CheckIndex(op.inputs() != nullptr && op.inputs()->size() > 0 ? op.inputs()->Get(0) : -1,
                   "DENSIFY's input");
    if (values_[t].defined)
      Fail("DENSIFY of a computed tensor (only constant weights are supported)");
    std::vector<float> dense = DenseFromSparse(t);
    values_[t].defined = true;
    Value& out = Output(op, 0, /*constant=*/true);
    CheckShape(out, values_[t].shape, "DENSIFY");
    if (TensorType(CheckIndex(op.outputs()->Get(0), "DENSIFY's output")) != TensorType(t))
      Fail("DENSIFY changes the element type");
    out.constant = std::move(dense);
  }

  void Concatenation(const tfl::Operator& op) {
    const auto* o = op.builtin_options_as_ConcatenationOptions();
    if (o == nullptr) Fail("CONCATENATION has no options");
    if (op.inputs() == nullptr || op.inputs()->size() < 1) Fail("CONCATENATION has no inputs");
    std::vector<const Value*> inputs;
    for (flatbuffers::uoffset_t i = 0; i < op.inputs()->size(); ++i) {
      const Value& v = Input(op, static_cast<int>(i));
      if (v.constant) Fail("CONCATENATION of a constant");
      inputs.push_back(&v);
    }
    const std::vector<int>& first = inputs[0]->shape;
    const int rank = static_cast<int>(first.size());
    int axis = o->axis();
    if (axis < 0) axis += rank;
    if (axis < 0 || axis >= rank) Fail(fmt::format("CONCATENATION along axis {}", o->axis()));
    std::vector<int> shape = first;
    shape[static_cast<std::size_t>(axis)] = 0;
    for (const Value* v : inputs) {
      for (int d = 0; d < rank; ++d)
        if (static_cast<int>(v->shape.size()) != rank ||
            (d != axis &&
             v->shape[static_cast<std::size_t>(d)] != first[static_cast<std::size_t>(d)]))
          Fail(fmt::format("CONCATENATION of shapes [{}] and [{}]", fmt::join(first, ","),
                           fmt::join(v->shape, ",")));
      shape[static_cast<std::size_t>(axis)] += v->shape[static_cast<std::size_t>(axis)];
    }
    Value& out = Output(op);
    CheckShape(out, shape, "CONCATENATION");
    // The network holds 4-D tensors as NCHW: NHWC axis 1, 2, 3 is NCHW 2, 3, 1.
    static constexpr int kNchwAxis[] = {0, 2, 3, 1};
    cv::dnn::LayerParams p;
    p.set("axis", rank == 4 ? kNchwAxis[axis] : axis);
    Finish(out, AddLayer("Concat", p, inputs), o->fused_activation_function());
  }

  // TensorFlow's depth_to_space (NHWC, depth-column-row order): output
  // (y * b + i, x * b + j, c) is input (y, x, (i * b + j) * C + c). In NCHW
  // that is a reshape to [N, b, b, C, H, W], a permutation to
  // [N, C, H, b, W, b] and a reshape to [N, C, H * b, W * b].
  void DepthToSpace(const tfl::Operator& op) {
    const auto* o = op.builtin_options_as_DepthToSpaceOptions();
    if (o == nullptr) Fail("DEPTH_TO_SPACE has no options");
    const Value& x = Input(op, 0);
    if (x.constant || x.shape.size() != 4) Fail("DEPTH_TO_SPACE's input is not a 4-D activation");
    const int b = o->block_size();
    const int n = x.shape[0], h = x.shape[1], w = x.shape[2], depth = x.shape[3];
    if (b < 1 || depth % (b * b) != 0)
      Fail(fmt::format("DEPTH_TO_SPACE with block size {} of depth {}", b, depth));
    const int c = depth / (b * b);
    Value& out = Output(op);
    CheckShape(out, {n, h * b, w * b, c}, "DEPTH_TO_SPACE");
    const int split[] = {n, b, b, c, h, w};
    cv::dnn::LayerParams r1;
    r1.set("dim", cv::dnn::DictValue::arrayInt(split, 6));
    Value split_up, permuted;
    split_up.layer = AddLayer("Reshape", r1, {&x});
    const int order[] = {0, 3, 4, 1, 5, 2};
    cv::dnn::LayerParams perm;
    perm.set("order", cv::dnn::DictValue::arrayInt(order, 6));
    permuted.layer = AddLayer("Permute", perm, {&split_up});
    const int joined[] = {n, c, h * b, w * b};
    cv::dnn::LayerParams r2;
    r2.set("dim", cv::dnn::DictValue::arrayInt(joined, 4));
    Finish(out, AddLayer("Reshape", r2, {&permuted}), tfl::ActivationFunctionType::NONE);
  }

  void ConvertOperator(const tfl::Operator& op) {
    const tfl::BuiltinOperator builtin = Builtin(op);
    switch (builtin) {
      case tfl::BuiltinOperator::CONV_2D:
        return Convolution(op, false);
      case tfl::BuiltinOperator::DEPTHWISE_CONV_2D:
        return Convolution(op, true);
      case tfl::BuiltinOperator::ADD:
        return Add(op);
      case tfl::BuiltinOperator::PAD:
        return Pad(op);
      case tfl::BuiltinOperator::RESIZE_BILINEAR:
        return ResizeBilinear(op);
      case tfl::BuiltinOperator::RESHAPE:
        return Reshape(op);
      case tfl::BuiltinOperator::MAX_POOL_2D:
        return MaxPool(op);
      case tfl::BuiltinOperator::LOGISTIC:
        return Logistic(op);
      case tfl::BuiltinOperator::DEQUANTIZE:
        return Dequantize(op);
      case tfl::BuiltinOperator::DENSIFY:
        return Densify(op);
      case tfl::BuiltinOperator::CONCATENATION:
        return Concatenation(op);
      case tfl::BuiltinOperator::DEPTH_TO_SPACE:
        return DepthToSpace(op);
      default:
        break;
    }
    const tfl::OperatorCode& code = *model_.operator_codes()->Get(op.opcode_index());
    std::string name = OperatorName(static_cast<int>(builtin));
    if (builtin == tfl::BuiltinOperator::CUSTOM && code.custom_code() != nullptr)
      name += " '" + code.custom_code()->str() + "'";
    Fail(fmt::format(
        "operator {} is not supported (divelab runs CONV_2D, DEPTHWISE_CONV_2D, ADD, PAD, "
        "RESIZE_BILINEAR, RESHAPE, MAX_POOL_2D, LOGISTIC, CONCATENATION, DEPTH_TO_SPACE, "
        "DEQUANTIZE and DENSIFY)",
        name));
  }

  const tfl::Model& model_;
  std::string source_;
  std::vector<TfliteLayer>& layers_;
  const tfl::SubGraph* graph_ = nullptr;
  std::vector<Value> values_;
  Value empty_;
  std::map<int, std::string> layer_names_;
  long parameters_ = 0;
  int op_index_ = -1;
  PointwiseKernel pointwise_;
  // ADD operators already done by the product before them: operator ->
  // the product's output tensor.
  std::map<int, int> fused_adds_;
  std::vector<int> consumers_;  // per tensor (CountConsumers)
  std::vector<int> consumer_;
};

}  // namespace

TfliteModel TfliteModel::FromBytes(const std::vector<std::uint8_t>& bytes,
                                   const std::string& source,
                                   const std::vector<std::string>& outputs,
                                   PointwiseKernel pointwise) {
  if (bytes.size() < 8 || !tfl::ModelBufferHasIdentifier(bytes.data()))
    throw ModelError(
        fmt::format("{} is not a TensorFlow Lite model ({} bytes, no 'TFL3' identifier)", source,
                    bytes.size()),
        {.file = source}, kModelHint);
  // The verifier checks every offset and length before anything is read, so a
  // truncated or tampered file is rejected instead of read out of bounds.
  flatbuffers::Verifier verifier(bytes.data(), bytes.size(), /*max_depth=*/64,
                                 /*max_tables=*/10'000'000);
  if (!tfl::VerifyModelBuffer(verifier))
    throw ModelError(
        fmt::format("{} is corrupt or truncated ({} bytes): the flatbuffer does not verify", source,
                    bytes.size()),
        {.file = source}, kModelHint);
  RegisterDepthwiseLayer();
  RegisterPointwiseLayer();
  TfliteModel model;
  auto layers = std::make_shared<std::vector<TfliteLayer>>();
  Converter converter(*tfl::GetModel(bytes.data()), source, *layers, pointwise);
  converter.Convert(outputs, model.input_, model.outputs_, model.output_layers_, model.summary_);
  model.layers_ = std::move(layers);
  model.BuildNet();
  return model;
}

void TfliteModel::BuildNet() {
  net_ = cv::dnn::Net();
  net_.setInputsNames({"input"});
  std::vector<int> ids{0};  // the converter's layer ids -> the network's
  for (const TfliteLayer& layer : *layers_) {
    cv::dnn::LayerParams params = layer.params;  // the blobs stay shared
    ids.push_back(net_.addLayer(layer.name, layer.type, params));
    for (std::size_t i = 0; i < layer.inputs.size(); ++i)
      net_.connect(ids.at(static_cast<std::size_t>(layer.inputs[i])), 0, ids.back(),
                   static_cast<int>(i));
  }
  net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
}

TfliteModel TfliteModel::Replica() const {
  TfliteModel replica;
  replica.layers_ = layers_;
  replica.input_ = input_;
  replica.outputs_ = outputs_;
  replica.output_layers_ = output_layers_;
  replica.summary_ = summary_;
  replica.BuildNet();
  return replica;
}

TfliteModel TfliteModel::Load(const std::filesystem::path& file,
                              const std::vector<std::string>& outputs, PointwiseKernel pointwise) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw ModelError(fmt::format("model file {} not found", file.string()), {.file = file.string()},
                     "run scripts/setup, which fetches the BlazePose models (npm package "
                     "@mediapipe/pose) into models/");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  return FromBytes(bytes, file.string(), outputs, pointwise);
}

std::vector<Tensor> TfliteModel::Run(const Tensor& input) {
  if (input.shape != input_.shape ||
      static_cast<long>(input.values.size()) != ElementCount(input.shape))
    throw ModelError(fmt::format("model input must have shape [{}], got [{}]",
                                 fmt::join(input_.shape, ","), fmt::join(input.shape, ",")));
  cv::Mat blob(ToNchw(input.shape), CV_32F);
  Relayout(input.values.data(), blob.ptr<float>(), input.shape, /*to_nchw=*/true);
  return RunBlob(blob);
}

std::vector<Tensor> TfliteModel::RunBlob(const cv::Mat& nchw_input) {
  const std::vector<int> expected = ToNchw(input_.shape);
  if (nchw_input.dims != 4 || !std::equal(expected.begin(), expected.end(), nchw_input.size.p) ||
      nchw_input.type() != CV_32F)
    throw ModelError(
        fmt::format("model input blob must be float NCHW [{}]", fmt::join(expected, ",")));
  net_.setInput(nchw_input, "input");
  std::vector<cv::Mat> blobs;
  net_.forward(blobs, output_layers_);
  std::vector<Tensor> result;
  for (std::size_t k = 0; k < blobs.size(); ++k) {
    const std::vector<int>& shape = outputs_[k].shape;
    Tensor t{shape, std::vector<float>(static_cast<std::size_t>(ElementCount(shape)))};
    cv::Mat b = blobs[k].isContinuous() ? blobs[k] : blobs[k].clone();
    if (static_cast<long>(b.total()) != ElementCount(shape))
      throw ModelError(fmt::format("model output '{}' has {} values, expected {}", outputs_[k].name,
                                   b.total(), ElementCount(shape)));
    Relayout(b.ptr<float>(), t.values.data(), shape, /*to_nchw=*/false);
    result.push_back(std::move(t));
  }
  return result;
}

std::map<std::string, double> TfliteModel::LastRunMsByLayerType() {
  std::vector<double> timings;
  net_.getPerfProfile(timings);
  std::map<std::string, double> by_type;
  const std::vector<std::string> names = net_.getLayerNames();
  for (std::size_t i = 0; i < names.size() && i < timings.size(); ++i) {
    const auto layer = net_.getLayer(names[i]);
    by_type[layer->type] += timings[i] * 1000.0 / cv::getTickFrequency();
  }
  return by_type;
}

std::vector<ConvolutionLayer> TfliteModel::Convolutions() {
  const auto& in = input_.shape;  // NHWC
  const cv::dnn::MatShape input{in.at(0), in.at(3), in.at(1), in.at(2)};
  std::vector<ConvolutionLayer> out;
  for (const TfliteLayer& layer : *layers_) {
    if (layer.type != kDepthwiseLayer && layer.type != kPointwiseLayer &&
        layer.type != "Convolution")
      continue;
    std::vector<cv::dnn::MatShape> ins, outs;
    net_.getLayerShapes(input, net_.getLayerId(layer.name), ins, outs);
    if (ins.empty()) continue;
    out.push_back({layer.type, layer.params, ins.front()});
  }
  return out;
}

}  // namespace divelab::digitize
