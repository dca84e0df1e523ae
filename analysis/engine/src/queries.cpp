#include "tasknet/analysis/queries.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "tasknet/analysis/file_io.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::analysis {
namespace {

bool identifier_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == ':' ||
         c == '#' || c == '\'';
}

// The position of a top-level `U` operator (outside parentheses and quotes), or npos.
std::size_t until_position(std::string_view body) {
  int depth = 0;
  bool quoted = false;
  for (std::size_t i = 0; i < body.size(); ++i) {
    const char c = body[i];
    if (c == '\'' || c == '"') quoted = !quoted;
    if (quoted) continue;
    if (c == '(' || c == '[') ++depth;
    if (c == ')' || c == ']') --depth;
    if (c != 'U' || depth != 0) continue;
    const bool before = i == 0 || !identifier_char(body[i - 1]);
    const bool after = i + 1 == body.size() || !identifier_char(body[i + 1]) ||
                       body[i + 1] == '<' || body[i + 1] == '>' || body[i + 1] == '[';
    if (before && after && !(i + 1 < body.size() && body[i + 1] == '\'')) return i;
  }
  return std::string_view::npos;
}

// The arguments of `filter(a, b, c)` split at its top-level commas.
std::vector<std::string_view> top_level_arguments(std::string_view inside) {
  std::vector<std::string_view> out;
  int depth = 0;
  bool quoted = false;
  std::size_t start = 0;
  for (std::size_t i = 0; i < inside.size(); ++i) {
    const char c = inside[i];
    if (c == '"') quoted = !quoted;
    if (quoted) continue;
    if (c == '(' || c == '[' || c == '{') ++depth;
    if (c == ')' || c == ']' || c == '}') --depth;
    if (c == ',' && depth == 0) {
      out.push_back(trim(inside.substr(start, i - start)));
      start = i + 1;
    }
  }
  out.push_back(trim(inside.substr(start)));
  return out;
}

class QueryParser {
 public:
  QueryParser(std::string_view text, const Net& net, const SourceLocation& where,
              const QueryNames& names)
      : text_(text), net_(net), where_(where), names_(names) {}

  Query parse() {
    std::string_view s = trim(text_);
    if (s.substr(0, 7) == "filter(") return parse_filter(s);
    Query q = parse_property(s);
    q.text = std::string(trim(text_));
    return q;
  }

 private:
  Query parse_filter(std::string_view s) {
    if (s.back() != ')') fail("expected filter(op, property[, states]) with a closing ')'");
    const std::vector<std::string_view> args = top_level_arguments(s.substr(7, s.size() - 8));
    if (args.size() < 2 || args.size() > 3) fail("expected filter(op, property[, states])");
    static const std::vector<std::pair<std::string_view, Query::Filter>> kOps = {
        {"min", Query::Filter::kMin},       {"max", Query::Filter::kMax},
        {"avg", Query::Filter::kAvg},       {"sum", Query::Filter::kSum},
        {"count", Query::Filter::kCount},   {"forall", Query::Filter::kForall},
        {"exists", Query::Filter::kExists}, {"first", Query::Filter::kFirst}};
    Query::Filter op = Query::Filter::kNone;
    for (const auto& [name, f] : kOps)
      if (args[0] == name) op = f;
    if (op == Query::Filter::kNone)
      fail("unknown filter '" + std::string(args[0]) +
           "'; expected min, max, avg, sum, count, forall, exists or first");
    Query q;
    if (is_state_formula(args[1])) {
      q.kind = Query::Kind::kCondition;
      q.target = condition(args[1]);
      q.compare = Query::Compare::kGreaterEqual;  // holds where its value is 1
      q.threshold = 1;
    } else {
      q = parse_property(args[1]);
    }
    const bool boolean =
        op == Query::Filter::kCount || op == Query::Filter::kForall || op == Query::Filter::kExists;
    if (boolean && q.compare == Query::Compare::kNone)
      fail("filter " + std::string(args[0]) +
           " counts states where the property holds: give a comparison, e.g. P>=0.9 [...]");
    if (!boolean && q.compare != Query::Compare::kNone)
      fail("filter " + std::string(args[0]) + " takes a value (P=? [...]), not a comparison");
    q.filter = op;
    if (args.size() == 3 && args[2] == "\"init\"")
      q.filter_initial = true;
    else if (args.size() == 3 && args[2] != "true")
      q.filter_states = condition(args[2]);
    q.text = std::string(trim(text_));
    return q;
  }

