// `divelab practice` end to end on a rendered practice (configs/synth/
// practice.yaml: three minutes at 60 fps, five dives among a balk, people
// climbing out of the water and walking on the deck): every dive is found
// and none invented, each clip has the margins asked for, what was not a
// dive is listed with what it was, and each dive's numbers are those of the
// same dive rendered alone and analysed alone.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/e2e/cli_support.h"

namespace divelab::testing_support {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

fs::path Scene(const std::string& name) { return fs::path(DIVELAB_TEST_SCENES) / name; }

Json Read(const fs::path& p) {
  std::ifstream in(p);
  return Json::parse(in);
}

// What the coach enters for the practice: the calibration, the board the
// scene was rendered with and the renderer's inertia (as a coach would give
// the diver's measured one). The same for every dive, in the practice and
// alone.
fs::path WriteConfig(const fs::path& dir) {
  const fs::path cfg = dir / "practice-config.yaml";
  std::ofstream(cfg) << Slurp(Scene("practice") / "calibration.yaml")
                     << "athlete:\n  body_mass_kg: 70\n"
                     << "board:\n  height_above_water_m: 1.0\n  model: lumped\n"
                     << "  stiffness_n_per_m: 7000\n  effective_mass_kg: 13.75\n"
                     << "  damping_n_s_per_m: 0\nrotation:\n  inertia: rods\n";
  return cfg;
}

struct Window {
  double start_s, end_s;
};
bool Overlap(const Window& a, const Window& b) {
  return a.start_s < b.end_s && b.start_s < a.end_s;
}

TEST(Practice, EveryDiveIsFoundNoneInventedAndEachMeasuresAsWhenAlone) {
  const Json truth = Read(Scene("practice") / "truth.json");
  const fs::path work =
      fs::temp_directory_path() / ("divelab_practice_" + std::to_string(getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const fs::path cfg = WriteConfig(work), out = work / "session";
  const auto r =
      RunDivelab("practice " + (Scene("practice") / "recording.mp4").string() + " --config " +
                 cfg.string() + " --no-report -j 2 --out " + out.string() + " < /dev/null");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // Found: one clip per dive, and its margins as asked (2 s before the
  // take-off, 1 s after the entry: practice.clip.*) within 0.5 s.
  const Json session = Read(out / "session.json");
  const Json& found = session["practice"]["dives"];
  const Json& dives = truth["dives"];
  ASSERT_EQ(found.size(), dives.size()) << session["practice"].dump(2);
  ASSERT_EQ(session["entries"].size(), dives.size());
  for (size_t k = 0; k < dives.size(); ++k) {
    const Json& t = dives[k];
    const Json& w = session["entries"][k]["recording"];
    const double takeoff = t["takeoff_s"], entry = t["entry"]["time_s"];
    EXPECT_NEAR(takeoff - w["clip_start_s"].get<double>(), 2.0, 0.5) << t["name"];
    EXPECT_NEAR(w["clip_end_s"].get<double>() - entry, 1.0, 0.5) << t["name"];
    EXPECT_NEAR(w["takeoff_s"].get<double>(), takeoff, 0.25) << t["name"];
    EXPECT_NEAR(w["entry_s"].get<double>(), entry, 0.25) << t["name"];
  }

  // The session page says where in the recording each dive is.
  EXPECT_EQ(CountOccurrences(Slurp(out / "session.html"), "<span class=\"at\">at "), dives.size());

  // Rejected: the balk, each climb out and each walk, each as what it was,
  // and nothing else; none of it overlapping a dive.
  const Json& rejected = session["practice"]["rejected"];
  size_t expected = 0;
  for (const auto& [kind, what] : {std::pair<const char*, const char*>{"balks", "balk"},
                                   {"climb_outs", "climb_out"},
                                   {"walks", "deck"}}) {
    for (const Json& e : truth[kind]) {
      ++expected;
      const Window event{e["start_s"], e["end_s"]};
      bool seen = false;
      for (const Json& x : rejected)
        seen = seen || (x["what"] == what && Overlap(event, {x["start_s"], x["end_s"]}));
      EXPECT_TRUE(seen) << what << " at " << event.start_s << " s: " << rejected.dump(2);
    }
  }
  EXPECT_EQ(rejected.size(), expected) << rejected.dump(2);
  for (const Json& x : rejected)
    for (const Json& t : dives)
      EXPECT_FALSE(Overlap({x["start_s"], x["end_s"]}, {t["takeoff_s"], t["entry"]["time_s"]}))
          << x.dump();

  // Each dive as when rendered alone (the same motion, picture and rate) and
  // analysed alone with the same config: every key number within twice the
  // two analyses' sds combined.
  std::ofstream manifest(work / "alone.yaml");
  manifest << "videos:\n";
  for (size_t k = 0; k < dives.size(); ++k)
    manifest << "  - {video: " << (Scene("practice_alone_" + std::to_string(k + 1)) / "video.mp4")
             << "}\n";
  manifest.close();
  const auto alone =
      RunDivelab("batch " + (work / "alone.yaml").string() + " --config " + cfg.string() +
                 " --no-report -j 2 --out " + (work / "alone").string() + " < /dev/null");
  ASSERT_EQ(alone.exit_code, 0) << alone.output;
  const Json alone_session = Read(work / "alone" / "session.json");
  for (size_t k = 0; k < dives.size(); ++k) {
    const Json p = Read(out / session["entries"][k]["id"].get<std::string>() / "summary.json");
    const Json a = Read(work / "alone" / alone_session["entries"][k]["id"].get<std::string>() /
                        "summary.json");
    for (const char* key :
         {"takeoff_vy_m_per_s", "apex_height_m", "contact_time_s", "board_depression_m",
          "entry_distance_m", "angular_momentum_kg_m2_per_s"}) {
      const std::string sd_key = std::string(key) + "_sd";
      ASSERT_TRUE(p[key].is_number() && a[key].is_number())
          << dives[k]["name"] << " " << key << ": " << p[key] << " / " << a[key];
      const double tolerance = 2 * std::hypot(p.value(sd_key, 0.0), a.value(sd_key, 0.0));
      EXPECT_NEAR(p[key].get<double>(), a[key].get<double>(), tolerance)
          << dives[k]["name"] << " " << key;
    }
    EXPECT_NEAR(p["takeoff_vy_m_per_s"].get<double>(), dives[k]["takeoff_vy_m_per_s"].get<double>(),
                2 * p["takeoff_vy_m_per_s_sd"].get<double>())
        << dives[k]["name"];
  }
  fs::remove_all(work);
}

}  // namespace
}  // namespace divelab::testing_support
