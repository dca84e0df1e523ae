#pragma once
// A scenario (docs/scenario-format.md): robots, model files, base tasks, initial predicates, the
// communication model and named measures; any value can be overridden (`--set key=value`) and
// named variants selected (`--set case=B`). Building it instantiates the templates and expands
// everything into one GSPN.
//
//   const Scenario s = load_scenario("configs/thesis/pass.yaml", {"comm.loss=0.3"});
//   const ScenarioNet sn = build_scenario(s);  // throws InputError("file:line: error: ...")
//   AnalysisRequest request;
//   request.measures = sn.measures;             // pass_success
//   const AnalysisResult r = analyse(sn.expanded.net, request);  // steady state 0.7

#include <map>
#include <string>
#include <vector>

#include "tasknet/analysis/measures.hpp"
#include "tasknet/analysis/qualitative.hpp"
#include "tasknet/analysis/queries.hpp"
#include "tasknet/framework/expansion.hpp"

namespace tasknet::analysis {

struct Scenario {
  std::string file;
  std::string name;
  std::string description;
  std::string source;  // where in the thesis it comes from
  std::vector<std::string> assumptions;
  std::vector<std::string> robots;
  ExpansionRequest request;  // models instantiated for the robots
  std::map<std::string, std::string>
      template_of;                       // instance model name → the model it was made from
  std::vector<std::string> model_files;  // the model files read (variants applied)
  std::vector<std::pair<std::string, std::string>> measures;  // name, definition
  // Named conditions a property may use ("name"), not reported as measures.
  std::vector<std::pair<std::string, std::string>> labels;  // name, condition
  // Reward structures (queries.hpp): a state reward (a condition or E[expr]) and impulses on
  // transitions (expanded-net ids, Rx for every robot), by name.
  struct Reward {
    std::string name;
    std::string state;                                     // empty: none
    std::vector<std::pair<std::string, double>> impulses;  // transition id, value
    SourceLocation where;
  };
  std::vector<Reward> rewards;
  // CSL queries (queries.hpp) as written, with where; analyse evaluates them after the measures.
  std::vector<std::pair<std::string, SourceLocation>> queries;
  // Where expressions were written, for their errors: "measures.NAME", "episodes.start", ...
  std::map<std::string, SourceLocation> written_at;
  std::vector<double> times;  // default transient grid
  // Episodes of runs and of the data collection experiment (§7.1): conditions on predicates.
  struct Episodes {
    std::string start;                 // a condition; empty: any state
    std::string end;                   // a condition; empty: episodes end by time or count
    std::vector<std::string> actions;  // actions of the data collection experiment
    // The predicates whose values are the identified states (§7.2); empty: every predicate of
    // the environment models.
    std::vector<std::string> predicates;
    std::vector<SourceLocation> predicate_locations;  // where each is listed
    // Environment models identification keeps as written (instances): their changes are the
    // world's own (a scored ball put back in the midfield), not any action's.
    std::vector<std::string> environment;
  } episodes;
  std::vector<std::string> overrides;  // as applied, "key=value"
};

// sum(Rx: e), all(Rx: c) and any(Rx: c) written once for every team size: the sum, conjunction or
// disjunction of e (c) for each robot, Rx standing for the robot (a property file's too).
std::string expand_over_robots(const std::string& text, const std::vector<std::string>& robots,
                               const SourceLocation& where);

// True when the file declares `format: tasknet-scenario/1`.
bool is_scenario_file(const std::string& path);

// Throws InputError (file:line for file content, "--set" for overrides).
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {});

struct ScenarioNet {
  ExpandedNet expanded;
  std::vector<Measure> measures;
  std::vector<Query> queries;  // R{"m"} names one of `measures` or `names.rewards`
  QueryNames names;            // what properties may name: measures, labels, reward structures
  double seconds = 0;
};
ScenarioNet build_scenario(const Scenario& scenario);

// The checks of §5 and §6.1.1.5 as verdicts: every predicate pair is a P-invariant, the action
// places of each robot form one, and the net is safe (Prop. 5.1.1; counters excepted).
struct Verdict {
  std::string name;
  bool holds = true;
  std::string detail;  // the violating place or transition when it does not hold
};
std::vector<Verdict> thesis_checks(const ExpandedNet& net, const QualitativeReport* logic);

}  // namespace tasknet::analysis