  // A filter's property may be a condition: "goal" || #p > 0, as against P>=0.9 [F goal].
  static bool is_state_formula(std::string_view s) {
    s = trim(s);
    const bool operator_letter =
        !s.empty() && std::string_view("PSTR").find(s[0]) != std::string_view::npos;
    return !(operator_letter && s.back() == ']');
  }

  Query parse_property(std::string_view s) {
    Query q;
    q.text = std::string(s);
    if (s.size() < 4 || (s[0] != 'P' && s[0] != 'S' && s[0] != 'T' && s[0] != 'R'))
      fail(
          "expected P=? [...], S=? [...], T=? [F ...], R{\"reward\"}=? [...], a comparison "
          "such as P>=0.9 [...], or filter(op, property)");
    const char op = s[0];
    s = trim(s.substr(1));
    if (op == 'R') q.reward = reward_structure(s);
    comparison(s, op, q);
    if (s.empty() || s.front() != '[' || s.back() != ']')
      fail("expected the path formula in brackets: " + std::string(1, op) + "=? [ ... ]");
    const std::string_view body = trim(s.substr(1, s.size() - 2));
    switch (op) {
      case 'R':
        q.kind = Query::Kind::kReward;
        reward_path(body, q);
        break;
      case 'S':
        q.kind = Query::Kind::kSteady;
        q.target = condition(body);
        break;
      case 'T': {
        q.kind = Query::Kind::kMeanTime;
        if (!starts_operator(body, 'F')) fail("T=? takes F and a condition: T=? [F psi]");
        std::string_view rest = trim(body.substr(1));
        if (!rest.empty() && (rest[0] == '<' || rest[0] == '>' || rest[0] == '['))
          fail("T=? takes no time bound: T=? [F psi]");
        q.target = condition(rest);
        break;
      }
      default:
        path(body, q);
    }
    return q;
  }

  // =? or <, <=, >, >= and a number, after the operator; `s` is advanced past it.
  void comparison(std::string_view& s, char op, Query& q) {
    if (s.substr(0, 2) == "=?") {
      s = trim(s.substr(2));
      return;
    }
    if (op == 'T') fail("expected '=?' after T: T=? [F psi]");
    if (s.substr(0, 2) == "<=")
      q.compare = Query::Compare::kLessEqual;
    else if (s.substr(0, 2) == ">=")
      q.compare = Query::Compare::kGreaterEqual;
    else if (s.substr(0, 1) == "<")
      q.compare = Query::Compare::kLess;
    else if (s.substr(0, 1) == ">")
      q.compare = Query::Compare::kGreater;
    else
      fail(std::string("expected '=?' or a comparison (<, <=, >, >= and a number) after ") + op);
    s = trim(s.substr(
        q.compare == Query::Compare::kLess || q.compare == Query::Compare::kGreater ? 1 : 2));
    std::size_t end = 0;
    while (end < s.size() && s[end] != '[') ++end;
    const std::optional<double> p = parse_double(std::string(trim(s.substr(0, end))));
    if (!p || !std::isfinite(*p)) fail("the bound of the comparison must be a number");
    if (op != 'R' && !(*p >= 0 && *p <= 1))
      fail("a probability is compared with a number in [0, 1], not " + format_double(*p));
    q.threshold = *p;
    s = trim(s.substr(end));
  }

