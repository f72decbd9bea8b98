// Headless Chromium for the report tests: the page's DOM after its scripts
// ran, and a screenshot. Offline flags as the machine's notes require (no
// background traffic, a fresh profile).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "report/report.h"

namespace divelab::testing_support {

// A fresh profile folder in the temporary folder, never beside the page: other
// tests copy the analysis folders while this one runs.
inline std::filesystem::path FreshProfile(const char* what) {
  static int n = 0;
  return std::filesystem::temp_directory_path() /
         ("divelab-chromium-" + std::string(what) + "-" + std::to_string(::getpid()) + "-" +
          std::to_string(++n));
}

inline std::string ChromiumCommand(const std::filesystem::path& chromium,
                                   const std::filesystem::path& profile) {
  return "timeout 120 '" + chromium.string() +
         "' --headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking "
         "--disable-component-update --disable-sync --disable-quic --user-data-dir='" +
         profile.string() + "' --virtual-time-budget=15000 --run-all-compositor-stages-before-draw";
}

/// The self-check element's attribute `name` in a dumped DOM ("" when absent).
inline std::string SelfCheckAttribute(const std::string& dom, const std::string& name) {
  const size_t at = dom.find("id=\"self-check\"");
  if (at == std::string::npos) return "";
  const size_t tag_start = dom.rfind('<', at), tag_end = dom.find('>', at);
  const std::string tag = dom.substr(tag_start, tag_end - tag_start);
  const size_t a = tag.find(" " + name + "=\"");
  if (a == std::string::npos) return "";
  const size_t v = a + name.size() + 3;
  std::string value = tag.substr(v, tag.find('"', v) - v);
  // Undo the DOM serialiser's attribute escaping.
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"&quot;", "\""},
                                 {"&lt;", "<"},
                                 {"&gt;", ">"},
                                 {"&amp;", "&"}}) {
    for (size_t p = value.find(from); p != std::string::npos; p = value.find(from, p + to.size()))
      value.replace(p, from.size(), to);
  }
  return value;
}

/// The DOM of `html` after its scripts ran, or nullopt when Chromium is missing.
/// A dump whose self-check says "not run" (the page's script did not get to
/// run: seen under two parallel tests' load, twice in a row once, while the
/// sanitizer builds had just finished) is taken up to three more times; a
/// page whose script never runs still says "not run".
inline std::optional<std::string> RenderedDom(const std::filesystem::path& html) {
  const auto chromium = report::FindChromium();
  if (!chromium) return std::nullopt;
  std::string out;
  for (int attempt = 0; attempt < 4; ++attempt) {
    const auto profile = FreshProfile("dom");
    const std::string cmd = ChromiumCommand(*chromium, profile) + " --dump-dom 'file://" +
                            std::filesystem::absolute(html).string() + "' 2>/dev/null";
    FILE* pipe = popen(cmd.c_str(), "r");
    out.clear();
    char buf[65536];
    while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
    pclose(pipe);
    std::filesystem::remove_all(profile);
    if (SelfCheckAttribute(out, "data-status") != "not run") break;
  }
  return out;
}

/// The DOM of the page at `url` (a served page) after `virtual_ms` of the
/// page's own time (its timers run on virtual time; its fetches are real and
/// pause that clock), or nullopt when Chromium is missing.
inline std::optional<std::string> RenderedDomOfUrl(const std::string& url, int virtual_ms) {
  const auto chromium = report::FindChromium();
  if (!chromium) return std::nullopt;
  const auto profile = FreshProfile("url");
  std::string cmd = ChromiumCommand(*chromium, profile);
  cmd.replace(cmd.find("--virtual-time-budget=15000"), 27,
              "--virtual-time-budget=" + std::to_string(virtual_ms));
  cmd += " --dump-dom '" + url + "' 2>/dev/null";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  char buf[65536];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  pclose(pipe);
  std::filesystem::remove_all(profile);
  return out;
}

/// Saves a screenshot of `html` (width x height CSS px) to `png`; false without Chromium.
inline bool Screenshot(const std::filesystem::path& html, const std::filesystem::path& png,
                       int width = 1280, int height = 4000) {
  const auto chromium = report::FindChromium();
  if (!chromium) return false;
  const auto profile = FreshProfile("shot");
  const std::string cmd = ChromiumCommand(*chromium, profile) +
                          " --window-size=" + std::to_string(width) + "," + std::to_string(height) +
                          " --screenshot='" + png.string() + "' 'file://" +
                          std::filesystem::absolute(html).string() + "' > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  std::filesystem::remove_all(profile);
  return rc == 0 && std::filesystem::exists(png);
}

}  // namespace divelab::testing_support
