#include "pipeline/athlete_store.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/hash.h"
#include "kinematics/flight.h"
#include "kinematics/kinematics.h"
#include "pipeline/analyze.h"
#include "pipeline/batch.h"
#include "synth/landmark_dive.h"

namespace divelab::pipeline {
namespace {

namespace fs = std::filesystem;

class AthleteStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("divelab_store_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// A forward dive from the landmark generator: a harder hurdle (a faster
// touchdown) gives a faster take-off and a higher flight.
kinematics::Kinematics Dive(double touchdown_vy_m_per_s) {
  synth::LandmarkDiveOptions so;
  so.flight_s = 1.0;
  so.touchdown_vy_m_per_s = touchdown_vy_m_per_s;
  kinematics::KinematicsOptions ko;
  ko.athlete.body_mass_kg = so.body_mass_kg;
  ko.entry.board_height_above_water_m = 1.0;
  ko.dive = ParseDiveCode("101A");
  return kinematics::ComputeKinematics(ko, synth::MakeLandmarkDive(so).track);
}

// The store entry an analysis of `k` makes (summary.json's numbers).
AthleteDive EntryOf(const kinematics::Kinematics& k, const std::string& video_id,
                    const std::string& date) {
  PipelineOptions o;
  o.kinematics.athlete.name = "Anna";
  o.kinematics.dive = ParseDiveCode("101A");
  o.kinematics.dive_date = date;
  Analysis a;
  a.video_sha256 = Sha256OfText(video_id);
  a.kinematics = k;
  const auto summary = Summarise(o, AnalysisInputs{}, a);
  return DiveFromSummary(summary, fs::path("/analyses") / video_id, "");
}

advise::Observation Observe(const kinematics::Kinematics& k, const advise::DiverHistory& h,
                            const std::string& fact) {
  const auto obs = advise::VideoObservations::Measure(advise::ObservationOptions{}, k, &h);
  const auto found = obs.Find(fact);
  if (!found) {
    const auto why = obs.not_measured().find(fact);
    ADD_FAILURE() << fact
                  << " not measured: " << (why == obs.not_measured().end() ? "?" : why->second);
    return {};
  }
  return *found;
}

// Three analyses of one athlete's 101A with rising flight height: the first
// two leave "lacks flight height" open (no usual yet), the third is answered
// against the median of the first two, and its evidence says so.
TEST_F(AthleteStoreTest, TheThirdDiveIsJudgedAgainstTheFirstTwo) {
  const AthleteStore store(dir_);
  const HistoryOptions options;
  const std::vector<double> touchdowns = {-3.2, -3.5, -3.9};
  std::vector<double> rises;
  for (size_t i = 0; i < touchdowns.size(); ++i) {
    const auto k = Dive(touchdowns[i]);
    const AthleteDive self =
        EntryOf(k, "video" + std::to_string(i), "2026-12-0" + std::to_string(i + 1));
    rises.push_back(self.flight_rise_m);
    const auto history = store.HistoryFor(self, options);
    ASSERT_EQ(history.flight_rise_m.size(), i);
    const auto obs = advise::VideoObservations::Measure(advise::ObservationOptions{}, k, &history);
    if (i < 2) {
      EXPECT_FALSE(obs.Find("lacks_flight_height").has_value()) << i;
      EXPECT_NE(obs.not_measured().at("lacks_flight_height").find("needed"), std::string::npos);
      EXPECT_NE(obs.not_measured().at("hurdle_height_usual").find("needed"), std::string::npos);
    } else {
      // The rise is v^2/2g of the take-off velocity: the fit is a free fall.
      EXPECT_NEAR(rises[i], std::pow(k.flight.vy0_m_per_s, 2) / (2 * kinematics::kGravity_m_per_s2),
                  0.002);
      const auto lacks = Observe(k, history, "lacks_flight_height");
      EXPECT_EQ(lacks.value, advise::Truth::kFalse);
      const double usual = 0.5 * (rises[0] + rises[1]);
      EXPECT_NEAR(*lacks.evidence.threshold, 0.9 * usual, 1e-9);
      EXPECT_NEAR(*lacks.evidence.value, rises[2], 1e-9);
      EXPECT_NE(lacks.where.find("2 dives"), std::string::npos) << lacks.where;
      EXPECT_NE(lacks.where.find(fmt::format("{:.3f}", rises[0])), std::string::npos)
          << lacks.where;
      // The hardest hurdle of the three: at least as high as the usual one.
      const auto hurdle = Observe(k, history, "hurdle_height_usual");
      EXPECT_EQ(hurdle.value, advise::Truth::kTrue);
      EXPECT_NEAR(*hurdle.evidence.value,
                  std::pow(touchdowns[2], 2) / (2 * kinematics::kGravity_m_per_s2), 0.02);
    }
    store.Record({self});
  }
  // The weakest dive again, judged against the two better ones: it lacks height.
  const auto weak = Dive(-2.8);
  AthleteDive self = EntryOf(weak, "video-weak", "2026-12-09");
  const auto history = store.HistoryFor(self, options);
  ASSERT_EQ(history.flight_rise_m.size(), 3u);
  const auto weak_obs = Observe(weak, history, "lacks_flight_height");
  EXPECT_EQ(weak_obs.value, advise::Truth::kTrue)
      << weak_obs.evidence.ToString() << " " << weak_obs.where;
  EXPECT_EQ(Observe(weak, history, "hurdle_height_usual").value, advise::Truth::kFalse);
}

// Re-analysing a video replaces its entry; the history leaves out the dive
// itself, its own session, other dives and boards, and later days.
TEST_F(AthleteStoreTest, EntriesAreReplacedAndOnlyComparableEarlierDivesCount) {
  const AthleteStore store(dir_);
  AthleteDive d;
  d.athlete = "Anna";
  d.dive_code = "101A";
  d.board = "duraflex_model_a 1 m";
  d.date = "2026-12-01";
  d.flight_rise_m = 1.0;
  auto with = [&](const std::string& id, auto change) {
    AthleteDive x = d;
    x.video_sha256 = Sha256OfText(id);
    change(x);
    return x;
  };
  store.Record({with("a", [](AthleteDive&) {}),
                with("b", [](AthleteDive& x) { x.dive_code = "101B"; }),
                with("c", [](AthleteDive& x) { x.board = "duraflex_model_a 3 m"; }),
                with("d", [](AthleteDive& x) { x.date = "2026-12-20"; }),
                with("e", [](AthleteDive& x) { x.session = "/batch/today"; })});
  store.Record({with("a", [](AthleteDive& x) { x.flight_rise_m = 1.2; })});
  EXPECT_EQ(store.Dives("Anna").size(), 5u);
  AthleteDive self = with("self", [](AthleteDive& x) {
    x.date = "2026-12-10";
    x.session = "/batch/today";
  });
  const auto h = store.HistoryFor(self, HistoryOptions{});
  ASSERT_EQ(h.flight_rise_m.size(), 1u);
  EXPECT_DOUBLE_EQ(h.flight_rise_m[0], 1.2);
  EXPECT_TRUE(store.HistoryFor(with("x", [](AthleteDive& x) { x.athlete = "Ben"; }), {})
                  .flight_rise_m.empty());
  // Two names that make one slug are two files.
  EXPECT_NE(store.FileOf("Anna B."), store.FileOf("anna b"));
}

// A store file that is not one is an error naming it, and is left as it was.
TEST_F(AthleteStoreTest, ACorruptStoreFileIsAnErrorNotAReset) {
  const AthleteStore store(dir_);
  fs::create_directories(dir_);
  const fs::path file = store.FileOf("Anna");
  std::ofstream(file)
      << "{\"format\": \"divelab athlete store 1\", \"athlete\": \"Anna\", \"dives\": [";
  AthleteDive d;
  d.athlete = "Anna";
  d.video_sha256 = Sha256OfText("a");
  try {
    store.Record({d});
    FAIL() << "a corrupt file was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, file.string());
    EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos) << e.what();
  }
  std::ifstream in(file);
  const std::string kept((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(kept.back(), '[');
}

// ---- the session --------------------------------------------------------------

TEST_F(AthleteStoreTest, AManifestNamesItsMistakesByLine) {
  fs::create_directories(dir_);
  std::ofstream(dir_ / "a.mp4") << "x";
  std::ofstream(dir_ / "s.csv")
      << "video,athlete,dive,date,board_height_m,notes\n"
      << "a.mp4,\"Smith, Anna\",105b,2026-12-01,1,\"fast, \"\"high\"\"\"\n"
      << "a.mp4,Ben,9999,2026-12-01,3,\n";
  try {
    ReadSession(dir_ / "s.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("s.csv line 3"), std::string::npos) << e.what();
  }
  std::ofstream(dir_ / "s.csv")
      << "video,athlete,dive,date,board_height_m,notes\n"
      << "a.mp4,\"Smith, Anna\",105b,2026-12-01,1,\"fast, \"\"high\"\"\"\n"
      << "a.mp4,Ben,,2026-12-02,3,\n";
  const Session s = ReadSession(dir_ / "s.csv");
  ASSERT_EQ(s.entries.size(), 2u);
  EXPECT_EQ(s.entries[0].athlete, "Smith, Anna");
  EXPECT_EQ(s.entries[0].dive_code, "105B");
  EXPECT_EQ(s.entries[0].notes, "fast, \"high\"");
  EXPECT_EQ(s.entries[0].video, (dir_ / "a.mp4").lexically_normal());
  // One video twice: two folders.
  EXPECT_EQ(s.entries[0].id, "a");
  EXPECT_EQ(s.entries[1].id, "a-2");
  std::ofstream(dir_ / "y.yaml")
      << "videos:\n  - video: a.mp4\n    athlete: Ben\n    colour: red\n";
  try {
    ReadSession(dir_ / "y.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("colour"), std::string::npos) << e.what();
    EXPECT_EQ(e.context().line, 4);
  }
}

// Every entry is in exactly one shard, and the shards differ by at most one.
TEST(Shards, EveryVideoIsInExactlyOneShard) {
  for (size_t n : {0u, 1u, 5u, 80u}) {
    for (int count : {1, 2, 3, 7}) {
      std::vector<int> seen(n, 0);
      size_t smallest = n, largest = 0;
      for (int i = 0; i < count; ++i) {
        const auto mine = ShardEntries(n, i, count);
        smallest = std::min(smallest, mine.size());
        largest = std::max(largest, mine.size());
        for (size_t e : mine) ++seen[e];
      }
      for (size_t e = 0; e < n; ++e) EXPECT_EQ(seen[e], 1) << n << " " << count << " " << e;
      EXPECT_LE(largest - smallest, 1u);
    }
  }
  EXPECT_EQ(ParseShard("2/4"), std::make_pair(2, 4));
  EXPECT_THROW(ParseShard("4/4"), Error);
  EXPECT_THROW(ParseShard("1-4"), Error);
  ::setenv("SLURM_ARRAY_TASK_ID", "3", 1);
  ::setenv("SLURM_ARRAY_TASK_MIN", "1", 1);
  ::setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
  EXPECT_EQ(ParseShard(""), std::make_pair(2, 4));
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  ::unsetenv("SLURM_ARRAY_TASK_MIN");
  ::unsetenv("SLURM_ARRAY_TASK_COUNT");
  EXPECT_EQ(ParseShard(""), std::make_pair(0, 1));
}

}  // namespace
}  // namespace divelab::pipeline
