#include "kinematics/segment_model.h"

#include <fmt/format.h>

#include <cmath>

#include "core/csv.h"
#include "core/data_path.h"
#include "core/error.h"

namespace divelab::kinematics {
namespace {

// The anatomical segment types of a table file, and the segments they describe.
struct TableRow {
  const char* name;
  std::array<Segment, 2> segments;
  int count;
};
constexpr std::array<TableRow, 8> kTableRows = {{
    {"head_neck", {Segment::kHeadNeck, Segment::kHeadNeck}, 1},
    {"trunk", {Segment::kTrunk, Segment::kTrunk}, 1},
    {"upper_arm", {Segment::kUpperArmR, Segment::kUpperArmL}, 2},
    {"forearm", {Segment::kForearmR, Segment::kForearmL}, 2},
    {"hand", {Segment::kHandR, Segment::kHandL}, 2},
    {"thigh", {Segment::kThighR, Segment::kThighL}, 2},
    {"shank", {Segment::kShankR, Segment::kShankL}, 2},
    {"foot", {Segment::kFootR, Segment::kFootL}, 2},
}};

}  // namespace

void AnthropometricOptions::Check() const {
  if (!(hand_knuckle_fraction > 0.3 && hand_knuckle_fraction <= 1.0)) {
    throw Error(fmt::format("must be in (0.3, 1], got {}", hand_knuckle_fraction),
                {.key = "anthropometrics.hand_knuckle_fraction"});
  }
}

SegmentParameters LoadSegmentParametersFile(const std::string& path) {
  const CsvTable table = ReadCsv(path);
  const auto name_col = table.Column("segment");
  const auto mass_col = table.Column("mass_fraction");
  const auto com_col = table.Column("com_fraction");
  if (!name_col || !mass_col || !com_col) {
    throw Error("an anthropometric table needs columns segment, mass_fraction, com_fraction",
                {.file = path});
  }
  const auto gyration_col = table.Column("radius_of_gyration_fraction");
  SegmentParameters params;
  params.source_file = path;
  params.radius_of_gyration_fraction.fill(std::nan(""));
  std::array<bool, kTableRows.size()> seen{};
  for (size_t r = 0; r < table.rows.size(); ++r) {
    const std::string& name = table.rows[r][*name_col];
    size_t which = kTableRows.size();
    for (size_t i = 0; i < kTableRows.size(); ++i) {
      if (name == kTableRows[i].name) which = i;
    }
    if (which == kTableRows.size()) {
      throw Error(fmt::format("unknown segment '{}'", name),
                  {.file = path, .line = table.line_numbers[r]});
    }
    const auto mass = ParseCsvNumber(table, r, *mass_col);
    const auto com = ParseCsvNumber(table, r, *com_col);
    if (!mass || !com || *mass <= 0 || *mass >= 1 || *com < 0 || *com > 1) {
      throw Error("mass_fraction must be in (0, 1) and com_fraction in [0, 1]",
                  {.file = path, .line = table.line_numbers[r]});
    }
    std::optional<double> gyration;
    if (gyration_col) {
      gyration = ParseCsvNumber(table, r, *gyration_col);
      if (gyration && !(*gyration > 0 && *gyration < 1)) {
        throw Error("radius_of_gyration_fraction must be in (0, 1)",
                    {.file = path, .line = table.line_numbers[r]});
      }
    }
    seen[which] = true;
    for (int k = 0; k < kTableRows[which].count; ++k) {
      params.mass_fraction[Index(kTableRows[which].segments[k])] = *mass;
      params.com_fraction[Index(kTableRows[which].segments[k])] = *com;
      if (gyration)
        params.radius_of_gyration_fraction[Index(kTableRows[which].segments[k])] = *gyration;
    }
  }
  for (size_t i = 0; i < kTableRows.size(); ++i) {
    if (!seen[i]) {
      throw Error(fmt::format("segment '{}' is missing", kTableRows[i].name), {.file = path});
    }
  }
  double sum = 0;
  for (double m : params.mass_fraction) sum += m;
  if (std::abs(sum - 1.0) > 0.01) {
    throw Error(fmt::format("mass fractions sum to {:.4f}, not 1", sum), {.file = path});
  }
  return params;
}

SegmentParameters LoadSegmentParameters(AnthropometricTable table, Sex sex) {
  const char* file = "kinematics/data/dempster_winter.csv";
  if (table == AnthropometricTable::kDeLeva) {
    file = sex == Sex::kMale ? "kinematics/data/de_leva_male.csv"
                             : "kinematics/data/de_leva_female.csv";
  }
  return LoadSegmentParametersFile(DataPath(file).string());
}

std::array<double, kBodySegmentCount> BodySegmentFractions(const SegmentParameters& params) {
  std::array<double, kBodySegmentCount> out{};
  for (int s = 0; s < kSegmentCount; ++s) {
    out[Index(BodySegmentOf(static_cast<Segment>(s)))] += params.mass_fraction[s];
  }
  return out;
}

SegmentModel::SegmentModel(const SegmentParameters& params, double hand_knuckle_fraction,
                           double body_mass_kg) {
  if (!(body_mass_kg > 0)) {
    throw Error(fmt::format("body mass must be > 0 kg, got {}", body_mass_kg),
                {.key = "athlete.body_mass_kg"});
  }
  segment_weights_.setZero();
  using L = Landmark;
  // Centre of mass = proximal + c * (distal - proximal), as landmark weights.
  auto set = [&](Segment s, const LandmarkRow& proximal, const LandmarkRow& distal, double c) {
    segment_weights_.row(Index(s)) = (1.0 - c) * proximal + c * distal;
  };
  auto unit = [](L l) {
    LandmarkRow r = LandmarkRow::Zero();
    r(Index(l)) = 1.0;
    return r;
  };
  const LandmarkRow mid_shoulder = 0.5 * (unit(L::kShoulderR) + unit(L::kShoulderL));
  const auto& c = params.com_fraction;
  set(Segment::kHeadNeck, mid_shoulder, unit(L::kEarR), c[Index(Segment::kHeadNeck)]);
  set(Segment::kTrunk, unit(L::kHipR), mid_shoulder, c[Index(Segment::kTrunk)]);
  set(Segment::kUpperArmR, unit(L::kShoulderR), unit(L::kElbowR), c[Index(Segment::kUpperArmR)]);
  set(Segment::kUpperArmL, unit(L::kShoulderL), unit(L::kElbowL), c[Index(Segment::kUpperArmL)]);
  set(Segment::kForearmR, unit(L::kElbowR), unit(L::kWristR), c[Index(Segment::kForearmR)]);
  set(Segment::kForearmL, unit(L::kElbowL), unit(L::kWristL), c[Index(Segment::kForearmL)]);
  // The tables' hand ends at the knuckle; ours at the fingertip.
  set(Segment::kHandR, unit(L::kWristR), unit(L::kFingertipR),
      hand_knuckle_fraction * c[Index(Segment::kHandR)]);
  set(Segment::kHandL, unit(L::kWristL), unit(L::kFingertipL),
      hand_knuckle_fraction * c[Index(Segment::kHandL)]);
  set(Segment::kThighR, unit(L::kHipR), unit(L::kKneeR), c[Index(Segment::kThighR)]);
  set(Segment::kThighL, unit(L::kHipR), unit(L::kKneeL), c[Index(Segment::kThighL)]);
  set(Segment::kShankR, unit(L::kKneeR), unit(L::kAnkleR), c[Index(Segment::kShankR)]);
  set(Segment::kShankL, unit(L::kKneeL), unit(L::kAnkleL), c[Index(Segment::kShankL)]);
  set(Segment::kFootR, unit(L::kAnkleR), unit(L::kToeR), c[Index(Segment::kFootR)]);
  set(Segment::kFootL, unit(L::kAnkleL), unit(L::kToeL), c[Index(Segment::kFootL)]);

  double sum = 0;
  for (double m : params.mass_fraction) sum += m;
  for (int s = 0; s < kSegmentCount; ++s) {
    // Normalise so the 14 segment masses add up to the body mass exactly.
    segment_mass_kg_[s] = body_mass_kg * params.mass_fraction[s] / sum;
  }
  std::array<double, kBodySegmentCount> masses{};
  for (int s = 0; s < kSegmentCount; ++s) {
    masses[Index(BodySegmentOf(static_cast<Segment>(s)))] += segment_mass_kg_[s];
  }
  // Varignon: each model segment's centre of mass is the mass-weighted mean of its members'.
  body_weights_.setZero();
  for (int s = 0; s < kSegmentCount; ++s) {
    const int b = Index(BodySegmentOf(static_cast<Segment>(s)));
    body_weights_.row(b) += segment_mass_kg_[s] / masses[b] * segment_weights_.row(s);
  }
  SetBodySegmentMasses(masses);
}

void SegmentModel::SetBodySegmentMasses(const std::array<double, kBodySegmentCount>& masses_kg) {
  body_mass_kg_ = masses_kg;
  total_mass_kg_ = 0;
  for (double m : masses_kg) total_mass_kg_ += m;
  cg_weights_.setZero();
  for (int b = 0; b < kBodySegmentCount; ++b) {
    cg_weights_ += masses_kg[b] / total_mass_kg_ * body_weights_.row(b);
  }
}

}  // namespace divelab::kinematics
