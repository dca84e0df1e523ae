// tasknet identify (thesis ch. 7): record, estimate, write the models, compare.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "out_lock.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/framework/identification.hpp"
#include "tasknet/framework/plan.hpp"
#include "tasknet/launch/launch.hpp"
#include "tasknet/runs/episodes.hpp"
#include "tasknet/runs/team_record.hpp"

namespace tasknet::runtime {

namespace fs = std::filesystem;
using nlohmann::json;
using tasknet::InputError;

namespace {

// The robot's observation lines, per episode, in the order written.
std::vector<analysis::CollectedEpisode> read_collection(const std::string& trace) {
  std::vector<analysis::CollectedEpisode> episodes;
  for (const json& line : read_json_lines(trace)) {
    if (line.value("ev", "") != "observe" || !line.contains("state")) continue;
    const std::uint64_t episode = line.value("episode", std::uint64_t{0});
    if (episodes.empty() || episodes.back().episode != episode) episodes.push_back({episode, {}});
    analysis::CollectedObservation o;
    o.time = line.value("t", 0.0);
    for (const json& p : line["state"]) o.true_predicates.push_back(p.get<std::string>());
    o.action = line.value("action", "");
    o.selected = line.value("selected", false);
    episodes.back().observations.push_back(std::move(o));
  }
  return episodes;
}

std::string literal(const std::string& predicate, bool value) {
  return (value ? "" : "NOT_") + predicate;
}

// Of the states the runs did not show long enough (kept), how many took the events of a seen
// state and how many the hand-written model's transitions.
std::pair<std::size_t, std::size_t> filled_from(const analysis::IdentifiedAction& a) {
  std::map<std::size_t, bool> from_seen;  // kept state → filled from a seen state
  for (std::size_t k = 0; k < a.kept.size(); ++k)
    from_seen[a.kept[k].from] = a.kept_transitions[k].rfind("state ", 0) == 0;
  std::size_t seen = 0;
  for (const auto& [state, borrowed] : from_seen) seen += borrowed;
  return {seen, from_seen.size() - seen};
}

// The states of an action the runs showed (time spent there, or an event into or out of it).
std::size_t observed_states(const analysis::IdentifiedAction& a) {
  std::vector<bool> seen(a.states.size(), false);
  for (std::size_t s = 0; s < a.states.size(); ++s) seen[s] = a.exposure[s] > 0;
  for (const auto* events : {&a.events, &a.consequences})
    for (const analysis::IdentifiedEvent& e : *events) seen[e.from] = seen[e.to] = true;
  return static_cast<std::size_t>(std::count(seen.begin(), seen.end(), true));
}

json event_json(const analysis::IdentifiedAction& a, const analysis::IdentifiedEvent& e,
                const analysis::TeamScope& scope) {
  json from = json::array(), to = json::array();
  for (std::size_t i = 0; i < a.variables.size(); ++i) {
    if (a.states[e.from][i] == a.states[e.to][i]) continue;
    from.push_back(literal(a.variables[i], a.states[e.from][i]));
    to.push_back(literal(a.variables[i], a.states[e.to][i]));
  }
  json out = {{"state", e.from},
              {"changes", from},
              {"to", to},
              {"count", e.count},
              {"rate", e.rate},
              {"interval", {e.lower, e.upper}},
              {"exposure", a.exposure[e.from]}};
  const auto s = std::find_if(
      scope.actions.begin(), scope.actions.end(),
      [&](const analysis::ActionScope& x) { return x.robot == a.robot && x.name == a.name; });
  if (s != scope.actions.end()) {
    const analysis::Counterpart c = analysis::handwritten_counterpart(*s, scope.predicates, a, e);
    out["handwritten"] = c.transitions.empty()
                             ? json(nullptr)
                             : json{{"transitions", c.transitions}, {"rate", c.rate}};
  }
  return out;
}

json phase_json(const analysis::PhaseType& fit) {
  json branches = json::array();
  for (const analysis::PhaseBranch& b : fit.branches)
    branches.push_back({{"weight", b.weight}, {"rates", b.rates}});
  return branches;
}

json stay_json(const analysis::IdentifiedAction& a, std::size_t s) {
  json state = json::array();
  for (std::size_t i = 0; i < a.variables.size(); ++i)
    if (a.states[s][i]) state.push_back(a.variables[i]);
  const analysis::IdentifiedStay& stay = a.stays[s];
  return {{"state", s},
          {"true", state},
          {"exposure", a.exposure[s]},
          {"completed", stay.moments.completed},
          {"censored", stay.moments.censored},
          {"mean", stay.moments.mean},
          {"scv", stay.moments.scv},
          {"fit", phase_json(stay.fit)}};
}

// What a joint event changed: "R1CloseToBall" or "NOT_R1CloseToBall", per predicate once.
std::vector<std::string> joint_changes(const analysis::Identification& id,
                                       const analysis::IdentifiedJointEvent& e) {
  std::vector<std::string> out;
  for (const auto& [predicate, change] : analysis::joint_values(id, e))
    if (change.first != change.second) out.push_back((change.second ? "" : "NOT_") + predicate);
  return out;
}

std::string joint_actions(const analysis::Identification& id,
                          const analysis::IdentifiedJointEvent& e) {
  std::string out;
  for (const analysis::IdentifiedJointEvent::Part& part : e.parts)
    out += (out.empty() ? "" : " + ") + id.actions[part.action].name;
  return out;
}

json joint_json(const analysis::Identification& id) {
  json out = json::array();
  for (const analysis::IdentifiedJointEvent& e : id.joint) {
    json parts = json::array();
    for (const analysis::IdentifiedJointEvent::Part& part : e.parts) {
      const analysis::IdentifiedAction& a = id.actions[part.action];
      json state = json::array();
      for (std::size_t i = 0; i < a.variables.size(); ++i)
        if (a.states[part.from][i]) state.push_back(a.variables[i]);
      parts.push_back({{"robot", a.robot},
                       {"action", a.name},
                       {"from", part.from},
                       {"true", state},
                       {"to", part.to}});
    }
    out.push_back({{"parts", parts},
                   {"changes", joint_changes(id, e)},
                   {"count", e.count},
                   {"exposure", e.exposure},
                   {"rate", e.rate},
                   {"interval", {e.lower, e.upper}}});
  }
  return out;
}

// The consequences of an action's events: events without a rate of their own.
json consequences_json(const analysis::IdentifiedAction& a, const analysis::TeamScope& scope) {
  json consequences = json::array();
  for (const analysis::IdentifiedEvent& e : a.consequences) {
    json c = event_json(a, e, scope);
    c.erase("rate");
    c.erase("interval");
    c.erase("exposure");
    c["always"] = e.from >= a.quiet.size() || a.quiet[e.from] == 0;
    consequences.push_back(c);
  }
  return consequences;
}

// The events of the states the runs did not show long enough, with the transition each is.
json kept_json(const analysis::IdentifiedAction& a, const analysis::TeamScope& scope) {
  json kept = json::array();
  for (std::size_t k = 0; k < a.kept.size(); ++k) {
    json h = event_json(a, a.kept[k], scope);
    for (const char* key : {"count", "interval", "handwritten"}) h.erase(key);
    h["transition"] = a.kept_transitions[k];
    kept.push_back(h);
  }
  return kept;
}

json action_json(const analysis::IdentifiedAction& a, const analysis::TeamScope& scope) {
  json coverage = json::array();
  for (const analysis::CoveragePoint& c : a.coverage)
    coverage.push_back({c.episodes, c.selections, c.fired, c.distinct});
  json events = json::array(), stays = json::array();
  for (const analysis::IdentifiedEvent& e : a.events) events.push_back(event_json(a, e, scope));
  const json consequences = consequences_json(a, scope);
  for (std::size_t s = 0; s < a.states.size(); ++s)
    if (a.stays[s].moments.completed > 0) stays.push_back(stay_json(a, s));
  const json kept = kept_json(a, scope);
  std::size_t chains = 0;
  for (const analysis::IdentifiedStay& s : a.stays) chains += !s.fit.branches.empty();
  const std::pair<std::size_t, std::size_t> filled = filled_from(a);
  return {{"name", a.name},
          {"robot", a.robot},
          {"model", a.model},
          {"variables", a.variables},
          {"selections", a.selections},
          {"fired", a.fired},
          {"distinct", a.events.size()},
          {"states", observed_states(a)},
          {"chains", chains},
          {"pooled", a.pooled},
          {"coverage_columns", {"episodes", "selections", "fired", "distinct"}},
          {"coverage", coverage},
          {"events", events},
          {"consequences", consequences},
          {"kept_states", a.kept_states},
          {"kept_from_seen", filled.first},
          {"kept_from_handwritten", filled.second},
          {"kept", kept},
          {"stays", stays}};
}

json pooling_json(const analysis::Identification& id) {
  json pooling = json::array();
  for (const analysis::PoolingTest& t : id.pooling)
    pooling.push_back({{"model", t.model},
                       {"instances", t.instances},
                       {"statistic", t.statistic},
                       {"degrees", t.degrees},
                       {"p_value", t.p_value},
                       {"pooled", t.pooled}});
  return pooling;
}

json contests_json(const analysis::Identification& id) {
  json contests = json::array();
  for (const analysis::ContestTest& t : id.contests)
    contests.push_back({{"model", t.model},
                        {"statistic", t.statistic},
                        {"degrees", t.degrees},
                        {"p_value", t.p_value},
                        {"contested", t.contested}});
  return contests;
}

json companions_json(const analysis::Identification& id) {
  json companions = json::array();
  for (const analysis::CompanionTest& t : id.companions)
    companions.push_back({{"action", t.action},
                          {"companion", t.companion},
                          {"statistic", t.statistic},
                          {"degrees", t.degrees},
                          {"p_value", t.p_value},
                          {"tried", t.tried},
                          {"kind", t.predicate ? "predicate" : "action"},
                          {"adopted", t.adopted}});
  return companions;
}

json identification_json(const analysis::Identification& id, const analysis::TeamScope& scope) {
  json actions = json::array();
  for (const analysis::IdentifiedAction& a : id.actions) actions.push_back(action_json(a, scope));
  const json pooling = pooling_json(id);
  const json contests = contests_json(id);
  const json companions = companions_json(id);
  json initial = json::array();
  for (std::size_t i = 0; i < id.predicates.size(); ++i)
    if (id.initial[i]) initial.push_back(id.predicates[i]);
  json departures = json::array();
  for (const analysis::Departure& d : analysis::departures(scope, id))
    departures.push_back({{"text", d.text}, {"weight", d.weight}});
  return {{"episodes", id.episodes},
          {"departures", departures},
          {"seconds", id.seconds},
          {"predicates", id.predicates},
          {"initial", initial},
          {"initial_episodes", id.initial_episodes},
          {"unattributed", id.unattributed},
          {"environmental", id.environmental},
          {"actions", actions},
          {"pooling", pooling},
          {"contests", contests},
          {"companions", companions},
          {"joint", joint_json(id)},
          {"options",
           {{"phases", id.options.phases},
            {"max_stages", id.options.fit.max_stages},
            {"regular_scv", id.options.fit.regular_scv},
            {"min_stays", id.options.fit.min_stays},
            {"confidence", id.options.confidence},
            {"pooling_level", id.options.pooling_level},
            {"contest_level", id.options.contest_level},
            {"companion_level", id.options.companion_level},
            {"keep_unseen", id.options.keep_unseen},
            {"joint", id.options.joint},
            {"joint_min_count", id.options.joint ? id.options.joint_min_count : 0}}}};
}

// How far a predicted P(measure by t) is from the measured one on a grid from 0: the area between
// the curves (∫|P̂ − P| dt, in seconds; for two distributions of the time to the outcome it is their
// Wasserstein distance), the largest difference (Kolmogorov–Smirnov) and the difference at the end.
struct CurveError {
  double area = 0, largest = 0, at_end = 0;
};
CurveError curve_error(const std::vector<double>& times, const std::vector<double>& predicted,
                       const std::vector<double>& measured) {
  CurveError e;
  const std::size_t n = std::min({times.size(), predicted.size(), measured.size()});
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::abs(predicted[i] - measured[i]);
    e.largest = std::max(e.largest, d);
    if (i > 0)
      e.area +=
          0.5 * (d + std::abs(predicted[i - 1] - measured[i - 1])) * (times[i] - times[i - 1]);
    e.at_end = d;
  }
  return e;
}

struct Comparison {
  int status = 0;
  json point, config, comparison;
};

// Fresh runs of the task and the predictions of both model sets on one grid.
Comparison compare(const LaunchOptions& fresh, const std::string& identified_scenario,
                   const std::string& measure, const std::atomic<bool>& interrupted) {
  Comparison out;
  const LaunchReport r = launch_point(fresh, interrupted);
  if (r.status != 0) {
    fresh.observer->message("identify: the fresh runs did not finish: " + r.message);
    out.status = r.status;
    return out;
  }
  const json launched =
      json::parse(analysis::read_text_file((fs::path(fresh.out) / "results.json").string()));
  out.point = launched["points"][0];
  out.config = launched["config"];
  // One fine grid over the whole episode length for the measured and both predicted curves.
  const int steps = std::max(100, static_cast<int>(std::ceil(fresh.episode.max_time / 0.1)));
  std::vector<double> times;
  for (int i = 0; i <= steps; ++i) times.push_back(fresh.episode.max_time * i / steps);
  const std::vector<json> episodes = finished_episodes(fs::path(fresh.out) / "logs" / "world.out");
  const std::vector<double> measured = measured_curve(episodes, times);
  LaunchOptions model = fresh;
  const json handwritten = predict(model, times);
  model.scenario = identified_scenario;
  const json identified = predict(model, times);
  const json& m = out.point["measures"][measure];
  const double proportion = m.value("proportion", 0.0);
  double last_outcome = 0;
  for (const json& e : episodes)
    if (e.value("end", "") == "end") last_outcome = std::max(last_outcome, e.value("time", 0.0));
  json& c = out.comparison;
  c = {{"measure", measure},
       {"episodes", episodes.size()},
       {"measured", proportion},
       {"interval", m["interval"]},
       {"max_time", fresh.episode.max_time},
       {"last_outcome", last_outcome}};
  auto entry = [&](const json& prediction) {
    const std::vector<double> curve =
        prediction["until_curve"]["values"].get<std::vector<double>>();
    const double p = prediction["measures"].value(measure, 0.0);
    const CurveError e = curve_error(times, curve, measured);
    return json{{"prediction", p},
                {"error", std::abs(p - proportion)},
                {"curve", curve},
                {"curve_area", e.area},
                {"curve_largest", e.largest},
                {"curve_at_end", e.at_end},
                {"states", prediction.value("states", 0)}};
  };
  c["handwritten"] = entry(handwritten);
  c["identified"] = entry(identified);
  // The plotted part: until every curve is within 1 % of where it ends, and a tenth more.
  std::size_t shown = times.size();
  for (std::size_t i = times.size(); i-- > 0;) {
    bool settled = times[i] >= last_outcome;
    for (const char* k : {"handwritten", "identified"}) {
      const json& curve = c[k]["curve"];
      settled = settled && std::abs(curve[i].get<double>() - curve.back().get<double>()) <= 0.01;
    }
    if (!settled) break;
    shown = i + 1;
  }
  c["shown"] = std::min(times.size(), shown + shown / 10 + 1);
  c["times"] = times;
  c["measured_curve"] = measured;
  return out;
}

// A finished launch with the same settings in `dir`, to be reused instead of run again.
bool reusable(const fs::path& dir, const LaunchOptions& o) {
  const fs::path results = dir / "results.json";
  if (!fs::exists(results)) return false;
  try {
    const json previous = json::parse(analysis::read_text_file(results.string()));
    const json& c = previous["config"];
    const json& point = previous["points"][0];
    return point.value("complete", false) && c.value("episodes", 0) == o.episode.episodes &&
           c.value("seed", 0ull) == o.episode.seed && c.value("field", "") == o.episode.field &&
           c["sets"] == json(o.sets) && c.value("max_time", 0.0) == o.episode.max_time &&
           c.value("until", "") == o.episode.until &&
           c.value("scenario", "") == fs::absolute(o.scenario).lexically_normal().string();
  } catch (const std::exception&) {
    return false;
  }
}

// Runs (or reuses) one launch; 0 when it finished.
int record(const LaunchOptions& launch, const std::string& what, bool progress,
           const std::atomic<bool>& interrupted) {
  if (reusable(launch.out, launch)) {
    if (progress)
      launch.observer->message("identify: reusing the finished " + what + " in " + launch.out);
    return 0;
  }
  if (progress)
    launch.observer->message("identify: " + what + ", " + std::to_string(launch.episode.episodes) +
                             " episodes on the ODE field");
  const LaunchReport r = launch_point(launch, interrupted);
  if (r.status != 0)
    launch.observer->message("identify: the " + what + " did not finish: " + r.message);
  return r.status;
}

LaunchOptions recording(const IdentifyOptions& o, const fs::path& out) {
  LaunchOptions l;
  l.scenario = o.scenario;
  l.sets = o.sets;
  l.episode.world = team_options::World::kOde;
  l.episode.field = o.field;
  l.episode.episodes = o.episodes;
  l.episode.seed = o.seed;
  l.out = out.string();
  l.dds.domain = o.domain;
  l.episode.max_time = o.max_time;
  l.progress = o.progress;
  l.prediction = o.prediction;
  l.observer = o.observer;
  return l;
}

// What the estimation reads, and what it knows about the data besides.
struct Recorded {
  int status = 0;
  analysis::TeamScope scope;
  analysis::Identification id;
  json channel = json::array();
  std::size_t stalled = 0, episodes = 0;
  std::set<std::string> worlds;  // of the runs identified from: "ode", "gspn"
};

// One robot runs one chain at a time, so long chains cost little; the chains of a team's robots
// run together and multiply the states.
analysis::IdentificationOptions estimation_options(const IdentifyOptions& o, bool team) {
  analysis::IdentificationOptions e;
  e.phases = o.phases;
  if (!o.contests) e.contest_level = 0;
  if (!o.companions) e.companion_level = 0;
  if (!o.fill) e.keep_unseen = 0;
  if (o.progress)
    e.on_progress = [&o](const std::string& what) { o.observer->message("identify: " + what); };
  e.fit.max_stages = static_cast<std::size_t>(o.max_stages.value_or(team ? 20 : 100));
  e.joint = o.joint_min_count > 0;
  e.joint_min_count = static_cast<std::uint64_t>(std::max(1, o.joint_min_count));
  return e;
}

// The runs that record the data: the one-robot data collection, or a team run per collection
// setting (none when the data comes --from earlier runs).
struct CollectionRun {
  LaunchOptions launch;
  std::string what;
};
std::vector<CollectionRun> collection_runs(const IdentifyOptions& o, bool team) {
  std::vector<CollectionRun> runs;
  if (!team) {
    LaunchOptions collect = recording(o, fs::path(o.out) / "collect");
    collect.collect = true;
    runs.push_back({collect, "data collection"});
    return runs;
  }
  if (!o.from.empty()) return runs;
  std::vector<std::string> settings = o.collect_sets;
  if (settings.empty()) settings.push_back("");
  for (std::size_t i = 0; i < settings.size(); ++i) {
    LaunchOptions run = recording(o, fs::path(o.out) / "collect" / ("point-" + std::to_string(i)));
    if (!settings[i].empty()) run.sets.push_back(settings[i]);
    run.episode.seed =
        o.seed + i;  // episodes end as the scenario says (episodes.end), else at max_time
    runs.push_back(
        {run, "team run" + (settings[i].empty() ? std::string() : " with " + settings[i])});
  }
  return runs;
}

// One collection run as the task of a Slurm job (a fixed domain D: run N on D + N).
int run_collection_task(const IdentifyOptions& o, bool team, const std::atomic<bool>& interrupted) {
  std::vector<CollectionRun> runs = collection_runs(o, team);
  if (o.slurm_task >= static_cast<int>(runs.size()))
    throw InputError({"--slurm-index", 0}, "no collection run " + std::to_string(o.slurm_task));
  CollectionRun& run = runs[static_cast<std::size_t>(o.slurm_task)];
  if (run.launch.dds.domain >= 0) run.launch.dds.domain += o.slurm_task;
  return record(run.launch, run.what, o.progress, interrupted);
}

// The collection runs that have not finished, each a task of one Slurm job; waits for them.
// The identification then reuses them as finished runs.
int collect_on_slurm(const IdentifyOptions& o, bool team, const std::atomic<bool>& interrupted) {
  const std::vector<CollectionRun> runs = collection_runs(o, team);
  std::vector<int> todo;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (!reusable(runs[i].launch.out, runs[i].launch)) todo.push_back(static_cast<int>(i));
  if (todo.empty()) return exit_status::kOk;
  const fs::path dir = fs::path(o.out) / "slurm";
  try {
    const cluster::Slurm slurm(*o.slurm);
    fs::create_directories(dir);
    o.observer->message("identify: checking that a job on the cluster can write " + dir.string() +
                        " (a probe job)");
    slurm.check_writable(dir, interrupted);
    const cluster::ArrayJob job = slurm.submit({"tasknet-identify", dir, todo, o.task_command});
    o.observer->message("identify: submitted Slurm job " + job.id + ": " +
                        std::to_string(todo.size()) +
                        " collection run(s); logs: " + cluster::task_logs(dir, job.id));
    cluster::JobWatch watch;
    watch.finished = [&](int t) {
      const LaunchOptions& l = runs[static_cast<std::size_t>(t)].launch;
      return reusable(l.out, l);
    };
    watch.unit = "collection runs";
    if (o.progress) watch.progress = [&](const std::string& l) { o.observer->progress(l); };
    watch.redraw = o.observer->live();
    const bool ended = cluster::wait_for_job(slurm, job, watch, interrupted);
    o.observer->end_progress();
    if (!ended) {
      o.observer->message("identify: cancelled Slurm job " + job.id);
      return exit_status::kInterrupted;
    }
    int status = exit_status::kOk;
    for (int t : todo) {
      if (watch.finished(t)) continue;
      o.observer->message(
          "identify: the " + runs[static_cast<std::size_t>(t)].what + " (task " + job.id + "_" +
          std::to_string(t) + ") ended " + slurm.end_state(job, t) +
          " without finishing; its log: " + cluster::task_log(dir, job.id, t).string() +
          " (the same command submits it again)");
      status = exit_status::kRunFailed;
    }
    return status;
  } catch (const cluster::SlurmError& e) {
    o.observer->message("--slurm: " + std::string(e.what()));
    return exit_status::kRunFailed;
  }
}

// A one-robot scenario: the data collection experiment of §7.1.
Recorded collect_one_robot(const IdentifyOptions& o, const analysis::Scenario& scenario,
                           const analysis::ScenarioNet& net, const std::atomic<bool>& interrupted) {
  Recorded r;
  const std::vector<analysis::CollectionAction> actions = analysis::collection_actions(scenario);
  const std::vector<std::string> predicates =
      analysis::identification_predicates(scenario, net.expanded);
  const LaunchOptions collect = collection_runs(o, false).front().launch;
  if ((r.status = record(collect, "data collection", o.progress, interrupted)) != 0) return r;
  const std::string robot = scenario.robots.empty() ? "R1" : scenario.robots.front();
  const std::vector<analysis::CollectedEpisode> episodes =
      read_collection((fs::path(collect.out) / "traces" / (robot + ".jsonl")).string());
  r.scope = analysis::collection_scope(predicates, actions, robot, &scenario);
  r.id = analysis::identify_team(r.scope, analysis::collection_record(predicates, episodes, robot),
                                 estimation_options(o, false));
  try {
    const json collected =
        json::parse(analysis::read_text_file((fs::path(collect.out) / "results.json").string()));
    r.stalled = collected["points"][0]["ends"].value("stalled", 0);
    r.episodes = collected["points"][0].value("episodes", 0);
  } catch (const std::exception&) {
    // no episode counts: nothing to warn about
  }
  return r;
}

// A run without one of its robots' traces would be identified from the others without a word.
void require_every_trace(const RunDirectory& run) {
  for (const fs::path& trace : expected_traces(run))
    if (!fs::exists(trace))
      throw InputError({trace.string(), 0},
                       "missing: the run's config.json names its writer, and its trace is not "
                       "there");
}

// A team (or any scenario with --from): the robots' own traces of their plan, robot by robot.
Recorded record_team(const IdentifyOptions& o, const analysis::Scenario& scenario,
                     const analysis::ScenarioNet& net, const std::atomic<bool>& interrupted) {
  Recorded r;
  std::vector<std::string> dirs = o.from;
  for (const CollectionRun& run : collection_runs(o, true)) {
    if ((r.status = record(run.launch, run.what, o.progress, interrupted)) != 0) return r;
    dirs.push_back(run.launch.out);
  }
  r.scope = analysis::team_scope(scenario, net.expanded);
  const analysis::TeamScope& scope = r.scope;
  analysis::TeamRecord all;
  all.robots = scope.robots;
  all.predicates = scope.predicates;
  for (const RunDirectory& run : run_directories(dirs)) {
    if (run.config.value("name", "") != scenario.name)
      throw InputError({(run.dir / "config.json").string(), 1},
                       "this run is of scenario '" + run.config.value("name", "") + "', not '" +
                           scenario.name + "'");
    require_every_trace(run);
    const std::vector<std::string> sets = run.config.value("sets", std::vector<std::string>{});
    const analysis::Scenario run_scenario = analysis::load_scenario(o.scenario, sets);
    const analysis::ScenarioNet run_net = analysis::build_scenario(run_scenario);
    analysis::TeamRecord one =
        read_team_record(run, scope, initial_values(scope, run_net.expanded.net));
    for (auto& e : one.episodes) all.episodes.push_back(std::move(e));
    json check = {{"run", run.dir.string()},
                  {"parameters", run.config.value("parameters", json::object())},
                  {"messages", check_channel(run, run_scenario)}};
    r.channel.push_back(check);
    r.worlds.insert(run.config.value("world", "ode"));
    for (const json& line : finished_episodes(run.dir / "logs" / "world.out")) {
      ++r.episodes;
      r.stalled += line.value("end", "") == "stalled";
    }
  }
  r.id = analysis::identify_team(scope, all, estimation_options(o, true));
  return r;
}

// The identified pair, checked in a staging directory first: a pair that does not load replaces
// nothing.
void write_identified(const fs::path& dir, const analysis::IdentifiedScenario& files,
                      const std::vector<std::string>& sets) {
  const fs::path staging = dir / ".staging";
  fs::create_directories(staging);
  try {  // a full disk, or a pair that does not load: nothing of it stays
    analysis::write_file_atomically((staging / "identified-models.yaml").string(), files.models);
    analysis::write_file_atomically((staging / "scenario.yaml").string(), files.scenario);
    analysis::build_scenario(analysis::load_scenario((staging / "scenario.yaml").string(), sets));
  } catch (...) {
    fs::remove_all(staging);
    throw;
  }
  fs::rename(staging / "identified-models.yaml", dir / "identified-models.yaml");
  fs::rename(staging / "scenario.yaml", dir / "scenario.yaml");
  fs::remove(staging);
}

void write_coverage(const fs::path& file, const analysis::Identification& id) {
  std::ostringstream coverage;
  coverage << "robot,action,episodes,selections,fired,distinct\n";
  for (const analysis::IdentifiedAction& a : id.actions)
    for (const analysis::CoveragePoint& c : a.coverage)
      coverage << a.robot << "," << a.name << "," << c.episodes << "," << c.selections << ","
               << c.fired << "," << c.distinct << "\n";
  analysis::write_file_atomically(file.string(), coverage.str());
}

// The joint events in a line, and the most frequent ones.
void print_joint(const analysis::Identification& id) {
  if (id.joint.empty()) return;
  std::uint64_t total = 0;
  for (const analysis::IdentifiedJointEvent& e : id.joint) total += e.count;
  std::printf(
      "  joint events: %zu, %llu occurrences (changes of several robots at the same world "
      "update, one event of their actions)\n",
      id.joint.size(), static_cast<unsigned long long>(total));
  std::vector<const analysis::IdentifiedJointEvent*> order;
  for (const analysis::IdentifiedJointEvent& e : id.joint) order.push_back(&e);
  std::stable_sort(order.begin(), order.end(),
                   [](const auto* a, const auto* b) { return a->count > b->count; });
  for (std::size_t k = 0; k < order.size() && k < 3; ++k) {
    std::string changes;
    for (const std::string& c : joint_changes(id, *order[k]))
      changes += (changes.empty() ? "" : ", ") + c;
    std::printf("    %s: {%s} %llu times, rate %.3g /s [%.3g, %.3g]\n",
                joint_actions(id, *order[k]).c_str(), changes.c_str(),
                static_cast<unsigned long long>(order[k]->count), order[k]->rate, order[k]->lower,
                order[k]->upper);
  }
}

// "= 0.0123", or "< 1e-15" where the χ² tail is below what a double resolves.
std::string p_text(double p) {
  char buffer[32];
  if (p < 1e-15) return "< 1e-15";
  std::snprintf(buffer, sizeof buffer, "= %.3g", p);
  return buffer;
}

void print_identification(const Recorded& r) {
  const analysis::Identification& id = r.id;
  std::printf("identified from %zu episodes (%.0f s simulated):\n", id.episodes, id.seconds);
  std::printf("  %-28s %9s %9s %9s %7s %7s %7s %15s\n", "action", "selected", "changes", "distinct",
              "states", "chains", "filled", "(seen/written)");
  for (const analysis::IdentifiedAction& a : id.actions) {
    std::size_t chains = 0;
    for (const analysis::IdentifiedStay& s : a.stays) chains += !s.fit.branches.empty();
    const auto [seen, written] = filled_from(a);
    const std::string split = "(" + std::to_string(seen) + "/" + std::to_string(written) + ")";
    std::printf("  %-28s %9llu %9llu %9zu %7zu %7zu %7zu %15s%s\n", a.name.c_str(),
                static_cast<unsigned long long>(a.selections),
                static_cast<unsigned long long>(a.fired), a.events.size(), observed_states(a),
                chains, a.kept_states, split.c_str(),
                a.pooled.empty() ? "" : (" pooled: " + a.pooled).c_str());
  }
  if (std::any_of(id.actions.begin(), id.actions.end(),
                  [](const analysis::IdentifiedAction& a) { return a.kept_states > 0; }))
    std::printf(
        "  filled: states the runs did not show the action in long enough to tell; there it does "
        "what it did in the most similar state seen (seen) or, where none of that can happen, what "
        "its hand-written model says (written); --no-fill leaves them without a way out\n");
  for (const analysis::PoolingTest& t : id.pooling)
    if (t.degrees == 0)
      std::printf("  %s: instances kept apart (no event seen from one state by two of them)\n",
                  t.model.c_str());
    else
      std::printf(
          "  %s: instances %s (likelihood-ratio G = %.2f, %zu degrees of freedom, p = %.3g)\n",
          t.model.c_str(), t.pooled ? "pooled" : "kept apart", t.statistic, t.degrees, t.p_value);
  for (const analysis::ContestTest& t : id.contests)
    if (t.degrees == 0)
      std::printf(
          "  %s: rates as they are (no event seen from one state both alone and while another "
          "robot runs it)\n",
          t.model.c_str());
    else
      std::printf(
          "  %s: %s another robot runs it too (likelihood-ratio G = %.2f, %zu degrees of freedom, "
          "p = %.3g)\n",
          t.model.c_str(), t.contested ? "rates differ while" : "same rates whether or not",
          t.statistic, t.degrees, t.p_value);
  for (const analysis::CompanionTest& t : id.companions)
    if (t.adopted)
      std::printf(
          "  %s: rates differ %s %s%s (likelihood-ratio G = %.2f, %zu degrees of freedom, "
          "p %s, best of %zu tried)\n",
          t.action.c_str(), t.predicate ? "with the teammate's" : "while", t.companion.c_str(),
          t.predicate ? "" : " runs", t.statistic, t.degrees, p_text(t.p_value).c_str(), t.tried);
  print_joint(id);
  const std::vector<analysis::Departure> differ = analysis::departures(r.scope, id);
  // The runs may come from the GSPN world (identify --from a GSPN launch): say what was seen.
  const char* seen = r.worlds.empty() || r.worlds == std::set<std::string>{"ode"} ? "the field"
                     : r.worlds == std::set<std::string>{"gspn"} ? "the GSPN world's runs"
                                                                 : "the runs";
  if (!differ.empty()) std::printf("where the hand-written models depart most from %s:\n", seen);
  for (std::size_t i = 0; i < differ.size() && i < 5; ++i)
    std::printf("  - %s\n", differ[i].text.c_str());
  for (const json& run : r.channel)
    for (const json& m : run["messages"])
      if (!m.value("agrees", true))
        std::printf(
            "  channel: %s in %s: dropped %.3f (model %.3f), mean delay %.3f s (model %.3f s): the "
            "run's "
            "communication model does not fit what the robots saw\n",
            m.value("message", "").c_str(), run.value("run", "").c_str(), m.value("loss", 0.0),
            m.value("model_loss", 0.0), m.value("mean_delay", 0.0), m.value("model_delay", 0.0));
}

}  // namespace

