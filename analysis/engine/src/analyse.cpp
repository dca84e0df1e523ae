#include "tasknet/analysis/analyse.hpp"

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>

#include "tasknet/analysis/symmetry.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::analysis {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The class with the most states, and how many classes have that many.
std::pair<std::size_t, std::size_t> largest_class(const ClassStructure& classes) {
  std::size_t best = 0, ties = 1;
  for (std::size_t c = 1; c < classes.classes.size(); ++c) {
    const std::size_t size = classes.classes[c].states.size(),
                      most = classes.classes[best].states.size();
    if (size > most) {
      best = c;
      ties = 1;
    } else if (size == most) {
      ++ties;
    }
  }
  return {best, ties};
}

}  // namespace

AnalysisResult analyse(const Net& net, const AnalysisRequest& request) {
  AnalysisResult out;
  if (request.semiflows) {
    out.p_flows = p_semiflows(net, request.semiflow_limit);
    out.t_flows = t_semiflows(net, request.semiflow_limit);
  }
  ExplorationResult explored = explore(net, request.exploration);
  out.status = explored.status;
  out.unbounded = std::move(explored.unbounded);
  out.exploration_seconds = explored.seconds;
  out.graph = std::move(explored.graph);
  out.graph_bytes = out.graph.memory_bytes();
  out.graph.release_index();
  if (out.status == ExplorationStatus::kCancelled) {
    out.cancelled = true;
    return out;
  }
  if (out.status == ExplorationStatus::kUnbounded) {
    out.coverability = coverability_tree(net, request.exploration.rule);
    return out;
  }
  if (out.status != ExplorationStatus::kComplete) return out;
  if (request.qualitative) {
    const auto started = Clock::now();
    out.logic = qualitative(out.graph);
    out.qualitative_seconds = since(started);
  }
  if (request.exploration.rule != FiringRule::kGspn) return out;

  const bool numbers =
      request.chain || request.steady || !request.times.empty() || !request.measures.empty();
  if (!numbers) return out;
  CtmcBuild built = build_ctmc(out.graph);
  out.ctmc_seconds = built.seconds;
  if (!built.chain) {
    out.ctmc_error = built.error;
    return out;
  }
  out.chain = std::move(built.chain);
  const Ctmc& chain = *out.chain;

  auto started = Clock::now();
  std::vector<MeasureRewards> rewards;
  for (const Measure& m : request.measures) rewards.push_back(measure_rewards(m, out.graph, chain));
  out.measures_seconds = since(started);
  if (!request.keep_graph) out.graph.release_edges();

  started = Clock::now();
  if (out.logic && out.graph.vanishing_count() == 0) {
    // Same edges (plus self-loops): the graph's components are the chain's classes, and its
    // breadth-first levels (a parent is one level up) give a single class's period.
    std::vector<std::uint32_t> levels(out.graph.size(), 0);
    for (StateIndex s = 1; s < out.graph.size(); ++s) levels[s] = levels[out.graph.parent(s)] + 1;
    out.classes = classify(chain, std::move(out.logic->graph_components), levels);
    out.logic->graph_components = {};
  } else {
    out.classes = classify(chain);
  }
  out.classes_seconds = since(started);
  if (request.steady) {
    started = Clock::now();
    if (request.largest_class && out.classes->classes.size() > 1) {
      const auto [largest, ties] = largest_class(*out.classes);
      if (ties > 1) {
        const std::size_t size = out.classes->classes[largest].states.size();
        out.steady_error = "the chain has " + std::to_string(ties) + " communicating classes of " +
                           std::to_string(size) + (size == 1 ? " state" : " states") +
                           ", none larger: which one's steady state to give is not defined";
        return out;
      }
      out.steady_class = largest;
      out.steady = steady_state_within(*out.chain, *out.classes, largest, request.solver);
    } else {
      out.steady = steady_state_borrowing(*out.chain, *out.classes, request.solver);
    }
    out.steady_seconds = since(started);
    out.probability_sum =
        std::accumulate(out.steady->distribution.begin(), out.steady->distribution.end(), 0.0);
  }
  auto interrupted = [](const std::atomic<bool>* flag) { return flag && flag->load(); };
  if (interrupted(request.solver.cancel)) {
    out.cancelled = true;
    return out;
  }
  if (!request.times.empty()) {
    std::vector<std::vector<double>> flat;  // copied only now: a reward vector per state is large
    for (const MeasureRewards& m : rewards)
      for (const auto& r : m.rewards) flat.push_back(r);
    out.curves = transient_borrowing(*out.chain, flat, request.times, request.transient);
  }
  if ((out.curves && out.curves->cancelled) || interrupted(request.transient.cancel)) {
    out.cancelled = true;
    return out;
  }

  std::size_t row = 0;
  for (std::size_t k = 0; k < request.measures.size(); ++k) {
    MeasureResult mr;
    mr.measure = request.measures[k];
    mr.values = rewards[k].values;
    for (const auto& r : rewards[k].rewards) {
      if (out.steady) {
        double v = 0;
        for (std::size_t i = 0; i < r.size(); ++i) v += out.steady->distribution[i] * r[i];
        mr.steady.push_back(v);
      }
      if (out.curves) mr.transient.push_back(out.curves->values[row]);
      ++row;
    }
    out.measures.push_back(std::move(mr));
  }
  return out;
}

