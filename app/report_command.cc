// `divelab report`: an analysis folder -> report.html and its companions.
#include "app/cli_support.h"
#include "app/command.h"

namespace divelab::app {
namespace {

struct ReportArgs {
  std::string dir, video;
  bool pdf = false, no_key_frames = false, no_overlay = false;
  int key_frame_width_px = 720, jpeg_quality = 82;
};

int RunReport(const ReportArgs& args) {
  report::ReportOptions o;
  o.key_frames = !args.no_key_frames;
  o.overlay_video = !args.no_overlay;
  o.key_frame_width_px = args.key_frame_width_px;
  o.jpeg_quality = args.jpeg_quality;
  if (!args.video.empty()) o.video = args.video;
  WriteAndAnnounceReport(args.dir, o, args.pdf);
  return 0;
}

}  // namespace

Command RegisterReport(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<ReportArgs>();
  auto* rpt = app.add_subcommand(
      "report",
      "an analysis folder -> report.html (self-contained: plots, key frames, timing, advice), "
      "report_data.json, landmarks.trc, overlay.mp4; --pdf also report.pdf (headless Chromium)");
  rpt->add_option("DIR", args->dir, "the --out folder of `divelab analyze`")->required();
  rpt->add_flag("--pdf", args->pdf, "also print the report to report.pdf (A4) with Chromium");
  rpt->add_option("--video", args->video,
                  "the analysed video, when it has moved since the analysis (checked by SHA-256)");
  rpt->add_flag("--no-key-frames", args->no_key_frames, "leave out the key frames");
  rpt->add_flag("--no-overlay", args->no_overlay, "leave out overlay.mp4");
  rpt->add_option("--key-frame-width", args->key_frame_width_px, "key frame width (px), 160..3840");
  rpt->add_option("--jpeg-quality", args->jpeg_quality, "key frame JPEG quality, 30..100");
  return {rpt, [args] { return RunReport(*args); }};
}

}  // namespace divelab::app
