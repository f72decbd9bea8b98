#include "simulate/board.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace divelab::simulate {
namespace {

const std::string kBoard =
    std::string(DIVELAB_SOURCE_DIR) + "/configs/boards/duraflex_model_a.yaml";

// Thesis Table E-1 (regression stiffness, N/m) and Table E-2 (M kg, period s);
// rows ahead / centered / back, columns 0.2 0.4 0.6 0.8 m from the free end.
constexpr double kFulcrum[3] = {2.59, 2.88, 3.17};
constexpr double kX[4] = {0.2, 0.4, 0.6, 0.8};
constexpr double kTableE1[3][4] = {
    {8851, 10802, 14127, 17926}, {8024, 9800, 12185, 16002}, {6397, 8174, 9568, 12912}};
constexpr double kTableE2Mass[3][4] = {
    {9.09, 11.09, 14.95, 19.21}, {8.77, 11.71, 14.90, 19.25}, {9.37, 11.67, 15.51, 19.83}};
constexpr double kTableE2Period[3][4] = {
    {0.20, 0.20, 0.20, 0.20}, {0.21, 0.22, 0.22, 0.22}, {0.24, 0.24, 0.25, 0.25}};

TEST(BoardDefinition, LoadsTheShippedDuraflexBoard) {
  const BoardDefinition b = LoadBoardDefinition(kBoard);
  EXPECT_EQ(b.name, "Duraflex Model A");
  EXPECT_EQ(b.elements.size(), 13u);
  EXPECT_EQ(b.static_tests.size(), 12u);
  EXPECT_NEAR(FulcrumSetting(b, "centered"), 2.88, 1e-12);
  EXPECT_NEAR(FulcrumSetting(b, "3.0"), 3.0, 1e-12);
  EXPECT_THROW(FulcrumSetting(b, "middle"), Error);
}

TEST(TabulatedBoard, RegressionReproducesTableE1) {
  const TabulatedBoard table(LoadBoardDefinition(kBoard));
  for (int f = 0; f < 3; ++f) {
    for (int x = 0; x < 4; ++x) {
      // The thesis's regression values; our fit through the origin agrees to ~0.5 %.
      EXPECT_NEAR(table.StaticStiffness(kFulcrum[f], kX[x]) / kTableE1[f][x], 1.0, 0.01)
          << f << "," << x;
    }
  }
}

TEST(TabulatedBoard, VibrationTestsGiveTableE2MassAndDamping) {
  const TabulatedBoard table(LoadBoardDefinition(kBoard));
  for (int f = 0; f < 3; ++f) {
    for (int x = 0; x < 4; ++x) {
      const LumpedBoard b = table.At(kFulcrum[f], kX[x]);
      // Table E-2 rounds M to 0.01 kg and computed it from unrounded periods.
      EXPECT_NEAR(b.effective_mass_kg / kTableE2Mass[f][x], 1.0, 0.005) << f << "," << x;
    }
  }
  // B = 2 M * decay: 1.90 N s/m centered at 0.2 m.
  EXPECT_NEAR(table.At(2.88, 0.2).damping_n_s_per_m, 1.90, 0.01);
}

TEST(TabulatedBoard, InterpolatesContinuouslyAndRefusesToExtrapolate) {
  const BoardDefinition def = LoadBoardDefinition(kBoard);
  const TabulatedBoard table(def);
  const double mid = table.StaticStiffness(2.735, 0.3);
  const double corners = 0.25 * (8851 + 10802 + 8024 + 9800);
  EXPECT_NEAR(mid / corners, 1.0, 0.01);
  try {
    table.At(2.88, 0.05);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("outside the measured range"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("board.extrapolate"), std::string::npos);
  }
  const TabulatedBoard extrapolating(def, true);
  EXPECT_LT(extrapolating.StaticStiffness(2.88, 0.0), table.StaticStiffness(2.88, 0.2));
}

// A uniform aluminium board of the Duraflex's length, as one geometry element.
BoardDefinition UniformBoard(double second_moment_m4) {
  BoardDefinition b;
  b.name = "uniform";
  b.length_m = 4.88;
  b.youngs_modulus_pa = 69e9;
  b.density_kg_per_m3 = 2710;
  b.elements = {{0.0, 4.88, second_moment_m4, 70e-4}};
  return b;
}

TEST(BeamBoard, UniformBeamMatchesAppendixD) {
  // Uniform propped beam: tip stiffness 3 EI / (L a^2), a the overhang (appendix D).
  const BeamBoard beam(UniformBoard(100e-8), BeamOptions{});
  for (double fulcrum : {2.59, 2.88, 3.17}) {
    const double ei = 69e9 * 100e-8;
    const double expected = 3 * ei / (4.88 * fulcrum * fulcrum);
    EXPECT_NEAR(beam.StaticStiffness(fulcrum, 0.0) / expected, 1.0, 1e-3) << fulcrum;
  }
}

// Anywhere on a uniform overhanging beam, not only at nodes: the load c from
// the fulcrum on the overhang, the hinge L - x away, k = 3 EI / (c^2 (L - x)).
TEST(BeamBoard, UniformBeamStiffnessIsTheClosedFormAtAnyPoint) {
  for (int subdivisions : {1, 4}) {
    BeamOptions o;
    o.subdivisions = subdivisions;
    const BeamBoard beam(UniformBoard(100e-8), o);
    const double ei = 69e9 * 100e-8, fulcrum = 2.59;
    for (double x : {0.0, 0.0137, 0.2, 0.20001, 0.2001, 0.201, 0.4001, 1.333, 2.2}) {
      const double c = fulcrum - x;
      const double expected = 3 * ei / (c * c * (4.88 - x));
      EXPECT_NEAR(beam.StaticStiffness(fulcrum, x) / expected, 1.0, 1e-9)
          << "x " << x << ", " << subdivisions << " subdivisions";
    }
  }
}

// On the real (tapered) board the stiffness rises smoothly toward the fulcrum:
// across element ends and between nodes alike, never a jump or a dip.
TEST(BeamBoard, StiffnessIsContinuousAndMonotoneAlongTheBoard) {
  BeamOptions o;
  o.subdivisions = 4;
  const BeamBoard beam(LoadBoardDefinition(kBoard), o);
  double previous = 0;
  // Every 2 mm over the first metre, and 10 um on either side of each point.
  for (int mm = 0; mm <= 1000; mm += 2) {
    const double x = mm * 1e-3;
    const double k = beam.StaticStiffness(2.59, x);
    ASSERT_TRUE(std::isfinite(k) && k > 0) << x;
    if (mm > 0) {
      EXPECT_GT(k, previous) << "at " << x << " m";
      EXPECT_LT(k / previous - 1, 0.01) << "a jump at " << x << " m";
    }
    previous = k;
    // Just beyond the point: the same stiffness.
    const double near = beam.StaticStiffness(2.59, x + 1e-5);
    EXPECT_NEAR(near / k, 1.0, 1e-4) << x;
  }
}

TEST(BeamBoard, StaticStiffnessAgreesWithTableE1) {
  const BeamBoard beam(LoadBoardDefinition(kBoard), BeamOptions{});
  for (int f = 0; f < 3; ++f) {
    for (int x = 0; x < 4; ++x) {
      const double k = beam.StaticStiffness(kFulcrum[f], kX[x]);
      EXPECT_NEAR(k / kTableE1[f][x], 1.0, f == 1 ? 0.10 : 0.25) << f << "," << x << ": " << k;
      if (x > 0) {
        EXPECT_GT(k, beam.StaticStiffness(kFulcrum[f], kX[x - 1]));  // stiffer toward the fulcrum
      }
      if (f > 0) {
        EXPECT_LT(k, beam.StaticStiffness(kFulcrum[f - 1], kX[x]));  // fulcrum back: softer
      }
    }
  }
}

TEST(BeamBoard, EffectiveMassAndPeriodAgreeWithTableE2) {
  BeamOptions o;
  o.total_mass_kg = 61.0;  // the nominal board; the sections integrate to ~95.6 kg
  const BeamBoard beam(LoadBoardDefinition(kBoard), o);
  BeamOptions from_sections;
  from_sections.total_mass_kg = 0;  // density x areas
  EXPECT_NEAR(BeamBoard(LoadBoardDefinition(kBoard), from_sections).total_mass_kg(), 95.6, 0.3);
  // One source of truth: the library's default is the config's.
  EXPECT_DOUBLE_EQ(BeamOptions{}.total_mass_kg, 61.0);
  for (int f = 0; f < 3; ++f) {
    const double period = 1.0 / beam.NaturalFrequencies(kFulcrum[f], 1)[0];
    for (int x = 0; x < 4; ++x) {
      EXPECT_NEAR(beam.EffectiveMass(kFulcrum[f], kX[x]) / kTableE2Mass[f][x], 1.0, 0.15)
          << f << "," << x << ": " << beam.EffectiveMass(kFulcrum[f], kX[x]);
      EXPECT_NEAR(period / kTableE2Period[f][x], 1.0, 0.15) << f << "," << x << ": " << period;
    }
  }
}

TEST(BeamBoard, LumpedAndConsistentMassBracketTheConvergedFrequency) {
  // Thesis Fig. 2-3 on a uniform board: consistent mass converges from above,
  // lumped mass from below, the gap closing as the mesh is refined.
  const BoardDefinition def = UniformBoard(120e-8);
  BeamOptions fine;
  fine.subdivisions = 64;
  const double converged = BeamBoard(def, fine).NaturalFrequencies(2.88, 1)[0];
  double last_gap = 1e9;
  for (int sub : {1, 2, 4, 8, 16}) {
    BeamOptions c, l;
    c.subdivisions = l.subdivisions = sub;
    l.mass_matrix = MassMatrix::kLumped;
    const double fc = BeamBoard(def, c).NaturalFrequencies(2.88, 1)[0];
    const double fl = BeamBoard(def, l).NaturalFrequencies(2.88, 1)[0];
    EXPECT_GE(fc, converged * (1 - 1e-7)) << sub;
    EXPECT_LE(fl, converged * (1 + 1e-7)) << sub;
    EXPECT_LT(fc - fl, 0.5 * last_gap) << sub;
    last_gap = fc - fl;
  }
  EXPECT_LT(last_gap / converged, 2e-3);  // 32 elements: within 0.2 %
}

TEST(BeamBoard, ParticipatingMassStartsLowAndSettles) {
  BeamOptions o;
  o.total_mass_kg = 61.0;
  const BeamBoard beam(LoadBoardDefinition(kBoard), o);
  const auto p = beam.ParticipatingMassRatio(2.88, 0.0, 400);
  // Right after an impulse at the tip only the board near it moves (thesis Fig. 2-8):
  // the ratio rises from a small value to its steady level.
  EXPECT_LT(p.ratio.front(), 0.5 * p.mean_ratio);
  EXPECT_GT(p.mean_ratio, 0.05);
  EXPECT_LT(p.mean_ratio, 1.0);
}

TEST(BoardDefinition, MissingFieldsAreNamed) {
  auto config =
      Config::FromString("name: x\nlength_m: 4\nbeam:\n  elements:\n    - [0, 1, 2]\n", "b.yaml");
  try {
    ReadOptions(*config, [](const ConfigSection& r) { return ReadBoardDefinition(r, "b.yaml"); });
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("b.yaml:5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("4 numbers"), std::string::npos) << e.what();
  }
}

TEST(LumpedBoard, NonPhysicalValuesAreErrorsNamingTheKey) {
  LumpedBoard b;
  b.stiffness_n_per_m = -5;
  try {
    b.Check("board");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("board.stiffness_n_per_m"), std::string::npos);
  }
}

}  // namespace
}  // namespace divelab::simulate
