// `divelab advise`: the coaching consultation on its own.
#include <spdlog/spdlog.h>

#include <fmt/format.h>

#include <iostream>

#include <unistd.h>

#include "advise/consultation.h"
#include "app/cli_support.h"
#include "app/command.h"
#include "core/hash.h"
#include "pipeline/stages.h"

namespace divelab::app {
namespace {

struct AdviseArgs {
  std::string fault, answers, observations, kb_dir, config, out;
  bool unknown_ok = false, interactive = false, trace = false;
};

int RunAdvise(const AdviseArgs& args) {
  const LoadedConfig l = LoadConfig(args.config);
  const bool interactive = args.interactive || isatty(fileno(stdin)) != 0;
  advise::TerminalIo terminal{&std::cin, &std::cout};
  pipeline::AdviceInputs in;
  if (!args.answers.empty()) in.answers = args.answers;
  if (!args.observations.empty()) in.observations_file = args.observations;
  if (!args.kb_dir.empty()) in.knowledge_base = args.kb_dir;
  in.terminal = interactive ? &terminal : nullptr;
  in.first_fault = args.fault;
  in.unknown_ok = args.unknown_ok;
  in.trace = args.trace;
  const auto r = pipeline::RunAdvice(l.options, in);
  const auto& result = r.consultation;
  if (result.status == advise::ConsultationStatus::kNeedsAnswers) {
    std::string list;
    for (const auto& m : result.missing) {
      const std::string text = r.kb.FactText(m);
      list += fmt::format("\n  {}{}", m, text.empty() ? "" : ": " + text);
    }
    // The consultation ran to where it needed the coach: a run that finished
    // without what it was asked for (exit 1, README's table), not bad input.
    const Error e(
        fmt::format("{} answer(s) needed and no terminal to ask:{}", result.missing.size(), list),
        {.file = args.answers},
        "add them to the answers file (`fact: yes|no|unknown`), run on a terminal, or "
        "pass --unknown-ok to take them as unknown");
    std::cerr << "divelab: advise: " << e.what() << "\n";
    return 1;
  }
  auto inputs = Inputs(l, "answers", args.answers);
  if (!args.observations.empty()) inputs["observations"] = Sha256OfFile(args.observations);
  pipeline::WriteAdviceFolder(args.out, r, RunYaml(l, args.answers), inputs);
  if (!interactive) {
    if (!result.final_conclusion.empty()) {
      std::cout << "conclusion: " << r.kb.FactText(result.final_conclusion) << "\n";
    } else {
      std::cout << "no final conclusion (" << advise::StatusName(result.status) << ")\n";
    }
  }
  for (const auto& e : result.events) {
    if (e.kind == advise::Event::Kind::kConflict) spdlog::warn("{}: {}", e.fact, e.detail);
  }
  PrintOutputs(args.out);
  return 0;
}

}  // namespace

Command RegisterAdvise(CLI::App& app, const CommandContext&) {
  auto args = std::make_shared<AdviseArgs>();
  auto* adv = app.add_subcommand(
      "advise",
      "coaching consultation: goal-driven rules find the cause of a fault and give advice -> "
      "transcript.txt, advice.json (interactive on a terminal, headless otherwise)");
  adv->add_option("--fault", args->fault, "first fault: short|long|far|close|aesthetics|twist");
  adv->add_option("--answers", args->answers, "answers file (YAML: faults, answers)");
  adv->add_option("--observations", args->observations,
                  "observations from the video (JSON: fact, value, confidence, evidence)");
  adv->add_flag("--unknown-ok", args->unknown_ok,
                "headless: take missing answers as unknown instead of stopping");
  adv->add_flag("--interactive", args->interactive,
                "ask at the terminal even when stdin is not a terminal (scripted input)");
  adv->add_flag("--trace", args->trace, "show each rule as it is tried");
  adv->add_option("--kb", args->kb_dir, "knowledge base folder (default advise/kb)");
  adv->add_option("-c,--config", args->config, "YAML config (section advise)");
  AddOutFolder(adv, args->out, "output folder")->required();
  return {adv, [args] { return RunAdvise(*args); }};
}

}  // namespace divelab::app
