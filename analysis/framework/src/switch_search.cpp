#include "tasknet/framework/switch_search.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "tasknet/analysis/analyse.hpp"
#include "tasknet/analysis/queries.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/framework/scenario.hpp"

namespace tasknet::analysis {

namespace {

const SourceLocation kSwitch{"--switch", 0};

// The transitions of the expanded net that are `name` (its variants name~k included).
std::vector<TransitionIndex> variants_of(const Net& net, const std::string& name) {
  std::vector<TransitionIndex> found;
  for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
    const std::string& id = net.transition(t).id;
    if (id == name || id.rfind(name + "~", 0) == 0) found.push_back(t);
  }
  return found;
}

std::set<PlaceIndex> input_places(const Net& net, const std::vector<TransitionIndex>& ts) {
  std::set<PlaceIndex> places;
  for (TransitionIndex t : ts)
    for (const Arc& a : net.transition(t).inputs) places.insert(a.place);
  return places;
}

// The two alternatives checked on the scenario as written: their weights there.
std::vector<double> checked_alternatives(const Net& net, const std::vector<std::string>& names) {
  if (names.size() != 2)
    throw InputError(kSwitch,
                     "expected two transitions, MODEL.T1,MODEL.T2 (e.g. "
                     "Score_Goal.t3,Score_Goal.t4); got " +
                         std::to_string(names.size()));
  std::vector<std::vector<TransitionIndex>> found;
  std::vector<double> weights;
  for (const std::string& name : names) {
    if (name.find('.') == std::string::npos)
      throw InputError(kSwitch, "'" + name + "': expected MODEL.TRANSITION, e.g. Score_Goal.t3");
    found.push_back(variants_of(net, name));
    if (found.back().empty())
      throw InputError(kSwitch, "'" + name + "' is no transition of the scenario's net");
    for (TransitionIndex t : found.back())
      if (!net.transition(t).immediate())
        throw InputError(kSwitch, "'" + name +
                                      "' is timed: a switch is a choice between immediate "
                                      "transitions");
    weights.push_back(net.transition(found.back().front()).weight);
  }
  if (names[0] == names[1]) throw InputError(kSwitch, "'" + names[0] + "' is given twice");
  const std::set<PlaceIndex> a = input_places(net, found[0]), b = input_places(net, found[1]);
  bool shared = false;
  for (PlaceIndex p : a) shared = shared || b.count(p) > 0;
  if (!shared)
    throw InputError(kSwitch, "'" + names[0] + "' and '" + names[1] +
                                  "' share no input place: they are never in conflict, so "
                                  "there is no choice between them to decide");
  return weights;
}

class Evaluator {
 public:
  Evaluator(const std::string& scenario, const std::vector<std::string>& sets,
            const SwitchSearch& search)
      : scenario_(scenario), sets_(sets), search_(search) {}

  // The objective with weights (share, 1 − share).
  double operator()(double share) {
    std::vector<std::string> sets = sets_;
    sets.push_back("weights." + search_.alternatives[0] + "=" + format_double(share));
    sets.push_back("weights." + search_.alternatives[1] + "=" + format_double(1 - share));
    return value(build_scenario(load_scenario(scenario_, sets)));
  }

  double value(const ScenarioNet& sn) {
    ++analyses_;
    if (search_.progress) search_.progress(analyses_);
    return exact_objective(sn, search_.objective, search_.objective_option, search_.cancel);
  }

  int analyses() const { return analyses_; }

