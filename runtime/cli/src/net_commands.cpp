// tasknet statespace | analyse | export: the analysis engine on one net file.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "commands.hpp"
#include "console.hpp"
#include "engine_options.hpp"
#include "slurm_simulation.hpp"
#include "sweep_plot.hpp"
#include "tasknet/analysis/analyse.hpp"
#include "tasknet/analysis/export.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/analysis/net_io.hpp"
#include "tasknet/analysis/queries.hpp"
#include "tasknet/analysis/symmetry.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/launch/lint.hpp"
#include "tasknet/statistical/exact_attempt.hpp"
#include "tasknet/team_options/team_options.hpp"

namespace tasknet::runtime::cli {
namespace {

using namespace tasknet::analysis;

struct NetOptions {
  std::string file;
  double default_rate = 1.0;
  std::uint64_t max_states = 0;
  std::optional<std::size_t> max_memory;  // unset: automatic_memory_budget()
  unsigned threads = 0;
  bool quiet = false;
  bool strict = false;  // warnings are errors
  std::vector<std::string> sets;
};

void add_net_options(CLI::App* sub, NetOptions& o) {
  sub->add_flag("--strict", o.strict,
                "Warnings are errors: a reader's warning (an unknown PNML element, ...) stops with "
                "exit 1; lint: any finding exits 1");
  sub->add_option(
         "net", o.file,
         "A scenario (format tasknet-scenario/1), a TaskNet net (.yaml) or PNML (ISO P/T or PIPE)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--set", o.sets,
                  "Scenario override KEY=VALUE: comm.loss, comm.delay_rate, comm.success_rate, "
                  "comm.failure_rate, comm.delay_stages, comm.burst, comm.semantics, "
                  "comm.model, rates.MODEL.TRANSITION, weights.MODEL.TRANSITION, robots, or a "
                  "variant (case=B); "
                  "repeatable. analyse: KEY=A:B:STEP or KEY=A,B,C sweeps the key; several such "
                  "keys sweep every combination (a table, one column per key)");
  sub->add_option(
         "--robots",
         [&o](const CLI::results_t& r) {
           o.sets.push_back("robots=" + r[0]);
           return true;
         },
         "Number of robots of a template scenario (the same as --set robots=N)")
      ->check(CLI::Range(1, 64));
  sub->add_option("--default-rate", o.default_rate,
                  "Rate given to the transitions of a P/T net, which carries no timing")
      ->capture_default_str();
  sub->add_option("--max-states", o.max_states,
                  "Stop exploring beyond this many markings (0: no limit)")
      ->check(tasknet::unsigned_check<CLI::Validator>("a number of markings"));
  sub->add_option("--max-memory", o.max_memory,
                  "Stop exploring once the markings, their index and edges take this much memory "
                  "(e.g. 512M, 8G; 0: no limit; default: 3/4 of the machine's memory, or half of "
                  "ulimit -v where lower)")
      ->transform(CLI::AsSizeValue(false))
      // Added last, run first: "-5M" is said as negative, not as a size that overflows.
      ->transform(CLI::Validator(
          [](std::string& v) {
            return v.find('-') == std::string::npos ? "" : "a size is not negative: '" + v + "'";
          },
          "SIZE"));
  sub->add_option("--threads", o.threads,
                  "Threads of the state-space exploration (0: one per core); the states are "
                  "numbered the same on any number")
      ->capture_default_str();
  sub->add_flag("-q,--quiet,--no-progress", o.quiet, "No progress output on stderr");
}

// A net file, or a scenario expanded into its net (with its measures and thesis checks).
struct Loaded {
  std::optional<ScenarioNet> scenario;
  std::optional<Scenario> spec;
  std::optional<Net> plain;
  const Net& net() const { return scenario ? scenario->expanded.net : *plain; }
};

Loaded load(const NetOptions& o) {
  if (!(o.default_rate > 0)) throw InputError({"--default-rate", 0}, "must be > 0");
  Loaded loaded;
  if (is_scenario_file(o.file)) {
    loaded.spec = load_scenario(o.file, o.sets);
    loaded.scenario = build_scenario(*loaded.spec);
    return loaded;
  }
  if (!o.sets.empty())
    throw InputError({"--set", 0}, "--set applies to scenarios; '" + o.file + "' is a net");
  WarningPolicy warnings(o.strict);
  NetReadOptions read;
  read.default_rate = o.default_rate;
  read.warnings = &warnings;
  loaded.plain = read_net_file(o.file, read);
  return loaded;
}

ExplorationOptions exploration_options(const NetOptions& o, const CommandContext& ctx,
                                       ProgressLine& line, FiringRule rule) {
  ExplorationOptions e;
  e.rule = rule;
  e.max_states = o.max_states;
  e.max_bytes = o.max_memory ? *o.max_memory : automatic_memory_budget();
  e.threads = o.threads;
  e.cancel = &ctx.interrupted;
  e.progress = [&line](const ExplorationProgress& p) {
    line.update("exploring: " + human_count(static_cast<double>(p.states)) + "markings (" +
                human_count(static_cast<double>(p.tangible)) + "tangible expanded), " +
                human_count(static_cast<double>(p.edges)) + "edges, " +
                human_count(static_cast<double>(p.states) / std::max(p.seconds, 1e-9)) +
                "markings/s, " + human_bytes(static_cast<double>(resident_bytes())) +
                " resident, " + fixed(p.seconds, 1) + " s");
  };
  return e;
}

std::string transitions_text(const Net& net, const std::vector<TransitionIndex>& ts,
                             std::size_t limit = 30) {
  std::string out;
  for (std::size_t i = 0; i < ts.size() && i < limit; ++i)
    out += (i ? " " : "") + net.transition(ts[i]).id;
  if (ts.size() > limit) out += " … (" + std::to_string(ts.size()) + " transitions)";
  return out.empty() ? "(the initial marking)" : out;
}

// The marked places a reader cares about: true predicates and marked actions, tasks and memory
// (negated predicates and complement places are implied).
std::string marking_text(const Net& net, const Marking& m, std::size_t limit = 12) {
  std::string out;
  std::size_t shown = 0, marked = 0;
  for (PlaceIndex p = 0; p < m.size(); ++p) {
    if (!m[p]) continue;
    const Place& place = net.place(p);
    if (place.parsed.negated || place.label.rfind("NOT_", 0) == 0) continue;
    ++marked;
    if (shown >= limit) continue;
    out += (shown++ ? " " : "") + net.place(p).id + (m[p] == 1 ? "" : "=" + std::to_string(m[p]));
  }
  if (marked > shown) out += " … (" + std::to_string(marked) + " marked places)";
  return "[" + out + "]";
}

// Why an exploration stopped short of its end, or nothing when it did not; with the exit status.
// `bytes`: what the state space took when it stopped.
// "1 marking", "42 markings".
std::string markings_text(std::size_t n) {
  return std::to_string(n) + (n == 1 ? " marking" : " markings");
}

std::optional<int> report_incomplete_exploration(const StateSpace& g, std::size_t bytes,
                                                 ExplorationStatus status, std::size_t max_bytes) {
  if (status == ExplorationStatus::kCancelled) {
    std::fprintf(stderr, "tasknet: interrupted after %s\n", markings_text(g.size()).c_str());
    return kInterrupted;
  }
  if (status == ExplorationStatus::kLimitReached) {
    std::fprintf(stderr, "tasknet: error: more than %s; raise --max-states\n",
                 markings_text(g.size() - 1).c_str());
    return kIncomplete;
  }
  if (status == ExplorationStatus::kMemoryLimit) {
    const std::string each = human_bytes(static_cast<double>(bytes) /
                                         static_cast<double>(std::max<std::size_t>(g.size(), 1)));
    if (max_bytes && bytes > max_bytes)
      std::fprintf(stderr,
                   "tasknet: error: the state space passed its memory limit of %s after %s (%s "
                   "per marking with its index and edges); raise --max-memory\n",
                   human_bytes(static_cast<double>(max_bytes)).c_str(),
                   markings_text(g.size()).c_str(), each.c_str());
    else
      std::fprintf(stderr,
                   "tasknet: error: the system refused more memory at %s, after %s (%s per "
                   "marking with its index and edges); give the process more memory\n",
                   human_bytes(static_cast<double>(bytes)).c_str(), markings_text(g.size()).c_str(),
                   each.c_str());
    return kIncomplete;
  }
  return std::nullopt;
}

int report_exploration_failure(const Net& net, const AnalysisResult& r, std::size_t max_bytes) {
  if (r.cancelled)  // also by a solver: the exploration may be complete
    return *report_incomplete_exploration(r.graph, r.graph_bytes, ExplorationStatus::kCancelled,
                                          max_bytes);
  if (const auto code = report_incomplete_exploration(r.graph, r.graph_bytes, r.status, max_bytes))
    return *code;
  if (r.status == ExplorationStatus::kUnbounded) {
    std::printf("the net is unbounded: place '%s' grows without limit\n",
                net.place(r.unbounded->place).id.c_str());
    std::printf("  reach:  %s\n", transitions_text(net, r.unbounded->prefix).c_str());
    std::printf("  repeat: %s\n", transitions_text(net, r.unbounded->pump).c_str());
    if (r.coverability) {
      std::printf("coverability tree (Alg. B.1.1): %zu nodes%s\n", r.coverability->nodes.size(),
                  r.coverability->truncated ? " (truncated)" : "");
      std::printf("bounds:");
      for (PlaceIndex p = 0; p < net.place_count(); ++p) {
        const Tokens b = r.coverability->place_bounds[p];
        std::printf(" %s=%s", net.place(p).id.c_str(),
                    b == kOmega ? "ω" : std::to_string(b).c_str());
      }
      std::printf("\n");
    }
    return kIncomplete;
  }
  return kOk;
}

// ----------------------------------------------------------------------------------- statespace

struct StatespaceOptions {
  NetOptions net;
  bool gspn = false, pt = false;
};

int run_statespace(const StatespaceOptions& o, const CommandContext& ctx) {
  const Loaded loaded = load(o.net);
  const Net& net = loaded.net();
  ProgressLine line(!o.net.quiet);
  AnalysisRequest request;
  if (o.gspn && o.pt) throw InputError({"--pt", 0}, "give --gspn or --pt, not both");
  // A scenario is a GSPN (the net the analyser solves); a net file is counted as the Model
  // Checking Contest does, with the untimed P/T rule.
  const bool gspn = o.gspn || (!o.pt && loaded.scenario.has_value());
  request.exploration = exploration_options(
      o.net, ctx, line, gspn ? FiringRule::kGspn : FiringRule::kPlaceTransition);
  request.qualitative = false;
  request.semiflows = false;
  request.steady = false;
  AnalysisResult r = analyse(net, request);
  line.finish();
  if (int code = report_exploration_failure(net, r, request.exploration.max_bytes); code != kOk)
    return code;
  const StateSpace& g = r.graph;
  Tokens max_place = 0;
  for (Tokens b : g.max_tokens_per_place()) max_place = std::max(max_place, b);
  std::printf("STATE_SPACE STATES %zu TECHNIQUES EXPLICIT\n", g.size());
  std::printf("STATE_SPACE TRANSITIONS %llu TECHNIQUES EXPLICIT\n",
              static_cast<unsigned long long>(g.edge_count()));
  std::printf("STATE_SPACE MAX_TOKEN_IN_PLACE %u TECHNIQUES EXPLICIT\n", max_place);
  std::printf("STATE_SPACE MAX_TOKEN_PER_MARKING %llu TECHNIQUES EXPLICIT\n",
              static_cast<unsigned long long>(g.max_tokens_per_marking()));
  if (!o.net.quiet)
    std::fprintf(
        stderr, "explored in %.2f s (%s markings/s, %.1f B/marking with its index and edges)\n",
        r.exploration_seconds,
        human_count(static_cast<double>(g.size()) / std::max(r.exploration_seconds, 1e-9)).c_str(),
        static_cast<double>(r.graph_bytes) /
            static_cast<double>(std::max<std::size_t>(g.size(), 1)));
  return kOk;
}

// ----------------------------------------------------------------------------------- analyse

struct AnalyseOptions {
  NetOptions net;
  std::vector<std::string> measures;
  std::vector<std::string> queries;
  std::vector<std::string> property_files;
  bool steady = false;
  bool largest_class = false;
  std::string times;
  std::string json;
  std::string plot;  // a sweep's SVG
  std::string method = "auto";
  double tolerance = 1e-12;
  std::string relaxation = "auto";
  double epsilon = 1e-10;
  std::size_t max_iterations = 200000;
  bool no_semiflows = false;
  bool no_symmetry = false;
  bool one_order = false;
  EngineOptions engine;
  SlurmFlags slurm;
};

LinearMethod parse_method(const std::string& s) {
  if (s == "auto") return LinearMethod::kAuto;
  if (s == "direct") return LinearMethod::kDirect;
  if (s == "gauss-seidel") return LinearMethod::kGaussSeidel;
  if (s == "jacobi") return LinearMethod::kJacobi;
  throw InputError({"--method", 0}, "'" + s + "'; expected auto, direct, gauss-seidel or jacobi");
}

// Evaluates the --query formulas on the analysed chain and prints one line each; returns them as
// the JSON's "queries" (an infinite mean time is null with "infinite": true).
nlohmann::json print_queries(const std::vector<Query>& queries, const AnalysisResult& r,
                             const AnalysisRequest& request) {
  nlohmann::json out = nlohmann::json::array();
  if (queries.empty() || !r.chain) return out;
  for (const Query& q : queries) {
    const QueryResult v = evaluate_query(q, r.graph, *r.chain, request.solver, request.transient,
                                         r.steady ? &*r.steady : nullptr);
    const bool infinite = std::isinf(v.value);
    const std::string verdict = v.holds ? (*v.holds ? "true, " : "false, ") : "";
    std::printf("query        %s = %s%s  (%s%s)\n", q.text.c_str(), verdict.c_str(),
                infinite ? "Infinity" : fixed(v.value, 10).c_str(), v.method.c_str(),
                v.converged ? "" : "; DID NOT CONVERGE");
    nlohmann::json entry = {{"query", q.text},
                            {"value", infinite || std::isnan(v.value) ? nlohmann::json(nullptr)
                                                                      : nlohmann::json(v.value)},
                            {"infinite", infinite},
                            {"method", v.method},
                            {"converged", v.converged}};
    if (v.holds) entry["holds"] = *v.holds;
    out.push_back(entry);
  }
  return out;
}

// Bounds, deadlocks, liveness and reversibility.
// How many of the dead markings are ones the plan means to end in (its episodes.end holds).
std::size_t intended_ends(const StateSpace& g, const Expression& end) {
  std::size_t n = 0;
  for (StateIndex s = 0; s < g.size(); ++s)
    if (g.kind(s) == StateKind::kDeadlock && end.evaluate(g.marking(s).data()) != 0) ++n;
  return n;
}

void print_logic(const Net& net, const StateSpace& g, const QualitativeReport& q, double seconds,
                 const Expression* intended_end) {
  std::string bounds;
  if (q.safe()) {
    bounds = "safe (every place holds at most one token)";
  } else {
    bounds = std::to_string(q.max_bound) + "-bounded, not safe; places above 1:";
    std::size_t shown = 0;
    for (PlaceIndex p = 0; p < net.place_count(); ++p) {
      if (q.place_bounds[p] <= 1) continue;
      if (shown++ < 10) bounds += " " + net.place(p).id + "≤" + std::to_string(q.place_bounds[p]);
    }
    if (shown > 10) bounds += " …";
  }
  std::printf("bounds       %s\n", bounds.c_str());
  if (q.deadlocks == 0) {
    std::printf("deadlocks    none\n");
  } else {
    // With symmetry reduction a state is an orbit: show the marking the sequence reaches.
    Marking reached = g.marking(*q.first_deadlock);
    if (g.symmetry()) {
      reached = net.initial_marking();
      for (TransitionIndex t : q.deadlock_sequence) reached = net.fire(t, reached);
    }
    std::string ends;
    if (intended_end) {
      const std::size_t n = intended_ends(g, *intended_end);
      ends = n == q.deadlocks ? ", all of them the plan's ends (episodes.end holds there)"
             : n == 0         ? ", none of them a plan's end (episodes.end holds in none)"
                              : ", " + std::to_string(n) +
                            " of them the plan's ends (episodes.end "
                            "holds there), " +
                            std::to_string(q.deadlocks - n) + " not";
    }
    std::printf("deadlocks    %zu%s%s; closest %s after %s\n", q.deadlocks,
                g.symmetry() ? " orbits" : "", ends.c_str(), marking_text(net, reached).c_str(),
                transitions_text(net, q.deadlock_sequence).c_str());
  }
  std::vector<TransitionIndex> dead, not_live;
  for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
    if (!q.fires[t])
      dead.push_back(t);
    else if (!q.live[t])
      not_live.push_back(t);
  }
  // With symmetry reduction liveness is that of transition orbits: from every marking some
  // robot's copy of the transition can fire again (docs/symmetry.md).
  const char* scope = g.symmetry() ? ", for transitions up to the robots' symmetry" : "";
  if (q.all_live()) {
    std::printf("liveness     live (every transition can always fire again%s)\n", scope);
  } else {
    std::printf(
        "liveness     not live: %zu never fire%s, %zu fire but not always again%s%s\n", dead.size(),
        dead.empty() ? "" : (" (" + transitions_text(net, dead, 10) + ")").c_str(), not_live.size(),
        not_live.empty() ? "" : (" (" + transitions_text(net, not_live, 10) + ")").c_str(), scope);
  }
  if (!q.reversible_decided) {
    std::printf(
        "reversible   not decided: the initial marking is vanishing and the markings explored "
        "in one order (--one-order) do not all return to it; without --one-order they decide "
        "it, %.2f s\n",
        seconds);
    return;
  }
  std::printf("reversible   %s (%zu strongly connected components%s, %zu terminal), %.2f s\n",
              q.reversible ? "yes" : "no", q.components, g.symmetry() ? " of orbits" : "",
              q.terminal_components, seconds);
}

void print_semiflows(const Net& net, const AnalysisResult& r) {
  auto flows_line = [&](const char* name, const SemiflowResult& f, bool places) {
    std::string text = std::to_string(f.flows.size()) +
                       (f.complete ? "" : " (incomplete: " + f.limit_reason + ")");
    for (std::size_t i = 0; i < f.flows.size() && i < 5; ++i) {
      text += i ? "; " : ": ";
      for (std::size_t k = 0; k < f.flows[i].size() && k < 8; ++k) {
        const auto& [idx, w] = f.flows[i][k];
        text += (k ? " + " : "") + (w == 1 ? "" : std::to_string(w) + "·") +
                (places ? net.place(idx).id : net.transition(idx).id);
      }
      if (f.flows[i].size() > 8) text += " + …";
    }
    if (f.flows.size() > 5) text += "; …";
    std::printf("%-12s %s\n", name, text.c_str());
  };
  if (r.p_flows) flows_line("P-semiflows", *r.p_flows, true);
  if (r.t_flows) flows_line("T-semiflows", *r.t_flows, false);
}

// The chain's size and classes.
void print_chain(const AnalysisResult& r) {
  std::size_t closed = 0, transient = 0;
  for (const ChainClass& c : r.classes->classes) {
    if (c.closed)
      ++closed;
    else
      transient += c.states.size();
  }
  std::printf(
      "CTMC         %zu states, %llu rates, %zu closed classes, %zu transient states, %.2f s "
      "(+%.2f s classes)\n",
      r.chain->size(), static_cast<unsigned long long>(r.chain->rates.entries()), closed, transient,
      r.ctmc_seconds, r.classes_seconds);
}

// How the steady state was solved, and the closed classes it ends in.
void print_steady_solution(const Net& net, const StateSpace& g, const AnalysisResult& r) {
  for (const SolveReport& s : r.steady->solves) {
    std::printf("solver       %s: %s, %zu iteration%s, residual %.3g, %.2f s%s%s\n",
                s.system.c_str(), s.method.c_str(), s.iterations, s.iterations == 1 ? "" : "s",
                s.residual, s.seconds,
                s.converged    ? ""
                : s.superseded ? " — replaced by the solve below: "
                               : " — NOT CONVERGED: ",
                s.message.c_str());
  }
  if (r.steady_class) {
    const ChainClass& k = r.classes->classes[*r.steady_class];
    std::printf(
        "steady class the largest communicating class alone, its exits cut: %zu of %zu tangible "
        "states (%.1f %%), %s, one of %zu classes; e.g. %s\n",
        k.states.size(), r.chain->size(),
        100.0 * static_cast<double>(k.states.size()) / static_cast<double>(r.chain->size()),
        k.closed ? "closed (no exits)" : "transient", r.classes->classes.size(),
        marking_text(net, g.marking(r.chain->graph_state(k.states[0])), 8).c_str());
  } else if (r.steady->mean_time_to_absorption) {
    std::printf("absorption   mean time to reach a closed class: %.10g\n",
                *r.steady->mean_time_to_absorption);
    std::size_t shown = 0;
    for (std::size_t c = 0; c < r.classes->classes.size(); ++c) {
      const ChainClass& k = r.classes->classes[c];
      if (!k.closed || r.steady->class_probability[c] <= 0) continue;
      if (shown++ >= 10) continue;
      std::printf("             P = %.12g  %s %s\n", r.steady->class_probability[c],
                  k.states.size() == 1 ? "absorbing"
                                       : ("class of " + std::to_string(k.states.size())).c_str(),
                  marking_text(net, g.marking(r.chain->graph_state(k.states[0])), 8).c_str());
    }
    if (shown > 10) std::printf("             … %zu closed classes in all\n", shown);
  }
  std::printf("check        Σ steady-state probabilities = %.15g\n", r.probability_sum);
}

// What a steady-state value is worth when its solve did not converge: "" when it did; a note
// after the value when an iteration stopped early; "none" when a solve gave no value at all (a
// failed factorisation leaves zeros that are no result).
std::string steady_caveat(const AnalysisResult& r) {
  if (!r.steady || r.steady->converged()) return "";
  std::string caveat;
  for (const SolveReport& s : r.steady->solves) {
    if (s.converged || s.superseded) continue;
    if (!s.has_value) return "none";
    caveat = "  NOT CONVERGED (residual " + fixed(s.residual, 3) + "; see 'solver')";
  }
  return caveat;
}

void print_measures(const AnalysisResult& r, const AnalysisRequest& request) {
  const std::string caveat = steady_caveat(r);
  for (const MeasureResult& m : r.measures) {
    std::printf("measure      %s = %s\n", m.measure.name.c_str(), m.measure.definition.c_str());
    for (std::size_t row = 0; row < std::max(m.steady.size(), m.transient.size()); ++row) {
      // One row per value of a distribution: "k=3  steady state …", a space between the two.
      std::string prefix = m.values.empty() ? "" : "k=" + std::to_string(m.values[row]) + "  ";
      if (!m.steady.empty() && caveat == "none")
        std::printf("  %ssteady state  none: the solver failed (see 'solver')\n", prefix.c_str());
      else if (!m.steady.empty())
        std::printf("  %ssteady state  %.12g%s\n", prefix.c_str(), m.steady[row], caveat.c_str());
      if (!m.transient.empty()) {
        const auto& times = request.times;
        for (std::size_t t = 0; t < times.size(); ++t)
          std::printf("  %st=%-10g %.12g\n", prefix.c_str(), times[t], m.transient[row][t]);
      }
    }
  }
}

// The group the exploration reduced by and what it saved, or why there was none.
void print_symmetry(const AnalysisRequest& request, const StateSpace& g) {
  const Symmetry* asked = request.exploration.symmetry.get();
  if (!asked) return;
  if (const Symmetry* used = g.symmetry()) {
    // With one order of independent immediates the vanishing markings counted are that order's.
    const bool one_order = g.interleavings() == Interleavings::kOneOrder;
    std::printf(
        "symmetry     %s (order %.0f): the states are orbits, standing for %.0f markings%s (%.0f "
        "tangible), %.1f× fewer\n",
        used->description().c_str(), used->group_order(), g.represented_markings(),
        one_order ? " of that order" : "", g.represented_tangible(),
        g.represented_markings() / static_cast<double>(std::max<std::size_t>(g.size(), 1)));
  } else if (!asked->refused().empty()) {
    std::printf("symmetry     not used: %s\n", asked->refused().c_str());
  } else if (!g.symmetry_refusal().empty()) {
    std::printf("symmetry     not used: %s\n", g.symmetry_refusal().c_str());
  } else {
    std::printf("symmetry     none among the robots\n");
  }
  for (const std::string& note : asked->notes()) std::printf("             %s\n", note.c_str());
}

void print_analysis(const Net& net, const AnalysisResult& r, const AnalysisRequest& request,
                    const Expression* intended_end) {
  const StateSpace& g = r.graph;
  std::printf("net          %s: %zu places, %zu transitions\n", net.name().c_str(),
              net.place_count(), net.transition_count());
  std::printf(
      "markings     %zu (%zu tangible, %zu vanishing%s), %llu edges, %.2f s, %.1f B/marking with "
      "its index and edges\n",
      g.size(), g.tangible_count(), g.vanishing_count(),
      g.interleavings() == Interleavings::kOneOrder ? " in one order of independent immediates"
                                                    : "",
      static_cast<unsigned long long>(g.edge_count()), r.exploration_seconds,
      static_cast<double>(r.graph_bytes) / static_cast<double>(std::max<std::size_t>(g.size(), 1)));
  print_symmetry(request, g);
  if (r.logic) print_logic(net, g, *r.logic, r.qualitative_seconds, intended_end);
  print_semiflows(net, r);
  if (!r.ctmc_error.empty()) {
    std::printf("CTMC         %s\n", r.ctmc_error.c_str());
    return;
  }
  if (!r.chain) return;
  print_chain(r);
  if (r.steady) print_steady_solution(net, g, r);
  if (r.curves)
    std::printf(
        "transient    uniformisation rate %.6g, %zu steps%s, error ≤ %.1e per value, %.2f s\n",
        r.curves->uniformisation_rate, r.curves->steps,
        r.curves->steady_after ? " (converged early)" : "", r.curves->error_bound,
        r.curves->seconds);
  print_measures(r, request);
}

// The lint findings of a scenario on stderr, before its analysis (the static checks only).
void print_lint(const Loaded& loaded) {
  if (!loaded.spec) return;
  runtime::LintOptions lo;
  lo.explore = false;
  for (const runtime::Finding& f : runtime::lint(*loaded.spec, *loaded.scenario, lo))
    std::fputs(runtime::format_finding(f).c_str(), stderr);
}

struct LintCommandOptions {
  NetOptions net;
  team_options::World world = team_options::World::kGspn;
  std::string until;
};

int run_lint(const LintCommandOptions& o) {
  const Loaded loaded = load(o.net);
  if (!loaded.spec)
    throw InputError({o.net.file, 1}, "not a scenario: lint checks scenarios (a net has no plan)");
  runtime::LintOptions lo;
  lo.world = o.world;
  lo.until = o.until;
  if (o.net.max_states > 0) lo.max_markings = o.net.max_states;
  lo.max_bytes = o.net.max_memory ? *o.net.max_memory : automatic_memory_budget();
  lo.threads = o.net.threads;
  const std::vector<runtime::Finding> findings = runtime::lint(*loaded.spec, *loaded.scenario, lo);
  for (const runtime::Finding& f : findings) std::fputs(runtime::format_finding(f).c_str(), stdout);
  std::printf("lint: %zu warning%s in %s\n", findings.size(), findings.size() == 1 ? "" : "s",
              o.net.file.c_str());
  return o.net.strict && !findings.empty() ? kBadInput : kOk;
}

// The analysis request of the options, for a loaded net (progress on `line`).
AnalysisRequest analysis_request(const AnalyseOptions& o, const Loaded& loaded,
                                 const CommandContext& ctx, ProgressLine& line) {
  const Net& net = loaded.net();
  AnalysisRequest request;
  if (loaded.scenario) request.measures = loaded.scenario->measures;
  for (const std::string& m : o.measures)
    request.measures.push_back(parse_measure_assignment(m, net, {"--measure", 0}));
  if (!o.times.empty())
    request.times = parse_time_grid(o.times, {"--times", 0});
  else if (loaded.spec && !o.steady)
    request.times = loaded.spec->times;
  request.steady = o.steady || request.times.empty() || loaded.scenario.has_value();
  if (o.largest_class && !request.steady)
    throw InputError({"--largest-class", 0},
                     "is a steady-state option; give --steady with --times");
  request.largest_class = o.largest_class;
  request.semiflows = !o.no_semiflows;
  request.solver.method = parse_method(o.method);
  if (!(o.tolerance > 0)) throw InputError({"--tolerance", 0}, "must be > 0");
  if (!(o.epsilon > 0 && o.epsilon < 1)) throw InputError({"--epsilon", 0}, "must be in (0, 1)");
  request.solver.adaptive_relaxation = o.relaxation == "auto";
  if (!request.solver.adaptive_relaxation) {
    const std::optional<double> factor = parse_double(o.relaxation);
    if (!factor || !(*factor > 0 && *factor < 2))
      throw InputError({"--relaxation", 0},
                       "must be auto or a number in (0, 2), not '" + o.relaxation + "'");
    request.solver.relaxation = *factor;
  }
  request.solver.tolerance = o.tolerance;
  request.solver.max_iterations = o.max_iterations;
  request.solver.cancel = &ctx.interrupted;
  request.transient.epsilon = o.epsilon;
  request.transient.cancel = &ctx.interrupted;
  request.exploration = exploration_options(o.net, ctx, line, FiringRule::kGspn);
  if (o.one_order) request.exploration.interleavings = Interleavings::kOneOrder;
  auto solver_progress = [&line](const SolverProgress& p) {
    line.update(p.phase + ": iteration " + std::to_string(p.iteration) + ", residual " +
                fixed(p.residual, 14) + ", " + fixed(p.seconds, 1) + " s, " +
                human_bytes(static_cast<double>(resident_bytes())));
  };
  request.solver.progress = solver_progress;
  request.transient.progress = solver_progress;
  // The report needs markings and counts, not the edges: the chain alone then holds its
  // generator, which the steady-state solver may borrow (the fast column-wise sweep, in half the
  // memory).
  request.keep_graph = false;
  return request;
}

// --largest-class cuts the firings that leave the class; a throughput (and a long-run reward
// over one) would still count them, so neither is answered with it.
void refuse_throughputs_in_a_cut_class(const AnalyseOptions& o, const AnalysisRequest& request,
                                       const std::vector<Query>& queries) {
  if (!o.largest_class) return;
  const char* why =
      ": --largest-class cuts the firings that leave the class, which it would count; analyse "
      "it without --largest-class";
  for (const Measure& m : request.measures)
    if (m.kind == MeasureKind::kThroughput)
      throw InputError({"--largest-class", 0}, "measure '" + m.name + "' is a throughput" + why);
  for (const Query& q : queries) {
    if (!q.reward || q.reward_path != Query::RewardPath::kLongRun) continue;
    for (const auto& [m, weight] : q.reward->terms)
      if (m.kind == MeasureKind::kThroughput)
        throw InputError({"--largest-class", 0},
                         "query '" + q.text + "' is a long-run reward over a throughput" + why);
  }
}

// An impulse reward on an immediate transition is paid on the vanishing paths, which are the
// graph's edges: keep them for such a query.
bool queries_need_edges(const std::vector<Query>& queries, const Net& net) {
  for (const Query& q : queries) {
    if (!q.reward) continue;
    for (const auto& [m, weight] : q.reward->terms)
      if (m.kind == MeasureKind::kThroughput && net.transition(m.transition).immediate())
        return true;
  }
  return false;
}

// Symmetry reduction of a scenario's interchangeable robots (unless --no-symmetry): the largest
// group of robot permutations that leaves the net and every measure and query as they are.
void attach_symmetry(AnalysisRequest& request, const AnalyseOptions& o, const Loaded& loaded,
                     const std::vector<Query>& queries) {
  if (o.no_symmetry || !loaded.spec) return;
  SymmetryRequirements keep;
  for (const Measure& m : request.measures) keep.add(m);
  for (const Query& q : queries) {
    if (q.hold) keep.expressions.push_back({q.text, &*q.hold});
    if (q.target) keep.expressions.push_back({q.text, &*q.target});
    if (q.reward)
      for (const auto& [m, weight] : q.reward->terms) keep.add(m);
    if (q.filter_states) keep.expressions.push_back({q.text, &*q.filter_states});
    using F = Query::Filter;
    if (q.filter == F::kCount || q.filter == F::kSum || q.filter == F::kAvg ||
        q.filter == F::kFirst)
      keep.counts_markings = "query '" + q.text + "'";
  }
  request.exploration.symmetry =
      std::make_shared<const Symmetry>(Symmetry::find(loaded.net(), loaded.spec->robots, keep));
}

// The scenario's queries, then those of --property files, then --query's; names are the
// request's measures, the scenario's labels and reward structures.
std::vector<Query> parse_queries(const AnalyseOptions& o, const Loaded& loaded,
                                 const AnalysisRequest& request) {
  std::vector<Query> queries;
  QueryNames names;
  if (loaded.scenario) {
    queries = loaded.scenario->queries;
    names = loaded.scenario->names;
  }
  names.measures = request.measures;
  // A property asked for twice (in the scenario and with -Q) is answered once.
  auto add = [&](Query q) {
    for (const Query& have : queries)
      if (have.text == q.text) return;
    queries.push_back(std::move(q));
  };
  for (const std::string& file : o.property_files)
    for (const auto& [text, where] : read_property_file(file)) {
      const std::string expanded =
          loaded.spec ? expand_over_robots(text, loaded.spec->robots, where) : text;
      add(parse_query(expanded, loaded.net(), where, names));
    }
  for (const std::string& q : o.queries) add(parse_query(q, loaded.net(), {"--query", 0}, names));
  return queries;
}

// ------------------------------------------------------------------------- analyse --set sweeps

// One --set whose value is a range START:STOP:STEP or a list A,B,C.
struct SweptKey {
  std::size_t index = 0;  // which --set
  std::string key;
  std::vector<std::string> values;
};

// Every --set with several values: the analysis runs at each combination (the first key varying
// slowest), one row of the table each.
struct Sweep {
  std::vector<SweptKey> keys;
  std::size_t points() const {
    std::size_t n = 1;
    for (const SweptKey& k : keys) n *= k.values.size();
    return n;
  }
  // The value of each key at point p.
  std::vector<std::string> at(std::size_t p) const {
    std::vector<std::string> out(keys.size());
    for (std::size_t k = keys.size(); k-- > 0;) {
      out[k] = keys[k].values[p % keys[k].values.size()];
      p /= keys[k].values.size();
    }
    return out;
  }
  std::string label(std::size_t p) const {
    const std::vector<std::string> values = at(p);
    std::string out;
    for (std::size_t k = 0; k < keys.size(); ++k)
      out += (k ? " " : "") + keys[k].key + "=" + values[k];
    return out;
  }
  std::string names() const {
    std::string out;
    for (const SweptKey& k : keys) out += (out.empty() ? "" : ", ") + k.key;
    return out;
  }
};

constexpr std::size_t kMaxSweepPoints = 1000;

std::string sweep_value_text(double v) {
  std::ostringstream out;
  out.precision(12);  // 0.1 + 2 * 0.1 prints as 0.3
  out << v;
  return out.str();
}

// The values of one --set, when it has several.
std::optional<SweptKey> swept_key(const std::string& set, std::size_t index) {
  static const std::regex range(R"(^\s*[-+0-9.eE]+:[-+0-9.eE]+:[-+0-9.eE]+\s*$)");
  const std::size_t eq = set.find('=');
  if (eq == std::string::npos) return std::nullopt;
  const std::string key = set.substr(0, eq), value = set.substr(eq + 1);
  SweptKey swept{index, key, {}};
  if (std::regex_match(value, range)) {
    for (double v : parse_time_grid(value, {"--set " + key, 0}))
      swept.values.push_back(sweep_value_text(v));
  } else if (value.find(',') != std::string::npos && value.front() != '[' && value.front() != '{') {
    std::stringstream list(value);
    for (std::string item; std::getline(list, item, ',');) {
      if (item.empty()) throw InputError({"--set", 0}, "'" + set + "': an empty value in the list");
      swept.values.push_back(item);
    }
  } else {
    return std::nullopt;
  }
  return swept;
}

std::optional<Sweep> find_sweep(const std::vector<std::string>& sets) {
  Sweep sweep;
  for (std::size_t i = 0; i < sets.size(); ++i) {
    std::optional<SweptKey> k = swept_key(sets[i], i);
    if (!k) continue;
    for (const SweptKey& other : sweep.keys)
      if (other.key == k->key)
        throw InputError({"--set", 0}, "'" + k->key + "' is swept twice; give its values once");
    sweep.keys.push_back(std::move(*k));
    if (sweep.points() > kMaxSweepPoints)
      throw InputError({"--set", 0}, "the sweep over " + sweep.names() + " has " +
                                         std::to_string(sweep.points()) + " points; at most " +
                                         std::to_string(kMaxSweepPoints));
  }
  if (sweep.keys.empty()) return std::nullopt;
  return sweep;
}

// The value a sweep reports of a measure: its steady-state value (distributions have several and
// are left out of the table; the JSON has them).
std::optional<double> sweep_value(const MeasureResult& m) {
  if (m.measure.kind == MeasureKind::kDistribution || m.steady.size() != 1) return std::nullopt;
  return m.steady[0];
}

// One column per swept key, then one per measure and query.
void print_sweep_table(const Sweep& sweep, const std::vector<std::string>& columns,
                       const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::string> heads;
  for (const SweptKey& k : sweep.keys) heads.push_back(k.key);
  heads.insert(heads.end(), columns.begin(), columns.end());
  std::vector<std::size_t> width(heads.size());
  for (std::size_t c = 0; c < heads.size(); ++c)
    width[c] = std::max<std::size_t>(heads[c].size(), c < sweep.keys.size() ? 0 : 12);
  std::vector<std::vector<std::string>> lines;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::vector<std::string> line = sweep.at(r);
    line.insert(line.end(), rows[r].begin(), rows[r].end());
    for (std::size_t c = 0; c < line.size() && c < width.size(); ++c)
      width[c] = std::max(width[c], line[c].size());
    lines.push_back(std::move(line));
  }
  auto print = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      std::string cell = cells[c];
      if (c + 1 < cells.size()) cell.resize(std::max(cell.size(), width[c]), ' ');
      text += (c ? "  " : "") + cell;
    }
    std::printf("%s\n", text.c_str());
  };
  print(heads);
  for (const auto& line : lines) print(line);
}