  // F, G, X, U with their time bounds, inside P[...].
  void path(std::string_view body, Query& q) {
    q.kind = Query::Kind::kReach;
    if (starts_operator(body, 'X')) {
      q.kind = Query::Kind::kNext;
      q.target = condition(trim(body.substr(1)));
      return;
    }
    if (starts_operator(body, 'F') || starts_operator(body, 'G')) {
      q.globally = body[0] == 'G';
      std::string_view rest = trim(body.substr(1));
      time_interval(rest, q);
      q.target = condition(rest);
      return;
    }
    const std::size_t u = until_position(body);
    if (u == std::string_view::npos)
      fail(
          "expected F psi, G phi, X psi or phi U psi (with a time bound <=t, >=t or [t1,t2]) "
          "inside P[ ]");
    q.hold = condition(trim(body.substr(0, u)));
    std::string_view rest = trim(body.substr(u + 1));
    time_interval(rest, q);
    q.target = condition(rest);
  }

  static bool starts_operator(std::string_view body, char op) {
    return body.size() > 1 && body[0] == op &&
           (std::isspace(static_cast<unsigned char>(body[1])) || body[1] == '<' || body[1] == '>' ||
            body[1] == '(' || body[1] == '[' || body[1] == '"' || body[1] == '!');
  }

  // {"name"} at the front of `s` (advanced past it): the reward structure or measure it names.
  RewardStructure reward_structure(std::string_view& s) {
    std::string names;
    for (const RewardStructure& r : names_.rewards) names += (names.empty() ? "" : ", ") + r.name;
    for (const Measure& m : names_.measures)
      if (m.kind != MeasureKind::kDistribution) names += (names.empty() ? "" : ", ") + m.name;
    const std::string known =
        names.empty() ? "none is defined (--measure NAME=DEFINITION, or the scenario's rewards)"
                      : "one of " + names;
    if (s.empty() || s.front() != '{')
      fail("name the reward: R{\"NAME\"}=? [...], NAME a reward structure or measure (" + known +
           ")");
    const std::size_t close = s.find('}');
    if (close == std::string_view::npos) fail("expected '}' after R{\"NAME\"");
    std::string_view name = trim(s.substr(1, close - 1));
    if (name.size() >= 2 && (name.front() == '"' || name.front() == '\'') &&
        name.back() == name.front())
      name = name.substr(1, name.size() - 2);
    s = trim(s.substr(close + 1));
    for (const RewardStructure& r : names_.rewards)
      if (r.name == name) return r;
    for (const Measure& m : names_.measures) {
      if (m.name != name) continue;
      if (m.kind == MeasureKind::kDistribution)
        fail("'" + m.name + "' is a distribution; a reward is a condition, E[expr] or T(t)");
      return RewardStructure{m.name, {{m, 1.0}}};
    }
    fail("no reward structure or measure named '" + std::string(name) + "' (" + known + ")");
  }

  // C<=t, I=t, S or F psi, the path of R.
  void reward_path(std::string_view body, Query& q) {
    if (body == "S") {
      q.reward_path = Query::RewardPath::kLongRun;
      return;
    }
    if (starts_operator(body, 'F')) {
      q.reward_path = Query::RewardPath::kReach;
      q.target = condition(trim(body.substr(1)));
      return;
    }
    const char path = body.empty() ? ' ' : body.front();
    if (path != 'C' && path != 'I') fail("R takes C<=t, I=t, S or F psi");
    std::string_view rest = trim(body.substr(1));
    if (path == 'C') {
      q.reward_path = Query::RewardPath::kCumulative;
      if (rest.substr(0, 2) != "<=") fail("expected C<=t: a cumulative reward needs a time bound");
      rest = trim(rest.substr(2));
    } else {
      q.reward_path = Query::RewardPath::kInstant;
      if (rest.substr(0, 1) != "=") fail("expected I=t: an instantaneous reward needs a time");
      rest = trim(rest.substr(1));
    }
    q.bound = time_value(rest);
    q.upper = *q.bound;
    if (!rest.empty()) fail("unexpected '" + std::string(rest) + "' after the time");
  }

