#include "pipeline/options.h"

#include "core/error.h"
#include "kinematics/flight.h"

namespace divelab::pipeline {

PipelineOptions ReadPipelineOptions(const ConfigSection& root,
                                    const std::filesystem::path& config_dir) {
  PipelineOptions o;
  o.config_dir = config_dir;
  o.video = capture::ReadVideoOptions(root);
  o.calibration = capture::ReadCalibrationOptions(root);
  const ConfigSection digitize = root.Section("digitize");
  o.digitize.backend = digitize.GetEnum("backend", o.digitize.backend, {"markers", "blazepose"});
  o.digitize.overlay = digitize.GetBool("overlay", o.digitize.overlay);
  o.digitize.pose = digitize::ReadPoseOptions(root);
  o.digitize.markers = digitize::ReadMarkerOptions(root);
  o.digitize.tracking = digitize::ReadTrackingOptions(root);
  o.digitize.silhouette = digitize::ReadSilhouetteOptions(root);
  o.import = digitize::ReadImportOptions(root);
  o.kinematics = kinematics::ReadKinematicsOptions(root);
  o.simulate = simulate::ReadSimulateConfig(root, config_dir);
  o.pattern_file = simulate::ReadPatternFileState(root);
  o.advise = advise::ReadAdviseOptions(root, config_dir);
  o.observations = advise::ReadObservationOptions(root);
  o.history = ReadHistoryOptions(root, config_dir);
  o.practice = ReadPracticeOptions(root);
  o.practice.board_height_above_water_m = o.kinematics.entry.board_height_above_water_m;
  // The track of the markerless backend ends at the entry (board tip at 0).
  o.digitize.pose.water_y_m = -o.kinematics.entry.board_height_above_water_m;
  o.digitize.silhouette.water_y_m = o.digitize.pose.water_y_m;
  // The body model's contact prior: the board the simulation will use.
  o.kinematics.contact_board_stiffness_n_per_m = o.simulate.simulation.board.stiffness_n_per_m;
  o.kinematics.contact_board_effective_mass_kg = o.simulate.simulation.board.effective_mass_kg;
  if (o.kinematics.phases.surface == kinematics::Surface::kFloor) {
    // A dry-land jump: the floor is the simulation's rigid ground and no
    // board force is fitted; a practice is scanned for jumps off the floor.
    o.practice.floor = true;
    o.simulate.simulation.rigid_floor = true;
    o.kinematics.contact_board_stiffness_n_per_m = 0;
    o.kinematics.contact_board_effective_mass_kg = 0;
  }
  if (o.kinematics.phases.board_takeoff_lift_m < 0) {
    // A board of effective mass m_b and stiffness k cannot follow a diver in
    // free fall above m_b g / k (the lift where the contact force vanishes).
    const auto& b = o.simulate.simulation.board;
    o.kinematics.phases.board_takeoff_lift_m = std::clamp(
        b.effective_mass_kg * kinematics::kGravity_m_per_s2 / b.stiffness_n_per_m, 0.0, 0.1);
  }
  return o;
}

PipelineOptions LoadPipelineOptions(const std::string& path, std::unique_ptr<Config>* config) {
  return LoadPipelineOptions(path, {}, config);
}

PipelineOptions LoadPipelineOptions(const std::string& path,
                                    const std::vector<ConfigOverride>& overrides,
                                    std::unique_ptr<Config>* config) {
  *config = path.empty() ? Config::Empty() : Config::Load(path);
  for (const auto& o : overrides) (*config)->Set(o.key, o.value_yaml, o.origin);
  const std::filesystem::path dir = path.empty() ? std::filesystem::current_path()
                                                 : std::filesystem::absolute(path).parent_path();
  return ReadOptions(**config,
                     [&](const ConfigSection& root) { return ReadPipelineOptions(root, dir); });
}

}  // namespace divelab::pipeline