int run_sweep(const AnalyseOptions& o, const Sweep& sweep, const CommandContext& ctx) {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  // The plot draws one key along its axis.
  SweepPlot plot{sweep.keys[0].key, sweep.keys[0].values, {}, {}};
  nlohmann::json points = nlohmann::json::array();
  int status = kOk;
  const std::size_t total = sweep.points();
  for (std::size_t k = 0; k < total; ++k) {
    if (ctx.interrupted.load()) {
      std::fprintf(stderr, "tasknet: interrupted after %zu of %zu sweep points\n", k, total);
      return kInterrupted;
    }
    NetOptions point = o.net;
    const std::vector<std::string> values = sweep.at(k);
    for (std::size_t i = 0; i < sweep.keys.size(); ++i)
      point.sets[sweep.keys[i].index] = sweep.keys[i].key + "=" + values[i];
    const Loaded loaded = load(point);
    if (k == 0) print_lint(loaded);
    ProgressLine line(!o.net.quiet);
    line.update("sweep " + sweep.label(k) + " (" + std::to_string(k + 1) + " of " +
                std::to_string(total) + ")");
    AnalysisRequest request = analysis_request(o, loaded, ctx, line);
    const std::vector<Query> queries = parse_queries(o, loaded, request);
    refuse_throughputs_in_a_cut_class(o, request, queries);
    attach_symmetry(request, o, loaded, queries);
    request.times.clear();  // a sweep reports steady-state values and queries
    request.steady = true;
    request.qualitative = false;
    request.semiflows = false;
    request.keep_graph = queries_need_edges(queries, loaded.net());
    const AnalysisResult r = analyse(loaded.net(), request);
    line.finish();
    if (r.cancelled) continue;  // said at the top of the next round
    if (!r.steady_error.empty())
      throw InputError({"--largest-class", 0}, sweep.label(k) + ": " + r.steady_error);
    if (k == 0) {
      for (const MeasureResult& m : r.measures)
        if (sweep_value(m)) columns.push_back(m.measure.name);
      for (const Query& q : queries) columns.push_back(q.text);
    }
    std::vector<std::string> row;
    std::vector<std::optional<double>> cells;
    nlohmann::json measures = nlohmann::json::object();
    if (!r.chain) {
      status = kIncomplete;
      row.assign(columns.size(), "-");
      cells.assign(columns.size(), std::nullopt);
      std::fprintf(stderr, "tasknet: %s: no CTMC: %s\n", sweep.label(k).c_str(),
                   r.ctmc_error.empty() ? "the exploration did not finish" : r.ctmc_error.c_str());
    } else {
      if (r.steady && !r.steady->converged()) status = kIncomplete;
      for (const MeasureResult& m : r.measures) {
        measures[m.measure.name] =
            m.steady.size() == 1 ? nlohmann::json(m.steady[0]) : nlohmann::json(m.steady);
        if (const auto v = sweep_value(m)) {
          row.push_back(fixed(*v, 10));
          cells.push_back(*v);
        }
      }
      for (const Query& q : queries) {
        const QueryResult v = evaluate_query(q, r.graph, *r.chain, request.solver,
                                             request.transient, r.steady ? &*r.steady : nullptr);
        if (!v.converged) status = kIncomplete;
        row.push_back(std::isinf(v.value) ? "Infinity" : fixed(v.value, 10));
        cells.push_back(std::isfinite(v.value) ? std::optional<double>(v.value) : std::nullopt);
      }
    }
    rows.push_back(row);
    plot.cells.push_back(cells);
    nlohmann::json point_values = nlohmann::json::object();
    for (std::size_t i = 0; i < sweep.keys.size(); ++i) point_values[sweep.keys[i].key] = values[i];
    points.push_back({{"value", values[0]}, {"values", point_values}, {"measures", measures}});
    if (r.steady_class)
      points.back()["steady_class_states"] = r.classes->classes[*r.steady_class].states.size();
  }
  if (ctx.interrupted.load()) return kInterrupted;
  std::printf("sweep        %s over %zu points (steady-state values and queries)\n",
              sweep.names().c_str(), total);
  print_sweep_table(sweep, columns, rows);
  if (!o.json.empty()) {
    nlohmann::json keys = nlohmann::json::array();
    for (const SweptKey& k : sweep.keys) keys.push_back(k.key);
    nlohmann::json j = {{"format", "tasknet-analysis-sweep/1"},
                        {"net", o.net.file},
                        {"key", sweep.keys[0].key},
                        {"keys", keys},
                        {"columns", columns},
                        {"points", points}};
    for (std::size_t k = 0; k < rows.size(); ++k) j["points"][k]["row"] = rows[k];
    write_file_atomically(o.json, j.dump(2) + "\n");
  }
  if (!o.plot.empty()) {
    plot.columns = columns;
    write_file_atomically(o.plot, sweep_svg(plot));
    std::fprintf(stderr, "wrote %s (%zu panels over %zu values of %s)\n", o.plot.c_str(),
                 columns.size(), sweep.keys[0].values.size(), sweep.keys[0].key.c_str());
  }
  return status;
}
// The scenario's name, source, robots and overrides, before its numbers.
void print_scenario_header(const Loaded& loaded) {
  if (!loaded.scenario) return;
  const ScenarioNet& sn = *loaded.scenario;
  const std::string source = loaded.spec->source.empty() ? "" : " (" + loaded.spec->source + ")";
  std::printf("scenario     %s%s, %zu robots, %zu model instances, expanded in %.3f s\n",
              loaded.spec->name.c_str(), source.c_str(), loaded.spec->robots.size(),
              sn.expanded.instances.size(), sn.seconds);
  for (const std::string& set : loaded.spec->overrides)
    std::printf("             --set %s\n", set.c_str());
}

