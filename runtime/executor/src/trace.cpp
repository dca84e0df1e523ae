#include "tasknet/executor/trace.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

#include "tasknet/analysis/file_io.hpp"
#include "tasknet/core/diagnostic.hpp"

namespace tasknet::runtime {

using nlohmann::json;
using tasknet::InputError;

namespace {

std::string_view source_name(PredicateChange::Source s) {
  switch (s) {
    case PredicateChange::Source::kWorld:
      return "world";
    case PredicateChange::Source::kObservation:
      return "observation";
    case PredicateChange::Source::kComm:
      return "comm";
    case PredicateChange::Source::kLiveness:
      return "liveness";
  }
  return "world";
}

}  // namespace

TraceWriter::TraceWriter(const std::string& path, std::string process, const PlanProgram* program)
    : out_(path), process_(std::move(process)), program_(program) {}

void TraceWriter::write(double time, const std::string& event, json fields) {
  json line = {
      {"t", time}, {"ev", event}, {"process", process_}, {"episode", episode_}, {"tick", tick_}};
  for (auto it = fields.begin(); it != fields.end(); ++it) line[it.key()] = it.value();
  out_.write(line.dump(), event == "start");
}

void TraceWriter::on_predicates(double time, const std::vector<PredicateChange>& changes) {
  if (changes.empty()) return;
  json list = json::array();
  for (const auto& c : changes)
    list.push_back({{"name", c.name}, {"value", c.value}, {"source", source_name(c.source)}});
  write(time, "predicates", {{"changes", list}});
}

void TraceWriter::on_fired(double time, TransitionIndex t) {
  write(time, "fired", {{"transition", program_->net().transition(t).id}});
}

void TraceWriter::on_settled(double time, const Effects& effects) {
  if (!effects.changed() || !executor_) return;
  json marked = json::array();
  for (PlaceIndex p : program_->robot_places())
    if (executor_->marking()[p] > 0) marked.push_back(program_->net().place(p).id);
  write(time, "marking", {{"marked", marked}, {"firings", effects.fired.size()}});
}

void TraceWriter::on_actions(double time, const std::vector<std::string>& active,
                             const std::vector<std::string>& commanded) {
  write(time, "actions", {{"active", active}, {"commanded", commanded}});
}

void TraceWriter::on_comm_event(const comm::CommEvent& e) {
  json fields = {
      {"kind", comm::to_string(e.kind)}, {"message", e.message}, {"sender", e.sender},
      {"receiver", e.receiver},          {"number", e.number},   {"send_time", e.send_time},
      {"deliver_time", e.deliver_time}};
  if (!e.reason.empty()) fields["reason"] = e.reason;
  write(e.at, "comm", fields);
}

// ------------------------------------------------------------------------------------- check

namespace {

const std::set<std::string> kEvents = {"start",    "episode", "predicates", "fired",  "marking",
                                       "actions",  "comm",    "command",    "stop",   "world",
                                       "liveness", "outcome", "settled",    "observe"};

struct Replay {
  const analysis::Net* net = nullptr;
  std::unique_ptr<PlanProgram> program;
  Marking marking;
  std::map<std::string, PredicatePlaces> predicates;
};

}  // namespace

// Empty when the trace's start line names this scenario with these overrides; else what differs.
std::string recorded_with(const json& start, const analysis::Scenario& scenario) {
  if (!start.contains("name") || !start["name"].is_string()) return "";
  const std::string name = start["name"];
  const std::string file = start.value("scenario", std::string());
  if (name != scenario.name)
    return "the trace was recorded with scenario '" + name + "' (" + file + "), not '" +
           scenario.name + "'; check it with --scenario " + file;
  if (start.contains("overrides") && start["overrides"].is_array()) {
    std::vector<std::string> recorded;
    for (const json& o : start["overrides"])
      if (o.is_string()) recorded.push_back(o);
    if (recorded != scenario.overrides) {
      std::string sets;
      for (const std::string& o : recorded) sets += " --set " + o;
      return "the trace was recorded with other overrides; check it with" +
             (sets.empty() ? std::string(" no --set") : sets);
    }
  }
  return "";
}

namespace {

// Replays one trace line by line against the robot's plan, collecting every error with its line.
class TraceChecker {
 public:
  TraceChecker(const std::string& path, const analysis::Scenario& scenario,
               const analysis::ExpandedNet& expanded, const ReplayObserver* observer)
      : path_(path), scenario_(scenario), expanded_(expanded), observer_(observer) {
    replay_.net = &expanded.net;
    for (const PredicatePlaces& p : analysis::predicates_of(expanded.net))
      replay_.predicates[p.name] = p;
  }

