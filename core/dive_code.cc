#include "core/dive_code.h"

#include <fmt/format.h>

#include <cctype>

#include "core/error.h"

namespace divelab {

const char* DivePositionName(DivePosition position) {
  switch (position) {
    case DivePosition::kStraight:
      return "straight";
    case DivePosition::kPike:
      return "pike";
    case DivePosition::kTuck:
      return "tuck";
    case DivePosition::kFree:
      return "free";
  }
  return "straight";
}

namespace {

std::string Halves(int halves, const char* one, const char* many) {
  const int whole = halves / 2;
  const bool half = halves % 2 == 1;
  if (whole == 0) return fmt::format("½ {}", one);
  if (whole == 1 && !half) return fmt::format("1 {}", one);
  return fmt::format("{}{} {}", whole, half ? "½" : "", many);
}

}  // namespace

const char* DirectionName(int direction) {
  static constexpr const char* kDirection[] = {"", "forward", "back", "reverse", "inward"};
  return direction >= 1 && direction <= 4 ? kDirection[direction] : "";
}

std::string DiveCode::Movement() const {
  std::string name = flying ? "flying " : "";
  name += DirectionName(direction);
  name +=
      half_somersaults == 1 ? " dive" : " " + Halves(half_somersaults, "somersault", "somersaults");
  if (half_twists > 0) name += ", " + Halves(half_twists, "twist", "twists");
  return name;
}

std::string DiveCode::Name() const { return Movement() + ", " + DivePositionName(position); }

DiveCode ParseDiveCode(std::string_view text, const std::string& key) {
  std::string s;
  for (char c : text) {
    if (!std::isspace(static_cast<unsigned char>(c)))
      s.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  }
  const std::string hint =
      "a FINA dive number: three digits and a letter for groups 1-4 (e.g. 105B, 201A, 403C) or "
      "four digits and a letter for twisting dives (e.g. 5132D, 5337D)";
  auto fail = [&](const std::string& why) -> DiveCode {
    throw ConfigError(
        fmt::format("`{}` is not a springboard dive number: {}", std::string(text), why),
        {.key = key}, hint);
  };
  if (s.size() < 4 || s.size() > 5) return fail("it must be 3 or 4 digits and a letter");
  for (size_t i = 0; i + 1 < s.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return fail("it must start with digits");
  }
  DiveCode d;
  d.code = s;
  const char letter = s.back();
  if (letter < 'A' || letter > 'D') return fail("the position letter must be A, B, C or D");
  d.position = static_cast<DivePosition>(letter - 'A');
  d.group = s[0] - '0';
  if (d.group == 6) return fail("armstand dives (group 6) start from a handstand on the platform");
  if (d.group < 1 || d.group > 5) return fail(fmt::format("there is no group {}", d.group));
  if (d.group <= 4) {
    if (s.size() != 4) return fail("dives of groups 1-4 have three digits");
    d.direction = d.group;
    if (s[1] != '0' && s[1] != '1') return fail("the second digit is 1 (flying) or 0");
    d.flying = s[1] == '1';
    d.half_somersaults = s[2] - '0';
    if (d.position == DivePosition::kFree)
      return fail("the free position (D) is for twisting dives only");
  } else {
    if (s.size() != 5) return fail("twisting dives (group 5) have four digits");
    d.direction = s[1] - '0';
    if (d.direction < 1 || d.direction > 4)
      return fail("the second digit of a twisting dive is its direction, 1-4");
    d.half_somersaults = s[2] - '0';
    d.half_twists = s[3] - '0';
    if (d.half_twists == 0) return fail("a twisting dive has at least a half twist");
  }
  if (d.half_somersaults == 0) return fail("a dive has at least a half somersault");
  if (d.flying && d.half_somersaults < 2) return fail("a flying dive has at least one somersault");
  return d;
}

}  // namespace divelab