nlohmann::json scenario_json(const Loaded& loaded, const std::vector<Verdict>& verdicts) {
  nlohmann::json checks = nlohmann::json::array();
  for (const Verdict& v : verdicts)
    checks.push_back({{"name", v.name}, {"holds", v.holds}, {"detail", v.detail}});
  return {{"name", loaded.spec->name},
          {"source", loaded.spec->source},
          {"overrides", loaded.spec->overrides},
          {"robots", loaded.spec->robots},
          {"expansion_seconds", loaded.scenario->seconds},
          {"thesis_checks", checks}};
}

// The questions of an analysis answered by the statistical engine instead (docs/statistical.md);
// `why` says why when --engine auto chose it.
int run_simulation(const AnalyseOptions& o, const Loaded& loaded, const AnalysisRequest& exact,
                   const std::vector<Query>& queries, const CommandContext& ctx,
                   const std::string& why) {
  const Net& net = loaded.net();
  SimulationRequest request;
  request.measures = exact.measures;
  request.times = exact.times;
  request.steady = exact.steady;
  request.queries = queries;
  if (request.measures.empty() && request.queries.empty()) {  // no answer, not an empty one
    print_scenario_header(loaded);
    std::printf("net          %s: %zu places, %zu transitions\n", net.name().c_str(),
                net.place_count(), net.transition_count());
    if (!why.empty()) std::printf("engine       auto: %s\n", why.c_str());
    std::printf(
        "simulation   nothing to estimate: the net has no measures and no queries (ask one "
        "with -Q)\n");
    return kIncomplete;
  }
  ProgressLine line(!o.net.quiet && !o.slurm.task);
  SimulationOptions options = simulation_options(o.engine, o.net.threads, &ctx.interrupted, &line);
  if (o.slurm.task) return answer_slurm_round(o.slurm, net, request, options);
  std::unique_ptr<SlurmSimulation> slurm;
  SimulationResult r;
  try {
    if (o.slurm.slurm) {
      slurm = std::make_unique<SlurmSimulation>(o.slurm, ctx.interrupted);
      slurm->attach(options);
    }
    r = simulate(net, request, options);
  } catch (const cluster::SlurmError& e) {
    line.finish();
    std::fprintf(stderr, "--slurm: %s\n", e.what());
    return kRunFailed;
  }
  line.finish();
  if (slurm && !slurm->failure().empty()) {
    std::fprintf(stderr, "--slurm: %s\n", slurm->failure().c_str());
    return kRunFailed;
  }
  if (r.cancelled) {
    if (slurm)
      std::fprintf(stderr, "--slurm: cancelled the round's Slurm job; its files are in %s\n",
                   slurm->directory().c_str());
    std::fprintf(stderr, "tasknet: interrupted\n");
    return kInterrupted;
  }
  if (r.needs_horizon) {
    std::fprintf(stderr,
                 "--horizon: error: %s; give --horizon T to cut the paths at time T (the "
                 "interval then covers the paths cut undecided)\n",
                 r.error.c_str());
    return kBadUsage;
  }
  print_scenario_header(loaded);
  std::printf("net          %s: %zu places, %zu transitions\n", net.name().c_str(),
              net.place_count(), net.transition_count());
  if (!why.empty()) std::printf("engine       auto: %s\n", why.c_str());
  if (!r.error.empty()) {
    std::printf("simulation   %s\n", r.error.c_str());
    return kIncomplete;
  }
  print_simulation(request, r, options);
  if (slurm) {
    std::printf("slurm        %s\n", slurm->summary().c_str());
    slurm->remove_directory();
  }
  if (!o.json.empty()) {
    nlohmann::json j = simulation_json(r, options);
    j["format"] = "tasknet-analysis/1";
    j["engine"] = "simulation";
    if (!why.empty()) j["engine_choice"] = why;
    j["net"] = {{"name", net.name()},
                {"places", net.place_count()},
                {"transitions", net.transition_count()},
                {"file", o.net.file}};
    if (loaded.spec) j["scenario"] = scenario_json(loaded, {});
    write_file_atomically(o.json, j.dump(2) + "\n");
  }
  return r.width_reached || options.paths ? kOk : kIncomplete;
}

