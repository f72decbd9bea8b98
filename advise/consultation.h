// The goal-driven inference engine and the consultation around it.
//
// A consultation starts with the knowledge base's start module (the dive
// position), shows the fault menu when a conclusion asks for it, and pursues
// each chosen module's goals by backward chaining: a conclusion is tried rule
// by rule in file order, a rule's condition left to right with
// short-circuiting, and a question is asked only when a rule in progress
// needs it. Logic is three-valued: an unknown answer makes a condition unknown
// unless the other parts decide it. Answers are kept for the whole
// consultation, so a second module reuses the first one's.
#pragma once

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "advise/answers.h"
#include "advise/knowledge_base.h"

namespace divelab::advise {

/// Where an answer came from, in the order the sources are consulted.
enum class AnswerOrigin {
  kGiven,        // given at the terminal earlier in this consultation (or changed with x)
  kCommandLine,  // --fault
  kAnswersFile,  // --answers
  kObservation,  // --observations (the video)
  kTerminal,     // asked now
  kRule,         // settled by a rule's also_false
  kDefault,      // a control question without an answer takes its default
  kUnknownOk,    // missing, taken as unknown because of --unknown-ok
  kMissing,      // missing and no terminal: the run stops and lists it
};
const char* AnswerOriginName(AnswerOrigin origin);

/// The options of a consultation (config section `advise` plus the CLI).
struct ConsultOptions {
  std::string first_fault;  // --fault: the first menu choice
  bool unknown_ok = false;  // --unknown-ok
  bool trace = false;       // --trace (can be toggled with `t`)
  double min_observation_confidence = 0.5;
  /// Fault choices the video suggests (an entry far from the board, short of
  /// its rotation, ...), used in order when neither --fault nor the answers
  /// file makes the choice: the fault key and why it was chosen.
  std::vector<std::pair<std::string, std::string>> automatic_faults;
};

/// Validates the options; the error names the config key.
void CheckConsultOptions(const ConsultOptions& options, const KnowledgeBase& kb);

/// An answer given at the terminal (kept across re-runs after `x`).
struct GivenAnswer {
  std::string fact;   // or "fault#N" for the N-th menu choice
  std::string value;  // yes/no/unknown, or a fault key
};

/// One thing that happened, for the transcript and advice.json.
struct Event {
  enum class Kind { kModule, kAnswer, kFault, kConclusion, kNote, kConflict, kTrace };
  Kind kind = Kind::kNote;
  std::string module;
  std::string fact;  // question or conclusion id; the fault key for kFault
  std::string key;   // the answer's key for `x`: fact id, fact@visit, or fault#N
  Truth value = Truth::kUnknown;
  AnswerOrigin origin = AnswerOrigin::kTerminal;
  std::string detail;  // source detail, rule id, or note text
  std::optional<Observation> observation;
  bool final_conclusion = false;
  std::vector<std::string> advice;  // advice ids shown (kConclusion)
  std::vector<std::string> show;    // glossary ids shown (kConclusion)
};

enum class ConsultationStatus {
  kConcluded,     // a module's final hypothesis was established
  kNoConclusion,  // the goals could not be established (unknown answers, or none fired)
  kQuit,          // the coach typed q
  kNeedsAnswers,  // headless, answers missing: see `missing`
};
const char* StatusName(ConsultationStatus status);

/// Whether `e` is the answer to a question nobody could give (headless: it
/// stays unknown, an open question).
inline bool IsOpenQuestion(const Event& e) {
  return e.kind == Event::Kind::kAnswer &&
         (e.origin == AnswerOrigin::kUnknownOk || e.origin == AnswerOrigin::kMissing);
}

/// An open question of a consultation, with where each of its answers leads.
struct DecidingQuestion {
  std::string fact;
  /// The final conclusion with the answer yes, and with no ("": none).
  std::string if_yes, if_no;
  /// What the video measured, too unsure to be used (below
  /// advise.min_observation_confidence); kUnknown: it measured nothing.
  Truth video_leans = Truth::kUnknown;
  double video_confidence = 0;
};

struct ConsultationResult {
  ConsultationStatus status = ConsultationStatus::kNoConclusion;
  std::vector<Event> events;
  std::vector<std::string> modules;  // modules visited, in order
  std::string final_conclusion;      // id, when concluded
  std::vector<std::string> missing;  // fact ids (or "fault choice") still needed
  std::vector<std::string> changes;  // answers changed with x, in order
  nlohmann::json proofs;             // per established conclusion: its proof tree
  nlohmann::json facts;              // every fact used: value, source, evidence
  /// The open questions whose answer alone would change the final conclusion
  /// (filled by DecidingQuestions, for a headless consultation).
  std::vector<DecidingQuestion> deciding;
};

/// The terminal side of an interactive consultation: reads the coach's keys
/// from `in` and writes prompts and explanations to `out`.
struct TerminalIo {
  std::istream* in = nullptr;
  std::ostream* out = nullptr;
};

/// What an Asker may ask of the consultation in progress: the coach's why,
/// how, trace, definitions, change-an-answer and quit.
class ConsultationView {
 public:
  virtual ~ConsultationView() = default;
  virtual const KnowledgeBase& kb() const = 0;
  /// The rule being tried, its condition with the values known, the chain to the goal.
  virtual std::string Why() const = 0;
  /// The facts established so far, in order.
  virtual std::vector<std::pair<std::string, Truth>> Established() const = 0;
  /// How a fact was established (its proof or the source of its answer).
  virtual std::string How(const std::string& fact) const = 0;
  /// The answers given so far that can be changed (questions and fault choices).
  virtual std::vector<const Event*> ChangeableAnswers() const = 0;
  /// Trace on or off; returns the new state.
  virtual bool ToggleTrace() = 0;
  /// Keeps an explanation shown to the coach in the transcript.
  virtual void Record(const std::string& what, const std::string& text) = 0;
  /// Ends this pass; the consultation runs again from the start with `edit`.
  [[noreturn]] virtual void Change(GivenAnswer edit, const std::string& description) = 0;
  /// Stops the consultation.
  [[noreturn]] virtual void Quit() = 0;
};

/// Where the questions that no file or observation answers go: the coach at a
/// terminal (advise/terminal.h), or a program.
class Asker {
 public:
  virtual ~Asker() = default;
  virtual Truth Ask(const Question& q, ConsultationView& view) = 0;
  /// A fault from the menu; `offered` are the ones not yet analysed.
  virtual std::string ChooseFault(const std::vector<std::string>& offered,
                                  ConsultationView& view) = 0;
  /// What the consultation shows as it goes (module headings, answers, conclusions).
  virtual void Show(const std::string& text) = 0;
};

/// Runs a whole consultation: the engine. `asker` is null for a headless
/// run. Answers come from, in order: answers given earlier, `answers`,
/// `observations`, the asker. A change of an answer re-runs the consultation
/// from the start with the edited answers; the result is deterministic in the
/// answers. The transcript and JSON renderers are in advise/render.h.
ConsultationResult RunConsultation(const KnowledgeBase& kb, const ConsultOptions& options,
                                   const AnswersFile* answers,
                                   const ObservationSource* observations, Asker* asker);
/// The questions `result` left unknown (nobody answered them and the video
/// could not) whose answer alone would change its final conclusion: first
/// those the video measured too unsurely to use, surest first (where the
/// coach's eye is best spent), then the others in the order they were
/// asked. Found by running the consultation again with each
/// answered yes and then no: it is deterministic in its answers, and a run
/// takes milliseconds, so trying them is cheaper and surer than reasoning
/// over the rules' conditions.
std::vector<DecidingQuestion> DecidingQuestions(const KnowledgeBase& kb,
                                                const ConsultOptions& options,
                                                const AnswersFile* answers,
                                                const ObservationSource* observations,
                                                const ConsultationResult& result);

/// The same with the terminal asker on `terminal` (null: headless).
ConsultationResult Consult(const KnowledgeBase& kb, const ConsultOptions& options,
                           const AnswersFile* answers, const ObservationSource* observations,
                           const TerminalIo* terminal);

}  // namespace divelab::advise