namespace {

const char* kind_name(MeasureKind k) {
  switch (k) {
    case MeasureKind::kProbability:
      return "probability";
    case MeasureKind::kExpectation:
      return "expectation";
    case MeasureKind::kDistribution:
      return "distribution";
    case MeasureKind::kThroughput:
      return "throughput";
  }
  return "probability";
}

nlohmann::json flows_json(const Net& net, const SemiflowResult& flows, bool places) {
  nlohmann::json list = nlohmann::json::array();
  for (const Semiflow& f : flows.flows) {
    nlohmann::json item = nlohmann::json::object();
    for (const auto& [i, w] : f) item[places ? net.place(i).id : net.transition(i).id] = w;
    list.push_back(item);
  }
  return {{"complete", flows.complete}, {"count", flows.flows.size()}, {"flows", list}};
}

nlohmann::json solve_json(const SolveReport& r) {
  nlohmann::json j = {{"system", r.system},       {"method", r.method},
                      {"converged", r.converged}, {"iterations", r.iterations},
                      {"residual", r.residual},   {"seconds", r.seconds}};
  if (r.method != "UMFPACK LU") j["relaxation"] = r.relaxation;
  if (!r.message.empty()) j["message"] = r.message;
  if (!r.has_value) j["has_value"] = false;
  return j;
}

}  // namespace

namespace {

const char* status_name(ExplorationStatus status) {
  switch (status) {
    case ExplorationStatus::kComplete:
      return "complete";
    case ExplorationStatus::kUnbounded:
      return "unbounded";
    case ExplorationStatus::kCancelled:
      return "cancelled";
    case ExplorationStatus::kLimitReached:
      return "state limit reached";
    case ExplorationStatus::kMemoryLimit:
      return "memory limit reached";
  }
  return "complete";
}

nlohmann::json marking_json(const Net& net, const Marking& m) {
  nlohmann::json marking = nlohmann::json::object();
  for (PlaceIndex p = 0; p < m.size(); ++p)
    if (m[p]) marking[net.place(p).id] = m[p];
  return marking;
}

nlohmann::json unbounded_json(const Net& net, const UnboundedWitness& w) {
  nlohmann::json prefix = nlohmann::json::array(), pump = nlohmann::json::array();
  for (auto t : w.prefix) prefix.push_back(net.transition(t).id);
  for (auto t : w.pump) pump.push_back(net.transition(t).id);
  return {{"place", net.place(w.place).id}, {"prefix", prefix}, {"pump", pump}};
}

nlohmann::json coverability_json(const Net& net, const CoverabilityTree& tree) {
  nlohmann::json bounds = nlohmann::json::object();
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    const Tokens b = tree.place_bounds[p];
    bounds[net.place(p).id] = b == kOmega ? nlohmann::json("omega") : nlohmann::json(b);
  }
  return {{"nodes", tree.nodes.size()}, {"bounds", bounds}, {"truncated", tree.truncated}};
}

