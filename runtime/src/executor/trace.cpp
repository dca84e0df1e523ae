#include "tasknet/runtime/trace.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

#include "tasknet/analysis/diagnostic.hpp"

namespace tasknet::runtime {

using analysis::InputError;
using nlohmann::json;

namespace {

std::string_view source_name(PredicateChange::Source s) {
  switch (s) {
    case PredicateChange::Source::kWorld:
      return "world";
    case PredicateChange::Source::kObservation:
      return "observation";
    case PredicateChange::Source::kComm:
      return "comm";
  }
  return "world";
}

}  // namespace

TraceWriter::TraceWriter(const std::string& path, std::string process, const PlanProgram* program)
    : path_(path), process_(std::move(process)), program_(program) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_)
    throw InputError({path, 0}, std::string("cannot create the trace: ") + std::strerror(errno));
}

TraceWriter::~TraceWriter() {
  if (file_) std::fclose(file_);
}

void TraceWriter::write(double time, const std::string& event, json fields) {
  json line = {
      {"t", time}, {"ev", event}, {"process", process_}, {"episode", episode_}, {"tick", tick_}};
  for (auto it = fields.begin(); it != fields.end(); ++it) line[it.key()] = it.value();
  const std::string text = line.dump() + "\n";
  // A full disk must stop the run, not cut the trace short unnoticed.
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size() || std::fflush(file_) != 0)
    throw std::runtime_error("cannot write the trace " + path_ + ": " + std::strerror(errno));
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

TraceCheckResult check_trace(const std::string& path, const analysis::Scenario& scenario,
                             const analysis::ExpandedNet& expanded) {
  TraceCheckResult result;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    result.errors.push_back(analysis::format_diagnostic({path, 0}, "cannot open the trace"));
    return result;
  }
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Replay replay;
  replay.net = &expanded.net;
  for (const PredicatePlaces& p : analysis::predicates_of(expanded.net))
    replay.predicates[p.name] = p;
  std::size_t begin = 0;
  int line_number = 0;
  double last_time = 0;
  std::uint64_t last_episode = 0;
  std::string process;
  auto error = [&](const std::string& message) {
    result.errors.push_back(analysis::format_diagnostic({path, line_number}, message));
  };
  while (begin < content.size()) {
    ++line_number;
    const std::size_t end = content.find('\n', begin);
    if (end == std::string::npos) {
      // The process died while writing this line: everything before it is complete.
      result.truncated = true;
      break;
    }
    const std::string text = content.substr(begin, end - begin);
    begin = end + 1;
    ++result.lines;
    json line;
    try {
      line = json::parse(text);
    } catch (const json::exception& e) {
      error(std::string("not a JSON object: ") + e.what());
      continue;
    }
    if (!line.is_object()) {
      error("expected a JSON object");
      continue;
    }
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
    if (!ok) continue;
    ++result.events;
    const std::string ev = line["ev"];
    const double t = line["t"];
    const std::uint64_t episode = line["episode"];
    if (!kEvents.count(ev)) {
      error("unknown event '" + ev + "'");
      continue;
    }
    if (process.empty()) {
      process = line["process"];
      if (ev != "start") error("the first event must be 'start', not '" + ev + "'");
      // A trace replayed on another scenario would show nothing but marking differences.
      if (const std::string other = recorded_with(line, scenario); !other.empty()) {
        error(other);
        return result;
      }
      if (process != "world" && process != "launcher") {
        try {
          replay.program =
              std::make_unique<PlanProgram>(PlanProgram::build(scenario, expanded, process));
          replay.marking = expanded.net.initial_marking();
        } catch (const InputError& e) {
          error(e.message());
        }
      }
    } else if (line["process"] != process) {
      error("event of process '" + line["process"].get<std::string>() + "' in the trace of '" +
            process + "'");
    }
    if (episode != last_episode) {
      last_episode = episode;
      last_time = 0;
    }
    if (t + 1e-12 < last_time)
      error("time goes back from " + std::to_string(last_time) + " to " + std::to_string(t));
    last_time = std::max(last_time, t);
    result.stopped = ev == "stop";
    if (ev == "episode" && line.value("action", "") == "start") {
      ++result.episodes;
      if (replay.program) replay.marking = expanded.net.initial_marking();
    }
    if (!replay.program) continue;
    if (ev == "predicates") {
      if (!line.contains("changes") || !line["changes"].is_array()) {
        error("'predicates' needs an array 'changes'");
        continue;
      }
      for (const json& c : line["changes"]) {
        if (!c.is_object() || !c.contains("name") || !c["name"].is_string() ||
            !c.contains("value") || !c["value"].is_boolean()) {
          error("a predicate change needs 'name' (string) and 'value' (boolean)");
          continue;
        }
        const auto it = replay.predicates.find(c["name"].get<std::string>());
        if (it == replay.predicates.end()) {
          error("unknown predicate '" + c["name"].get<std::string>() + "'");
          continue;
        }
        const analysis::Tokens v = c["value"].get<bool>() ? 1 : 0;
        replay.marking[it->second.positive] = v;
        if (it->second.negative) replay.marking[*it->second.negative] = 1 - v;
      }
    } else if (ev == "fired") {
      ++result.fired;
      const std::string id = line.value("transition", "");
      const auto t_index = expanded.net.find_transition(id);
      if (!t_index) {
        error("unknown transition '" + id + "'");
        continue;
      }
      if (!replay.program->owns(*t_index)) {
        error("transition '" + id + "' is not one of " + process + "'s plan transitions");
        continue;
      }
      if (!expanded.net.locally_enabled(*t_index, replay.marking)) {
        error("transition '" + id + "' fired but is not enabled in the replayed marking");
        continue;
      }
      replay.marking = expanded.net.fire(*t_index, replay.marking);
      for (const Link& l : replay.program->sends()) replay.marking[l.place] = 0;
    } else if (ev == "observe") {
      // The data collection experiment: the world's true predicates and the running action.
      bool valid = line.contains("state") && line["state"].is_array() && line.contains("action") &&
                   line["action"].is_string() && line.contains("selected") &&
                   line["selected"].is_boolean();
      if (valid)
        for (const json& p : line["state"]) valid = valid && p.is_string();
      if (!valid) {
        error(
            "'observe' needs 'state' (an array of predicate names), 'action' (a string) and "
            "'selected' (a boolean)");
        continue;
      }
      for (const json& p : line["state"])
        if (!replay.predicates.count(p.get<std::string>()))
          error("unknown predicate '" + p.get<std::string>() + "'");
    } else if (ev == "marking") {
      if (!line.contains("marked") || !line["marked"].is_array()) {
        error("'marking' needs an array 'marked'");
        continue;
      }
      std::set<std::string> seen;
      for (const json& p : line["marked"])
        if (p.is_string()) seen.insert(p.get<std::string>());
      std::set<std::string> expected;
      for (PlaceIndex p : replay.program->robot_places())
        if (replay.marking[p] > 0) expected.insert(expanded.net.place(p).id);
      if (seen != expected) {
        std::string diff;
        for (const auto& s : expected)
          if (!seen.count(s)) diff += " -" + s;
        for (const auto& s : seen)
          if (!expected.count(s)) diff += " +" + s;
        error("marking differs from the replay:" + diff);
      }
    }
  }
  if (line_number == 0)
    result.errors.push_back(analysis::format_diagnostic({path, 0}, "the trace is empty"));
  return result;
}

}  // namespace tasknet::runtime
