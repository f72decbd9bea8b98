#include "pipeline/stage.h"

#include <fmt/format.h>

#include "core/error.h"

namespace divelab::pipeline {

const char* StageName(Stage stage) {
  switch (stage) {
    case Stage::kCalibrate:
      return "calibrate";
    case Stage::kDigitize:
      return "digitize";
    case Stage::kKinematics:
      return "kinematics";
    case Stage::kSimulate:
      return "simulate";
    case Stage::kOptimise:
      return "optimise";
    case Stage::kAdvise:
      return "advise";
  }
  return "";
}

const char* StageFolder(Stage stage) {
  switch (stage) {
    case Stage::kCalibrate:
      return "calibration";
    case Stage::kDigitize:
      return "landmarks";
    case Stage::kKinematics:
      return "kinematics";
    case Stage::kSimulate:
      return "simulation";
    case Stage::kOptimise:
      return "optimisation";
    case Stage::kAdvise:
      return "advice";
  }
  return "";
}

Stage ParseStage(std::string_view name, const std::string& option) {
  for (Stage s : kStages) {
    if (name == StageName(s)) return s;
  }
  throw ConfigError(
      fmt::format("`{}` is not a stage", name), {.key = option},
      "stages, in order: calibrate, digitize, kinematics, simulate, optimise, advise");
}

}  // namespace divelab::pipeline
