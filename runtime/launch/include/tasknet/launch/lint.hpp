#pragma once
// Checks of a scenario that find the mistakes an analysis or a run would not stop at but that
// make its numbers mean little: messages one robot waits for and no robot sends, robots the
// initial predicates forget, robots that can never start an action, measures written for fewer
// robots than the team has, predicates the ODE field does not compute.
//
//   const analysis::Scenario s = analysis::load_scenario("plan.yaml", {"robots=4"});
//   const analysis::ScenarioNet net = analysis::build_scenario(s);
//   for (const runtime::Finding& f : runtime::lint(s, net, {.world = team_options::World::kOde}))
//     std::fputs(runtime::format_finding(f).c_str(), stderr);
//
// `tasknet lint SCENARIO` prints them; `tasknet analyse` and `tasknet launch` print them too.

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "tasknet/core/diagnostic.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/team_options/team_options.hpp"

namespace tasknet::runtime {

struct Finding {
  tasknet::SourceLocation where;
  std::string check;    // short name of the check, e.g. "never-sent"
  std::string message;  // what is wrong
  std::string hint;     // what to do about it
};

struct LintOptions {
  // kOde: also check the field's predicates; else skipped.
  team_options::World world = team_options::World::kGspn;
  std::string until;                     // an end condition given on the command line
  bool explore = true;                   // the "never acts" check explores the net
  std::uint64_t max_markings = 200'000;  // its exploration bound
  std::size_t max_bytes = 0;             // and its memory bound (0: none)
  unsigned threads = 0;                  // of the exploration (0: one per core)
};

std::vector<Finding> lint(const analysis::Scenario& scenario, const analysis::ScenarioNet& net,
                          const LintOptions& options = {});

// "file:line: warning: message\n  hint: hint\n".
std::string format_finding(const Finding& finding);
// The finding as a warning's message: "MESSAGE [check]\n  hint: HINT" (for a WarningPolicy).
std::string finding_text(const Finding& finding);

// The predicates the ODE field does not compute, split into those the plan reads or a measure or
// `until` names (a run would keep them at their initial values) and the others.
struct MissingFieldPredicates {
  std::vector<std::string> read, unread;
};
MissingFieldPredicates missing_field_predicates(const analysis::Scenario& scenario,
                                                const analysis::ScenarioNet& net,
                                                const std::string& until);

}  // namespace tasknet::runtime
