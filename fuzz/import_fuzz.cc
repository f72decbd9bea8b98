// The importers of landmarks digitised elsewhere: TRC, DeepLabCut, Kinovea
// (the first byte picks the format), mapped onto our 16 landmarks.
#include "digitize/import.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  using divelab::digitize::ImportFormat;
  static const ImportFormat formats[] = {ImportFormat::kTrc, ImportFormat::kDeepLabCut,
                                         ImportFormat::kKinovea};
  const int which = data[0] % 3;
  const auto file = divelab::fuzz::AsFile(data + 1, size - 1, "input");
  divelab::digitize::ImportOptions options;
  options.frame_rate_hz = 100;
  divelab::fuzz::Expect([&] {
    (void)divelab::digitize::ImportLandmarks(file, formats[which],
                                             DIVELAB_SOURCE_DIR "/configs/mappings/identity.yaml",
                                             options, nullptr);
  });
  return 0;
}