  // An optional time bound at the front of `rest` (advanced past it): <=t or <t (by t), >=t or >t
  // (from t on), [t1,t2] (between). In continuous time < and <= are the same.
  void time_interval(std::string_view& rest, Query& q) {
    if (rest.substr(0, 2) == "<=" || rest.substr(0, 1) == "<") {
      rest = trim(rest.substr(rest[1] == '=' ? 2 : 1));
      q.upper = time_value(rest);
      q.bound = q.upper;
    } else if (rest.substr(0, 2) == ">=" || rest.substr(0, 1) == ">") {
      rest = trim(rest.substr(rest[1] == '=' ? 2 : 1));
      q.lower = time_value(rest);
    } else if (!rest.empty() && rest.front() == '[') {
      const std::size_t close = rest.find(']');
      const std::size_t comma = rest.find(',');
      if (close == std::string_view::npos || comma == std::string_view::npos || comma > close)
        fail("expected a time interval [t1,t2]");
      std::string_view first = trim(rest.substr(1, comma - 1));
      std::string_view second = trim(rest.substr(comma + 1, close - comma - 1));
      q.lower = time_value(first);
      q.upper = time_value(second);
      if (!first.empty() || !second.empty()) fail("expected a time interval [t1,t2]");
      if (q.upper < q.lower)
        fail("the interval [" + format_double(q.lower) + "," + format_double(q.upper) +
             "] ends before it starts");
      if (q.lower == 0) q.bound = q.upper;
      rest = trim(rest.substr(close + 1));
    }
  }

  // A time at the front of `rest`, which is advanced past it.
  double time_value(std::string_view& rest) {
    std::size_t end = 0;
    while (end < rest.size() && !std::isspace(static_cast<unsigned char>(rest[end])) &&
           rest[end] != ',' && rest[end] != ']')
      ++end;
    const std::optional<double> t = parse_double(std::string(rest.substr(0, end)));
    if (!t || !(*t >= 0) || !std::isfinite(*t))
      fail("the time bound '" + std::string(rest.substr(0, end)) +
           "' must be a finite number >= 0");
    rest = trim(rest.substr(end));
    return *t;
  }

  // A condition, in which "name" is a label or measure and a bare measure or label name (one
  // that is no place) stands for its condition.
  Expression condition(std::string_view text) {
    if (text.empty()) fail("a condition is missing");
    const std::string expanded = with_names(text);
    Expression e = Expression::parse(expanded, net_, where_);
    if (!e.is_condition())
      fail("'" + std::string(text) + "' is not a condition (compare counts: #p > 0)");
    return e;
  }

  const Measure* named(std::string_view name) const {
    for (const Measure& m : names_.labels)
      if (m.name == name) return &m;
    for (const Measure& m : names_.measures)
      if (m.name == name && m.kind == MeasureKind::kProbability) return &m;
    return nullptr;
  }

  bool is_place(const std::string& name) const {
    try {
      Expression::parse(name, net_, where_);
      return true;
    } catch (const InputError&) {
      return false;
    }
  }

  std::string with_names(std::string_view text) {
    std::string out;
    for (std::size_t i = 0; i < text.size();) {
      const char c = text[i];
      if (c == '"') {
        const std::size_t close = text.find('"', i + 1);
        if (close == std::string_view::npos) fail("a label's name has no closing '\"'");
        const std::string_view name = text.substr(i + 1, close - i - 1);
        const Measure* m = named(name);
        if (!m) fail("no label or measure named \"" + std::string(name) + "\"" + labels_known());
        out += "(" + m->definition + ")";
        i = close + 1;
        continue;
      }
      const bool starts = std::isalpha(static_cast<unsigned char>(c)) || c == '_';
      const bool after_count = i > 0 && (text[i - 1] == '#' || identifier_char(text[i - 1]));
      if (!starts || after_count) {
        out += c;
        ++i;
        continue;
      }
      std::size_t end = i;
      while (end < text.size() && identifier_char(text[end]) && text[end] != '#') ++end;
      const std::string word(text.substr(i, end - i));
      const Measure* m = named(word);
      out += m && !is_place(word) ? "(" + m->definition + ")" : word;
      i = end;
    }
    return out;
  }

