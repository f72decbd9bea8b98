#include "advise/consultation.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <istream>
#include <map>
#include <ostream>
#include <set>
#include <sstream>

#include "advise/render.h"
#include "advise/terminal.h"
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

namespace {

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
class Engine final : public ConsultationView {
 public:
  Engine(const KnowledgeBase& kb, const ConsultOptions& options, const AnswersFile* answers,
         const ObservationSource* observations, Asker* asker, std::vector<GivenAnswer>& given,
         bool trace)
      : kb_(kb),
        options_(options),
        answers_(answers),
        observations_(observations),
        asker_(asker),
        given_(given),
        trace_(trace) {}

  // ---- what the asker may ask (ConsultationView) ------------------------------

  const KnowledgeBase& kb() const override { return kb_; }
  std::vector<std::pair<std::string, Truth>> Established() const override {
    std::vector<std::pair<int, std::string>> order;
    for (const auto& [id, state] : known_) {
      if (state.value != Truth::kUnknown) order.emplace_back(state.order, id);
    }
    std::sort(order.begin(), order.end());
    std::vector<std::pair<std::string, Truth>> out;
    for (const auto& [n, id] : order) out.emplace_back(id, known_.at(id).value);
    return out;
  }
  std::string How(const std::string& fact) const override {
    std::set<std::string> visited;
    return How(fact, 0, visited);
  }
  std::vector<const Event*> ChangeableAnswers() const override {
    std::vector<const Event*> answers;
    for (const auto& e : result_.events) {
      if ((e.kind == Event::Kind::kAnswer && e.origin != AnswerOrigin::kRule) ||
          e.kind == Event::Kind::kFault) {
        answers.push_back(&e);
      }
    }
    return answers;
  }
  bool ToggleTrace() override {
    trace_ = !trace_;
    return trace_;
  }
  void Record(const std::string& what, const std::string& text) override {
    Event e;
    e.kind = Event::Kind::kNote;
    e.module = module_;
    e.fact = what;
    e.detail = text;
    result_.events.push_back(std::move(e));
  }
  [[noreturn]] void Change(GivenAnswer edit, const std::string& description) override {
    throw ChangeRequested{std::move(edit), description};
  }
  [[noreturn]] void Quit() override { throw QuitRequested{}; }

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
  Asker* asker_;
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
    if (asker_ != nullptr) asker_->Show(text);
  }

  void Note(const std::string& text) {
    Event e;
    e.kind = Event::Kind::kNote;
    e.module = module_;
    e.detail = text;
    result_.events.push_back(std::move(e));
    Say(WrapText(text, 0));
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
      std::vector<std::string> unknown;
      for (const auto& [id, state] : known_) {
        if (state.is_question && state.value == Truth::kUnknown) unknown.push_back(id);
      }
      // (Answers still missing stop a headless run first: they are listed.)
      if (!pending_menu_ && module == kb_.start_module() && !unknown.empty() &&
          result_.missing.empty()) {
        // The start module settles what the dive was (its position); the
        // fault modules do not need it settled to find what went wrong, and
        // an unknown answer there must not cost the coach every advice.
        Note(
            fmt::format("Module {} could not be settled (unknown: {}); the fault modules go on "
                        "without it.",
                        m->id, fmt::join(unknown, ", ")));
        pending_menu_ = true;
      }
      if (!pending_menu_) {
        result_.status = ConsultationStatus::kNoConclusion;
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
        Say(WrapText("Conflict on `" + q.id + "`: " + conflict.detail, 0));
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
        Note(fmt::format(
            "The video's answer to `{}` ({}) is not used: its confidence {:.2f} is "
            "below advise.min_observation_confidence = {:.2f}.",
            q.id, TruthName(observation->value),
            // Rounded down, so that 0.499 does not print as the
            // floor it fell short of.
            std::floor(observation->confidence * 100) / 100, options_.min_observation_confidence));
      }
      if (asker_ != nullptr) {
        asking_ = q.id;
        state.value = asker_->Ask(q, *this);
        asking_.clear();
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
    } else if (asker_ != nullptr) {
      fault = asker_->ChooseFault(offered, *this);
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
  std::string Why() const override {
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
  if (terminal == nullptr) return RunConsultation(kb, options, answers, observations, nullptr);
  TerminalAsker asker(*terminal);
  return RunConsultation(kb, options, answers, observations, &asker);
}

namespace {

// The observations with one more question answered, as surely as a coach
// would answer it (the answers file, which comes first, did not).
class WithOneAnswer : public ObservationSource {
 public:
  WithOneAnswer(const ObservationSource* base, std::string fact, Truth value)
      : base_(base), fact_(std::move(fact)), value_(value) {}
  std::optional<Observation> Find(std::string_view fact) const override {
    if (fact != fact_) return base_ != nullptr ? base_->Find(fact) : std::nullopt;
    Observation o;
    o.fact = fact_;
    o.value = value_;
    o.where = "assumed, to see whether it decides the advice";
    return o;
  }

 private:
  const ObservationSource* base_;
  std::string fact_;
  Truth value_;
};

}  // namespace

std::vector<DecidingQuestion> DecidingQuestions(const KnowledgeBase& kb,
                                                const ConsultOptions& options,
                                                const AnswersFile* answers,
                                                const ObservationSource* observations,
                                                const ConsultationResult& result) {
  std::vector<std::string> open;
  for (const auto& e : result.events) {
    if (IsOpenQuestion(e) && std::find(open.begin(), open.end(), e.fact) == open.end())
      open.push_back(e.fact);
  }
  ConsultOptions headless = options;
  headless.unknown_ok = true;
  headless.trace = false;
  std::vector<DecidingQuestion> out;
  for (const auto& fact : open) {
    auto concludes = [&](Truth value) {
      const WithOneAnswer assumed(observations, fact, value);
      return RunConsultation(kb, headless, answers, &assumed, nullptr).final_conclusion;
    };
    DecidingQuestion q{fact, concludes(Truth::kTrue), concludes(Truth::kFalse)};
    if (q.if_yes == result.final_conclusion && q.if_no == result.final_conclusion) continue;
    if (const auto seen = observations != nullptr ? observations->Find(fact) : std::nullopt) {
      q.video_leans = seen->value;
      q.video_confidence = seen->confidence;
    }
    out.push_back(std::move(q));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const DecidingQuestion& a, const DecidingQuestion& b) {
                     const bool a_seen = a.video_leans != Truth::kUnknown,
                                b_seen = b.video_leans != Truth::kUnknown;
                     if (a_seen != b_seen) return a_seen;
                     return a_seen && a.video_confidence > b.video_confidence;
                   });
  return out;
}

ConsultationResult RunConsultation(const KnowledgeBase& kb, const ConsultOptions& options,
                                   const AnswersFile* answers,
                                   const ObservationSource* observations, Asker* asker) {
  CheckConsultOptions(options, kb);
  std::vector<GivenAnswer> given;
  std::vector<std::string> changes;
  bool trace = options.trace;
  while (true) {
    Engine engine(kb, options, answers, observations, asker, given, trace);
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
      if (asker != nullptr) {
        asker->Show("\nAnswer changed (" + change.description +
                    "). Going through the consultation again with the edited answers.\n");
      }
    }
  }
}

}  // namespace divelab::advise
