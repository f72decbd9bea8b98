// The stages of an analysis, their names and their folders.
#pragma once

#include <array>
#include <string>
#include <string_view>

namespace divelab::pipeline {

enum class Stage { kCalibrate, kDigitize, kKinematics, kSimulate, kOptimise, kAdvise };
inline constexpr std::array<Stage, 6> kStages = {Stage::kCalibrate,  Stage::kDigitize,
                                                 Stage::kKinematics, Stage::kSimulate,
                                                 Stage::kOptimise,   Stage::kAdvise};

/// The stage's name on the command line: calibrate, digitize, kinematics,
/// simulate, optimise, advise.
const char* StageName(Stage stage);
/// Its folder in an analysis folder: calibration, landmarks, kinematics,
/// simulation, optimisation, advice.
const char* StageFolder(Stage stage);
/// Parses a stage name (`option` names the option in the error, e.g. "--from").
Stage ParseStage(std::string_view name, const std::string& option);

inline bool operator<(Stage a, Stage b) { return static_cast<int>(a) < static_cast<int>(b); }
inline bool operator<=(Stage a, Stage b) { return static_cast<int>(a) <= static_cast<int>(b); }

}  // namespace divelab::pipeline