  std::string labels_known() const {
    std::string names;
    for (const Measure& m : names_.labels) names += (names.empty() ? "" : ", ") + m.name;
    for (const Measure& m : names_.measures)
      if (m.kind == MeasureKind::kProbability) names += (names.empty() ? "" : ", ") + m.name;
    return names.empty() ? " (none is defined)" : " (expected one of " + names + ")";
  }

  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(where_, "in query '" + std::string(trim(text_)) + "': " + message);
  }

  std::string_view text_;
  const Net& net_;
  SourceLocation where_;
  const QueryNames& names_;
};

// ------------------------------------------------------------------------------ evaluation

using Initial = std::vector<std::pair<std::uint32_t, double>>;

std::vector<char> holds(const Expression& e, const StateSpace& graph, const Ctmc& chain) {
  Measure m;
  m.kind = MeasureKind::kProbability;
  m.expression = e;
  const std::vector<double> r = measure_rewards(m, graph, chain).rewards.at(0);
  std::vector<char> out(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) out[i] = r[i] != 0;
  return out;
}

std::vector<char> negated(std::vector<char> set) {
  for (char& c : set) c = !c;
  return set;
}

// The chain with the states in `stop` made absorbing (their rows emptied), starting in `initial`.
Ctmc absorbing(const Ctmc& chain, const std::vector<char>& stop, const Initial& initial) {
  const std::size_t n = chain.size();
  Ctmc m;
  m.exit_rate.assign(n, 0.0);
  m.initial = initial;
  SparseRows::Builder builder(n);
  auto for_each_entry = [&](auto&& visit) {
    for (std::uint32_t i = 0; i < n; ++i) {
      if (stop[i]) continue;
      for (std::uint64_t e = chain.rates.row_begin(i); e < chain.rates.row_end(i); ++e)
        if (chain.rates.col(e) != i) visit(i, chain.rates.col(e), chain.rates.value(e));
    }
  };
  for_each_entry([&](std::uint32_t i, std::uint32_t, double q) {
    builder.count(i, q);
    m.exit_rate[i] += q;
  });
  builder.start_fill();
  for_each_entry([&](std::uint32_t i, std::uint32_t j, double q) { builder.fill(i, j, q); });
  m.rates = builder.finish();
  return m;
}

double mass_on(const std::vector<double>& distribution, const std::vector<char>& set) {
  double p = 0;
  for (std::size_t i = 0; i < distribution.size(); ++i)
    if (set[i]) p += distribution[i];
  return p;
}

double expected(const std::vector<double>& distribution, const std::vector<double>& reward) {
  double v = 0;
  for (std::size_t i = 0; i < distribution.size(); ++i) v += distribution[i] * reward[i];
  return v;
}

struct Evaluator {
  const Query& query;
  const StateSpace& graph;
  const Ctmc& chain;
  const SolverOptions& solver;
  const TransientOptions& transient_options;
  const SteadyState* steady;  // of the chain from its own initial distribution

  // The long-run average of a reward per state (S=? and R=? [S]).
  QueryResult long_run(const std::vector<double>& reward, const Initial& initial) const {
    QueryResult out;
    out.method = "steady state";
    if (steady && initial == chain.initial) {
      out.value = expected(steady->distribution, reward);
      return out;
    }
    const std::vector<char> none(chain.size(), 0);
    const Ctmc started = absorbing(chain, none, initial);
    const SteadyState s = steady_state(started, classify(started), solver);
    out.value = expected(s.distribution, reward);
    out.solves = s.solves;
    out.converged = s.converged();
    return out;
  }

  QueryResult reward(const Initial& initial) const {
    const std::vector<double> r = reward_rates(*query.reward, graph, chain);
    if (query.reward_path == Query::RewardPath::kLongRun) return long_run(r, initial);
    if (query.reward_path == Query::RewardPath::kReach) return reward_until(r, initial);
    QueryResult out;
    const std::vector<char> none(chain.size(), 0);
    const Ctmc started = absorbing(chain, none, initial);
    const TransientCurves c = transient(started, {r}, {*query.bound}, transient_options);
    const bool cumulative = query.reward_path == Query::RewardPath::kCumulative;
    out.value = cumulative ? c.cumulative.at(0).at(0) : c.values.at(0).at(0);
    out.method = std::string(cumulative ? "cumulative " : "") + "uniformisation, " +
                 std::to_string(c.steps) + " steps";
    out.converged = !c.cancelled;
    return out;
  }

