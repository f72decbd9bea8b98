// The coach at a terminal: asks the questions no other source answers, with
// the 1989 commands at every question (why, how, trace, definitions, change
// an answer, quit). The engine (consultation.h) runs without it headless.
#pragma once

#include <string>
#include <vector>

#include "advise/consultation.h"

namespace divelab::advise {

class TerminalAsker final : public Asker {
 public:
  explicit TerminalAsker(TerminalIo io);
  Truth Ask(const Question& q, ConsultationView& view) override;
  std::string ChooseFault(const std::vector<std::string>& offered, ConsultationView& view) override;
  void Show(const std::string& text) override;

 private:
  std::string ReadLine(ConsultationView& view);
  void Explain(ConsultationView& view, const std::string& what, const std::string& text);
  void DefinitionsAtTerminal(ConsultationView& view, const std::string& text,
                             const std::vector<std::string>& terms);
  void HowAtTerminal(ConsultationView& view);
  void ChangeAtTerminal(ConsultationView& view);
  TerminalIo io_;
};

}  // namespace divelab::advise