 private:
  std::string scenario_;
  std::vector<std::string> sets_;
  const SwitchSearch& search_;
  int analyses_ = 0;
};

// Golden-section search for the best share in [low, high] (`better`: the order wanted).
template <class Better>
SwitchPoint refine(Evaluator& f, double low, double high, double tolerance, Better better,
                   const std::atomic<bool>* cancel) {
  const double ratio = (std::sqrt(5.0) - 1) / 2;
  double a = low, b = high;
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > tolerance && !(cancel && cancel->load())) {
    if (better(fc, fd)) {
      b = d, d = c, fd = fc;
      c = b - ratio * (b - a);
      fc = f(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + ratio * (b - a);
      fd = f(d);
    }
  }
  return better(fc, fd) ? SwitchPoint{c, fc} : SwitchPoint{d, fd};
}

// The best point of the grid, refined around it.
template <class Better>
SwitchPoint best_of(Evaluator& f, const std::vector<SwitchPoint>& grid, const SwitchSearch& s,
                    Better better) {
  std::size_t at = 0;
  for (std::size_t i = 1; i < grid.size(); ++i)
    if (better(grid[i].value, grid[at].value)) at = i;
  const double low = grid[at == 0 ? 0 : at - 1].share;
  const double high = grid[std::min(grid.size() - 1, at + 1)].share;
  const SwitchPoint refined = refine(f, low, high, s.tolerance, better, s.cancel);
  return better(refined.value, grid[at].value) ? refined : grid[at];
}

}  // namespace

double exact_objective(const Net& net, const std::vector<Measure>& measures,
                       const QueryNames& names, const std::string& objective,
                       const std::string& option, const std::atomic<bool>* cancel) {
  AnalysisRequest request;
  request.measures = measures;
  request.qualitative = false;
  request.semiflows = false;
  // A query computes the steady state itself when it needs one; a measure's value is its steady
  // state. (The steady state of a chain with transient markings solves their expected times: on a
  // long chain that is most of the work, and a P=? [F ...] does not use it.)
  request.steady = objective.find("=?") == std::string::npos;
  request.chain = true;
  request.exploration.cancel = cancel;
  request.solver.cancel = cancel;
  request.transient.cancel = cancel;
  const AnalysisResult r = analyse(net, request);
  if (r.cancelled || (cancel && cancel->load())) throw std::runtime_error("interrupted");
  if (!r.chain)
    throw std::runtime_error("no Markov chain: " + (r.ctmc_error.empty()
                                                        ? std::string("the exploration did not "
                                                                      "finish")
                                                        : r.ctmc_error));
  if (objective.find("=?") != std::string::npos) {
    const Query q = parse_query(objective, net, {option, 0}, names);
    return evaluate_query(q, r.graph, *r.chain, request.solver, request.transient,
                          r.steady ? &*r.steady : nullptr)
        .value;
  }
  for (const MeasureResult& m : r.measures)
    if (m.measure.name == objective && m.steady.size() == 1) return m.steady[0];
  throw InputError({option, 0},
                   "'" + objective +
                       "' is neither a query (P=? [...], T=? [...], ...) nor a measure of the "
                       "scenario with one value");
}

double exact_objective(const ScenarioNet& sn, const std::string& objective,
                       const std::string& option, const std::atomic<bool>* cancel) {
  return exact_objective(sn.expanded.net, sn.measures, sn.names, objective, option, cancel);
}

SwitchResult search_switch(const std::string& scenario, const std::vector<std::string>& sets,
                           const SwitchSearch& s) {
  SwitchResult r;
  Evaluator f(scenario, sets, s);
  const ScenarioNet written = build_scenario(load_scenario(scenario, sets));
  r.written = checked_alternatives(written.expanded.net, s.alternatives);
  const double total = r.written[0] + r.written[1];
  r.as_written = {total > 0 ? r.written[0] / total : 0.5, f.value(written)};
  if (s.grid < 1 || s.grid > 10000) throw InputError({"--grid", 0}, "must be in 1..10000");
  if (!(s.tolerance > 0 && s.tolerance < 1))
    throw InputError({"--tolerance", 0}, "must be in (0, 1)");
  for (int i = 0; i <= s.grid; ++i) {
    if (s.cancel && s.cancel->load()) {
      r.cancelled = true;
      return r;
    }
    const double share = static_cast<double>(i) / s.grid;
    r.grid.push_back({share, f(share)});
  }
  auto larger = [](double a, double b) { return a > b; };
  auto smaller = [](double a, double b) { return a < b; };
  r.best = s.maximise ? best_of(f, r.grid, s, larger) : best_of(f, r.grid, s, smaller);
  r.worst = s.maximise ? best_of(f, r.grid, s, smaller) : best_of(f, r.grid, s, larger);
  r.cancelled = s.cancel && s.cancel->load();
  r.analyses = f.analyses();
  return r;
}

}  // namespace tasknet::analysis
