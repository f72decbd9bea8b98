// Where divelab finds the data files it ships (anthropometric tables, ...).
#pragma once

#include <filesystem>
#include <string_view>

namespace divelab {

/// The path of a shipped data file, relative to the repository root, e.g.
/// DataPath("kinematics/data/dempster_winter.csv"). The root is the source tree
/// the program was built from, or $DIVELAB_DATA_DIR when set.
std::filesystem::path DataPath(std::string_view relative);

}  // namespace divelab
