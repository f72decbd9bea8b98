// Importing landmarks from TRC, DeepLabCut and Kinovea files through mappings.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <unistd.h>
#include <fstream>

#include "core/error.h"
#include "digitize/import.h"
#include "synth/camera.h"
#include "synth/landmark_dive.h"

namespace divelab::digitize {
namespace {

class ImportFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("divelab_import_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    synth::LandmarkDiveOptions o;
    o.sample_rate_hz = 50;
    dive_ = synth::MakeLandmarkDive(o);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string MappingFile(const char* name) const {
    return std::string(DIVELAB_SOURCE_DIR) + "/configs/mappings/" + name;
  }
  std::filesystem::path dir_;
  synth::LandmarkDive dive_;
};

std::string Name(int l) { return std::string(LandmarkName(static_cast<Landmark>(l))); }

TEST_F(ImportFiles, TrcIsProjectedOntoThePlaneOfTheDive) {
  // The dive's plane in a lab frame: forward along -Z, up along +Y, origin
  // (1000, 0, 2000) mm; every point also sits 150 mm off the plane.
  std::string trc =
      "PathFileType\t4\t(X/Y/Z)\tdive.trc\n"
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNu"
      "mFrames\n";
  trc += fmt::format("50\t50\t{}\t16\tmm\t50\t1\t{}\nFrame#\tTime", dive_.track.size(),
                     dive_.track.size());
  for (int l = 0; l < kLandmarkCount; ++l) trc += "\t" + Name(l) + "\t\t";
  trc += "\n\t";
  for (int l = 0; l < kLandmarkCount; ++l) trc += fmt::format("\tX{0}\tY{0}\tZ{0}", l + 1);
  trc += "\n\n";
  for (std::size_t i = 0; i < dive_.track.size(); ++i) {
    trc += fmt::format("{}\t{:.6f}", i + 1, dive_.track.time_s[i]);
    for (int l = 0; l < kLandmarkCount; ++l) {
      const double x = dive_.track.x_m[l][i] * 1000, y = dive_.track.y_m[l][i] * 1000;
      trc += fmt::format("\t{:.6f}\t{:.6f}\t{:.6f}", 1000 + 150.0, y, 2000 - x);
    }
    trc += "\n";
  }
  std::ofstream(dir_ / "dive.trc") << trc;
  ImportOptions o;
  o.plane_origin = {1000, 0, 2000};
  o.plane_forward = {0, 0, -1};
  o.plane_up = {0, 1, 0};
  const auto track = ImportLandmarks(dir_ / "dive.trc", ImportFormat::kTrc,
                                     MappingFile("identity.yaml"), o, nullptr);
  ASSERT_EQ(track.size(), dive_.track.size());
  for (std::size_t i = 0; i < track.size(); i += 5) {
    for (int l = 0; l < kLandmarkCount; ++l) {
      EXPECT_NEAR(track.x_m[l][i], dive_.track.x_m[l][i], 1e-8);
      EXPECT_NEAR(track.y_m[l][i], dive_.track.y_m[l][i], 1e-8);
    }
  }
}

TEST_F(ImportFiles, HarringtonHipFromPelvisMarkers) {
  // Pelvis markers around a known frame: ASIS 0.24 m apart, PSIS 0.15 m
  // behind; the hip centre follows Harrington's regression.
  const double pw = 0.24, pd = 0.15;
  std::string trc =
      "PathFileType\t4\t(X/Y/"
      "Z)\tp.trc\nDataRate\tUnits\n100\tm\nFrame#"
      "\tTime\tRASI\t\t\tLASI\t\t\tRPSI\t\t\tLPSI\t\t\n\t\tX1\tY1\tZ1\n\n";
  // Pelvis frame = lab frame: x anterior (+X), y up (+Y), z right (+Z).
  trc += fmt::format("1\t0\t0\t1\t{0}\t0\t1\t{1}\t{2}\t1\t0.05\t{2}\t1\t-0.05\n", pw / 2, -pw / 2,
                     -pd);
  std::ofstream(dir_ / "p.trc") << trc;
  const PointData data = ReadTrc(dir_ / "p.trc");
  digitize::Mapping m;
  m.source = "test";
  for (int l = 0; l < kLandmarkCount; ++l)
    m.landmarks[static_cast<Landmark>(l)] = {PointExpression::Kind::kName, {"RASI"}};
  m.landmarks[Landmark::kHipR] = {
      PointExpression::Kind::kHarringtonHip, {"RASI", "LASI", "RPSI", "LPSI"}, 0, true};
  ImportOptions o;  // forward +X, up +Y
  const auto track = ApplyMapping(data, m, o, nullptr);
  EXPECT_NEAR(track.x_m[Index(Landmark::kHipR)][0], -0.24 * pd - 0.0099, 1e-9);
  EXPECT_NEAR(track.y_m[Index(Landmark::kHipR)][0], 1 - 0.30 * pw - 0.0109, 1e-9);
}

TEST_F(ImportFiles, DeepLabCutPixelsGoThroughTheCalibration) {
  synth::CameraOptions co;
  const synth::CameraModel camera(co);
  std::string csv = "scorer";
  for (int l = 0; l < kLandmarkCount; ++l) csv += ",DLC_resnet50,DLC_resnet50,DLC_resnet50";
  csv += "\nbodyparts";
  for (int l = 0; l < kLandmarkCount; ++l) csv += "," + Name(l) + "," + Name(l) + "," + Name(l);
  csv += "\ncoords";
  for (int l = 0; l < kLandmarkCount; ++l) csv += ",x,y,likelihood";
  csv += "\n";
  for (std::size_t i = 0; i < dive_.track.size(); ++i) {
    csv += std::to_string(i);
    for (int l = 0; l < kLandmarkCount; ++l) {
      const auto px = camera.Project({dive_.track.x_m[l][i], dive_.track.y_m[l][i]});
      // One low-likelihood point: it becomes a missing sample.
      const double like = (i == 10 && l == 3) ? 0.05 : 0.99;
      csv += fmt::format(",{:.6f},{:.6f},{}", px.x, px.y, like);
    }
    csv += "\n";
  }
  std::ofstream(dir_ / "dlc.csv") << csv;
  capture::CalibrationResult cal;
  cal.plane_to_pixel = camera.plane_to_pixel();
  cal.pixel_to_plane = camera.plane_to_pixel().inv();
  ImportOptions o;
  o.frame_rate_hz = 50;
  const auto track = ImportLandmarks(dir_ / "dlc.csv", ImportFormat::kDeepLabCut,
                                     MappingFile("identity.yaml"), o, &cal);
  EXPECT_NEAR(track.time_s[20], 20 / 50.0, 1e-12);
  EXPECT_TRUE(std::isnan(track.x_m[3][10]));
  EXPECT_NEAR(track.confidence[4][10], 0.99, 1e-12);
  for (std::size_t i = 0; i < track.size(); i += 7) {
    for (int l = 0; l < kLandmarkCount; ++l) {
      if (i == 10 && l == 3) continue;
      EXPECT_NEAR(track.x_m[l][i], dive_.track.x_m[l][i], 1e-5);
      EXPECT_NEAR(track.y_m[l][i], dive_.track.y_m[l][i], 1e-5);
    }
  }
  // Without a frame rate DeepLabCut has no times: an error naming the key.
  try {
    ImportLandmarks(dir_ / "dlc.csv", ImportFormat::kDeepLabCut, MappingFile("identity.yaml"), {},
                    &cal);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.context().key, "import.frame_rate_hz");
  }
}

TEST_F(ImportFiles, KinoveaCalibratedExport) {
  std::string csv = "# Kinovea trajectories\nTime (ms)";
  for (int l = 0; l < kLandmarkCount; ++l) csv += "," + Name(l) + "/X (cm)," + Name(l) + "/Y (cm)";
  csv += "\n";
  for (std::size_t i = 0; i < dive_.track.size(); ++i) {
    csv += fmt::format("{:.3f}", dive_.track.time_s[i] * 1000);
    for (int l = 0; l < kLandmarkCount; ++l) {
      csv +=
          fmt::format(",{:.4f},{:.4f}", dive_.track.x_m[l][i] * 100, dive_.track.y_m[l][i] * 100);
    }
    csv += "\n";
  }
  std::ofstream(dir_ / "k.csv") << csv;
  const auto track = ImportLandmarks(dir_ / "k.csv", ImportFormat::kKinovea,
                                     MappingFile("identity.yaml"), {}, nullptr);
  EXPECT_NEAR(track.time_s[5], dive_.track.time_s[5], 1e-6);
  EXPECT_NEAR(track.y_m[Index(Landmark::kHipR)][30], dive_.track.y_m[Index(Landmark::kHipR)][30],
              1e-6);
}

TEST_F(ImportFiles, AMappingNamingPointsTheFileLacksIsAnError) {
  std::ofstream(dir_ / "dive.trc")
      << "PathFileType\t4\t(X/Y/"
         "Z)\tx.trc\nUnits\nm\nFrame#\tTime\tRHip\t\t\n\t\tX1\tY1\tZ1\n\n1\t0\t0\t1\t0\n";
  try {
    ImportLandmarks(dir_ / "dive.trc", ImportFormat::kTrc, MappingFile("halpe26.yaml"), {},
                    nullptr);
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("names points that"), std::string::npos) << m;
    EXPECT_NE(m.find("REar"), std::string::npos) << m;
    EXPECT_NE(m.find("the file has: RHip"), std::string::npos) << m;
  }
}