int run_analyse(const AnalyseOptions& o, const CommandContext& ctx) {
  if ((o.slurm.slurm || o.slurm.task) && o.engine.engine != "simulate")
    throw InputError({"--slurm", 0},
                     "draws the statistical engine's paths on a cluster: give --engine simulate");
  if (o.largest_class && o.engine.engine != "exact")
    throw InputError({"--largest-class", 0},
                     "cuts a class out of the exact chain: give --engine exact (the default)");
  if (std::optional<Sweep> sweep = find_sweep(o.net.sets)) {
    if (o.engine.engine != "exact")
      throw InputError({"--engine", 0},
                       "a sweep (--set KEY=A:B:STEP or KEY=A,B,C) runs the exact analysis; give "
                       "one value per run with --engine " +
                           o.engine.engine);
    if (sweep->keys.size() > 1 && !o.plot.empty())
      throw InputError({"--plot", 0}, "draws a sweep over one key; this one sweeps " +
                                          sweep->names() + " (the JSON has every point)");
    return run_sweep(o, *sweep, ctx);
  }
  if (!o.plot.empty())
    throw InputError({"--plot", 0},
                     "draws a sweep: give a --set KEY=START:STOP:STEP or KEY=A,B,C as well");
  const Loaded loaded = load(o.net);
  print_lint(loaded);
  const Net& net = loaded.net();
  ProgressLine line(!o.net.quiet);
  AnalysisRequest request = analysis_request(o, loaded, ctx, line);
  const std::vector<Query> queries = parse_queries(o, loaded, request);
  refuse_throughputs_in_a_cut_class(o, request, queries);
  if (o.engine.engine == "simulate") {
    line.finish();
    return run_simulation(o, loaded, request, queries, ctx, "");
  }
  const bool automatic = o.engine.engine == "auto";
  const bool budgeted =
      automatic && (o.net.max_states == 0 || o.engine.state_budget < o.net.max_states);
  if (budgeted) request.exploration.max_states = o.engine.state_budget;
  // auto: the exact analysis within its seconds too; Ctrl-C still reaches it through the attempt.
  ExactAttempt attempt(&ctx.interrupted, automatic ? o.engine.time_budget : 0);
  request.exploration.cancel = request.solver.cancel = request.transient.cancel = attempt.flag();
  attach_symmetry(request, o, loaded, queries);
  if (queries_need_edges(queries, net)) request.keep_graph = true;
  AnalysisResult r = analyse(net, request);
  line.finish();
  if (attempt.expired())
    return run_simulation(o, loaded, request, queries, ctx,
                          "the exact analysis took longer than its " +
                              fixed(o.engine.time_budget, 1) +
                              " s (--time-budget); the simulation answered");
  if (budgeted && r.status == ExplorationStatus::kLimitReached)
    return run_simulation(o, loaded, request, queries, ctx,
                          "the exact analysis stopped at its budget of " +
                              std::to_string(o.engine.state_budget) + " markings (" +
                              fixed(r.exploration_seconds, 1) +
                              " s, --state-budget); the simulation answered");
  if (automatic && r.status == ExplorationStatus::kMemoryLimit)
    return run_simulation(o, loaded, request, queries, ctx,
                          "the exact analysis passed its memory limit of " +
                              human_bytes(static_cast<double>(request.exploration.max_bytes)) +
                              " at " + std::to_string(r.graph.size()) +
                              " markings (--max-memory); the simulation answered");
  if (int code = report_exploration_failure(net, r, request.exploration.max_bytes); code != kOk)
    return code;
  if (r.cancelled) {
    std::fprintf(stderr, "tasknet: interrupted\n");
    return kInterrupted;
  }
  if (!r.steady_error.empty()) throw InputError({"--largest-class", 0}, r.steady_error);
  std::vector<Verdict> verdicts;
  if (loaded.scenario)
    verdicts = thesis_checks(loaded.scenario->expanded, r.logic ? &*r.logic : nullptr);
  print_scenario_header(loaded);
  if (o.engine.engine == "auto")
    std::printf("engine       auto: the exact analysis fit its budget (%zu of %llu markings)\n",
                r.graph.size(), static_cast<unsigned long long>(o.engine.state_budget));
  std::optional<Expression> intended_end;
  if (loaded.spec && !loaded.spec->episodes.end.empty())
    intended_end = Expression::parse(loaded.spec->episodes.end, net, {loaded.spec->file, 0});
  print_analysis(net, r, request, intended_end ? &*intended_end : nullptr);
  const nlohmann::json query_json = print_queries(queries, r, request);
  for (const Verdict& v : verdicts)
    std::printf("thesis check %s: %s%s%s\n", v.name.c_str(), v.holds ? "holds" : "DOES NOT HOLD",
                v.detail.empty() ? "" : " — ", v.detail.c_str());
  if (!o.json.empty()) {
    nlohmann::json j = to_json(net, r);
    j["net"]["file"] = o.net.file;
    j["engine"] = "exact";
    if (!queries.empty()) j["queries"] = query_json;
    if (loaded.spec) j["scenario"] = scenario_json(loaded, verdicts);
    write_file_atomically(o.json, j.dump(2) + "\n");
  }
  if (!r.ctmc_error.empty()) return kIncomplete;
  if (r.steady && !r.steady->converged()) return kIncomplete;
  for (const auto& q : query_json)
    if (!q["converged"].get<bool>()) return kIncomplete;
  return kOk;
}

