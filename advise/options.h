// Config section `advise`.
#pragma once

#include <filesystem>
#include <string>

#include "core/config.h"

namespace divelab::advise {

/// Options of the advise stage read from the config.
struct AdviseOptions {
  /// Observations below this confidence are not used as answers.
  double min_observation_confidence = 0.5;
  /// Knowledge base folder (with kb.yaml); empty = the shipped advise/kb.
  std::filesystem::path knowledge_base;
};

/// Reads and validates section `advise`; a relative knowledge_base path is
/// taken relative to `config_dir`.
AdviseOptions ReadAdviseOptions(const ConfigSection& root, const std::filesystem::path& config_dir);

/// The knowledge base folder to use: `override_dir` if given, else the
/// configured one, else the shipped advise/kb.
std::filesystem::path KnowledgeBaseDir(const AdviseOptions& options,
                                       const std::filesystem::path& override_dir);

}  // namespace divelab::advise