  // One complete line of the trace; false when checking cannot go on (another scenario's trace).
  bool line(const std::string& text, int number) {
    line_number_ = number;
    ++result_.lines;
    json line;
    try {
      line = json::parse(text);
    } catch (const json::exception& e) {
      error(std::string("not a JSON object: ") + e.what());
      return true;
    }
    if (!line.is_object()) {
      error("expected a JSON object");
      return true;
    }
    if (!has_common_fields(line)) return true;
    ++result_.events;
    const std::string ev = line["ev"];
    if (!kEvents.count(ev)) {
      error("unknown event '" + ev + "'");
      return true;
    }
    if (!check_process(line, ev)) return false;
    check_time(line["t"], line["episode"]);
    result_.stopped = ev == "stop";
    if (ev == "episode" && line.value("action", "") == "start") {
      ++result_.episodes;
      if (replay_.program) replay_.marking = expanded_.net.initial_marking();
    }
    if (!replay_.program) return true;
    if (ev == "predicates") replay_predicates(line);
    if (ev == "fired") replay_fired(line);
    if (ev == "observe") check_observation(line);
    if (ev == "marking") compare_marking(line);
    if (observer_ && *observer_) (*observer_)(ReplayedLine{number, line, replayed_marked()});
    return true;
  }

  TraceCheckResult& result() { return result_; }

 private:
  void error(const std::string& message) {
    result_.errors.push_back(tasknet::format_diagnostic({path_, line_number_}, message));
  }

  bool has_common_fields(const json& line) {
    bool ok = true;
    auto need = [&](const char* key, json::value_t type) {
      const auto it = line.find(key);
      const bool number = type == json::value_t::number_float;
      const bool unsigned_int = type == json::value_t::number_unsigned;
      if (it == line.end() || (number && !it->is_number()) ||
          (unsigned_int && !it->is_number_unsigned()) ||
          (!number && !unsigned_int && it->type() != type)) {
        error(std::string("missing or mistyped field '") + key + "'");
        ok = false;
      }
    };
    need("t", json::value_t::number_float);
    need("ev", json::value_t::string);
    need("process", json::value_t::string);
    need("episode", json::value_t::number_unsigned);
    need("tick", json::value_t::number_unsigned);
    return ok;
  }

  // The first line names the process (and builds its plan); every later one must be its.
  bool check_process(const json& line, const std::string& ev) {
    if (!process_.empty()) {
      if (line["process"] != process_)
        error("event of process '" + line["process"].get<std::string>() + "' in the trace of '" +
              process_ + "'");
      return true;
    }
    process_ = line["process"];
    if (ev != "start") error("the first event must be 'start', not '" + ev + "'");
    // A trace replayed on another scenario would show nothing but marking differences.
    if (const std::string other = recorded_with(line, scenario_); !other.empty()) {
      error(other);
      return false;
    }
    if (process_ != "world" && process_ != "launcher") {
      try {
        replay_.program =
            std::make_unique<PlanProgram>(PlanProgram::build(scenario_, expanded_, process_));
        replay_.marking = expanded_.net.initial_marking();
      } catch (const InputError& e) {
        error(e.message());
      }
    }
    return true;
  }

  void check_time(double t, std::uint64_t episode) {
    if (episode != last_episode_) {
      last_episode_ = episode;
      last_time_ = 0;
    }
    if (t + 1e-12 < last_time_)
      error("time goes back from " + std::to_string(last_time_) + " to " + std::to_string(t));
    last_time_ = std::max(last_time_, t);
  }

  void replay_predicates(const json& line) {
    if (!line.contains("changes") || !line["changes"].is_array()) {
      error("'predicates' needs an array 'changes'");
      return;
    }
    for (const json& c : line["changes"]) {
      if (!c.is_object() || !c.contains("name") || !c["name"].is_string() || !c.contains("value") ||
          !c["value"].is_boolean()) {
        error("a predicate change needs 'name' (string) and 'value' (boolean)");
        continue;
      }
      const auto it = replay_.predicates.find(c["name"].get<std::string>());
      if (it == replay_.predicates.end()) {
        error("unknown predicate '" + c["name"].get<std::string>() + "'");
        continue;
      }
      const analysis::Tokens v = c["value"].get<bool>() ? 1 : 0;
      replay_.marking[it->second.positive] = v;
      if (it->second.negative) replay_.marking[*it->second.negative] = 1 - v;
    }
  }

