// The practice scan (pipeline/practice.h) on a small rendered practice: a
// dive is found with its take-off and entry, a walker on the deck and a
// diver climbing out are listed as what they were; its options name their
// keys.
#include "pipeline/practice.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "capture/live_recording.h"

#include "core/config.h"
#include "core/error.h"
#include "synth/scene.h"

namespace divelab::pipeline {
namespace {

namespace fs = std::filesystem;

TEST(PracticeOptions, EachBadValueNamesItsKey) {
  const auto key_of = [](const PracticeOptions& o, bool board) {
    try {
      board ? o.CheckBoardHeight() : o.Check();
    } catch (const Error& e) {
      return e.context().key;
    }
    return std::string("(accepted)");
  };
  PracticeOptions o;
  EXPECT_EQ(key_of(o, false), "(accepted)");
  EXPECT_EQ(key_of(o, true), "board.height_above_water_m");  // not given: NaN
  o.board_height_above_water_m = 3;
  EXPECT_EQ(key_of(o, true), "(accepted)");
  PracticeOptions slow;
  slow.scan_rate_hz = 2;
  EXPECT_EQ(key_of(slow, false), "practice.scan.rate_hz");
  PracticeOptions on_the_floor;
  on_the_floor.floor = true;  // no water: no height above it needed
  EXPECT_EQ(key_of(on_the_floor, true), "(accepted)");
  on_the_floor.max_jump_flight_s = 0.1;
  EXPECT_EQ(key_of(on_the_floor, false), "practice.scan.max_jump_flight_s");
  PracticeOptions short_clip;
  short_clip.before_takeoff_s = 0.1;
  EXPECT_EQ(key_of(short_clip, false), "practice.clip.before_takeoff_s");
}

TEST(PracticeScan, FindsTheDiveAndTellsTheWalkerAndTheClimberFromIt) {
  const fs::path dir =
      fs::temp_directory_path() / ("divelab_practice_scan_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  // 17 s at 30 fps, 960x540: someone walking fast along the deck from
  // 0.5 s (gone by 5.5 s), the demo's forward pike from 6 s, someone
  // climbing out at 12 s (the diver surfacing is the dive's).
  const std::string yaml =
      "practice:\n  duration_s: 17\n  rate_hz: 30\n"
      "  dives:\n    - {config: " DIVELAB_SOURCE_DIR
      "/configs/synth/forward_dive_pike.yaml, "
      "start_s: 6}\n"
      "  climb_outs:\n    - {start_s: 12}\n  walks:\n    - {start_s: 0.5, speed_m_per_s: -2}\n"
      "scene:\n  width: 960\n  height: 540\n  focal_px: 1050\n  distance_m: 10\n  aim_x_m: 0\n"
      "  aim_y_m: 1.0\n  figure: human\n"
      "  tags: {pole_x_m: 1.8, ids: [0, 1, 2, 3, 4], heights_m: [-0.6, 0.0, 0.6, 1.2, 1.8],\n"
      "         size_m: 0.2, extra: [[5, 0.2, -3.6, 0.5], [6, 0.2, -3.6, 1.1]],\n"
      "         board_tag: true, board_tag_id: 20, board_tag_size_m: 0.16}\n";
  auto config = Config::FromString(yaml, "practice.yaml");
  synth::SceneOptions scene;
  synth::PracticeScript script;
  ReadOptions(*config, [&](const ConfigSection& root) {
    scene = synth::ReadSceneOptions(root);
    script = synth::ReadPracticeScript(root, DIVELAB_SOURCE_DIR "/configs/synth");
    return 0;
  });
  const auto truth = synth::RenderPractice(scene, script, dir / "recording.mp4");
  synth::WritePracticeTruth(dir, scene, truth, "");
  auto calibration_config = Config::Load(dir / "calibration.yaml");
  const auto calibration_options = ReadOptions(*calibration_config, [](const ConfigSection& r) {
    return capture::ReadCalibrationOptions(r);
  });
  capture::VideoOptions first;
  first.end_s = 3;
  const auto calibration =
      capture::CalibrateVideo(dir / "recording.mp4", first, calibration_options);
  PracticeOptions o;
  o.board_height_above_water_m = 1.0;
  const PracticeScan scan = ScanPractice(dir / "recording.mp4", {}, calibration, o);

  ASSERT_EQ(scan.dives.size(), 1u) << PracticeScanJson(scan).dump(2);
  const auto& dive = truth["dives"][0];
  // A look every 1/15 s: the take-off and the entry within two looks.
  EXPECT_NEAR(scan.dives[0].takeoff_s, dive["takeoff_s"].get<double>(), 2.0 / 15);
  EXPECT_NEAR(scan.dives[0].entry_s, dive["entry"]["time_s"].get<double>(), 2.0 / 15);
  EXPECT_NEAR(scan.dives[0].clip_start_s, scan.dives[0].takeoff_s - o.before_takeoff_s, 1e-9);
  EXPECT_NEAR(scan.dives[0].clip_end_s, scan.dives[0].entry_s + o.after_entry_s, 1e-9);
  ASSERT_EQ(scan.rejected.size(), 2u) << PracticeScanJson(scan).dump(2);
  EXPECT_EQ(scan.rejected[0].what, "deck");
  EXPECT_LT(scan.rejected[0].start_s, 2.0);
  EXPECT_EQ(scan.rejected[1].what, "climb_out");
  EXPECT_NEAR(scan.rejected[1].start_s, 12.0, 0.5);
  EXPECT_NEAR(scan.duration_s, 17.0, 0.05);

  // Live: the same practice as a camera's stream (a key frame a second),
  // recorded by FFmpeg into segments and scanned one segment at a time.
  // While recording, the dive is given only once its clip's end is in; at
  // the end the scan is the whole file's, look for look.
  const fs::path stream = dir / "stream.ts";
  ASSERT_EQ(
      std::system(("ffmpeg -nostdin -v error -i " + (dir / "recording.mp4").string() +
                   " -c:v libx264 -preset veryfast -crf 14 -g 30 -f mpegts " + stream.string())
                      .c_str()),
      0);
  capture::LiveRecordingOptions live;
  live.segment_s = 2;
  {
    capture::LiveRecorder recorder(stream.string(), dir / "take", live);
    while (recorder.Running()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_FALSE(recorder.failed()) << recorder.end_reason();
    EXPECT_EQ(recorder.end_reason().rfind("the source stopped sending", 0), 0u)
        << recorder.end_reason();
  }
  capture::SegmentClock clock;
  const auto segments = clock.Place(capture::ReadRecordedSegments(dir / "take"));
  ASSERT_GE(segments.size(), 7u);  // 17 s in segments of 2 s, cut at key frames
  EXPECT_NEAR(segments.back().end_s, 17.0, 0.1);
  const PracticeScan whole = ScanPractice(stream, {}, calibration, o);
  PracticeScanner pieces(calibration, o);
  for (const auto& segment : segments) {
    EXPECT_NEAR(segment.start_s, pieces.duration_s() + (pieces.duration_s() > 0 ? 1.0 / 30 : 0),
                1e-3)
        << "segments follow each other";
    pieces.Scan(segment.path, {}, segment.start_s);
    const PracticeScan so_far = pieces.Result(true);
    const bool clip_in = pieces.duration_s() >= whole.dives[0].entry_s + o.after_entry_s;
    EXPECT_EQ(so_far.dives.size(), clip_in ? 1u : 0u) << "at " << pieces.duration_s() << " s";
  }
  const PracticeScan last = pieces.Result(false);
  ASSERT_EQ(last.dives.size(), whole.dives.size());
  EXPECT_NEAR(last.dives[0].takeoff_s, whole.dives[0].takeoff_s, 1.5 / 15);
  EXPECT_NEAR(last.dives[0].entry_s, whole.dives[0].entry_s, 1.5 / 15);
  EXPECT_EQ(last.rejected.size(), whole.rejected.size()) << PracticeScanJson(last).dump(2);

  // The same view at half the size (an adaptive stream): scaled to the
  // calibration's pixels, the same dive.
  const fs::path half = dir / "half.ts";
  ASSERT_EQ(std::system(("ffmpeg -nostdin -v error -i " + stream.string() +
                         " -vf scale=480:270 -c:v libx264 -preset veryfast -crf 14 -f mpegts " +
                         half.string())
                            .c_str()),
            0);
  const PracticeScan halved = ScanPractice(half, {}, calibration, o);
  ASSERT_EQ(halved.dives.size(), 1u) << PracticeScanJson(halved).dump(2);
  EXPECT_NEAR(halved.dives[0].takeoff_s, whole.dives[0].takeoff_s, 1.5 / 15);
  EXPECT_NEAR(halved.dives[0].entry_s, whole.dives[0].entry_s, 1.5 / 15);

  // Kept and given back (a restart): the same result.
  PracticeScanner restored(calibration, o);
  restored.RestoreSamples(pieces.SamplesJson());
  EXPECT_EQ(PracticeScanJson(restored.Result()).dump(), PracticeScanJson(last).dump());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace divelab::pipeline