namespace {

// Identification fits durations between what the robots see; with a rendezvous the sender's wait
// depends on its receiver, which no identified model can see.

void require_hand_over(const analysis::Scenario& scenario) {
  if (!scenario.request.comm.any_rendezvous()) return;
  const auto at = scenario.written_at.find("comm");
  throw InputError(at == scenario.written_at.end() ? SourceLocation{scenario.file, 1} : at->second,
                   "communication semantics rendezvous: tasknet identify records and fits "
                   "hand_over runs only (--set comm.semantics=hand_over)");
}

// The same for runs recorded earlier: their overrides may have made them a rendezvous.
void require_hand_over_runs(const IdentifyOptions& o) {
  for (const std::string& from : o.from) {
    const fs::path config = fs::path(from) / "config.json";
    if (!fs::is_regular_file(config)) continue;  // said where the runs are read
    json c;
    try {
      c = json::parse(analysis::read_text_file(config.string()));
    } catch (const json::exception&) {
      continue;  // said where the runs are read
    }
    if (!c.is_object() || !c.contains("sets") || !c["sets"].is_array()) continue;
    std::vector<std::string> sets;
    for (const json& v : c["sets"])
      if (v.is_string()) sets.push_back(v.get<std::string>());
    if (analysis::load_scenario(o.scenario, sets).request.comm.any_rendezvous())
      throw InputError({config.string(), 1},
                       "this run's robots ran comm.semantics rendezvous: tasknet identify fits "
                       "hand_over runs only");
  }
}

// Everything the options and the scenario can get wrong, checked before minutes of recording;
// returns the measure to compare.
std::string check_identify_request(const IdentifyOptions& o, const analysis::Scenario& scenario,
                                   const analysis::ScenarioNet& net, bool team) {
  if (!team) analysis::identification_predicates(scenario, net.expanded);
  if (!team && !o.collect_sets.empty())
    throw InputError(
        {"--collect-set", 0},
        "a one-robot scenario runs the data collection experiment; --collect-set is for teams");
  std::string measure = o.measure;
  if (measure.empty() && !scenario.measures.empty()) measure = scenario.measures.front().first;
  if (o.compare_episodes > 0 && measure.empty())
    throw InputError(scenario.request.origin,
                     "the scenario has no measure to compare (give --measure)");
  if (!o.measure.empty() && std::none_of(scenario.measures.begin(), scenario.measures.end(),
                                         [&](const auto& m) { return m.first == o.measure; }))
    throw InputError({"--measure", 0}, "'" + o.measure + "' is not a measure of the scenario");
  for (const auto& [list, option] :
       {std::pair{&o.compare_sets, "--compare-set"}, std::pair{&o.collect_sets, "--collect-set"}})
    for (const std::string& v : *list) {
      std::vector<std::string> sets = o.sets;
      sets.push_back(v);
      try {
        analysis::build_scenario(analysis::load_scenario(o.scenario, sets));
      } catch (const InputError& e) {
        // The value came with this option, not with --set: say so.
        if (e.where().file != "--set" || std::find(o.sets.begin(), o.sets.end(), v) != o.sets.end())
          throw;
        throw InputError({option, 0}, e.message());
      }
    }
  if (!o.from.empty())
    for (const RunDirectory& run : run_directories(o.from)) require_every_trace(run);
  return measure;
}

void check_identify_options(const IdentifyOptions& o) {
  if (o.out.empty()) throw InputError({"--out", 0}, "an output directory is needed");
  if (o.episodes < 1) throw InputError({"--episodes", 0}, "must be ≥ 1");
  if (o.compare_episodes < 0) throw InputError({"--compare", 0}, "must be ≥ 0");
  if (o.max_stages && (*o.max_stages < 1 || *o.max_stages > 1000))
    throw InputError({"--max-stages", 0}, "must be in 1..1000");
  if (o.joint_min_count < 0) throw InputError({"--joint-min-count", 0}, "must be ≥ 0");
}

// The identified pair, the coverage and the summary of what was identified.
json write_identification(const IdentifyOptions& o, const analysis::Scenario& scenario,
                          const analysis::ScenarioNet& net, const Recorded& rec, bool team) {
  const fs::path dir = o.out;
  const analysis::IdentifiedScenario files =
      analysis::identified_scenario(scenario, net.expanded, rec.id, "identified-models.yaml");
  write_identified(dir, files, o.sets);
  write_coverage(dir / "coverage.csv", rec.id);
  json summary = identification_json(rec.id, rec.scope);
  summary["team"] = team;
  summary["channel"] = rec.channel;
  summary["models"] = (dir / "identified-models.yaml").string();
  summary["scenario"] = (dir / "scenario.yaml").string();
  print_identification(rec);
  std::printf("models: %s\nscenario: %s\n", (dir / "identified-models.yaml").c_str(),
              (dir / "scenario.yaml").c_str());
  return summary;
}

void print_comparison(const std::string& label, const std::string& measure, double max_time,
                      const json& comparison) {
  std::printf(
      "%s, %s over %zu fresh episodes: measured %.3f; eventual probability predicted %.3f "
      "(hand-written), %.3f (identified)\n",
      label.c_str(), measure.c_str(),
      static_cast<std::size_t>(comparison["episodes"].get<std::size_t>()),
      comparison["measured"].get<double>(), comparison["handwritten"]["prediction"].get<double>(),
      comparison["identified"]["prediction"].get<double>());
  std::printf(
      "  P(%s by t) against the measured share, t in [0, %.0f s]: area between the curves %.3f s "
      "(hand-written) / %.3f s (identified), largest difference %.3f / %.3f\n",
      measure.c_str(), max_time, comparison["handwritten"]["curve_area"].get<double>(),
      comparison["identified"]["curve_area"].get<double>(),
      comparison["handwritten"]["curve_largest"].get<double>(),
      comparison["identified"]["curve_largest"].get<double>());
}

// Fresh runs of the task per compared variant (seeds the recording never saw), against both
// predictions: their points go into `results`, the comparisons are returned.
json compare_fresh(const IdentifyOptions& o, const std::string& measure, json& results, int& status,
                   const std::atomic<bool>& interrupted) {
  const fs::path dir = o.out;
  std::vector<std::string> variants = o.compare_sets;
  if (variants.empty()) variants.push_back("");
  json comparisons = json::array();
  for (std::size_t i = 0; i < variants.size() && !interrupted.load(); ++i) {
    LaunchOptions fresh = recording(o, dir / "fresh" / ("point-" + std::to_string(i)));
    if (!variants[i].empty()) fresh.sets.push_back(variants[i]);
    fresh.episode.episodes = o.compare_episodes;
    fresh.episode.seed = o.seed + 7919;  // runs the recording never saw
    fresh.episode.until = measure;
    const std::string label = variants[i].empty() ? "(scenario as given)" : variants[i];
    if (o.progress)
      o.observer->message("identify: " + std::to_string(o.compare_episodes) +
                          " fresh episodes of " + label);
    const Comparison c = compare(fresh, (dir / "scenario.yaml").string(), measure, interrupted);
    if (c.status != 0) {
      status = c.status;
      return comparisons;
    }
    json point = c.point;
    point["id"] = "point-" + std::to_string(i);
    point["label"] = label;
    results["points"].push_back(point);
    if (i == 0) results["config"] = c.config;
    json comparison = c.comparison;
    comparison["label"] = label;
    comparisons.push_back(comparison);
    print_comparison(label, measure, o.max_time, comparison);
  }
  return comparisons;
}

}  // namespace

