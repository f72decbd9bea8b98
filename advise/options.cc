#include "advise/options.h"

#include <fmt/format.h>

#include "core/data_path.h"
#include "core/error.h"

namespace divelab::advise {

AdviseOptions ReadAdviseOptions(const ConfigSection& root,
                                const std::filesystem::path& config_dir) {
  const ConfigSection s = root.Section("advise");
  AdviseOptions o;
  o.min_observation_confidence =
      s.GetDouble("min_observation_confidence", o.min_observation_confidence);
  if (!(o.min_observation_confidence >= 0.0 && o.min_observation_confidence <= 1.0)) {
    throw Error(fmt::format("must be between 0 and 1, not {}", o.min_observation_confidence),
                {.key = s.Path("min_observation_confidence")});
  }
  const std::string kb = s.GetString("knowledge_base", "");
  if (!kb.empty()) {
    o.knowledge_base =
        std::filesystem::path(kb).is_absolute() ? std::filesystem::path(kb) : config_dir / kb;
    if (!std::filesystem::exists(o.knowledge_base / "kb.yaml")) {
      throw Error(fmt::format("no kb.yaml in `{}`", o.knowledge_base.string()),
                  {.key = s.Path("knowledge_base")},
                  "point it at a knowledge base folder, or remove it to use advise/kb");
    }
  }
  return o;
}

std::filesystem::path KnowledgeBaseDir(const AdviseOptions& options,
                                       const std::filesystem::path& override_dir) {
  if (!override_dir.empty()) return override_dir;
  if (!options.knowledge_base.empty()) return options.knowledge_base;
  return DataPath("advise/kb");
}

}  // namespace divelab::advise