  // R=? [F psi]: the reward accumulated until psi, through the expected time in each state
  // before it (infinite, as in PRISM, unless psi is reached with probability 1).
  QueryResult reward_until(const std::vector<double>& r, const Initial& initial) const {
    QueryResult out;
    const std::vector<char> target = holds(*query.target, graph, chain);
    const Ctmc cut = absorbing(chain, target, initial);
    const SteadyState s = steady_state(cut, classify(cut), solver);
    out.solves = s.solves;
    out.converged = s.converged();
    out.method = "expected reward until absorption";
    if (mass_on(s.distribution, target) < 1 - 1e-9) {
      out.value = std::numeric_limits<double>::infinity();
      return out;
    }
    double total = 0;
    for (std::size_t i = 0; i < r.size() && i < s.expected_time.size(); ++i)
      total += s.expected_time[i] * r[i];
    out.value = total;
    return out;
  }

  // P(hold U[lower, upper] target) from `initial`: phi holds up to the time psi does, which is
  // in the interval.
  QueryResult reach(const std::optional<std::vector<char>>& hold, const std::vector<char>& target,
                    const Initial& initial) const {
    QueryResult out;
    std::vector<char> stop = target;
    if (hold)
      for (std::size_t i = 0; i < stop.size(); ++i) stop[i] = stop[i] || !(*hold)[i];
    Initial start = initial;
    std::string method;
    if (query.lower > 0) {
      // Up to the lower bound the path only has to stay in phi; where it is then is where psi
      // may start to count.
      const std::vector<char> leave = hold ? negated(*hold) : std::vector<char>(chain.size(), 0);
      const Ctmc first = absorbing(chain, leave, initial);
      std::vector<double> at =
          transient_distribution(first, query.lower, transient_options.epsilon);
      start.clear();
      for (std::uint32_t i = 0; i < at.size(); ++i)
        if (at[i] > 0 && (!hold || (*hold)[i])) start.emplace_back(i, at[i]);
      method = "uniformisation to " + format_double(query.lower) + ", then ";
    }
    const Ctmc cut = absorbing(chain, stop, start);
    if (query.bounded()) {
      std::vector<double> reward(target.begin(), target.end());
      const TransientCurves c =
          transient(cut, {reward}, {query.upper - query.lower}, transient_options);
      out.value = c.values.at(0).at(0);
      out.method = method + "uniformisation, " + std::to_string(c.steps) + " steps";
      out.converged = !c.cancelled;
      return out;
    }
    const SteadyState s = steady_state(cut, classify(cut), solver);
    out.solves = s.solves;
    out.converged = s.converged();
    out.value = mass_on(s.distribution, target);
    out.method = method + "absorption probabilities";
    return out;
  }

  // P(X psi): the marking after the next change (the jump chain; a deadlock stays).
  // P(X psi) from each of `states`, given where psi holds: the jump chain's step (an absorbing
  // state stays where it is).
  std::vector<double> next_values(const std::vector<char>& target,
                                  const std::vector<std::uint32_t>& states) const {
    std::vector<double> out;
    out.reserve(states.size());
    chain.rates.with_values([&](auto values) {
      for (std::uint32_t i : states) {
        double rate = 0, to_target = 0;
        for (std::uint64_t e = chain.rates.row_begin(i); e < chain.rates.row_end(i); ++e) {
          if (chain.rates.col(e) == i) continue;
          rate += values(e);
          if (target[chain.rates.col(e)]) to_target += values(e);
        }
        out.push_back(rate > 0 ? to_target / rate : (target[i] ? 1.0 : 0.0));
      }
    });
    return out;
  }