  void replay_fired(const json& line) {
    ++result_.fired;
    const std::string id = line.value("transition", "");
    const auto t_index = expanded_.net.find_transition(id);
    if (!t_index) return error("unknown transition '" + id + "'");
    if (!replay_.program->owns(*t_index)) {
      // The network's word on a rendezvous Send of this robot: its message is delivered or lost.
      for (const Link& l : replay_.program->sends()) {
        if (!l.rendezvous || (t_index != l.delivered && t_index != l.lost)) continue;
        if (!analysis::end_rendezvous(replay_.marking, l, t_index == l.delivered))
          return error("transition '" + id + "' ends a Send that holds no message");
        return;
      }
      return error("transition '" + id + "' is not one of " + process_ + "'s plan transitions");
    }
    if (!expanded_.net.locally_enabled(*t_index, replay_.marking))
      return error("transition '" + id + "' fired but is not enabled in the replayed marking");
    replay_.marking = expanded_.net.fire(*t_index, replay_.marking);
    for (const Link& l : replay_.program->sends())
      if (!l.rendezvous) replay_.marking[l.place] = 0;
  }

  // The data collection experiment: the world's true predicates and the running action.
  void check_observation(const json& line) {
    bool valid = line.contains("state") && line["state"].is_array() && line.contains("action") &&
                 line["action"].is_string() && line.contains("selected") &&
                 line["selected"].is_boolean();
    if (valid)
      for (const json& p : line["state"]) valid = valid && p.is_string();
    if (!valid)
      return error(
          "'observe' needs 'state' (an array of predicate names), 'action' (a string) and "
          "'selected' (a boolean)");
    for (const json& p : line["state"])
      if (!replay_.predicates.count(p.get<std::string>()))
        error("unknown predicate '" + p.get<std::string>() + "'");
  }

  // The robot's plan places that hold tokens in the replayed marking, by id.
  std::vector<std::string> replayed_marked() const {
    std::vector<std::string> out;
    for (PlaceIndex p : replay_.program->robot_places())
      if (replay_.marking[p] > 0) out.push_back(expanded_.net.place(p).id);
    return out;
  }

  void compare_marking(const json& line) {
    if (!line.contains("marked") || !line["marked"].is_array())
      return error("'marking' needs an array 'marked'");
    std::set<std::string> seen;
    for (const json& p : line["marked"])
      if (p.is_string()) seen.insert(p.get<std::string>());
    std::set<std::string> expected;
    for (PlaceIndex p : replay_.program->robot_places())
      if (replay_.marking[p] > 0) expected.insert(expanded_.net.place(p).id);
    if (seen == expected) return;
    std::string diff;
    for (const auto& s : expected)
      if (!seen.count(s)) diff += " -" + s;
    for (const auto& s : seen)
      if (!expected.count(s)) diff += " +" + s;
    error("marking differs from the replay:" + diff);
  }

  const std::string& path_;
  const analysis::Scenario& scenario_;
  const analysis::ExpandedNet& expanded_;
  const ReplayObserver* observer_;
  TraceCheckResult result_;
  Replay replay_;
  int line_number_ = 0;
  double last_time_ = 0;
  std::uint64_t last_episode_ = 0;
  std::string process_;
};

}  // namespace

TraceCheckResult check_trace(const std::string& path, const analysis::Scenario& scenario,
                             const analysis::ExpandedNet& expanded) {
  return replay_trace(path, scenario, expanded, {});
}

TraceCheckResult replay_trace(const std::string& path, const analysis::Scenario& scenario,
                              const analysis::ExpandedNet& expanded,
                              const ReplayObserver& observer) {
  analysis::require_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    TraceCheckResult result;
    result.errors.push_back(tasknet::format_diagnostic({path, 0}, "cannot open the trace"));
    return result;
  }
  const std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  TraceChecker checker(path, scenario, expanded, &observer);
  int line_number = 0;
  for (std::size_t begin = 0; begin < content.size();) {
    ++line_number;
    const std::size_t end = content.find('\n', begin);
    if (end == std::string::npos) {
      // The process died while writing this line: everything before it is complete.
      checker.result().truncated = true;
      break;
    }
    if (!checker.line(content.substr(begin, end - begin), line_number)) break;
    begin = end + 1;
  }
  TraceCheckResult result = std::move(checker.result());
  if (line_number == 0)
    result.errors.push_back(tasknet::format_diagnostic({path, 0}, "the trace is empty"));
  return result;
}

}  // namespace tasknet::runtime
