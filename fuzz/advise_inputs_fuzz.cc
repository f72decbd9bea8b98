// The consultation's inputs: an answers file (YAML) or an observations file
// (JSON), by the first byte; and the knowledge base's loader on a module file.
#include "advise/answers.h"
#include "advise/knowledge_base.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using divelab::advise::KnowledgeBase;
  static const KnowledgeBase kb = KnowledgeBase::Load(DIVELAB_SOURCE_DIR "/advise/kb");
  if (size < 1) return 0;
  const auto file = divelab::fuzz::AsFile(data + 1, size - 1, "input");
  divelab::fuzz::Expect([&] {
    switch (data[0] % 3) {
      case 0:
        (void)divelab::advise::AnswersFile::Load(file, kb);
        break;
      case 1:
        (void)divelab::advise::JsonObservations::Load(file, kb);
        break;
      default: {
        // A knowledge base whose one file is the input.
        const auto dir = file.parent_path() / "kb";
        std::filesystem::create_directories(dir);
        std::filesystem::copy_file(file, dir / "kb.yaml",
                                   std::filesystem::copy_options::overwrite_existing);
        (void)KnowledgeBase::Load(dir);
      }
    }
  });
  return 0;
}