  QueryResult next(const Initial& initial) const {
    const std::vector<char> target = holds(*query.target, graph, chain);
    std::vector<std::uint32_t> states;
    for (const auto& [i, p] : initial) states.push_back(i);
    const std::vector<double> values = next_values(target, states);
    QueryResult out;
    out.method = "one step of the jump chain";
    for (std::size_t k = 0; k < states.size(); ++k) out.value += initial[k].second * values[k];
    return out;
  }

  // The value from each of `states`: in one pass for X psi and a condition, else one
  // evaluation from each (at most kMaxFilterStates of them).
  std::vector<QueryResult> each_state(const std::vector<std::uint32_t>& states) const;

  QueryResult mean_time(const Initial& initial) const {
    QueryResult out;
    const std::vector<char> target = holds(*query.target, graph, chain);
    const Ctmc cut = absorbing(chain, target, initial);
    const SteadyState s = steady_state(cut, classify(cut), solver);
    out.solves = s.solves;
    out.converged = s.converged();
    out.method = "mean time to absorption";
    // PRISM: the expected time is infinite unless the target is reached with probability 1.
    if (mass_on(s.distribution, target) < 1 - 1e-9)
      out.value = std::numeric_limits<double>::infinity();
    else
      out.value = s.mean_time_to_absorption.value_or(0.0);
    return out;
  }

  QueryResult from(const Initial& initial) const {
    switch (query.kind) {
      case Query::Kind::kReward:
        return reward(initial);
      case Query::Kind::kSteady: {
        const std::vector<char> target = holds(*query.target, graph, chain);
        return long_run(std::vector<double>(target.begin(), target.end()), initial);
      }
      case Query::Kind::kMeanTime:
        return mean_time(initial);
      case Query::Kind::kNext:
        return next(initial);
      case Query::Kind::kCondition: {
        const std::vector<char> target = holds(*query.target, graph, chain);
        QueryResult out;
        out.method = "the condition";
        for (const auto& [state, p] : initial) out.value += p * (target[state] ? 1 : 0);
        return out;
      }
      case Query::Kind::kReach:
        break;
    }
    const std::vector<char> target = holds(*query.target, graph, chain);
    if (query.globally) {  // G phi = ¬F ¬phi
      QueryResult out = reach(std::nullopt, negated(target), initial);
      out.value = 1 - out.value;
      out.method = "1 − " + out.method;
      return out;
    }
    std::optional<std::vector<char>> hold;
    if (query.hold) hold = holds(*query.hold, graph, chain);
    return reach(hold, target, initial);
  }
};

constexpr std::size_t kMaxFilterStates = 2000;

std::vector<QueryResult> Evaluator::each_state(const std::vector<std::uint32_t>& states) const {
  std::vector<QueryResult> out(states.size());
  if (query.kind == Query::Kind::kNext || query.kind == Query::Kind::kCondition) {
    const std::vector<char> target = holds(*query.target, graph, chain);
    std::vector<double> values;
    if (query.kind == Query::Kind::kNext) {
      values = next_values(target, states);
    } else {
      for (std::uint32_t s : states) values.push_back(target[s] ? 1.0 : 0.0);
    }
    for (std::size_t k = 0; k < states.size(); ++k) out[k].value = values[k];
    return out;
  }
  if (states.size() > kMaxFilterStates)
    throw std::runtime_error("query '" + query.text + "': the filter is over " +
                             std::to_string(states.size()) + " states; at most " +
                             std::to_string(kMaxFilterStates) +
                             " (give a condition that picks fewer)");
  for (std::size_t k = 0; k < states.size(); ++k) out[k] = from({{states[k], 1.0}});
  return out;
}