// ----------------------------------------------------------------------------------- export

struct ExportOptions {
  NetOptions net;
  std::string to;
  std::string output;
  std::vector<std::string> labels;
  std::vector<std::string> rewards;  // prism: NAME=DEFINITION or NAME, each a .srew file
};

// NAME=CONDITION, or the NAME of a scenario's label or condition measure.
Measure export_label(const std::string& text, const Loaded& loaded) {
  if (text.find('=') != std::string::npos || !loaded.scenario)
    return parse_measure_assignment(text, loaded.net(), {"--label", 0});
  const QueryNames& names = loaded.scenario->names;
  for (const auto* list : {&names.labels, &loaded.scenario->measures})
    for (const Measure& m : *list)
      if (m.name == text) return m;
  throw InputError({"--label", 0}, "'" + text +
                                       "': expected NAME=CONDITION or the name of one of the "
                                       "scenario's labels or measures");
}

// NAME=DEFINITION, or the NAME of a scenario's reward structure or measure.
RewardStructure export_reward(const std::string& text, const Loaded& loaded) {
  if (text.find('=') == std::string::npos && loaded.scenario) {
    for (const RewardStructure& r : loaded.scenario->names.rewards)
      if (r.name == text) return r;
    for (const Measure& m : loaded.scenario->measures)
      if (m.name == text && m.kind != MeasureKind::kDistribution)
        return RewardStructure{m.name, {{m, 1.0}}};
    throw InputError({"--reward", 0}, "'" + text +
                                          "': expected NAME=DEFINITION or the name of one of "
                                          "the scenario's reward structures or measures");
  }
  const Measure m = parse_measure_assignment(text, loaded.net(), {"--reward", 0});
  if (m.kind == MeasureKind::kDistribution)
    throw InputError(
        {"--reward", 0},
        "'" + m.name + "' is a distribution; a reward is a condition, E[expr] or T(t)");
  return RewardStructure{m.name, {{m, 1.0}}};
}

