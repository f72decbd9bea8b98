// The .tflite model loader (flatbuffer verification, operators, shapes).
#include "digitize/tflite/tflite_model.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::uint8_t> bytes(data, data + size);
  divelab::fuzz::Expect(
      [&] { (void)divelab::digitize::TfliteModel::FromBytes(bytes, "fuzz.tflite"); });
  return 0;
}
