#include "core/run_yaml.h"

#include "core/atomic_file.h"

namespace divelab {

std::string RunYamlText(std::string_view effective_config_yaml, std::string_view input) {
  std::string text = "# effective configuration of this run (defaults included)\n";
  if (!input.empty()) text += "# input: " + std::string(input) + "\n";
  return text + std::string(effective_config_yaml);
}

void WriteRunYaml(const std::filesystem::path& dir, std::string_view effective_config_yaml,
                  std::string_view input) {
  WriteFileAtomically(dir / "run.yaml", RunYamlText(effective_config_yaml, input));
}

}  // namespace divelab
