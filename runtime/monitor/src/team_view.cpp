#include "team_view.hpp"

#include <algorithm>

namespace tasknet::runtime::monitor {

using nlohmann::json;

namespace {

constexpr std::size_t kMessagesShown = 40;

std::vector<std::string> strings_of(const json& line, const char* key) {
  std::vector<std::string> out;
  const auto it = line.find(key);
  if (it == line.end() || !it->is_array()) return out;
  for (const json& v : *it)
    if (v.is_string()) out.push_back(v.get<std::string>());
  return out;
}

// A message's fate in words: what the page's messages table shows.
std::string fate_of(const json& line) {
  const std::string kind = line.value("kind", "");
  if (kind == "sent") {
    const double delay = line.value("deliver_time", 0.0) - line.value("send_time", 0.0);
    return delay > 1e-9 ? "delayed" : "sent";
  }
  return kind;
}

}  // namespace

TeamView::TeamView(std::vector<std::string> robots,
                   std::map<std::string, std::vector<std::string>> initial_marked)
    : robots_(std::move(robots)), initial_marked_(std::move(initial_marked)) {
  for (const std::string& r : robots_) views_[r].marked = initial_marked_[r];
}

void TeamView::apply(const std::string& process, std::uint64_t number, const json& line,
                     const std::vector<std::string>* replayed, std::uint64_t wall_ns) {
  if (!line.is_object()) return;
  if (process == "world") return apply_world(line, number);
  const auto it = views_.find(process);
  if (it == views_.end()) return;  // a process of another plan: not drawn
  apply_robot(process, it->second, number, line, replayed, wall_ns);
  if (line.value("ev", "") == "comm") add_message(process, line);
}

void TeamView::apply_robot(const std::string& robot, RobotView& v, std::uint64_t number,
                           const json& line, const std::vector<std::string>* replayed,
                           std::uint64_t wall_ns) {
  const std::string ev = line.value("ev", "");
  v.line = number;
  v.episode = line.value("episode", v.episode);
  v.tick = line.value("tick", v.tick);
  v.time = line.value("t", v.time);
  if (ev == "episode" && line.value("action", "") == "start") {
    v.marked = initial_marked_[robot];
    v.marking_line = number;
    v.fired.clear();
    v.settling.clear();
  } else if (ev == "fired") {
    v.settling.push_back(line.value("transition", ""));
    ++v.firings;
    if (replayed) v.fired = v.settling;  // the replayed state is the one after this firing
  } else if (ev == "marking") {
    if (!replayed) {
      v.marked = strings_of(line, "marked");
      v.fired = v.settling;
    }
    v.settling.clear();
    v.marking_line = number;
    v.wall_ns = wall_ns;
  } else if (ev == "actions") {
    v.active = strings_of(line, "active");
    v.commanded = strings_of(line, "commanded");
  } else if (ev == "predicates" && line.contains("changes") && line["changes"].is_array()) {
    for (const json& c : line["changes"])
      if (c.is_object() && c.contains("name") && c["name"].is_string() && c.contains("value") &&
          c["value"].is_boolean())
        set_predicate(v, c["name"].get<std::string>(), c["value"].get<bool>(),
                      c.value("source", ""));
  } else if (ev == "stop") {
    v.stopped = true;
    v.stop_reason = line.value("reason", "");
  }
  if (replayed) {
    // The replay's plan state is the truth at every line, not only at `marking` lines.
    v.marked = *replayed;
    v.marking_line = number;
  }
}

void TeamView::set_predicate(RobotView& v, const std::string& name, bool value,
                             const std::string& source) {
  v.predicates[name] = value;
  // A change from the world is the world's predicate, the same for every robot.
  if (source == "world") world_.predicates[name] = value;
}

void TeamView::apply_predicates(const std::string& process, std::uint64_t number,
                                const PredicateLine& line) {
  const auto it = views_.find(process);
  if (it == views_.end()) return;
  RobotView& v = it->second;
  v.line = number;
  v.episode = static_cast<std::uint32_t>(line.episode);
  v.tick = line.tick;
  v.time = line.t;
  for (const PredicateLine::Change& c : line.changes) set_predicate(v, c.name, c.value, c.source);
}

void TeamView::skip_robot_line(const std::string& process, std::string_view ev) {
  const auto it = views_.find(process);
  if (it == views_.end()) return;
  if (ev == "fired") ++it->second.firings;
  if (ev == "marking") it->second.settling.clear();
}

void TeamView::apply_world(const json& line, std::uint64_t number) {
  const std::string ev = line.value("ev", "");
  world_.line = number;
  world_.time = line.value("t", world_.time);
  if (ev == "episode") {
    world_.episode = line.value("episode", world_.episode);
    world_.running = line.value("action", "") == "start";
  } else if (ev == "world") {
    ++world_.firings;
  } else if (ev == "outcome") {
    ++world_.finished;
    ++world_.ends[line.value("end", "?")];
    if (line.contains("measures") && line["measures"].is_object())
      for (const auto& [name, held] : line["measures"].items())
        if (held.is_boolean() && held.get<bool>()) ++world_.held[name];
  } else if (ev == "stop") {
    world_.stopped = true;
  }
}

void TeamView::add_message(const std::string& process, const json& line) {
  ++messages_seen_;
  json m = {{"by", process},
            {"episode", line.value("episode", 0)},
            {"t", line.value("t", 0.0)},
            {"fate", fate_of(line)},
            {"message", line.value("message", "")},
            {"sender", line.value("sender", "")},
            {"receiver", line.value("receiver", "")},
            {"number", line.value("number", 0)},
            {"send_time", line.value("send_time", 0.0)},
            {"deliver_time", line.value("deliver_time", 0.0)},
            {"reason", line.value("reason", "")}};
  messages_.push_back(std::move(m));
  while (messages_.size() > kMessagesShown) messages_.pop_front();
}

bool TeamView::stopped() const {
  if (!world_.stopped) return false;
  return std::all_of(views_.begin(), views_.end(),
                     [](const auto& entry) { return entry.second.stopped; });
}

json TeamView::to_json() const {
  json robots = json::array();
  for (const std::string& r : robots_) {
    const RobotView& v = views_.at(r);
    robots.push_back({{"robot", r},
                      {"episode", v.episode},
                      {"tick", v.tick},
                      {"t", v.time},
                      {"line", v.line},
                      {"marking_line", v.marking_line},
                      {"marked", v.marked},
                      {"active", v.active},
                      {"commanded", v.commanded},
                      {"fired", v.fired},
                      {"predicates", v.predicates},
                      {"firings", v.firings},
                      {"wall_ns", v.wall_ns},
                      {"stopped", v.stopped},
                      {"stop_reason", v.stop_reason}});
  }
  json world = {{"episode", world_.episode},
                {"running", world_.running},
                {"finished", world_.finished},
                {"firings", world_.firings},
                {"t", world_.time},
                {"ends", world_.ends},
                {"held", world_.held},
                {"predicates", world_.predicates},
                {"stopped", world_.stopped}};
  return {{"robots", robots},
          {"world", world},
          {"messages", json(std::vector<json>(messages_.begin(), messages_.end()))},
          {"messages_seen", messages_seen_}};
}

}  // namespace tasknet::runtime::monitor