int run_export(const ExportOptions& o, const CommandContext& ctx) {
  const Loaded loaded = load(o.net);
  const Net& net = loaded.net();
  auto emit = [&](const std::string& text) {
    if (o.output.empty() || o.output == "-")
      std::fwrite(text.data(), 1, text.size(), stdout);
    else
      write_file_atomically(o.output, text);
  };
  if (o.to == "pnml") return emit(write_pnml(net)), kOk;
  if (o.to == "pipe") return emit(write_pipe_pnml(net)), kOk;
  if (o.to == "yaml") return emit(write_yaml_net(net)), kOk;
  if (o.to == "dot") return emit(write_dot(net)), kOk;
  if (o.to != "prism" && o.to != "rg-dot")
    throw InputError({"--to", 0},
                     "'" + o.to + "'; expected pnml, pipe, yaml, dot, rg-dot or prism");
  // Labels and rewards are checked before the exploration, which may take long.
  std::vector<Measure> labels;
  for (const std::string& l : o.labels) {
    labels.push_back(export_label(l, loaded));
    if (labels.back().kind != MeasureKind::kProbability)
      throw InputError({"--label", 0}, "label '" + labels.back().name + "' must be a condition");
  }
  std::vector<RewardStructure> rewards;
  for (const std::string& text : o.rewards) {
    rewards.push_back(export_reward(text, loaded));
    for (std::size_t k = 0; k + 1 < rewards.size(); ++k)
      if (rewards[k].name == rewards.back().name)
        throw InputError({"--reward", 0}, "reward '" + rewards.back().name + "' is given twice");
  }
  ProgressLine line(!o.net.quiet);
  AnalysisRequest request;
  request.exploration = exploration_options(o.net, ctx, line, FiringRule::kGspn);
  request.qualitative = false;
  request.semiflows = false;
  request.steady = false;
  AnalysisResult r = analyse(net, request);
  line.finish();
  if (int code = report_exploration_failure(net, r, request.exploration.max_bytes); code != kOk)
    return code;
  if (o.to == "rg-dot") return emit(write_reachability_dot(r.graph)), kOk;
  if (o.output.empty() || o.output == "-")
    throw InputError({"--to", 0}, "prism needs -o BASE (writes BASE.sta, BASE.tra, BASE.lab)");
  CtmcBuild built = build_ctmc(r.graph);
  if (!built.chain) {
    std::fprintf(stderr, "tasknet: error: %s\n", built.error.c_str());
    return kIncomplete;
  }
  const PrismFiles files = write_prism(r.graph, *built.chain, labels);
  write_file_atomically(o.output + ".sta", files.sta);
  write_file_atomically(o.output + ".tra", files.tra);
  write_file_atomically(o.output + ".lab", files.lab);
  // One reward: BASE.srew, which -importmodel picks up; several: BASE.NAME.srew, each given
  // to PRISM with -importstaterewards (R{"NAME"} in either tool).
  const std::string base = o.output;
  std::string written = "sta,tra,lab", load = base + ".sta,tra,lab";
  for (const RewardStructure& reward : rewards) {
    const std::string file =
        rewards.size() == 1 ? base + ".srew" : base + "." + reward.name + ".srew";
    write_file_atomically(file, write_prism_state_rewards(r.graph, *built.chain, reward));
    if (rewards.size() == 1) {
      written += ",srew";
      load += ",srew";
    } else {
      written += "," + reward.name + ".srew";
      load += " -importstaterewards " + file;
    }
  }
  std::fprintf(stderr, "wrote %s.{%s} (%zu states); load with: prism -importmodel %s -ctmc\n",
               base.c_str(), written.c_str(), built.chain->size(), load.c_str());
  return kOk;
}

