// The landmark CSV reader (kinematics' input, and every stage's landmarks.csv).
#include "core/landmark_track.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  divelab::fuzz::Expect([&] {
    const auto track = divelab::ParseLandmarkCsv(text, "fuzz.csv");
    (void)divelab::LandmarkCsvText(track);  // what was read can be written back
  });
  return 0;
}
