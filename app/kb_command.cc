// `divelab kb lint` and `divelab kb show TERM`: the coaching knowledge base.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <iostream>

#include "advise/knowledge_base.h"
#include "advise/lint.h"
#include "advise/render.h"
#include "app/command.h"
#include "core/data_path.h"
#include "core/error.h"

namespace divelab::app {
namespace {

namespace fs = std::filesystem;

struct KbArgs {
  std::string kb_dir;
  std::vector<std::string> term_words;
};

fs::path KbFolder(const KbArgs& args) {
  return args.kb_dir.empty() ? DataPath("advise/kb") : fs::path(args.kb_dir);
}

int RunKbLint(const KbArgs& args) {
  const fs::path dir = KbFolder(args);
  const auto kb = advise::KnowledgeBase::Load(dir);
  const auto findings = advise::Lint(kb);
  for (const auto& f : findings) std::cout << f.ToString() << "\n";
  std::cout << fmt::format(
      "{}: {} modules, {} rules, {} questions, {} conclusions, {} advice, {} "
      "glossary terms; {} problem(s)\n",
      dir.string(), kb.modules().size(), kb.rules().size(), kb.questions().size(),
      kb.conclusions().size(), kb.advice().size(), kb.glossary().size(), findings.size());
  return findings.empty() ? 0 : 1;
}

int RunKbShow(const KbArgs& args) {
  const auto kb = advise::KnowledgeBase::Load(KbFolder(args));
  std::string term;
  for (const auto& w : args.term_words) term += (term.empty() ? "" : " ") + w;
  const auto* entry = kb.LookupTerm(term);
  if (entry == nullptr) {
    std::string all;
    for (const auto& g : kb.glossary()) all += (all.empty() ? "" : ", ") + g.term;
    throw Error(fmt::format("no glossary entry for `{}`", term), {}, "defined terms: " + all);
  }
  std::cout << advise::FormatDefinition(*entry) << "\n";
  if (!entry->see.empty())
    std::cout << "see also: " << fmt::format("{}", fmt::join(entry->see, ", ")) << "\n";
  return 0;
}

}  // namespace

std::vector<Command> RegisterKb(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<KbArgs>();
  auto* kbc = app.add_subcommand("kb", "the coaching knowledge base: lint, show TERM");
  kbc->require_subcommand(1);
  auto* lint = kbc->add_subcommand("lint", "check the knowledge base; exit 1 on any problem");
  lint->add_option("--kb", args->kb_dir, "knowledge base folder (default advise/kb)");
  auto* show = kbc->add_subcommand("show", "print a glossary entry");
  show->add_option("TERM", args->term_words, "the term, e.g. hurdle or \"press leg\"")->required();
  show->add_option("--kb", args->kb_dir, "knowledge base folder (default advise/kb)");
  return {{lint, [args] { return RunKbLint(*args); }}, {show, [args] { return RunKbShow(*args); }}};
}

}  // namespace divelab::app
