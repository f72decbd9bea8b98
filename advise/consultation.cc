#include "advise/consultation.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <istream>
#include <map>
#include <ostream>
#include <set>
#include <sstream>

#include "core/error.h"

namespace divelab::advise {

const char* AnswerOriginName(AnswerOrigin origin) {
  switch (origin) {
    case AnswerOrigin::kGiven:
      return "given";
    case AnswerOrigin::kCommandLine:
      return "command_line";
    case AnswerOrigin::kAnswersFile:
      return "answers_file";
    case AnswerOrigin::kObservation:
      return "observation";
    case AnswerOrigin::kTerminal:
      return "terminal";
    case AnswerOrigin::kRule:
      return "rule";
    case AnswerOrigin::kDefault:
      return "default";
    case AnswerOrigin::kUnknownOk:
      return "unknown_ok";
    case AnswerOrigin::kMissing:
      return "missing";
  }
  return "unknown";
}

const char* StatusName(ConsultationStatus status) {
  switch (status) {
    case ConsultationStatus::kConcluded:
      return "concluded";
    case ConsultationStatus::kNoConclusion:
      return "no_conclusion";
    case ConsultationStatus::kQuit:
      return "quit";
    case ConsultationStatus::kNeedsAnswers:
      return "needs_answers";
  }
  return "unknown";
}

void CheckConsultOptions(const ConsultOptions& options, const KnowledgeBase& kb) {
  if (!(options.min_observation_confidence >= 0.0 && options.min_observation_confidence <= 1.0)) {
    throw ConfigError(fmt::format("min_observation_confidence {} is outside [0, 1]",
                                  options.min_observation_confidence),
                      {.key = "advise.min_observation_confidence"});
  }
  if (!options.first_fault.empty() && kb.FindModuleByFault(options.first_fault) == nullptr) {
    std::string valid;
    for (const auto& o : kb.menu_options()) valid += (valid.empty() ? "" : ", ") + o;
    throw ConfigError(fmt::format("--fault `{}` is not on the fault menu", options.first_fault),
                      {.key = "--fault"}, "use one of: " + valid);
  }
}

std::string FormatDefinition(const GlossaryEntry& entry) {
  std::string s = fmt::format("{}: {}", entry.term, entry.text);
  if (!entry.illustration.empty()) s += fmt::format(" [illustration: {}]", entry.illustration);
  return s;
}

namespace {

// Word-wraps `text` to `width` columns with `indent` spaces on every line.
std::string Wrap(std::string_view text, std::size_t indent, std::size_t width = 78) {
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

struct QuitRequested {};
struct ChangeRequested {
  GivenAnswer edit;
  std::string description;
};

// The state of one fact during a run.
struct FactState {
  Truth value = Truth::kUnknown;
  bool is_question = false;
  AnswerOrigin origin = AnswerOrigin::kTerminal;
  std::string detail;
  std::optional<Observation> observation;
  const Rule* rule = nullptr;  // the rule that established a conclusion
  std::string module;
  int order = 0;
};

void AppendUnique(std::vector<std::string>& list, const std::vector<std::string>& items) {
  for (const auto& i : items) {
    if (std::find(list.begin(), list.end(), i) == list.end()) list.push_back(i);
  }
}

Truth Not(Truth t) {
  if (t == Truth::kTrue) return Truth::kFalse;
  if (t == Truth::kFalse) return Truth::kTrue;
  return Truth::kUnknown;
}

// One pass of a consultation over a fixed set of given answers. A change of an
// answer (x) throws ChangeRequested out of Run(); Consult() starts a new pass.
class Engine {
 public:
  Engine(const KnowledgeBase& kb, const ConsultOptions& options, const AnswersFile* answers,
         const ObservationSource* observations, const TerminalIo* terminal,
         std::vector<GivenAnswer>& given, bool trace)
      : kb_(kb),
        options_(options),
        answers_(answers),
        observations_(observations),
        terminal_(terminal),
        given_(given),
        trace_(trace) {}

  bool trace() const { return trace_; }

  ConsultationResult Run() {
    try {
      RunModules();
    } catch (const QuitRequested&) {
      result_.status = ConsultationStatus::kQuit;
      Note("The consultation was stopped at the coach's request.");
    }
    if (result_.status != ConsultationStatus::kQuit && !result_.missing.empty()) {
      result_.status = ConsultationStatus::kNeedsAnswers;
    }
    Finish();
    return std::move(result_);
  }

 private:
  const KnowledgeBase& kb_;
  const ConsultOptions& options_;
  const AnswersFile* answers_;
  const ObservationSource* observations_;
  const TerminalIo* terminal_;
  std::vector<GivenAnswer>& given_;
  bool trace_;

  std::map<std::string, FactState, std::less<>> known_;
  std::vector<const Rule*> rule_stack_;  // rules in progress, outermost first
  std::vector<std::string> goal_stack_;  // conclusions in progress (cycle check)
  std::string asking_;                   // the question being asked now
  std::string module_;
  std::map<std::string, int> visits_;
  std::set<std::string> analysed_faults_;
  bool pending_menu_ = false;
  int fault_choices_ = 0;
  int order_ = 0;
  ConsultationResult result_;

  // ---- output -------------------------------------------------------------

  void Say(const std::string& text) {
    if (terminal_ != nullptr) *terminal_->out << text;
  }

  void Note(const std::string& text) {
    Event e;
    e.kind = Event::Kind::kNote;
    e.module = module_;
    e.detail = text;
    result_.events.push_back(std::move(e));
    Say(Wrap(text, 0));
  }

  void TraceLine(const std::string& text) {
    if (!trace_) return;
    Event e;
    e.kind = Event::Kind::kTrace;
    e.module = module_;
    e.detail = text;
    result_.events.push_back(std::move(e));
    Say("  [trace] " + text + "\n");
  }

  // ---- the consultation ---------------------------------------------------

  void RunModules() {
    std::string module = kb_.start_module();
    while (true) {
      const Module* m = kb_.FindModule(module);
      if (m == nullptr)
        throw Error(fmt::format("module `{}` is not in the knowledge base", module));
      EnterModule(*m);
      pending_menu_ = false;
      std::string established;
      for (const auto& goal : m->goals) {
        if (Evaluate(goal) == Truth::kTrue) {
          established = goal;
          break;
        }
      }
      if (!established.empty()) {
        result_.status = ConsultationStatus::kConcluded;
        result_.final_conclusion = established;
        return;
      }
      if (!pending_menu_) {
        result_.status = ConsultationStatus::kNoConclusion;
        std::vector<std::string> unknown;
        for (const auto& [id, state] : known_) {
          if (state.is_question && state.value == Truth::kUnknown) unknown.push_back(id);
        }
        Note(unknown.empty()
                 ? fmt::format("No conclusion could be reached in module {}.", m->id)
                 : fmt::format("No conclusion could be reached in module {}; unknown answers "
                               "blocked it: {}.",
                               m->id, fmt::join(unknown, ", ")));
        return;
      }
      const std::string fault = ChooseFault();
      if (fault.empty()) {
        result_.status = ConsultationStatus::kNoConclusion;
        return;
      }
      module = kb_.FindModuleByFault(fault)->id;
    }
  }

  void EnterModule(const Module& m) {
    module_ = m.id;
    const int visit = ++visits_[m.id];
    result_.modules.push_back(m.id);
    if (!m.fault.empty() && m.fault != "exit") analysed_faults_.insert(m.fault);
    if (visit > 1) {
      // A module entered again starts afresh on its visit-scoped questions and
      // on everything it concluded from them.
      for (const auto& q : kb_.questions()) {
        if (q.module == m.id && q.visit_scoped) known_.erase(q.id);
      }
      for (const auto& c : kb_.conclusions()) {
        if (c.module == m.id) known_.erase(c.id);
      }
    }
    Event e;
    e.kind = Event::Kind::kModule;
    e.module = m.id;
    e.detail = m.title;
    result_.events.push_back(std::move(e));
    Say(fmt::format("\n== {} ==\n", m.title));
  }

  // ---- backward chaining ----------------------------------------------------

  Truth Evaluate(const std::string& fact) {
    if (const auto it = known_.find(fact); it != known_.end()) return it->second.value;
    if (const Question* q = kb_.FindQuestion(fact)) return Ask(*q);
    const Conclusion* c = kb_.FindConclusion(fact);
    if (c == nullptr) {
      throw Error(fmt::format("the knowledge base uses `{}` but defines no such fact", fact), {},
                  "run `divelab kb lint`");
    }
    if (std::find(goal_stack_.begin(), goal_stack_.end(), fact) != goal_stack_.end()) {
      throw Error(fmt::format("the rules for `{}` depend on it: {} -> {}", fact,
                              fmt::join(goal_stack_, " -> "), fact),
                  {}, "run `divelab kb lint`");
    }
    goal_stack_.push_back(fact);
    Truth result = Truth::kFalse;
    for (const Rule* rule : kb_.RulesConcluding(fact)) {
      rule_stack_.push_back(rule);
      TraceLine(fmt::format("trying rule {} ({}) for: {}", rule->id, rule->label, c->text));
      const Truth t = EvaluateCondition(rule->condition);
      rule_stack_.pop_back();
      if (t == Truth::kTrue) {
        TraceLine(fmt::format("rule {} fires", rule->id));
        goal_stack_.pop_back();
        Establish(*c, *rule);
        return Truth::kTrue;
      }
      TraceLine(fmt::format("rule {} does not fire (its condition is {})", rule->id,
                            t == Truth::kFalse ? "false" : "unknown"));
      if (t == Truth::kUnknown) result = Truth::kUnknown;
    }
    goal_stack_.pop_back();
    FactState state;
    state.value = result;
    state.module = module_;
    state.order = ++order_;
    known_[fact] = state;
    return result;
  }

  Truth EvaluateCondition(const Condition& c) {
    switch (c.kind) {
      case Condition::Kind::kFact:
        return Evaluate(c.fact);
      case Condition::Kind::kNot:
        return Not(EvaluateCondition(c.children.front()));
      case Condition::Kind::kAll: {
        bool unknown = false;
        for (const auto& child : c.children) {
          const Truth t = EvaluateCondition(child);
          if (t == Truth::kFalse) return Truth::kFalse;
          unknown |= t == Truth::kUnknown;
        }
        return unknown ? Truth::kUnknown : Truth::kTrue;
      }
      case Condition::Kind::kAny: {
        bool unknown = false;
        for (const auto& child : c.children) {
          const Truth t = EvaluateCondition(child);
          if (t == Truth::kTrue) return Truth::kTrue;
          unknown |= t == Truth::kUnknown;
        }
        return unknown ? Truth::kUnknown : Truth::kFalse;
      }
    }
    return Truth::kUnknown;
  }

  void Establish(const Conclusion& c, const Rule& rule) {
    FactState state;
    state.value = Truth::kTrue;
    state.rule = &rule;
    state.module = module_;
    state.order = ++order_;
    known_[c.id] = state;
    Event e;
    e.kind = Event::Kind::kConclusion;
    e.module = module_;
    e.fact = c.id;
    e.value = Truth::kTrue;
    e.detail = rule.id;
    e.final_conclusion = c.hypothesis;
    AppendUnique(e.advice, rule.advice);
    AppendUnique(e.advice, c.advice);
    AppendUnique(e.show, rule.show);
    AppendUnique(e.show, c.show);
    for (const auto& a : e.advice) {
      if (const Advice* advice = kb_.FindAdvice(a)) AppendUnique(e.show, advice->show);
    }
    Say(RenderConclusion(kb_, e));
    result_.events.push_back(e);
    for (const auto& f : rule.also_false) {
      if (known_.count(f) != 0) continue;
      FactState implied;
      implied.value = Truth::kFalse;
      implied.is_question = true;
      implied.origin = AnswerOrigin::kRule;
      implied.detail = fmt::format("rule {}", rule.id);
      implied.module = module_;
      implied.order = ++order_;
      known_[f] = implied;
      RecordAnswer(f, implied, f);
    }
    if (c.action == ConclusionAction::kChooseFault) pending_menu_ = true;
  }

 public:
  static std::string RenderConclusion(const KnowledgeBase& kb, const Event& e) {
    const Conclusion* c = kb.FindConclusion(e.fact);
    std::string out =
        "\n" + Wrap(fmt::format("{} (rule {}): {}", e.final_conclusion ? "I conclude" : "I deduce",
                                e.detail, c != nullptr ? c->text : e.fact),
                    0);
    for (const auto& id : e.advice) {
      if (const Advice* a = kb.FindAdvice(id)) out += Wrap(a->text, 4);
    }
    for (const auto& id : e.show) {
      if (const GlossaryEntry* g = kb.FindGlossaryEntry(id)) out += Wrap(FormatDefinition(*g), 4);
    }
    return out;
  }

 private:
  // ---- answers --------------------------------------------------------------

  std::string GivenKey(const Question& q) const {
    if (!q.visit_scoped) return q.id;
    const auto it = visits_.find(q.module);
    return fmt::format("{}@{}", q.id, it == visits_.end() ? 0 : it->second);
  }

  const GivenAnswer* FindGiven(const std::string& key) const {
    for (const auto& g : given_) {
      if (g.fact == key) return &g;
    }
    return nullptr;
  }

  void RecordAnswer(const std::string& fact, const FactState& state, const std::string& key) {
    Event e;
    e.kind = Event::Kind::kAnswer;
    e.module = module_;
    e.fact = fact;
    e.key = key;
    e.value = state.value;
    e.origin = state.origin;
    e.detail = state.detail;
    e.observation = state.observation;
    result_.events.push_back(std::move(e));
  }

  Truth Ask(const Question& q) {
    FactState state;
    state.is_question = true;
    state.module = module_;
    const std::string key = GivenKey(q);
    const std::optional<Observation> observation =
        observations_ != nullptr ? observations_->Find(q.id) : std::nullopt;
    const FileAnswer* file_answer = answers_ != nullptr ? answers_->Find(q.id) : nullptr;
    if (const GivenAnswer* given = FindGiven(key)) {
      state.value = ParseTruth(given->value).value_or(Truth::kUnknown);
      state.origin = AnswerOrigin::kGiven;
      state.detail = "given at the terminal";
      Say(fmt::format("{}\n  -> {} (given earlier)\n", q.text, TruthName(state.value)));
    } else if (file_answer != nullptr) {
      state.value = file_answer->value;
      state.origin = AnswerOrigin::kAnswersFile;
      state.detail = fmt::format("{}:{}", answers_->path(), file_answer->line);
      if (observation && observation->value != file_answer->value) {
        // The coach's explicit answer wins over the measurement; both are kept.
        Event conflict;
        conflict.kind = Event::Kind::kConflict;
        conflict.module = module_;
        conflict.fact = q.id;
        conflict.value = file_answer->value;
        conflict.observation = observation;
        conflict.detail = fmt::format(
            "the answers file ({}) says {} but the video says {} ({}; confidence {:.2f}); the "
            "answers file is used",
            state.detail, TruthName(file_answer->value), TruthName(observation->value),
            observation->evidence.ToString(), observation->confidence);
        result_.events.push_back(conflict);
        Say(Wrap("Conflict on `" + q.id + "`: " + conflict.detail, 0));
      }
      Say(fmt::format("{}\n  -> {} (answers file)\n", q.text, TruthName(state.value)));
    } else if (observation && observation->confidence >= options_.min_observation_confidence) {
      state.value = observation->value;
      state.origin = AnswerOrigin::kObservation;
      state.detail = observation->where;
      state.observation = observation;
      Say(fmt::format("{}\n  -> {} (from the video: {})\n", q.text, TruthName(state.value),
                      observation->evidence.ToString()));
    } else {
      if (observation) {
        Note(
            fmt::format("The video's answer to `{}` ({}) is not used: its confidence {:.2f} is "
                        "below advise.min_observation_confidence = {:.2f}.",
                        q.id, TruthName(observation->value), observation->confidence,
                        options_.min_observation_confidence));
      }
      if (terminal_ != nullptr) {
        state.value = AskAtTerminal(q);
        state.origin = AnswerOrigin::kTerminal;
        state.detail = "answered at the terminal";
        given_.push_back({key, TruthName(state.value)});
      } else if (q.control) {
        state.value = q.default_yes ? Truth::kTrue : Truth::kFalse;
        state.origin = AnswerOrigin::kDefault;
        state.detail = "not in the answers file; the control question's default";
      } else if (options_.unknown_ok) {
        state.value = Truth::kUnknown;
        state.origin = AnswerOrigin::kUnknownOk;
        state.detail = "not answered; taken as unknown (--unknown-ok)";
      } else {
        state.value = Truth::kUnknown;
        state.origin = AnswerOrigin::kMissing;
        state.detail = "not answered";
        if (std::find(result_.missing.begin(), result_.missing.end(), q.id) ==
            result_.missing.end()) {
          result_.missing.push_back(q.id);
        }
      }
    }
    state.order = ++order_;
    known_[q.id] = state;
    RecordAnswer(q.id, state, key);
    return state.value;
  }

  std::string ChooseFault() {
    std::vector<std::string> offered;
    for (const auto& f : kb_.menu_options()) {
      if (kb_.FindModuleByFault(f) == nullptr) continue;
      if (f != "exit" && analysed_faults_.count(f) != 0) continue;
      offered.push_back(f);
    }
    const int n = fault_choices_++;
    const std::string key = fmt::format("fault#{}", n + 1);
    std::string fault;
    AnswerOrigin origin = AnswerOrigin::kTerminal;
    std::string detail;
    ErrorContext where;
    if (const GivenAnswer* given = FindGiven(key)) {
      fault = given->value;
      origin = AnswerOrigin::kGiven;
      detail = "given at the terminal";
    } else if (n == 0 && !options_.first_fault.empty()) {
      fault = options_.first_fault;
      origin = AnswerOrigin::kCommandLine;
      detail = "--fault";
      where.key = "--fault";
    } else if (answers_ != nullptr && static_cast<std::size_t>(n) < answers_->faults().size()) {
      const auto& f = answers_->faults()[static_cast<std::size_t>(n)];
      fault = f.fault;
      origin = AnswerOrigin::kAnswersFile;
      detail = fmt::format("{}:{}", answers_->path(), f.line);
      where = {.file = answers_->path(), .line = f.line};
    } else if (NextAutomaticFault(offered, &fault, &detail)) {
      origin = AnswerOrigin::kObservation;
    } else if (terminal_ != nullptr) {
      fault = AskFaultAtTerminal(offered);
      given_.push_back({key, fault});
      detail = "chosen at the terminal";
    } else if (options_.unknown_ok) {
      Note("No fault was chosen (the answers file lists no more); the consultation ends here.");
      return {};
    } else {
      result_.missing.push_back(fmt::format("fault choice {} (add it to `faults:`)", n + 1));
      return {};
    }
    if (std::find(offered.begin(), offered.end(), fault) == offered.end()) {
      throw Error(fmt::format("fault choice {} is `{}`, which {}", n + 1, fault,
                              kb_.FindModuleByFault(fault) == nullptr
                                  ? "is not on the menu"
                                  : "was already analysed in this consultation"),
                  where, fmt::format("choose one of: {}", fmt::join(offered, ", ")));
    }
    Event e;
    e.kind = Event::Kind::kFault;
    e.module = module_;
    e.fact = fault;
    e.key = key;
    e.origin = origin;
    e.detail = detail;
    result_.events.push_back(std::move(e));
    return fault;
  }

  // The next fault the video suggests that is still on offer.
  bool NextAutomaticFault(const std::vector<std::string>& offered, std::string* fault,
                          std::string* detail) {
    while (automatic_used_ < options_.automatic_faults.size()) {
      const auto& [key, why] = options_.automatic_faults[automatic_used_++];
      if (std::find(offered.begin(), offered.end(), key) == offered.end()) continue;
      *fault = key;
      *detail = "the video: " + why;
      return true;
    }
    return false;
  }
  std::size_t automatic_used_ = 0;

  // ---- the terminal ---------------------------------------------------------

  std::string ReadLine() {
    std::string line;
    if (!std::getline(*terminal_->in, line)) {
      Say("\n(input ended)\n");
      throw QuitRequested{};
    }
    const auto b = line.find_first_not_of(" \t\r");
    const auto e = line.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : line.substr(b, e - b + 1);
  }

  Truth AskAtTerminal(const Question& q) {
    asking_ = q.id;
    while (true) {
      Say(fmt::format("\nIs this true?  {}\n", q.text));
      Say("  y=yes n=no u=unknown w=why h=how t=trace d=definitions x=change an answer q=quit\n> ");
      const std::string reply = ReadLine();
      const char key = reply.empty() ? '\0' : static_cast<char>(std::tolower(reply[0]));
      switch (key) {
        case 'y':
          asking_.clear();
          return Truth::kTrue;
        case 'n':
          asking_.clear();
          return Truth::kFalse;
        case 'u':
          asking_.clear();
          return Truth::kUnknown;
        case 'w':
          Explain("why", Why());
          break;
        case 'h':
          HowAtTerminal();
          break;
        case 't':
          trace_ = !trace_;
          Say(fmt::format("Trace is {}.\n", trace_ ? "on" : "off"));
          break;
        case 'd':
          DefinitionsAtTerminal(q.text, q.terms);
          break;
        case 'x':
          ChangeAtTerminal();
          break;
        case 'q':
          throw QuitRequested{};
        default:
          Say("Please answer y, n or u (or w, h, t, d, x, q).\n");
      }
    }
  }

  // The menu keeps the same numbers throughout (as the 1989 menu did); faults
  // already analysed are marked and refused.
  std::string AskFaultAtTerminal(const std::vector<std::string>& offered) {
    std::vector<std::string> all;
    for (const auto& f : kb_.menu_options()) {
      if (kb_.FindModuleByFault(f) != nullptr) all.push_back(f);
    }
    while (true) {
      Say(fmt::format("\n{}\n", kb_.menu_prompt()));
      for (std::size_t i = 0; i < all.size(); ++i) {
        const bool done = std::find(offered.begin(), offered.end(), all[i]) == offered.end();
        Say(fmt::format("  {}. {}{}\n", i + 1, kb_.FindModuleByFault(all[i])->menu_label,
                        done ? "  (already analysed)" : ""));
      }
      Say("Enter a number or a fault name (w=why x=change an answer q=quit)\n> ");
      const std::string reply = ReadLine();
      std::string chosen;
      for (std::size_t i = 0; i < all.size(); ++i) {
        if (reply == std::to_string(i + 1) || reply == all[i]) chosen = all[i];
      }
      if (!chosen.empty()) {
        if (std::find(offered.begin(), offered.end(), chosen) != offered.end()) return chosen;
        Say("That fault was already analysed in this consultation; choose another.\n");
      } else if (reply == "w") {
        Explain("why",
                "Each fault has its own module of rules; the one you choose decides which "
                "causes are looked for next. Answers already given are reused.\n");
      } else if (reply == "x") {
        ChangeAtTerminal();
      } else if (reply == "q") {
        throw QuitRequested{};
      } else {
        Say("Please enter one of the numbers shown.\n");
      }
    }
  }

  // Shows an explanation and keeps it in the transcript.
  void Explain(const std::string& what, const std::string& text) {
    Event e;
    e.kind = Event::Kind::kNote;
    e.module = module_;
    e.fact = what;
    e.detail = text;
    result_.events.push_back(std::move(e));
    Say(text);
  }

  void DefinitionsAtTerminal(const std::string& text, const std::vector<std::string>& terms) {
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
    Say(
        fmt::format("Terms in this question: {}\nWhich term? (Enter for all of them, or type any "
                    "term)\n> ",
                    listed.empty() ? "none" : listed));
    const std::string word = ReadLine();
    std::string shown;
    if (word.empty()) {
      for (const auto* g : entries) shown += Wrap(FormatDefinition(*g), 2);
    } else if (const auto* g = kb_.LookupTerm(word)) {
      shown = Wrap(FormatDefinition(*g), 2);
    } else {
      std::string all;
      for (const auto& g : kb_.glossary()) all += (all.empty() ? "" : ", ") + g.term;
      shown = Wrap(fmt::format("No definition of `{}`. Defined terms: {}.", word, all), 2);
    }
    if (shown.empty()) shown = "  (no terms to define)\n";
    Explain("definitions", shown);
  }

  void HowAtTerminal() {
    std::vector<std::pair<int, std::string>> established;
    for (const auto& [id, state] : known_) {
      if (state.value != Truth::kUnknown) established.emplace_back(state.order, id);
    }
    std::sort(established.begin(), established.end());
    if (established.empty()) {
      Say("Nothing is established yet.\n");
      return;
    }
    Say("Established so far:\n");
    for (std::size_t i = 0; i < established.size(); ++i) {
      const auto& id = established[i].second;
      Say(fmt::format("  {}. [{}] {}\n", i + 1, TruthName(known_.at(id).value), kb_.FactText(id)));
    }
    Say("Which one? (number or fact id)\n> ");
    const std::string reply = ReadLine();
    std::string fact;
    for (std::size_t i = 0; i < established.size(); ++i) {
      if (reply == std::to_string(i + 1) || reply == established[i].second) {
        fact = established[i].second;
      }
    }
    if (fact.empty()) {
      Say("Not one of the facts listed.\n");
      return;
    }
    std::set<std::string> visited;
    Explain("how", How(fact, 0, visited));
  }

  void ChangeAtTerminal() {
    std::vector<const Event*> answers;
    for (const auto& e : result_.events) {
      if ((e.kind == Event::Kind::kAnswer && e.origin != AnswerOrigin::kRule) ||
          e.kind == Event::Kind::kFault) {
        answers.push_back(&e);
      }
    }
    if (answers.empty()) {
      Say("There are no answers to change yet.\n");
      return;
    }
    Say("Answers so far:\n");
    for (std::size_t i = 0; i < answers.size(); ++i) {
      const Event& e = *answers[i];
      if (e.kind == Event::Kind::kFault) {
        Say(fmt::format("  {}. fault chosen: {} ({})\n", i + 1, e.fact, e.detail));
      } else {
        Say(fmt::format("  {}. {} -> {} ({})\n", i + 1, kb_.FactText(e.fact), TruthName(e.value),
                        AnswerOriginName(e.origin)));
      }
    }
    Say("Which answer? (number, Enter to cancel)\n> ");
    const std::string reply = ReadLine();
    const Event* chosen = nullptr;
    for (std::size_t i = 0; i < answers.size(); ++i) {
      if (reply == std::to_string(i + 1)) chosen = answers[i];
    }
    if (chosen == nullptr) {
      Say("No answer changed.\n");
      return;
    }
    if (chosen->kind == Event::Kind::kFault) {
      Say(fmt::format("New fault ({})\n> ", fmt::join(kb_.menu_options(), ", ")));
      const std::string fault = ReadLine();
      if (kb_.FindModuleByFault(fault) == nullptr) {
        Say("Not a fault on the menu; no answer changed.\n");
        return;
      }
      throw ChangeRequested{{chosen->key, fault},
                            fmt::format("{}: {} -> {}", chosen->key, chosen->fact, fault)};
    }
    Say("New answer (y, n or u)\n> ");
    const auto value = ParseTruth(ReadLine());
    if (!value) {
      Say("Not y, n or u; no answer changed.\n");
      return;
    }
    throw ChangeRequested{
        {chosen->key, TruthName(*value)},
        fmt::format("{}: {} -> {}", chosen->fact, TruthName(chosen->value), TruthName(*value))};
  }

  // ---- explanations ---------------------------------------------------------

  std::string LeafStatus(const std::string& fact) const {
    if (fact == asking_) return "<- asking now";
    const auto it = known_.find(fact);
    if (it == known_.end()) return "not yet known";
    return TruthName(it->second.value);
  }

  void RenderCondition(const Condition& c, int indent, std::string& out) const {
    const std::string pad(static_cast<std::size_t>(indent), ' ');
    switch (c.kind) {
      case Condition::Kind::kFact:
        out +=
            fmt::format("{}[{}] {} ({})\n", pad, LeafStatus(c.fact), kb_.FactText(c.fact), c.fact);
        return;
      case Condition::Kind::kNot:
        out += pad + "NOT\n";
        RenderCondition(c.children.front(), indent + 2, out);
        return;
      case Condition::Kind::kAll:
      case Condition::Kind::kAny:
        out += pad + (c.kind == Condition::Kind::kAll ? "ALL of:\n" : "ANY of:\n");
        for (const auto& child : c.children) RenderCondition(child, indent + 2, out);
        return;
    }
  }

 public:
  std::string Why() const {
    if (rule_stack_.empty()) return "No rule is being tried at the moment.\n";
    const Rule& r = *rule_stack_.back();
    std::string out = fmt::format(
        "I am trying rule {} ({}) of module {}. It concludes\n  \"{}\"\nwhen this holds (known "
        "values in brackets; `not yet known` is what remains):\n",
        r.id, r.label, r.module, kb_.FactText(r.concludes));
    RenderCondition(r.condition, 2, out);
    for (std::size_t i = rule_stack_.size() - 1; i-- > 0;) {
      const Rule& outer = *rule_stack_[i];
      out += fmt::format("That is needed by rule {} ({}), which concludes \"{}\".\n", outer.id,
                         outer.label, kb_.FactText(outer.concludes));
    }
    out += fmt::format("The goal of module {} is \"{}\".\n", module_,
                       kb_.FactText(kb_.FindModule(module_)->goals.front()));
    return out;
  }

  std::string How(const std::string& fact, int indent, std::set<std::string>& visited) const {
    const std::string pad(static_cast<std::size_t>(indent), ' ');
    const auto it = known_.find(fact);
    if (it == known_.end()) return fmt::format("{}{}: not established\n", pad, fact);
    const FactState& s = it->second;
    std::string out = fmt::format("{}\"{}\" is {}", pad, kb_.FactText(fact), TruthName(s.value));
    if (s.is_question) {
      out += fmt::format(": {} ({})", AnswerOriginName(s.origin), s.detail);
      if (s.observation) out += "; " + s.observation->evidence.ToString();
      return out + "\n";
    }
    if (!visited.insert(fact).second) return out + " (explained above)\n";
    if (s.rule != nullptr) {
      out += fmt::format(", by rule {} ({}) because:\n", s.rule->id, s.rule->label);
      RenderCondition(s.rule->condition, indent + 2, out);
      ExplainConclusionLeaves(s.rule->condition, indent + 4, visited, out);
      return out;
    }
    out += ": no rule concluding it fired:\n";
    for (const Rule* r : kb_.RulesConcluding(fact)) {
      out += fmt::format("{}  rule {} ({}):\n", pad, r->id, r->label);
      RenderCondition(r->condition, indent + 4, out);
    }
    return out;
  }

 private:
  void ExplainConclusionLeaves(const Condition& c, int indent, std::set<std::string>& visited,
                               std::string& out) const {
    if (c.kind == Condition::Kind::kFact) {
      if (kb_.FindConclusion(c.fact) != nullptr && known_.count(c.fact) != 0) {
        out += How(c.fact, indent, visited);
      }
      return;
    }
    for (const auto& child : c.children) ExplainConclusionLeaves(child, indent, visited, out);
  }

  // ---- results --------------------------------------------------------------

  nlohmann::json ConditionJson(const Condition& c, std::set<std::string>& visited) const {
    switch (c.kind) {
      case Condition::Kind::kFact: {
        nlohmann::json leaf = {{"fact", c.fact}};
        const auto it = known_.find(c.fact);
        if (it == known_.end()) {
          leaf["evaluated"] = false;
        } else {
          leaf["value"] = TruthName(it->second.value);
          if (!it->second.is_question) leaf["proof"] = ProofJson(c.fact, visited);
        }
        return leaf;
      }
      case Condition::Kind::kNot:
        return {{"not", ConditionJson(c.children.front(), visited)}};
      case Condition::Kind::kAll:
      case Condition::Kind::kAny: {
        nlohmann::json list = nlohmann::json::array();
        for (const auto& child : c.children) list.push_back(ConditionJson(child, visited));
        return {{c.kind == Condition::Kind::kAll ? "all" : "any", list}};
      }
    }
    return {};
  }

  nlohmann::json ProofJson(const std::string& fact, std::set<std::string>& visited) const {
    const FactState& s = known_.at(fact);
    nlohmann::json proof = {{"fact", fact}, {"value", TruthName(s.value)}};
    if (!visited.insert(fact).second) {
      proof["see"] = "proved above";
      return proof;
    }
    if (s.rule != nullptr) {
      proof["rule"] = s.rule->id;
      proof["condition"] = ConditionJson(s.rule->condition, visited);
    } else {
      nlohmann::json failed = nlohmann::json::array();
      for (const Rule* r : kb_.RulesConcluding(fact)) {
        failed.push_back({{"rule", r->id}, {"condition", ConditionJson(r->condition, visited)}});
      }
      proof["rules_not_fired"] = failed;
    }
    return proof;
  }

  void Finish() {
    std::vector<std::pair<int, std::string>> ordered;
    for (const auto& [id, state] : known_) ordered.emplace_back(state.order, id);
    std::sort(ordered.begin(), ordered.end());
    result_.facts = nlohmann::json::array();
    result_.proofs = nlohmann::json::object();
    for (const auto& [order, id] : ordered) {
      const FactState& s = known_.at(id);
      nlohmann::json f = {{"id", id},
                          {"kind", s.is_question ? "question" : "conclusion"},
                          {"text", kb_.FactText(id)},
                          {"value", TruthName(s.value)},
                          {"module", s.module}};
      if (s.is_question) {
        f["source"] = AnswerOriginName(s.origin);
        f["detail"] = s.detail;
        if (s.observation) {
          const auto& ev = s.observation->evidence;
          nlohmann::json evidence = {{"metric", ev.metric}};
          if (ev.value) evidence["value"] = *ev.value;
          if (ev.threshold) evidence["threshold"] = *ev.threshold;
          if (ev.time_s) evidence["time_s"] = *ev.time_s;
          if (ev.frame) evidence["frame"] = *ev.frame;
          f["evidence"] = evidence;
          f["confidence"] = s.observation->confidence;
        }
      } else if (s.rule != nullptr) {
        f["source"] = "rule";
        f["rule"] = s.rule->id;
      } else {
        f["source"] = "no rule fired";
      }
      result_.facts.push_back(f);
      if (!s.is_question && s.value == Truth::kTrue) {
        std::set<std::string> visited;
        result_.proofs[id] = ProofJson(id, visited);
      }
    }
  }
};

}  // namespace

ConsultationResult Consult(const KnowledgeBase& kb, const ConsultOptions& options,
                           const AnswersFile* answers, const ObservationSource* observations,
                           const TerminalIo* terminal) {
  CheckConsultOptions(options, kb);
  std::vector<GivenAnswer> given;
  std::vector<std::string> changes;
  bool trace = options.trace;
  while (true) {
    Engine engine(kb, options, answers, observations, terminal, given, trace);
    try {
      ConsultationResult result = engine.Run();
      result.changes = changes;
      return result;
    } catch (const ChangeRequested& change) {
      // Replace (or add) the edited answer and run the whole consultation
      // again: the same answers always give the same questions and conclusions.
      auto it = std::find_if(given.begin(), given.end(),
                             [&](const GivenAnswer& g) { return g.fact == change.edit.fact; });
      if (it != given.end()) {
        *it = change.edit;
      } else {
        given.push_back(change.edit);
      }
      changes.push_back(change.description);
      trace = engine.trace();
      if (terminal != nullptr) {
        *terminal->out << "\nAnswer changed (" << change.description
                       << "). Going through the consultation again with the edited answers.\n";
      }
    }
  }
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
        out += fmt::format("Q{:<3} {}\n", ++question, kb.FactText(e.fact));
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
        out += Engine::RenderConclusion(kb, e);
        break;
      case Event::Kind::kConflict:
        out += Wrap("CONFLICT on " + e.fact + ": " + e.detail, 0);
        break;
      case Event::Kind::kTrace:
        out += "  [trace] " + e.detail + "\n";
        break;
      case Event::Kind::kNote:
        if (e.fact.empty()) {
          out += Wrap(e.detail, 0);
        } else {
          out += fmt::format("(you asked: {})\n{}", e.fact, e.detail);
        }
        break;
    }
  }
  out += "\nSummary\n";
  if (!result.final_conclusion.empty()) {
    out += Wrap("Conclusion: " + kb.FactText(result.final_conclusion), 2);
  } else {
    out += "  No final conclusion.\n";
  }
  for (const auto& e : result.events) {
    const Conclusion* c = kb.FindConclusion(e.fact);
    if (e.kind == Event::Kind::kConclusion && !e.final_conclusion && c != nullptr &&
        c->action == ConclusionAction::kNone) {
      out += Wrap("Found: " + kb.FactText(e.fact), 2);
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
  return j;
}

}  // namespace divelab::advise
