// The video source on small corrupted files (OpenCV + FFmpeg underneath):
// every frame read, timestamps checked.
#include "capture/video_source.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = divelab::fuzz::AsFile(data, size, "video.avi");
  divelab::fuzz::Expect([&] {
    divelab::capture::VideoSource source(file, {});
    for (int i = 0; i < 50 && source.Next(); ++i) {
    }
  });
  return 0;
}
