#include "advise/terminal.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <istream>
#include <ostream>

#include "advise/render.h"

namespace divelab::advise {

TerminalAsker::TerminalAsker(TerminalIo io) : io_(io) {}

void TerminalAsker::Show(const std::string& text) {
  if (io_.out != nullptr) *io_.out << text;
}

// The prompts, as methods of TerminalAsker (their state is the streams).

std::string TerminalAsker::ReadLine(ConsultationView& view) {
  std::string line;
  if (!std::getline(*io_.in, line)) {
    Show("\n(input ended)\n");
    view.Quit();
  }
  const auto b = line.find_first_not_of(" \t\r");
  const auto e = line.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : line.substr(b, e - b + 1);
}

Truth TerminalAsker::Ask(const Question& q, ConsultationView& view) {
  while (true) {
    Show(fmt::format("\nIs this true?  {}\n", q.text));
    Show("  y=yes n=no u=unknown w=why h=how t=trace d=definitions x=change an answer q=quit\n> ");
    const std::string reply = ReadLine(view);
    const char key = reply.empty() ? '\0' : static_cast<char>(std::tolower(reply[0]));
    switch (key) {
      case 'y':
        return Truth::kTrue;
      case 'n':
        return Truth::kFalse;
      case 'u':
        return Truth::kUnknown;
      case 'w':
        Explain(view, "why", view.Why());
        break;
      case 'h':
        HowAtTerminal(view);
        break;
      case 't':
        Show(fmt::format("Trace is {}.\n", view.ToggleTrace() ? "on" : "off"));
        break;
      case 'd':
        DefinitionsAtTerminal(view, q.text, q.terms);
        break;
      case 'x':
        ChangeAtTerminal(view);
        break;
      case 'q':
        view.Quit();
        break;  // not reached: Quit() ends the consultation
      default:
        Show("Please answer y, n or u (or w, h, t, d, x, q).\n");
    }
  }
}

// The menu keeps the same numbers throughout (as the 1989 menu did); faults
// already analysed are marked and refused.
std::string TerminalAsker::ChooseFault(const std::vector<std::string>& offered,
                                       ConsultationView& view) {
  const KnowledgeBase& kb_ = view.kb();
  std::vector<std::string> all;
  for (const auto& f : kb_.menu_options()) {
    if (kb_.FindModuleByFault(f) != nullptr) all.push_back(f);
  }
  while (true) {
    Show(fmt::format("\n{}\n", kb_.menu_prompt()));
    for (std::size_t i = 0; i < all.size(); ++i) {
      const bool done = std::find(offered.begin(), offered.end(), all[i]) == offered.end();
      Show(fmt::format("  {}. {}{}\n", i + 1, kb_.FindModuleByFault(all[i])->menu_label,
                       done ? "  (already analysed)" : ""));
    }
    Show("Enter a number or a fault name (w=why x=change an answer q=quit)\n> ");
    const std::string reply = ReadLine(view);
    std::string chosen;
    for (std::size_t i = 0; i < all.size(); ++i) {
      if (reply == std::to_string(i + 1) || reply == all[i]) chosen = all[i];
    }
    if (!chosen.empty()) {
      if (std::find(offered.begin(), offered.end(), chosen) != offered.end()) return chosen;
      Show("That fault was already analysed in this consultation; choose another.\n");
    } else if (reply == "w") {
      Explain(view, "why",
              "Each fault has its own module of rules; the one you choose decides which "
              "causes are looked for next. Answers already given are reused.\n");
    } else if (reply == "x") {
      ChangeAtTerminal(view);
    } else if (reply == "q") {
      view.Quit();
    } else {
      Show("Please enter one of the numbers shown.\n");
    }
  }
}

// Shows an explanation and keeps it in the transcript.
void TerminalAsker::Explain(ConsultationView& view, const std::string& what,
                            const std::string& text) {
  view.Record(what, text);
  Show(text);
}

void TerminalAsker::DefinitionsAtTerminal(ConsultationView& view, const std::string& text,
                                          const std::vector<std::string>& terms) {
  const KnowledgeBase& kb_ = view.kb();
  std::vector<const GlossaryEntry*> entries;
  for (const auto& phrase : UpperCasePhrases(text)) {
    if (const auto* g = kb_.LookupTerm(phrase)) {
      if (std::find(entries.begin(), entries.end(), g) == entries.end()) entries.push_back(g);
    }
  }
  for (const auto& t : terms) {
    if (const auto* g = kb_.FindGlossaryEntry(t)) {
      if (std::find(entries.begin(), entries.end(), g) == entries.end()) entries.push_back(g);
    }
  }
  std::string listed;
  for (const auto* g : entries) listed += (listed.empty() ? "" : ", ") + g->term;
  Show(
      fmt::format("Terms in this question: {}\nWhich term? (Enter for all of them, or type any "
                  "term)\n> ",
                  listed.empty() ? "none" : listed));
  const std::string word = ReadLine(view);
  std::string shown;
  if (word.empty()) {
    for (const auto* g : entries) shown += WrapText(FormatDefinition(*g), 2);
  } else if (const auto* g = kb_.LookupTerm(word)) {
    shown = WrapText(FormatDefinition(*g), 2);
  } else {
    std::string all;
    for (const auto& g : kb_.glossary()) all += (all.empty() ? "" : ", ") + g.term;
    shown = WrapText(fmt::format("No definition of `{}`. Defined terms: {}.", word, all), 2);
  }
  if (shown.empty()) shown = "  (no terms to define)\n";
  Explain(view, "definitions", shown);
}

void TerminalAsker::HowAtTerminal(ConsultationView& view) {
  const KnowledgeBase& kb_ = view.kb();
  const auto established = view.Established();
  if (established.empty()) {
    Show("Nothing is established yet.\n");
    return;
  }
  Show("Established so far:\n");
  for (std::size_t i = 0; i < established.size(); ++i) {
    const auto& [id, value] = established[i];
    Show(fmt::format("  {}. [{}] {}\n", i + 1, TruthName(value), kb_.FactText(id)));
  }
  Show("Which one? (number or fact id)\n> ");
  const std::string reply = ReadLine(view);
  std::string fact;
  for (std::size_t i = 0; i < established.size(); ++i) {
    if (reply == std::to_string(i + 1) || reply == established[i].first) {
      fact = established[i].first;
    }
  }
  if (fact.empty()) {
    Show("Not one of the facts listed.\n");
    return;
  }
  Explain(view, "how", view.How(fact));
}

void TerminalAsker::ChangeAtTerminal(ConsultationView& view) {
  const KnowledgeBase& kb_ = view.kb();
  const std::vector<const Event*> answers = view.ChangeableAnswers();
  if (answers.empty()) {
    Show("There are no answers to change yet.\n");
    return;
  }
  Show("Answers so far:\n");
  for (std::size_t i = 0; i < answers.size(); ++i) {
    const Event& e = *answers[i];
    if (e.kind == Event::Kind::kFault) {
      Show(fmt::format("  {}. fault chosen: {} ({})\n", i + 1, e.fact, e.detail));
    } else {
      Show(fmt::format("  {}. {} -> {} ({})\n", i + 1, kb_.FactText(e.fact), TruthName(e.value),
                       AnswerOriginName(e.origin)));
    }
  }
  Show("Which answer? (number, Enter to cancel)\n> ");
  const std::string reply = ReadLine(view);
  const Event* chosen = nullptr;
  for (std::size_t i = 0; i < answers.size(); ++i) {
    if (reply == std::to_string(i + 1)) chosen = answers[i];
  }
  if (chosen == nullptr) {
    Show("No answer changed.\n");
    return;
  }
  if (chosen->kind == Event::Kind::kFault) {
    Show(fmt::format("New fault ({})\n> ", fmt::join(kb_.menu_options(), ", ")));
    const std::string fault = ReadLine(view);
    if (kb_.FindModuleByFault(fault) == nullptr) {
      Show("Not a fault on the menu; no answer changed.\n");
      return;
    }
    view.Change({chosen->key, fault},
                fmt::format("{}: {} -> {}", chosen->key, chosen->fact, fault));
  }
  Show("New answer (y, n or u)\n> ");
  const auto value = ParseTruth(ReadLine(view));
  if (!value) {
    Show("Not y, n or u; no answer changed.\n");
    return;
  }
  view.Change(
      {chosen->key, TruthName(*value)},
      fmt::format("{}: {} -> {}", chosen->fact, TruthName(chosen->value), TruthName(*value)));
}

}  // namespace divelab::advise
