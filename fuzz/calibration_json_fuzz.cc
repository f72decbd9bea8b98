// calibration.json, as `--calibration` reads it.
#include "capture/calibration.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = divelab::fuzz::AsFile(data, size, "calibration.json");
  divelab::fuzz::Expect([&] { (void)divelab::capture::LoadCalibrationJson(file); });
  return 0;
}