QueryResult evaluate_filter(const Evaluator& e) {
  const Query& q = e.query;
  std::vector<std::uint32_t> states;
  if (q.filter_initial) {
    for (const auto& [i, p] : e.chain.initial) states.push_back(i);
    std::sort(states.begin(), states.end());
  } else {
    const std::vector<char> in =
        q.filter_states ? holds(*q.filter_states, e.graph, e.chain) : std::vector<char>();
    for (std::uint32_t i = 0; i < e.chain.size(); ++i)
      if (in.empty() || in[i]) states.push_back(i);
  }
  QueryResult out;
  out.method =
      "filter over " + std::to_string(states.size()) + (states.size() == 1 ? " state" : " states");
  if (states.empty()) {
    out.value = std::numeric_limits<double>::quiet_NaN();
    out.method += " (none satisfies the filter)";
    return out;
  }
  double best_min = std::numeric_limits<double>::infinity(), best_max = -best_min, sum = 0;
  std::size_t count = 0;
  const std::vector<QueryResult> values = e.each_state(states);
  for (const QueryResult& one : values) {
    out.converged = out.converged && one.converged;
    best_min = std::min(best_min, one.value);
    best_max = std::max(best_max, one.value);
    sum += one.value;
    count += compare_holds(q, one.value);
  }
  if (q.filter == Query::Filter::kFirst) out.value = values.front().value;
  switch (q.filter) {
    case Query::Filter::kMin:
      out.value = best_min;
      break;
    case Query::Filter::kMax:
      out.value = best_max;
      break;
    case Query::Filter::kAvg:
      out.value = sum / static_cast<double>(states.size());
      break;
    case Query::Filter::kSum:
      out.value = sum;
      break;
    case Query::Filter::kCount:
      out.value = static_cast<double>(count);
      break;
    case Query::Filter::kForall:
      out.holds = count == states.size();
      out.value = *out.holds ? 1 : 0;
      break;
    case Query::Filter::kExists:
      out.holds = count > 0;
      out.value = *out.holds ? 1 : 0;
      break;
    default:
      break;
  }
  return out;
}

}  // namespace

std::vector<double> reward_rates(const RewardStructure& reward, const StateSpace& graph,
                                 const Ctmc& chain) {
  std::vector<double> total(chain.size(), 0.0);
  for (const auto& [measure, weight] : reward.terms) {
    const std::vector<double> r = measure_rewards(measure, graph, chain).rewards.at(0);
    for (std::size_t i = 0; i < total.size(); ++i) total[i] += weight * r[i];
  }
  return total;
}

Query parse_query(std::string_view text, const Net& net, const SourceLocation& where,
                  const QueryNames& names) {
  return QueryParser(text, net, where, names).parse();
}

Query parse_query(std::string_view text, const Net& net, const SourceLocation& where,
                  const std::vector<Measure>& rewards) {
  QueryNames names;
  names.measures = rewards;
  return QueryParser(text, net, where, names).parse();
}

std::vector<std::pair<std::string, SourceLocation>> read_property_file(const std::string& path) {
  std::istringstream in(read_text_file(path));
  std::vector<std::pair<std::string, SourceLocation>> out;
  int line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    std::string_view text = trim(line);
    if (text.empty() || text.substr(0, 2) == "//" || text.front() == '#') continue;
    if (const std::size_t comment = text.find("//"); comment != std::string_view::npos)
      text = trim(text.substr(0, comment));
    out.emplace_back(std::string(text), SourceLocation{path, line_number});
  }
  if (out.empty()) throw InputError({path, 1}, "the property file holds no property");
  return out;
}

bool compare_holds(const Query& query, double value) {
  switch (query.compare) {
    case Query::Compare::kLess:
      return value < query.threshold;
    case Query::Compare::kLessEqual:
      return value <= query.threshold;
    case Query::Compare::kGreater:
      return value > query.threshold;
    case Query::Compare::kGreaterEqual:
      return value >= query.threshold;
    case Query::Compare::kNone:
      return true;
  }
  return true;
}

QueryResult evaluate_query(const Query& query, const StateSpace& graph, const Ctmc& chain,
                           const SolverOptions& solver, const TransientOptions& transient_options,
                           const SteadyState* steady) {
  const Evaluator e{query, graph, chain, solver, transient_options, steady};
  if (query.filter != Query::Filter::kNone) return evaluate_filter(e);
  QueryResult out = e.from(chain.initial);
  if (query.compare != Query::Compare::kNone) out.holds = compare_holds(query, out.value);
  return out;
}

}  // namespace tasknet::analysis
