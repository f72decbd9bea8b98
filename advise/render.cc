#include "advise/render.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <set>
#include <sstream>

namespace divelab::advise {

// Word-wraps `text` to `width` columns with `indent` spaces on every line.
std::string WrapText(std::string_view text, std::size_t indent, std::size_t width) {
  std::istringstream words{std::string(text)};
  std::string word, out, line;
  const std::string pad(indent, ' ');
  while (words >> word) {
    if (!line.empty() && pad.size() + line.size() + 1 + word.size() > width) {
      out += pad + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) out += pad + line + "\n";
  return out;
}

std::string FormatDefinition(const GlossaryEntry& entry) {
  std::string s = fmt::format("{}: {}", entry.term, entry.text);
  if (!entry.illustration.empty()) s += fmt::format(" [illustration: {}]", entry.illustration);
  return s;
}

std::string RenderConclusion(const KnowledgeBase& kb, const Event& e) {
  const Conclusion* c = kb.FindConclusion(e.fact);
  std::string out = "\n" + WrapText(fmt::format("{} (rule {}): {}",
                                                e.final_conclusion ? "I conclude" : "I deduce",
                                                e.detail, c != nullptr ? c->text : e.fact),
                                    0);
  for (const auto& id : e.advice) {
    if (const Advice* a = kb.FindAdvice(id)) out += WrapText(a->text, 4);
  }
  for (const auto& id : e.show) {
    if (const GlossaryEntry* g = kb.FindGlossaryEntry(id)) out += WrapText(FormatDefinition(*g), 4);
  }
  return out;
}

std::string RenderTranscript(const KnowledgeBase& kb, const ConsultationResult& result) {
  std::string out = "divelab advice consultation\n";
  out += fmt::format("Knowledge base: {} modules, {} rules, {} questions, {} glossary terms\n",
                     kb.modules().size(), kb.rules().size(), kb.questions().size(),
                     kb.glossary().size());
  out += fmt::format("Status: {}\n", StatusName(result.status));
  for (const auto& c : result.changes)
    out += fmt::format("Answer changed during the consultation: {}\n", c);
  int question = 0;
  for (const auto& e : result.events) {
    switch (e.kind) {
      case Event::Kind::kModule:
        out += fmt::format("\n== {} ({}) ==\n", e.detail, e.module);
        break;
      case Event::Kind::kAnswer: {
        std::string source;
        switch (e.origin) {
          case AnswerOrigin::kObservation:
            source = fmt::format("from the video: {}, confidence {:.2f}",
                                 e.observation->evidence.ToString(), e.observation->confidence);
            break;
          case AnswerOrigin::kAnswersFile:
            source = "answers file " + e.detail;
            break;
          default:
            source = e.detail;
        }
        if (e.origin == AnswerOrigin::kRule) {
          // Settled by a conclusion, never asked: not numbered as a question.
          out += fmt::format("  (implied) {}\n", kb.FactText(e.fact));
        } else {
          out += fmt::format("Q{:<3} {}\n", ++question, kb.FactText(e.fact));
        }
        out += fmt::format("      -> {}   [{}]\n", TruthName(e.value), source);
        break;
      }
      case Event::Kind::kFault: {
        const Module* m = kb.FindModuleByFault(e.fact);
        out += fmt::format("\nFault chosen: {}   [{}{}]\n", m != nullptr ? m->menu_label : e.fact,
                           e.origin == AnswerOrigin::kAnswersFile ? "answers file " : "", e.detail);
        break;
      }
      case Event::Kind::kConclusion:
        out += RenderConclusion(kb, e);
        break;
      case Event::Kind::kConflict:
        out += WrapText("CONFLICT on " + e.fact + ": " + e.detail, 0);
        break;
      case Event::Kind::kTrace:
        out += "  [trace] " + e.detail + "\n";
        break;
      case Event::Kind::kNote:
        if (e.fact.empty()) {
          out += WrapText(e.detail, 0);
        } else {
          out += fmt::format("(you asked: {})\n{}", e.fact, e.detail);
        }
        break;
    }
  }
  out += "\nSummary\n";
  if (!result.final_conclusion.empty()) {
    out += WrapText("Conclusion: " + kb.FactText(result.final_conclusion), 2);
  } else {
    out += "  No final conclusion.\n";
  }
  for (const auto& e : result.events) {
    const Conclusion* c = kb.FindConclusion(e.fact);
    if (e.kind == Event::Kind::kConclusion && !e.final_conclusion && c != nullptr &&
        c->action == ConclusionAction::kNone) {
      out += WrapText("Found: " + kb.FactText(e.fact), 2);
    }
  }
  for (const auto& m : result.missing) out += fmt::format("  Still needed: {}\n", m);
  return out;
}

nlohmann::json AdviceJson(const KnowledgeBase& kb, const ConsultationResult& result) {
  nlohmann::json j;
  j["status"] = StatusName(result.status);
  j["modules"] = result.modules;
  nlohmann::json faults = nlohmann::json::array();
  nlohmann::json conclusions = nlohmann::json::array();
  nlohmann::json conflicts = nlohmann::json::array();
  for (const auto& e : result.events) {
    if (e.kind == Event::Kind::kFault) {
      faults.push_back(
          {{"fault", e.fact}, {"source", AnswerOriginName(e.origin)}, {"detail", e.detail}});
    }
    if (e.kind == Event::Kind::kConflict) {
      conflicts.push_back({{"fact", e.fact},
                           {"used", TruthName(e.value)},
                           {"used_source", "answers_file"},
                           {"observed", TruthName(e.observation->value)},
                           {"observation", e.observation->where},
                           {"evidence", e.observation->evidence.ToString()},
                           {"message", e.detail}});
    }
    if (e.kind != Event::Kind::kConclusion) continue;
    const Conclusion* c = kb.FindConclusion(e.fact);
    nlohmann::json advice = nlohmann::json::array();
    for (const auto& id : e.advice) {
      if (const Advice* a = kb.FindAdvice(id)) advice.push_back({{"id", id}, {"text", a->text}});
    }
    nlohmann::json definitions = nlohmann::json::array();
    for (const auto& id : e.show) {
      if (const GlossaryEntry* g = kb.FindGlossaryEntry(id)) {
        definitions.push_back({{"id", g->id},
                               {"term", g->term},
                               {"text", g->text},
                               {"illustration", g->illustration}});
      }
    }
    nlohmann::json item = {{"id", e.fact},
                           {"text", c != nullptr ? c->text : e.fact},
                           {"module", e.module},
                           {"final", e.final_conclusion},
                           {"rule", e.detail},
                           {"advice", advice},
                           {"definitions", definitions}};
    if (c != nullptr && !c->suggests.empty()) item["suggests_fault"] = c->suggests;
    conclusions.push_back(item);
  }
  j["faults"] = faults;
  j["final_conclusion"] = result.final_conclusion.empty()
                              ? nlohmann::json()
                              : nlohmann::json{{"id", result.final_conclusion},
                                               {"text", kb.FactText(result.final_conclusion)}};
  j["conclusions"] = conclusions;
  j["facts"] = result.facts;
  j["proofs"] = result.proofs;
  j["conflicts"] = conflicts;
  j["changes"] = result.changes;
  j["missing"] = result.missing;
  nlohmann::json deciding = nlohmann::json::array();
  auto id_or_null = [](const std::string& id) {
    return id.empty() ? nlohmann::json() : nlohmann::json(id);
  };
  for (const auto& q : result.deciding)
    deciding.push_back({{"fact", q.fact},
                        {"if_yes", id_or_null(q.if_yes)},
                        {"if_no", id_or_null(q.if_no)},
                        {"video_leans", q.video_leans == Truth::kUnknown
                                            ? nlohmann::json()
                                            : nlohmann::json(TruthName(q.video_leans))},
                        {"video_confidence", q.video_leans == Truth::kUnknown
                                                 ? nlohmann::json()
                                                 : nlohmann::json(q.video_confidence)}});
  j["deciding"] = deciding;
  return j;
}

}  // namespace divelab::advise
