// A config file through every stage's options reader (ReadOptions), as
// `divelab analyze --config` reads it.
#include "core/config.h"
#include "fuzz_support.h"
#include "pipeline/options.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  divelab::fuzz::Expect([&] {
    auto config = divelab::Config::FromString(text, "fuzz.yaml");
    divelab::ReadOptions(*config, [&](const divelab::ConfigSection& root) {
      return divelab::pipeline::ReadPipelineOptions(root, DIVELAB_SOURCE_DIR "/configs");
    });
    (void)config->EffectiveYaml();
  });
  return 0;
}