int run_identify(const IdentifyOptions& o, const std::atomic<bool>& interrupted) {
  check_identify_options(o);
  const analysis::Scenario scenario = analysis::load_scenario(o.scenario, o.sets);
  require_hand_over(scenario);
  require_hand_over_runs(o);
  const analysis::ScenarioNet net = analysis::build_scenario(scenario);
  const bool team = scenario.robots.size() > 1 || !o.from.empty();
  const std::string measure = check_identify_request(o, scenario, net, team);
  const fs::path dir = o.out;
  // A task of a Slurm job records under the submitter's lock on the directory.
  if (o.slurm_task >= 0) return run_collection_task(o, team, interrupted);
  const OutLock out_lock = OutLock::acquire(dir);
  // A run still being written would be read half-way.
  for (const std::string& from : o.from) OutLock::acquire(from, "--from");
  fs::create_directories(dir);
  if (o.slurm)
    if (const int status = collect_on_slurm(o, team, interrupted); status != exit_status::kOk)
      return status;

  const Recorded rec = team ? record_team(o, scenario, net, interrupted)
                            : collect_one_robot(o, scenario, net, interrupted);
  if (rec.status != 0) return rec.status;
  // Stalled episodes mean the robot got stuck (an obstacle, a ball out of sight): its data is
  // thin, and the user should know.
  if (rec.stalled * 10 > rec.episodes && !team)
    WarningPolicy(false, [&o](const std::string& line) { o.observer->warning(line); })
        .warn({"identify", 0},
              std::to_string(rec.stalled) + " of " + std::to_string(rec.episodes) +
                  " collection episodes stalled (nothing changed for 20 s); a field where the "
                  "robot sees the ball all round and meets no obstacle avoids it "
                  "(configs/field/identification.yaml, docs/identification.md)");
  if (rec.id.episodes == 0) {
    o.observer->message("identify: the recorded traces hold no complete episode");
    return exit_status::kRunFailed;
  }
  json summary = write_identification(o, scenario, net, rec, team);

  json results = {{"format", "tasknet-results/1"},
                  {"name", scenario.name},
                  {"scenario", fs::absolute(o.scenario).lexically_normal().string()},
                  {"description", scenario.description},
                  {"source", scenario.source},
                  {"points", json::array()}};
  if (o.compare_episodes > 0) {
    int status = 0;
    summary["comparisons"] = compare_fresh(o, measure, results, status, interrupted);
    if (status != 0) return status;
  }
  results["identification"] = summary;
  analysis::write_file_atomically((dir / "results.json").string(), results.dump(2) + "\n");
  std::printf("results: %s (tasknet report %s)\n", (dir / "results.json").c_str(), dir.c_str());
  return interrupted.load() ? exit_status::kInterrupted : exit_status::kOk;
}

}  // namespace tasknet::runtime
