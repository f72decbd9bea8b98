#include "kinematics/landmark_track.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "synth/landmark_dive.h"

namespace divelab::kinematics {
namespace {

std::string ValidCsv() {
  synth::LandmarkDiveOptions o;
  o.flight_s = 0.1;
  return LandmarkCsvText(synth::MakeLandmarkDive(o).track);
}

// Runs the parser on `text` and returns the error message (empty if none).
std::string ErrorOf(const std::string& text) {
  try {
    ParseLandmarkCsv(text, "dive.csv");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string ReplaceFirst(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  if (p != std::string::npos) s.replace(p, from.size(), to);
  return s;
}

// Replaces field `col` of data row `row` (0-based, after the header).
std::string SetCell(const std::string& csv, int row, int col, const std::string& value) {
  std::vector<std::string> lines;
  std::string line;
  std::istringstream in(csv);
  while (std::getline(in, line)) lines.push_back(line);
  std::vector<std::string> fields;
  std::string f;
  std::istringstream fl(lines[1 + row]);
  while (std::getline(fl, f, ',')) fields.push_back(f);
  fields[col] = value;
  std::string joined;
  for (size_t i = 0; i < fields.size(); ++i) joined += (i ? "," : "") + fields[i];
  lines[1 + row] = joined;
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

TEST(LandmarkCsv, RoundTripsThroughText) {
  const std::string csv = ValidCsv();
  const LandmarkTrack track = ParseLandmarkCsv(csv, "dive.csv");
  EXPECT_GT(track.size(), 50u);
  EXPECT_TRUE(track.has_board());
  EXPECT_EQ(LandmarkCsvText(track), csv);
}

TEST(LandmarkCsv, MissingColumnIsNamed) {
  const std::string msg = ErrorOf(ReplaceFirst(ValidCsv(), ",ear_r_y_m,", ",ear_r_q,"));
  EXPECT_NE(msg.find("dive.csv:1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ear_r_q"), std::string::npos) << msg;
  const std::string msg2 = ErrorOf(ReplaceFirst(ValidCsv(), ",toe_l_y_m,", ",toe_l_conf2,"));
  EXPECT_NE(msg2.find("toe_l"), std::string::npos) << msg2;
}

TEST(LandmarkCsv, NanIsAnErrorWithLineAndColumn) {
  const std::string msg = ErrorOf(SetCell(ValidCsv(), 4, 3, "NaN"));
  EXPECT_NE(msg.find("dive.csv:6"), std::string::npos) << msg;
  EXPECT_NE(msg.find("ear_r_y_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("empty"), std::string::npos) << msg;  // says what to do instead
}

TEST(LandmarkCsv, EmptyCellIsAMissingSample) {
  const std::string csv = SetCell(SetCell(ValidCsv(), 4, 2, ""), 4, 3, "");
  const LandmarkTrack track = ParseLandmarkCsv(csv, "dive.csv");
  EXPECT_TRUE(std::isnan(track.x_m[0][4]));
  EXPECT_EQ(track.confidence[0][4], 0.0);
}

TEST(LandmarkCsv, TimeGoingBackwardsIsAnError) {
  const std::string msg = ErrorOf(SetCell(ValidCsv(), 10, 1, "0.05"));
  EXPECT_NE(msg.find("backwards"), std::string::npos) << msg;
  EXPECT_NE(msg.find("dive.csv:12"), std::string::npos) << msg;
}

TEST(LandmarkCsv, TooFewFramesIsAnError) {
  std::string csv = ValidCsv();
  std::istringstream in(csv);
  std::string line, shortened;
  for (int i = 0; i < 6 && std::getline(in, line); ++i) shortened += line + "\n";
  const std::string msg = ErrorOf(shortened);
  EXPECT_NE(msg.find("only 5 frames"), std::string::npos) << msg;
}

TEST(LandmarkCsv, UnknownLandmarkIsNamed) {
  const std::string msg = ErrorOf(ReplaceFirst(ValidCsv(), "ear_r_conf", "nose_conf"));
  EXPECT_NE(msg.find("unknown landmark 'nose'"), std::string::npos) << msg;
}

TEST(LandmarkCsv, ConfidenceOutsideUnitRangeIsAnError) {
  const std::string msg = ErrorOf(SetCell(ValidCsv(), 3, 4, "1.5"));
  EXPECT_NE(msg.find("outside [0, 1]"), std::string::npos) << msg;
}

}  // namespace
}  // namespace divelab::kinematics
