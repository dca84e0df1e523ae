#include "tasknet/launch/lint.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <regex>
#include <tuple>

#include "tasknet/analysis/state_space.hpp"
#include "tasknet/field_config/field_config.hpp"
#include "tasknet/framework/plan.hpp"

namespace tasknet::runtime {
namespace {

using analysis::PlanProgram;
using analysis::Scenario;
using analysis::ScenarioNet;
using tasknet::SourceLocation;

std::vector<std::string> team_of(const Scenario& s) {
  return s.robots.empty() ? std::vector<std::string>{"R1"} : s.robots;
}

SourceLocation written(const Scenario& s, const std::string& key) {
  auto it = s.written_at.find(key);
  return it != s.written_at.end() ? it->second : SourceLocation{s.file, 1};
}

// Whether a name (a predicate, a place id or label) belongs to `robot`: one of its parts
// (split at '.' and ':') starts with the robot's tag, not followed by a digit (R1 is not R10).
bool names_robot(const std::string& name, const std::string& robot) {
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t end = std::min(name.find_first_of(".:#'", start), name.size());
    const std::string part = name.substr(start, end - start);
    if (part.rfind(robot, 0) == 0 &&
        (part.size() == robot.size() ||
         !std::isdigit(static_cast<unsigned char>(part[robot.size()]))))
      return true;
    start = end + 1;
  }
  return false;
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

// A communication action written in a task model: m.<sender>Send<receiver>_<message> or
// m.<receiver>Recv<sender>_<message>.
struct WrittenLink {
  std::string sender, receiver, message;
  SourceLocation where;  // the model that writes it
  bool operator<(const WrittenLink& o) const {
    return std::tie(sender, receiver, message) < std::tie(o.sender, o.receiver, o.message);
  }
};

void collect_links(const Scenario& s, std::set<WrittenLink>& sends,
                   std::set<WrittenLink>& receives) {
  const std::vector<std::string> team = team_of(s);
  const std::set<std::string> members(team.begin(), team.end());
  // m.<a>Send<b>_<message> or m.<a>Recv<b>_<message>: split at the verb, then find b among the
  // team (every pair of robots tried against every place was minutes for sixty robots).
  for (const analysis::Model& m : s.request.models)
    for (analysis::PlaceIndex p = 0; p < m.net.place_count(); ++p) {
      const std::string& id = m.net.place(p).id;
      if (id.rfind("m.", 0) != 0) continue;
      for (const bool send : {true, false}) {
        const std::string verb = send ? "Send" : "Recv";
        for (auto at = id.find(verb, 2); at != std::string::npos; at = id.find(verb, at + 1)) {
          const std::string a = id.substr(2, at - 2);
          if (!members.count(a)) continue;
          const std::string rest = id.substr(at + verb.size());
          for (const std::string& b : team) {
            const std::string head = b + "_";
            if (a == b || rest.rfind(head, 0) != 0 || rest.size() == head.size()) continue;
            const std::string message = rest.substr(head.size());
            if (send)
              sends.insert({a, b, message, m.origin});
            else
              receives.insert({b, a, message, m.origin});
          }
        }
      }
    }
}

void check_messages(const Scenario& s, std::vector<Finding>& out) {
  std::set<WrittenLink> sends, receives;
  collect_links(s, sends, receives);
  for (const WrittenLink& r : receives)
    if (!sends.count(r))
      out.push_back({r.where, "never-sent",
                     r.receiver + " waits for '" + r.message + "' from " + r.sender + ", which " +
                         r.sender + " never sends",
                     "give " + r.sender + "'s plan m." + r.sender + "Send" + r.receiver + "_" +
                         r.message + ", or remove the receive (it can never end)"});
  for (const WrittenLink& l : sends)
    if (!receives.count(l))
      out.push_back({l.where, "never-received",
                     l.sender + " sends '" + l.message + "' to " + l.receiver + ", which " +
                         l.receiver + " never receives",
                     "the message can never arrive anywhere; give " + l.receiver + "'s plan m." +
                         l.receiver + "Recv" + l.sender + "_" + l.message});
}

void check_initial_predicates(const Scenario& s, std::vector<Finding>& out) {
  const std::vector<std::string> team = team_of(s);
  if (team.size() < 2) return;
  std::map<std::string, int> count;
  for (const std::string& p : s.request.true_predicates)
    for (const std::string& r : team)
      if (names_robot(p, r)) ++count[r];
  if (count.empty()) return;  // the initial predicates name no robot at all: nothing to compare
  std::vector<std::string> named, forgotten;
  for (const std::string& r : team) (count[r] > 0 ? named : forgotten).push_back(r);
  for (const std::string& r : forgotten)
    out.push_back({written(s, "initial"), "no-initial-state",
                   "no initial predicate names " + r + " (they name " + join(named) + ")",
                   "list " + r + "'s true predicates under 'initial', as for " + named.front() +
                       "; without them " + r + " starts in a state no robot of the team is in"});
}

void check_actions(const Scenario& s, const ScenarioNet& net,
                   const std::map<std::string, PlanProgram>& plans, const LintOptions& o,
                   std::vector<Finding>& out) {
  std::vector<std::string> inactive;
  for (const auto& [robot, plan] : plans)
    if (plan.actions().empty())
      out.push_back({written(s, "robots"), "never-acts", robot + "'s plan has no action",
                     "a robot's plan needs at least one action place (a.NAME)"});
  analysis::ExplorationOptions eo;
  eo.max_states = o.max_markings;
  eo.max_bytes = o.max_bytes;
  eo.threads = o.threads;
  const analysis::ExplorationResult explored = analysis::explore(net.expanded.net, eo);
  if (explored.status == analysis::ExplorationStatus::kMemoryLimit) {
    out.push_back({written(s, "robots"), "never-acts",
                   "not checked whether every robot acts: the net's markings passed the memory "
                   "limit (" +
                       std::to_string(explored.graph.size()) + " explored)",
                   "raise the bound with --max-memory"});
    return;
  }
  if (explored.status != analysis::ExplorationStatus::kComplete) {
    out.push_back({written(s, "robots"), "never-acts",
                   "not checked whether every robot acts: the net has more than " +
                       std::to_string(o.max_markings) + " markings",
                   "raise the bound with --max-states"});
    return;
  }
  for (const auto& [robot, plan] : plans) {
    if (plan.actions().empty()) continue;
    bool acts = false;
    for (analysis::StateIndex i = 0; i < explored.graph.size() && !acts; ++i)
      for (const analysis::ActionPlace& a : plan.actions())
        if (explored.graph.tokens(i, a.place) > 0) {
          acts = true;
          break;
        }
    if (!acts)
      out.push_back({written(s, "robots"), "never-acts",
                     robot + " never starts an action in any reachable marking",
                     "check " + robot +
                         "'s initial predicates and the conditions of its plan's "
                         "first transitions"});
  }
}

void check_measures(const Scenario& s, std::vector<Finding>& out) {
  const std::vector<std::string> team = team_of(s);
  if (team.size() < 2) return;
  static const std::regex identifier("#?'[^']*'|#?[A-Za-z_][A-Za-z0-9_.:]*");
  for (const auto& [name, definition] : s.measures) {
    std::set<std::string> named;
    for (auto it = std::sregex_iterator(definition.begin(), definition.end(), identifier);
         it != std::sregex_iterator(); ++it)
      for (const std::string& r : team)
        if (names_robot(it->str(), r)) named.insert(r);
    if (named.size() < 2 || named.size() == team.size()) continue;
    std::vector<std::string> missing;
    for (const std::string& r : team)
      if (!named.count(r)) missing.push_back(r);
    out.push_back({written(s, "measures." + name), "measure-robots",
                   "measure '" + name + "' names " + join({named.begin(), named.end()}) +
                       " but not " + join(missing),
                   "the team has " + std::to_string(team.size()) +
                       " robots: write the measure for each of them, or name one robot only"});
  }
}

void check_field(const Scenario& s, const ScenarioNet& net, const LintOptions& o,
                 std::vector<Finding>& out) {
  const MissingFieldPredicates missing = missing_field_predicates(s, net, o.until);
  if (!missing.read.empty())
    out.push_back({{s.file, 1},
                   "field-predicates",
                   "the ODE field computes no predicate named " + join(missing.read) +
                       ", which the plan or a measure reads",
                   "such a predicate keeps its initial value; docs/world.md lists what the "
                   "field computes (a launch on the field refuses to start without --force)"});
  if (!missing.unread.empty())
    out.push_back({{s.file, 1},
                   "field-predicates",
                   "the ODE field computes no predicate named " + join(missing.unread),
                   "nothing reads them; they keep their initial values on the field"});
}

}  // namespace

MissingFieldPredicates missing_field_predicates(const Scenario& scenario, const ScenarioNet& net,
                                                const std::string& until) {
  const std::vector<std::string> robots = team_of(scenario);
  const std::set<std::string> computed = sim_ode::field_predicate_names(robots, robots.size() == 1);
  std::set<analysis::PlaceIndex> owned, read;
  const auto shared = std::make_shared<const analysis::ExpandedNet>(net.expanded);
  for (const std::string& r : robots) {
    const PlanProgram p = PlanProgram::build(scenario, shared, r);
    for (const auto& o : p.observation_predicates()) owned.insert(o.positive);
    for (const auto& l : p.sends()) owned.insert(l.predicate);
    for (const auto& l : p.receives()) owned.insert(l.predicate);
    for (const auto& q : p.peers()) owned.insert(q.places.positive);
    for (analysis::TransitionIndex t : p.transitions()) {
      const auto& tr = net.expanded.net.transition(t);
      for (const auto* arcs : {&tr.inputs, &tr.tests, &tr.inhibitors})
        for (const auto& a : *arcs) read.insert(a.place);
    }
  }
  std::string text = until + " " + scenario.episodes.end;
  for (const auto& [name, definition] : scenario.measures) text += " " + definition;
  MissingFieldPredicates out;
  for (const auto& p : analysis::predicates_of(net.expanded.net)) {
    if (owned.count(p.positive) || computed.count(p.name)) continue;
    const bool named =
        std::regex_search(text, std::regex("(^|[^A-Za-z0-9_.])" + p.name + "($|[^A-Za-z0-9_])"));
    const bool used = read.count(p.positive) || (p.negative && read.count(*p.negative)) || named;
    (used ? out.read : out.unread).push_back(p.name);
  }
  return out;
}

std::vector<Finding> lint(const Scenario& scenario, const ScenarioNet& net,
                          const LintOptions& options) {
  std::map<std::string, PlanProgram> plans;
  const auto shared = std::make_shared<const analysis::ExpandedNet>(net.expanded);
  for (const std::string& r : team_of(scenario))
    plans.emplace(r, PlanProgram::build(scenario, shared, r));
  std::vector<Finding> out;
  check_messages(scenario, out);
  check_initial_predicates(scenario, out);
  if (options.explore) check_actions(scenario, net, plans, options, out);
  check_measures(scenario, out);
  if (options.world == team_options::World::kOde) check_field(scenario, net, options, out);
  return out;
}

std::string finding_text(const Finding& f) {
  return f.message + " [" + f.check + "]\n  hint: " + f.hint;
}

std::string format_finding(const Finding& f) {
  return format_warning(f.where, finding_text(f)) + "\n";
}

}  // namespace tasknet::runtime