nlohmann::json qualitative_json(const Net& net, const AnalysisResult& r) {
  const QualitativeReport& q = *r.logic;
  nlohmann::json bounds = nlohmann::json::object();
  for (PlaceIndex p = 0; p < net.place_count(); ++p) bounds[net.place(p).id] = q.place_bounds[p];
  nlohmann::json sequence = nlohmann::json::array(), dead = nlohmann::json::array(),
                 not_live = nlohmann::json::array();
  for (auto t : q.deadlock_sequence) sequence.push_back(net.transition(t).id);
  for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
    if (!q.fires[t]) dead.push_back(net.transition(t).id);
    if (!q.live[t]) not_live.push_back(net.transition(t).id);
  }
  const nlohmann::json reversible = q.reversible_decided ? nlohmann::json(q.reversible) : nullptr;
  nlohmann::json j = {{"max_bound", q.max_bound},
                      {"safe", q.safe()},
                      {"bounds", bounds},
                      {"deadlocks", q.deadlocks},
                      {"deadlock_free", q.deadlocks == 0},
                      {"deadlock_sequence", sequence},
                      {"live", q.all_live()},
                      {"dead_transitions", dead},
                      {"non_live_transitions", not_live},
                      {"reversible", reversible},
                      {"components", q.components},
                      {"terminal_components", q.terminal_components},
                      {"seconds", r.qualitative_seconds}};
  if (q.first_deadlock)
    j["deadlock_marking"] = marking_json(net, r.graph.marking(*q.first_deadlock));
  return j;
}

nlohmann::json ctmc_json(const AnalysisResult& r) {
  std::size_t closed = 0, transient_states = 0;
  nlohmann::json periods = nlohmann::json::object();
  for (const ChainClass& c : r.classes->classes) {
    if (c.closed) {
      ++closed;
      periods[std::to_string(c.period)] = periods.value(std::to_string(c.period), 0) + 1;
    } else {
      transient_states += c.states.size();
    }
  }
  return {{"states", r.chain->size()},
          {"entries", r.chain->rates.entries()},
          {"classes", r.classes->classes.size()},
          {"closed_classes", closed},
          {"closed_class_periods", periods},
          {"transient_states", transient_states},
          {"seconds", r.ctmc_seconds},
          {"classes_seconds", r.classes_seconds},
          {"bytes", r.chain->memory_bytes()}};
}

// The closed classes the chain ends in, with their probabilities and an example marking each.
nlohmann::json absorption_json(const Net& net, const AnalysisResult& r) {
  nlohmann::json absorption = nlohmann::json::array();
  for (std::size_t c = 0; c < r.classes->classes.size(); ++c) {
    const ChainClass& k = r.classes->classes[c];
    if (!k.closed || r.steady->class_probability[c] <= 0) continue;
    absorption.push_back({{"probability", r.steady->class_probability[c]},
                          {"states", k.states.size()},
                          {"period", k.period},
                          {"example_marking",
                           marking_json(net, r.graph.marking(r.chain->graph_state(k.states[0])))}});
  }
  nlohmann::json j = {{"classes", absorption}};
  if (r.steady->mean_time_to_absorption) j["mean_time"] = *r.steady->mean_time_to_absorption;
  return j;
}

nlohmann::json measures_json(const AnalysisResult& r) {
  nlohmann::json measures = nlohmann::json::object();
  // A solve that left no value gives no steady-state value (null); an unconverged one gives its
  // last iterate, flagged.
  const bool steady_value = !r.steady || r.steady->has_value();
  const bool steady_converged = !r.steady || r.steady->converged();
  for (const MeasureResult& m : r.measures) {
    nlohmann::json item = {{"kind", kind_name(m.measure.kind)},
                           {"definition", m.measure.definition}};
    if (!m.steady.empty() && !steady_converged) item["steady_converged"] = false;
    auto curve = [&](std::size_t row) {
      nlohmann::json points = nlohmann::json::array();
      for (std::size_t t = 0; t < r.curves->times.size(); ++t)
        points.push_back({{"t", r.curves->times[t]}, {"value", m.transient[row][t]}});
      return points;
    };
    if (m.measure.kind == MeasureKind::kDistribution) {
      nlohmann::json dist = nlohmann::json::object(), curves = nlohmann::json::object();
      for (std::size_t k = 0; k < m.values.size(); ++k) {
        if (!m.steady.empty())
          dist[std::to_string(m.values[k])] =
              steady_value ? nlohmann::json(m.steady[k]) : nlohmann::json(nullptr);
        if (r.curves) curves[std::to_string(m.values[k])] = curve(k);
      }
      if (!m.steady.empty()) item["steady"] = dist;
      if (r.curves) item["transient"] = curves;
    } else {
      if (!m.steady.empty())
        item["steady"] = steady_value ? nlohmann::json(m.steady[0]) : nlohmann::json(nullptr);
      if (r.curves) item["transient"] = curve(0);
    }
    measures[m.measure.name] = item;
  }
  return measures;
}

}  // namespace