// ----------------------------------------------------------------------------------- expand

struct ExpandOptions {
  NetOptions net;
  std::string output;
  bool states = false;
};

int run_expand(const ExpandOptions& o, const CommandContext& ctx) {
  analysis::require_regular_file(o.net.file);
  if (!is_scenario_file(o.net.file))
    throw InputError({o.net.file, 0}, "not a scenario (expected 'format: tasknet-scenario/1')");
  const Loaded loaded = load(o.net);
  const ScenarioNet& sn = *loaded.scenario;
  const Net& net = sn.expanded.net;
  std::size_t immediate = 0;
  for (const Transition& t : net.transitions()) immediate += t.immediate();
  std::fprintf(stderr,
               "%s: %zu places, %zu transitions (%zu immediate), %zu model instances, expanded "
               "in %.3f s\n",
               loaded.spec->name.c_str(), net.place_count(), net.transition_count(), immediate,
               sn.expanded.instances.size(), sn.seconds);
  if (!o.output.empty()) {
    const std::string ext = std::filesystem::path(o.output).extension().string();
    std::string text;
    if (ext == ".yaml" || ext == ".yml")
      text = write_yaml_net(net);
    else if (ext == ".pnml" || ext == ".xml")
      text = write_pnml(net);
    else if (ext == ".dot")
      text = write_dot(net);
    else
      throw InputError({"-o", 0},
                       "unknown output type '" + ext + "'; expected .yaml, .pnml or .dot");
    write_file_atomically(o.output, text);
    std::fprintf(stderr, "wrote %s\n", o.output.c_str());
  }
  if (o.states) {
    ProgressLine line(!o.net.quiet);
    ExplorationOptions e = exploration_options(o.net, ctx, line, FiringRule::kGspn);
    ExplorationResult r = explore(net, e);
    line.finish();
    if (const auto code =
            report_incomplete_exploration(r.graph, r.graph.memory_bytes(), r.status, e.max_bytes))
      return *code;
    if (r.status == ExplorationStatus::kUnbounded) {
      std::fprintf(stderr, "tasknet: error: the net is unbounded: place '%s' grows without limit\n",
                   net.place(r.unbounded->place).id.c_str());
      return kIncomplete;
    }
    std::printf("markings %zu (%zu tangible, %zu vanishing), %llu edges, explored in %.3f s\n",
                r.graph.size(), r.graph.tangible_count(), r.graph.vanishing_count(),
                static_cast<unsigned long long>(r.graph.edge_count()), r.seconds);
  }
  // Every model instance: the tasks with their layer's priority and active markings, then the
  // actions, environment and joint models (an instance named after a second place of its
  // model, R1Get_Ball#2, says which model it is).
  for (const ModelKind kind :
       {ModelKind::kTask, ModelKind::kAction, ModelKind::kEnvironment, ModelKind::kJoint}) {
    for (const auto& i : sn.expanded.instances) {
      if (i.kind != kind) continue;
      std::string line = std::string(to_string(kind));
      line.resize(12, ' ');
      line += i.name;
      line.resize(std::max<std::size_t>(line.size() + 1, 41), ' ');
      line += "robot " + (i.robot.empty() ? std::string("-") : i.robot);
      if (kind == ModelKind::kTask) {
        line.resize(std::max<std::size_t>(line.size(), 52), ' ');
        line += " priority " + std::to_string(i.priority) + ", " +
                std::to_string(i.active_markings) + " active markings";
      }
      if (i.model != i.name) line += " (model " + i.model + ")";
      std::printf("%s\n", line.c_str());
    }
  }
  return kOk;
}