TEST_F(ImportFiles, BadMappingsAndPixelFilesWithoutCalibrationAreErrors) {
  std::ofstream(dir_ / "m.yaml") << "landmarks:\n  ear_r: REar\n  elbow_x: RElbow\n";
  try {
    LoadMapping(dir_ / "m.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.context().line, 3);
    EXPECT_NE(std::string(e.what()).find("`elbow_x` is not one of our landmarks"),
              std::string::npos);
  }
  std::ofstream(dir_ / "m2.yaml") << "landmarks:\n  ear_r: REar\n";
  try {
    LoadMapping(dir_ / "m2.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("does not say how to make shoulder_r"), std::string::npos)
        << e.what();
  }
  std::ofstream(dir_ / "k.csv") << "Time (ms),ear_r/X (px),ear_r/Y (px)\n0,10,10\n";
  PointData d = ReadKinovea(dir_ / "k.csv");
  EXPECT_TRUE(d.pixels);
  try {
    ImportLandmarks(dir_ / "k.csv", ImportFormat::kKinovea, MappingFile("identity.yaml"), {},
                    nullptr);
    FAIL();
  } catch (const Error& e) {
    // The mapping check comes first here (the file has only ear_r).
    EXPECT_NE(std::string(e.what()).find("names points that"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace divelab::digitize

namespace divelab::digitize {
namespace {

// Found by fuzz_import: a blank frame index used to reach a cast of NaN to
// long (undefined behaviour) in the DeepLabCut and TRC readers.
TEST(ImportFrameNumbers, BlankOrHugeFrameIndexIsAnErrorNamingTheLine) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("divelab_import_frames_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "dlc.csv") << "scorer,dlc,dlc,dlc\nbodyparts,ear_r,ear_r,ear_r\n"
                                    "coords,x,y,likelihood\n0,1,1,0.9\n,1,1,0.9\n";
  ImportOptions o;
  o.frame_rate_hz = 100;
  try {
    ReadDeepLabCut(dir / "dlc.csv", o);
    ADD_FAILURE() << "a blank frame index was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().line, 5) << e.what();
    EXPECT_NE(std::string(e.what()).find("frame index"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "dlc2.csv") << "scorer,dlc,dlc,dlc\nbodyparts,ear_r,ear_r,ear_r\n"
                                     "coords,x,y,likelihood\n1e300,1,1,0.9\n";
  EXPECT_THROW(ReadDeepLabCut(dir / "dlc2.csv", o), Error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace divelab::digitize
