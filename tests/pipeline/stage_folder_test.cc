// Stage folders and their manifests, the reuse of earlier stages (--from),
// and the batch's record matching, tested as a library (the CLI tests run
// the same code through the binary).
#include "pipeline/stage_folder.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "core/hash.h"
#include "pipeline/analyze.h"
#include "pipeline/batch.h"
#include "pipeline/stages.h"
#include "synth/landmark_dive.h"

namespace divelab::pipeline {
namespace {

namespace fs = std::filesystem;

class StageFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("divelab_stage_folder_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static void Write(const fs::path& file, const std::string& text) {
    fs::create_directories(file.parent_path());
    std::ofstream(file) << text;
  }
  // The message of what `f` throws ("" when it throws nothing).
  template <typename F>
  static std::string ErrorOf(F&& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(StageFolderTest, ACommittedFolderListsItsFilesAndInputs) {
  const fs::path folder = dir_ / "kinematics";
  {
    StageWriter w(folder, Stage::kKinematics);
    Write(w.path() / "a.csv", "x\n1\n");
    Write(w.path() / "sub" / "b.json", "{}");
    EXPECT_FALSE(fs::exists(folder)) << "visible before the commit";
    w.Commit({{"video", std::string(64, 'a')}});
  }
  const Manifest m = ReadManifest(folder, Stage::kKinematics);
  EXPECT_EQ(m.stage, "kinematics");
  EXPECT_EQ(m.inputs.at("video"), std::string(64, 'a'));
  EXPECT_EQ(m.files.at("a.csv"), Sha256OfText("x\n1\n"));
  EXPECT_EQ(m.files.at("sub/b.json"), Sha256OfText("{}"));
}

TEST_F(StageFolderTest, AnUncommittedWriterLeavesNothing) {
  const fs::path folder = dir_ / "advice";
  {
    StageWriter w(folder, Stage::kAdvise);
    Write(w.path() / "advice.json", "{}");
  }
  EXPECT_FALSE(fs::exists(folder));
  for (const auto& e : fs::directory_iterator(dir_))
    ADD_FAILURE() << "left behind: " << e.path().filename().string();
}

TEST_F(StageFolderTest, ATamperedFileIsNotAFinishedStage) {
  const fs::path folder = dir_ / "landmarks";
  {
    StageWriter w(folder, Stage::kDigitize);
    Write(w.path() / "landmarks.csv", "frame\n0\n");
    w.Commit({});
  }
  Write(folder / "landmarks.csv", "frame\n1\n");
  const std::string e = ErrorOf([&] { ReadManifest(folder, Stage::kDigitize); });
  EXPECT_NE(e.find("landmarks.csv"), std::string::npos) << e;
}

TEST_F(StageFolderTest, AFolderWithoutAManifestOrOfAnotherStageIsRefused) {
  Write(dir_ / "half" / "landmarks.csv", "frame\n");  // a folder a killed run could leave
  EXPECT_NE(ErrorOf([&] { ReadManifest(dir_ / "half", Stage::kDigitize); }), "");
  {
    StageWriter w(dir_ / "calibration", Stage::kCalibrate);
    w.Commit({});
  }
  EXPECT_NE(ErrorOf([&] { ReadManifest(dir_ / "calibration", Stage::kDigitize); }), "");
}

// ---- reuse (--from) --------------------------------------------------------------

// An analysis folder whose landmarks folder was made from `video` (pixels
// only, so that no calibration is needed): a synthetic dive's track.
void WriteLandmarks(const fs::path& out, const fs::path& video, const std::string& config_sha256) {
  DigitizeResult r;
  r.track = synth::MakeLandmarkDive(synth::LandmarkDiveOptions{}).track;
  r.warnings = {"a warning of the earlier run"};
  PipelineOptions o;
  o.digitize.overlay = false;
  WriteLandmarksFolder(out / "landmarks", r, o, video, "# run.yaml\n",
                       {{"video", Sha256OfFile(video)}, {"config", config_sha256}});
}

TEST_F(StageFolderTest, FromReusesTheEarlierStagesAndSaysSo) {
  const fs::path video = dir_ / "dive.mp4";
  Write(video, "not really a video");
  const std::string yaml = "digitize: {}\n";
  WriteLandmarks(dir_ / "out", video, Sha256OfText(yaml));
  AnalysisInputs in;
  in.video = video;
  in.pixels_only = true;
  in.out_dir = dir_ / "out";
  in.effective_config_yaml = yaml;
  AnalysisControl c;
  c.from = Stage::kKinematics;
  NullProgress progress;
  const Analysis a = Analyze(PipelineOptions{}, in, c, progress);
  ASSERT_TRUE(a.landmarks.has_value());
  EXPECT_EQ(a.landmarks->size(),
            synth::MakeLandmarkDive(synth::LandmarkDiveOptions{}).track.size());
  const auto* digitize = a.summary.Stage("digitize");
  ASSERT_NE(digitize, nullptr);
  EXPECT_EQ(digitize->outcome, StageOutcome::kReused);
  EXPECT_EQ(a.summary.Stage("calibrate")->outcome, StageOutcome::kSkipped);
  EXPECT_EQ(a.summary.Stage("kinematics")->outcome, StageOutcome::kSkipped);
  // The earlier run's warnings come along; no warning of a changed config.
  EXPECT_EQ(a.warnings, std::vector<std::string>{"digitize: a warning of the earlier run"});
  EXPECT_TRUE(fs::exists(dir_ / "out" / "summary.json"));
}

TEST_F(StageFolderTest, FromWarnsWhenTheConfigChanged) {
  const fs::path video = dir_ / "dive.mp4";
  Write(video, "not really a video");
  WriteLandmarks(dir_ / "out", video, Sha256OfText("another config\n"));
  AnalysisInputs in{.video = video, .pixels_only = true, .out_dir = dir_ / "out"};
  in.effective_config_yaml = "digitize: {}\n";
  AnalysisControl c;
  c.from = Stage::kKinematics;
  NullProgress progress;
  const Analysis a = Analyze(PipelineOptions{}, in, c, progress);
  ASSERT_EQ(a.warnings.size(), 2u);
  EXPECT_NE(a.warnings[0].find("configuration differs"), std::string::npos) << a.warnings[0];
}

TEST_F(StageFolderTest, FromRefusesAFolderOfAnotherVideo) {
  const fs::path video = dir_ / "dive.mp4", other = dir_ / "other.mp4";
  Write(video, "one dive");
  Write(other, "another dive");
  WriteLandmarks(dir_ / "out", other, "");
  AnalysisInputs in{.video = video, .pixels_only = true, .out_dir = dir_ / "out"};
  AnalysisControl c;
  c.from = Stage::kKinematics;
  NullProgress progress;
  const std::string e = ErrorOf([&] { Analyze(PipelineOptions{}, in, c, progress); });
  EXPECT_NE(e.find("another video"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "summary.json"));
}

// ---- the batch's records ---------------------------------------------------------

TEST_F(StageFolderTest, ABatchSkipsOnlyWhatItFinishedWithTheSameInputs) {
  SessionEntry entry;
  entry.video = dir_ / "v.mp4";
  entry.id = "v";
  entry.athlete = "Ann";
  const fs::path a = dir_ / "v";
  const std::string video(64, 'v'), config(64, 'c');
  fs::create_directories(a);
  EXPECT_EQ(PlanEntry(entry, a, video, config, false, false), EntryPlan::kRun) << "no record";
  BatchRecord r{
      .status = "done", .entry = entry.ToJson(), .video_sha256 = video, .config_sha256 = config};
  WriteBatchRecord(a, r);
  EXPECT_EQ(PlanEntry(entry, a, video, config, false, false), EntryPlan::kRun)
      << "done but no summary.json";
  Write(a / "summary.json", "{}");
  EXPECT_EQ(PlanEntry(entry, a, video, config, false, false), EntryPlan::kSkipDone);
  EXPECT_EQ(PlanEntry(entry, a, video, config, false, true), EntryPlan::kRun) << "--force";
  EXPECT_EQ(PlanEntry(entry, a, video, std::string(64, 'd'), false, false), EntryPlan::kRun)
      << "another config";
  EXPECT_EQ(PlanEntry(entry, a, std::string(64, 'w'), config, false, false), EntryPlan::kRun)
      << "another video";
  SessionEntry renamed = entry;
  renamed.athlete = "Bea";
  EXPECT_EQ(PlanEntry(renamed, a, video, config, false, false), EntryPlan::kRun)
      << "the manifest's row changed";
  r.status = "failed";
  WriteBatchRecord(a, r);
  EXPECT_EQ(PlanEntry(entry, a, video, config, false, false), EntryPlan::kSkipFailed);
  EXPECT_EQ(PlanEntry(entry, a, video, config, true, false), EntryPlan::kRun) << "--retry-failed";
}

TEST_F(StageFolderTest, SessionJsonReadsBackItsEntries) {
  Session s;
  s.source = dir_ / "session.csv";
  SessionEntry e;
  e.video = dir_ / "v.mp4";
  e.id = "v";
  e.athlete = "Ann";
  e.dive_code = "101B";
  e.board_height_m = 1.0;
  e.notes = "a, \"quoted\" note";
  s.entries = {e};
  WriteSessionJson(dir_, s);
  const Session back = ReadSessionJson(dir_);
  ASSERT_EQ(back.entries.size(), 1u);
  EXPECT_EQ(back.entries[0].ToJson(), e.ToJson());
  EXPECT_EQ(back.source, s.source);
  Write(dir_ / "session.json", "{\"entries\": [");
  EXPECT_NE(ErrorOf([&] { ReadSessionJson(dir_); }).find("session.json is damaged"),
            std::string::npos);
  fs::remove(dir_ / "session.json");
  EXPECT_NE(ErrorOf([&] { ReadSessionJson(dir_); }).find("not a batch folder"), std::string::npos);
}

}  // namespace
}  // namespace divelab::pipeline
