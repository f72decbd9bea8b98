// A consultation as a coach reads it (transcript.txt) and as a program reads
// it (advice.json). The engine (consultation.h) produces the events; these
// functions only render them.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "advise/consultation.h"

namespace divelab::advise {

/// The transcript: questions, answers and their sources, conclusions and
/// advice, in the order they happened. Only real questions are numbered;
/// answers a rule settled are shown as implied.
std::string RenderTranscript(const KnowledgeBase& kb, const ConsultationResult& result);

/// advice.json: modules, conclusions with advice and definitions, every fact
/// used with its source and evidence, the proof trees, conflicts.
nlohmann::json AdviceJson(const KnowledgeBase& kb, const ConsultationResult& result);

/// A conclusion with its advice and definitions, as shown when it is reached.
std::string RenderConclusion(const KnowledgeBase& kb, const Event& e);

/// A glossary entry as shown to the coach ("HURDLE: ... [illustration: ...]").
std::string FormatDefinition(const GlossaryEntry& entry);

/// Word-wraps `text` to `width` columns with `indent` spaces on every line.
std::string WrapText(std::string_view text, std::size_t indent, std::size_t width = 78);

}  // namespace divelab::advise