nlohmann::json to_json(const Net& net, const AnalysisResult& r) {
  nlohmann::json j;
  j["format"] = "tasknet-analysis/1";
  j["net"] = {
      {"name", net.name()}, {"places", net.place_count()}, {"transitions", net.transition_count()}};
  j["status"] = status_name(r.status);
  const bool one_order = r.graph.interleavings() == Interleavings::kOneOrder;
  j["states"] = {{"total", r.graph.size()},
                 {"tangible", r.graph.tangible_count()},
                 {"vanishing", r.graph.vanishing_count()},
                 {"deadlocks", r.graph.deadlock_count()},
                 {"edges", r.graph.edge_count()},
                 {"interleavings", one_order ? "one order" : "all"},
                 {"seconds", r.exploration_seconds},
                 {"bytes", r.graph_bytes}};
  if (const Symmetry* g = r.graph.symmetry()) {
    j["states"]["symmetry"] = {{"group", g->description()},
                               {"order", g->group_order()},
                               {"represented_markings", r.graph.represented_markings()},
                               {"represented_tangible", r.graph.represented_tangible()}};
  }
  if (r.unbounded) j["unbounded"] = unbounded_json(net, *r.unbounded);
  if (r.coverability) j["coverability"] = coverability_json(net, *r.coverability);
  if (r.logic) j["qualitative"] = qualitative_json(net, r);
  if (r.p_flows) j["p_semiflows"] = flows_json(net, *r.p_flows, true);
  if (r.t_flows) j["t_semiflows"] = flows_json(net, *r.t_flows, false);
  if (!r.ctmc_error.empty()) j["ctmc_error"] = r.ctmc_error;
  if (r.chain) j["ctmc"] = ctmc_json(r);
  if (r.steady) {
    nlohmann::json solves = nlohmann::json::array();
    for (const auto& s : r.steady->solves) solves.push_back(solve_json(s));
    j["solver"] = {{"solves", solves},
                   {"converged", r.steady->converged()},
                   {"seconds", r.steady_seconds},
                   {"probability_sum", r.probability_sum}};
    if (r.steady_class) {
      const ChainClass& k = r.classes->classes[*r.steady_class];
      j["steady_class"] = {{"states", k.states.size()},
                           {"tangible_states", r.chain->size()},
                           {"closed", k.closed},
                           {"classes", r.classes->classes.size()},
                           {"example_marking",
                            marking_json(net, r.graph.marking(r.chain->graph_state(k.states[0])))}};
    } else {
      j["absorption"] = absorption_json(net, r);
    }
  }
  if (r.curves) {
    j["transient"] = {{"uniformisation_rate", r.curves->uniformisation_rate},
                      {"steps", r.curves->steps},
                      {"error_bound", r.curves->error_bound},
                      {"seconds", r.curves->seconds}};
    if (r.curves->steady_after) j["transient"]["steady_after_step"] = *r.curves->steady_after;
  }
  j["measures"] = measures_json(r);
  return j;
}

std::vector<double> parse_time_grid(const std::string& text, const SourceLocation& where) {
  std::vector<double> out;
  auto number = [&](std::string_view s) {
    auto v = parse_double(s);
    if (!v || *v < 0 || !std::isfinite(*v))
      throw InputError(where,
                       "time '" + std::string(s) + "' in '" + text + "' is not a number >= 0");
    return *v;
  };
  if (text.find(':') != std::string::npos) {
    const auto a = text.find(':'), b = text.find(':', a + 1);
    if (b == std::string::npos || text.find(':', b + 1) != std::string::npos)
      throw InputError(where, "time grid '" + text + "' must be START:STOP:STEP");
    const double start = number(std::string_view(text).substr(0, a));
    const double stop = number(std::string_view(text).substr(a + 1, b - a - 1));
    const double step = number(std::string_view(text).substr(b + 1));
    if (step <= 0) throw InputError(where, "time grid '" + text + "' needs a step > 0");
    if (stop < start) throw InputError(where, "time grid '" + text + "' stops before it starts");
    const auto count = static_cast<std::size_t>(std::floor((stop - start) / step + 1e-9)) + 1;
    if (count > 1000000)
      throw InputError(where, "time grid '" + text + "' has more than 10^6 points");
    for (std::size_t k = 0; k < count; ++k) out.push_back(start + static_cast<double>(k) * step);
    return out;
  }
  std::size_t start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    if (i == text.size() || text[i] == ',') {
      out.push_back(number(std::string_view(text).substr(start, i - start)));
      start = i + 1;
    }
  }
  return out;
}

}  // namespace tasknet::analysis