// A bound on an exploration that does not happen would be silently ignored: refused instead.
void refuse_exploration_options(const CLI::App& sub, const std::string& why) {
  for (const char* option : {"--max-states", "--max-memory", "--threads"})
    if (sub.count(option) > 0) throw InputError({option, 0}, "has no effect: " + why);
}

void add_expand_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<ExpandOptions>();
  CLI::App* sub =
      app.add_subcommand("expand", "Compose a scenario's models into its one GSPN (thesis §5.1)");
  add_net_options(sub, o->net);
  sub->add_option("-o,--out,--output", o->output, "Write the composed net: .yaml, .pnml or .dot");
  sub->add_flag("--states", o->states, "Also explore it and print its state count and time");
  sub->callback([o, sub, &ctx] {
    ctx.run = [o, sub, &ctx] {
      if (!o->states) refuse_exploration_options(*sub, "expand explores nothing without --states");
      return run_expand(*o, ctx);
    };
  });
}

void add_statespace_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<StatespaceOptions>();
  CLI::App* sub = app.add_subcommand(
      "statespace",
      "Explore the reachability graph and print the Model Checking Contest StateSpace lines");
  add_net_options(sub, o->net);
  sub->add_flag(
      "--gspn", o->gspn,
      "GSPN firing (immediate transitions and priorities pre-empt), the default for a scenario");
  sub->add_flag("--pt", o->pt,
                "The untimed P/T rule of the Model Checking Contest, the default for a net file");
  sub->callback([o, &ctx] { ctx.run = [o, &ctx] { return run_statespace(*o, ctx); }; });
}

void add_lint_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<LintCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "lint",
      "Check a scenario for mistakes that make its numbers mean little: messages never sent or "
      "never received, robots without initial predicates or that never act, measures naming "
      "fewer robots than the team has, predicates the ODE field does not compute");
  add_net_options(sub, o->net);
  team_options::add_world_option(*sub, o->world, "gspn or ode (ode: also the field's predicates)");
  sub->add_option("--until", o->until, "An end condition a launch would be given");
  sub->callback([o, &ctx] { ctx.run = [o] { return run_lint(*o); }; });
}

void add_analyse_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<AnalyseOptions>();
  CLI::App* sub = app.add_subcommand(
      "analyse",
      "Logical properties, CTMC, steady state, absorption and transient measures of a net");
  sub->alias("analyze");
  add_net_options(sub, o->net);
  sub->add_option(
      "-m,--measure", o->measures,
      "NAME=DEFINITION: a condition (#p > 0 && q), E[expr], D[#p] or T(transition); repeatable");
  sub->add_option("-Q,--query", o->queries,
                  "A CSL query as PRISM writes it: 'P=? [F<=t psi]', 'P=? [phi U<=t psi]', "
                  "'P=? [F psi]', 'S=? [phi]', 'T=? [F psi]' (mean time), or a reward over a "
                  "measure: 'R{\"m\"}=? [C<=t]', 'R{\"m\"}=? [I=t]', 'R{\"m\"}=? [S]'; "
                  "repeatable, after the scenario's queries. Also P>=p [...], S<p [...], "
                  "G, X, F[t1,t2], F>=t, R=? [F psi], filter(op, property, states), \"label\" "
                  "and measure names (docs/properties.md)");
  sub->add_option("-P,--property-file", o->property_files,
                  "A file of properties, one a line (// and # start comments); repeatable")
      ->check(CLI::ExistingFile);
  sub->add_flag("--steady", o->steady,
                "Steady-state values (the default when --times is not given)");
  sub->add_flag("--largest-class", o->largest_class,
                "Steady state of the largest communicating class alone, the rates that leave it "
                "cut: the long run of a chain whose few absorbing states come from too little "
                "data (docs/properties.md)");
  sub->add_option("--times", o->times,
                  "Transient time points: START:STOP:STEP or a list t1,t2,...");
  sub->add_option("--plot", o->plot,
                  "With a swept --set: write the values as an SVG plot, one panel per measure "
                  "and query, to FILE");
  sub->add_option("--json", o->json,
                  "Write the machine-readable result (docs/analysis-json.md) to FILE");
  sub->add_option("--method", o->method,
                  "Linear solver: auto, direct (UMFPACK), gauss-seidel or jacobi")
      ->capture_default_str();
  sub->add_option("--tolerance", o->tolerance, "Residual target of iterative solvers (1-norm)")
      ->capture_default_str();
  sub->add_option("--relaxation", o->relaxation,
                  "SOR relaxation factor for gauss-seidel: auto (searched from 1 upwards while "
                  "the sweeps speed up) or a number in (0, 2)")
      ->capture_default_str();
  sub->add_option("--max-iterations", o->max_iterations, "Iteration limit of iterative solvers")
      ->capture_default_str();
  sub->add_option("--epsilon", o->epsilon, "Transient truncation error bound per value")
      ->capture_default_str();
  sub->add_flag("--no-semiflows", o->no_semiflows, "Skip P- and T-semiflows");
  sub->add_flag("--no-symmetry", o->no_symmetry,
                "Explore every marking: no reduction by the robots that a scenario's template "
                "makes interchangeable (on by default where exact: docs/symmetry.md)");
  sub->add_flag("--one-order", o->one_order,
                "Fire immediate transitions that cannot affect one another in one order only: "
                "the same tangible markings, measures, queries and throughputs, fewer vanishing "
                "markings (their count then covers that order; docs/symmetry.md)");
  add_engine_options(sub, o->engine, "exact", true);
  add_slurm_options(sub, o->slurm, "round of the simulation's path slices and batches",
                    SlurmUse::kPieces);
  sub->callback([o, sub, &ctx] {
    // Each task: this command again, answering its share of a round's pieces.
    o->slurm.command = task_command(*sub, {"json", "plot"});
    for (const char* word : {"--slurm-task", "--slurm-round", "{round}", "--slurm-index", "{task}"})
      o->slurm.command.push_back(word);
    ctx.run = [o, sub, &ctx] {
      refuse_slurm_options_alone(*sub, o->slurm);
      return run_analyse(*o, ctx);
    };
  });
}

void add_export_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* sub = app.add_subcommand("export", "Write a net (or its CTMC) in another format");
  add_net_options(sub, o->net);
  sub->add_option(
         "--to", o->to,
         "pnml (ISO P/T), pipe (PIPE GSPN), yaml (TaskNet), dot (the net), rg-dot (reachability "
         "graph) or prism (explicit CTMC .sta/.tra/.lab)")
      ->required();
  sub->add_option("-o,--out,--output", o->output,
                  "Output file (default: stdout); for prism the base name");
  sub->add_option("--label", o->labels,
                  "prism: NAME=CONDITION written as a label, or the NAME of a scenario's label "
                  "or condition measure; repeatable");
  sub->add_option("--reward", o->rewards,
                  "prism: NAME=DEFINITION (a condition, E[expr] or T(transition)), or the NAME "
                  "of a scenario's reward structure or measure, written as state reward rates "
                  "(an impulse at its transition's firing rate): BASE.srew, or BASE.NAME.srew each "
                  "when repeated");
  sub->callback([o, sub, &ctx] {
    ctx.run = [o, sub, &ctx] {
      if (o->to != "rg-dot" && o->to != "prism")
        refuse_exploration_options(
            *sub, "export --to " + o->to + " explores no state space (rg-dot and prism do)");
      return run_export(*o, ctx);
    };
  });
}

}  // namespace

void add_net_commands(CLI::App& app, CommandContext& ctx) {
  add_expand_command(app, ctx);
  add_statespace_command(app, ctx);
  add_lint_command(app, ctx);
  add_analyse_command(app, ctx);
  add_optimise_command(app, ctx);
  add_export_command(app, ctx);
}

}  // namespace tasknet::runtime::cli
