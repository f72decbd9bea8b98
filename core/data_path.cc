#include "core/data_path.h"

#include <cstdlib>

namespace divelab {

std::filesystem::path DataPath(std::string_view relative) {
  if (const char* env = std::getenv("DIVELAB_DATA_DIR"); env != nullptr && *env != '\0') {
    return std::filesystem::path(env) / relative;
  }
  return std::filesystem::path(DIVELAB_SOURCE_DATA_ROOT) / relative;
}

}  // namespace divelab
