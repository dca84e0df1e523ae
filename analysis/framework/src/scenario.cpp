#include "tasknet/framework/scenario.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "net_draft.hpp"
#include "tasknet/analysis/analyse.hpp"
#include "tasknet/analysis/file_io.hpp"
#include "tasknet/analysis/invariants.hpp"
#include "tasknet/analysis/yaml_input.hpp"
#include "tasknet/core/communication.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::analysis {
namespace {

constexpr std::string_view kFormat = "tasknet-scenario/1";
const SourceLocation kSetOption{"--set", 0};

// Deep merge: mappings merge key by key, anything else is replaced.
void overlay(YAML::Node target, const YAML::Node& patch) {
  if (!patch.IsMap() || !target.IsMap()) return;
  for (const auto& kv : patch) {
    const std::string key = kv.first.Scalar();
    YAML::Node existing = target[key];
    if (existing.IsDefined() && existing.IsMap() && kv.second.IsMap())
      overlay(existing, kv.second);
    else
      target[key] = clone_keeping_lines(kv.second);
  }
}

YAML::Node scalar_value(const std::string& text) {
  try {
    YAML::Node n = YAML::Load(text);
    return n.IsNull() ? YAML::Node(text) : n;
  } catch (const YAML::Exception&) {
    return YAML::Node(text);
  }
}

// A variant of an identified scenario that sets rates of actions the runs measured (tasknet
// identify lists them as `replaced_rates`): without them it would be another variant.
void refuse_replaced_rates(const YAML::Node& variant, const std::string& selection) {
  const YAML::Node replaced = variant.IsMap() ? variant["replaced_rates"] : YAML::Node();
  if (!replaced.IsDefined() || !replaced.IsSequence() || replaced.size() == 0) return;
  std::string keys;
  for (const auto& k : replaced) keys += (keys.empty() ? "" : ", ") + k.as<std::string>("?");
  throw InputError(
      kSetOption, "'" + selection + "' sets rates of actions whose models are identified (" + keys +
                      "): their rates are what the runs measured, so the variant cannot be "
                      "applied; analyse the original scenario for it");
}

// A variant group `key` (a key without a dot that names one): overlays its variant `value` and
// returns true; false when `key` is no variant group.
bool select_variant(YAML::Node root, const std::string& key, const std::string& value) {
  YAML::Node variants = root["variants"];
  if (key.find('.') == std::string::npos && variants.IsDefined() && variants[key].IsDefined()) {
    YAML::Node group = variants[key];
    if (!group[value].IsDefined()) {
      std::string names;
      for (const auto& kv : group) names += (names.empty() ? "" : ", ") + kv.first.Scalar();
      throw InputError(kSetOption,
                       "no variant '" + value + "' of '" + key + "'; expected one of: " + names);
    }
    refuse_replaced_rates(group[value], key + "=" + value);
    overlay(root, group[value]);
    root["selected_variants"][key] = value;
    return true;
  }
  return false;
}

// The keys from the root to the setting `key` names: its dot-separated parts, except that in
// rates.<model>.<transition> and measures.<name> the rest of the key is one name.
std::vector<std::string> override_path(const std::string& key) {
  std::vector<std::string> path;
  const auto dot = key.find('.');
  const std::string head = key.substr(0, dot);
  if (dot != std::string::npos && (head == "rates" || head == "weights" || head == "measures")) {
    path = {head, key.substr(dot + 1)};
  } else {
    std::size_t start = 0;
    for (std::size_t i = 0; i <= key.size(); ++i)
      if (i == key.size() || key[i] == '.') {
        path.push_back(key.substr(start, i - start));
        start = i + 1;
      }
  }
  return path;
}

void check_override_key(const std::string& key, const std::vector<std::string>& path) {
  static const std::set<std::string> kTop = {
      "name",  "description", "robots",   "models", "environment", "base",   "initial", "comm",
      "rates", "weights",     "measures", "times",  "episodes",    "labels", "rewards"};
  if (!kTop.count(path[0]))
    throw InputError(
        kSetOption,
        "unknown key '" + key +
            "'; documented keys: comm.model, comm.success_rate, "
            "comm.failure_rate, comm.loss, comm.delay_rate, comm.delay_stages, comm.burst, "
            "comm.semantics, "
            "rates.<model>.<transition>, "
            "weights.<model>.<transition>, robots, times, measures.<name>, or a variant group");
  // A mistyped communication key is the command line's error, not the scenario file's.
  static const std::vector<std::string> kComm = {"burst",        "delay_rate", "delay_stages",
                                                 "failure_rate", "loss",       "messages",
                                                 "model",        "semantics",  "success_rate"};
  if (path[0] == "comm" && path.size() == 2 &&
      std::find(kComm.begin(), kComm.end(), path[1]) == kComm.end()) {
    std::string known, nearest;
    std::size_t best = 3;  // at most two edits away
    for (const std::string& k : kComm) {
      known += (known.empty() ? "comm." : ", comm.") + k;
      if (const std::size_t d = edit_distance(path[1], k); d < best) {
        best = d;
        nearest = k;
      }
    }
    throw InputError(kSetOption,
                     "unknown key '" + key + "'" +
                         (nearest.empty() ? "" : " (did you mean comm." + nearest + "?)") +
                         "; expected one of: " + known);
  }
}

// The communication rates have two equivalent forms (λs, λf) and (loss, delay rate); setting
// comm.`setting` of one form converts what the scenario gave in the other, keeping the rest.
void convert_comm_form(YAML::Node root, const std::string& setting) {
  YAML::Node comm = root["comm"];
  // A burst gives the loss, so it keeps only the delay rate; a loss set later ends the burst.
  const bool burst = setting == "burst";
  if (comm.IsDefined() && comm.IsMap() &&
      (setting == "loss" || setting == "success_rate" || setting == "failure_rate"))
    comm.remove("burst");
  const bool fault_form = burst || setting == "loss" || setting == "delay_rate";
  const bool rate_form = setting == "success_rate" || setting == "failure_rate";
  auto number = [](const YAML::Node& n, double fallback) {
    if (!n.IsDefined() || !n.IsScalar()) return fallback;
    auto v = parse_double(n.Scalar());
    return v ? *v : fallback;
  };
  if (comm.IsDefined() && comm.IsMap()) {
    if (fault_form && (comm["success_rate"].IsDefined() || comm["failure_rate"].IsDefined())) {
      const FaultLaw f =
          faults_from_rates({number(comm["success_rate"], 1.0), number(comm["failure_rate"], 0.0)});
      comm.remove("success_rate");
      comm.remove("failure_rate");
      if (!burst) {
        comm["loss"] = f.loss;
        mark_as_override(comm["loss"]);
      }
      comm["delay_rate"] = f.delay_rate;
      mark_as_override(comm["delay_rate"]);
    } else if (burst) {
      comm.remove("loss");
    } else if (rate_form && (comm["loss"].IsDefined() || comm["delay_rate"].IsDefined())) {
      const CommRates r =
          rates_from_faults(number(comm["loss"], 0.0), number(comm["delay_rate"], 1.0));
      comm.remove("loss");
      comm.remove("delay_rate");
      comm["success_rate"] = r.success;
      comm["failure_rate"] = r.failure;
      mark_as_override(comm["success_rate"]);
      mark_as_override(comm["failure_rate"]);
    }
  }
}

void apply_override(YAML::Node root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(kSetOption, "'" + assignment + "' must be KEY=VALUE");
  const std::string key(trim(std::string_view(assignment).substr(0, eq)));
  const std::string value(trim(std::string_view(assignment).substr(eq + 1)));
  // A variant group: select one of its named overlays.
  if (select_variant(root, key, value)) return;
  const std::vector<std::string> path = override_path(key);
  check_override_key(key, path);
  if (path.size() >= 2 && path[path.size() - 2] == "comm" && path.size() == 2)
    convert_comm_form(root, path.back());
  // yaml-cpp's Node::operator= assigns through the reference; reset() moves the handle.
  YAML::Node node = root;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    if (!node[path[i]].IsDefined() || !node[path[i]].IsMap()) {
      node[path[i]] = YAML::Node(YAML::NodeType::Map);
      mark_as_override(node[path[i]]);
    }
    YAML::Node child = node[path[i]];
    node.reset(child);
  }
  YAML::Node written = scalar_value(value);
  mark_as_override(written);
  node[path.back()] = written;
}

CommModel read_comm(const std::string& file, const YAML::Node& node, const std::string& context) {
  MapReader m(file, node, context);
  CommModel c;
  if (auto kind = m.optional_string("model")) {
    if (*kind == "instantaneous")
      c.kind = CommKind::kInstantaneous;
    else if (*kind == "delay")
      c.kind = CommKind::kDelay;
    else if (*kind == "delay_loss")
      c.kind = CommKind::kDelayLoss;
    else
      throw InputError(
          location_of(file, m.get("model")),
          "communication model '" + *kind + "'; expected instantaneous, delay or delay_loss");
  }
  const auto success = m.optional_double("success_rate");
  const auto failure = m.optional_double("failure_rate");
  const auto loss = m.optional_double("loss");
  const auto delay = m.optional_double("delay_rate");
  const auto burst = m.optional_string("burst");
  if (const auto stages = m.optional_integer("delay_stages")) {
    if (*stages < 1 || *stages > kMaxDelayStages)
      throw InputError(location_of(file, m.get("delay_stages")),
                       "delay_stages " + std::to_string(*stages) + " must be in [1, " +
                           std::to_string(kMaxDelayStages) + "]");
    if (c.kind == CommKind::kInstantaneous && *stages > 1)
      throw InputError(location_of(file, m.get("delay_stages")),
                       "delay_stages needs a delay: model delay or delay_loss in " + context);
    c.delay_stages = static_cast<int>(*stages);
  }
  if (auto semantics = m.optional_string("semantics")) {
    if (*semantics == "rendezvous")
      c.semantics = CommSemantics::kRendezvous;
    else if (*semantics != "hand_over")
      throw InputError(
          location_of(file, m.get("semantics")),
          "communication semantics '" + *semantics + "'; expected hand_over or rendezvous");
  }
  m.allow("messages");
  if ((success || failure) && (loss || delay))
    throw InputError(m.where(), "give either success_rate/failure_rate or loss/delay_rate in " +
                                    context + ", not both");
  if (burst) {
    const SourceLocation where = location_of(file, m.get("burst"));
    c.burst = parse_burst(*burst, where);
    if (success || failure || loss)
      throw InputError(where, "a burst gives the loss itself: give it with delay_rate only in " +
                                  context + " (not with " +
                                  (loss      ? "loss"
                                   : success ? "success_rate"
                                             : "failure_rate") +
                                  ")");
    if (c.kind != CommKind::kDelayLoss)
      throw InputError(where, "a burst needs model delay_loss in " + context);
    if (c.semantics == CommSemantics::kRendezvous)
      throw InputError(where, "a burst needs semantics hand_over in " + context +
                                  " (a rendezvous keeps no per-link chain)");
  }
  if (loss || delay) {
    const double p = loss.value_or(0.0), mu = delay.value_or(1.0);
    if (p < 0 || p > 1)
      throw InputError(location_of(file, m.get("loss")),
                       "loss " + format_double(p) + " must be in [0, 1]");
    if (!(mu > 0))
      throw InputError(location_of(file, m.get("delay_rate")),
                       "delay_rate " + format_double(mu) + " must be > 0");
    c.rates = rates_from_faults(p, mu);
  } else {
    c.rates.success = success.value_or(1.0);
    c.rates.failure = failure.value_or(0.0);
  }
  if (!(c.rates.success > 0))
    throw InputError(m.where(), "the communication success rate must be > 0 in " + context);
  if (c.rates.failure < 0)
    throw InputError(m.where(), "the communication failure rate must be >= 0 in " + context);
  if (c.rates.failure > 0 && c.kind != CommKind::kDelayLoss)
    throw InputError(m.where(), "a failure rate needs model delay_loss in " + context);
  m.finish();
  return c;
}

Model with_values(const Model& m,
                  const std::map<std::string, std::pair<double, SourceLocation>>& rates,
                  const std::map<std::string, std::pair<double, SourceLocation>>& weights,
                  std::set<std::string>& used) {
  bool touched = false;
  detail::NetDraft d = detail::NetDraft::from(m.net);
  for (detail::DraftTransition& t : d.transitions) {
    const std::string key = m.name + "." + t.meta.id;
    if (auto it = rates.find(key); it != rates.end()) {
      if (t.meta.immediate())
        throw InputError(it->second.second,
                         "transition '" + key + "' is immediate: set its weight, not a rate");
      if (!(it->second.first > 0))
        throw InputError(it->second.second, "rate of '" + key + "' must be > 0");
      t.meta.rate = it->second.first;
      used.insert(key);
      touched = true;
    }
    if (auto it = weights.find(key); it != weights.end()) {
      if (!t.meta.immediate())
        throw InputError(it->second.second,
                         "transition '" + key + "' is exponential: set its rate, not a weight");
      if (!(it->second.first >= 0))
        throw InputError(it->second.second, "weight of '" + key + "' must be >= 0");
      t.meta.weight = it->second.first;
      used.insert(key);
      touched = true;
    }
  }
  if (!touched) return m;
  Model out = m;
  out.net = d.build(m.name, m.origin);
  return out;
}

// Whether the file looks meant as a model file: near its top, a line "format: tasknet-models/1",
// or the "models:" or "kind:" key of a model file or a single model.
bool is_model_file(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  for (int i = 0; i < 50 && std::getline(in, line); ++i) {
    if (line.rfind("format:", 0) == 0) return line.find("tasknet-models/") != std::string::npos;
    if (line.rfind("models:", 0) == 0 || line.rfind("kind:", 0) == 0) return true;
  }
  return false;
}

// A model file outside the scenario's folder may be any file of the machine (a typo, or
// "../../etc/shadow"): when it is not a model, the error names it without quoting what it holds.
std::vector<Model> read_models_of_scenario(const std::string& path, const std::string& relative,
                                           const std::filesystem::path& scenario_dir,
                                           const SourceLocation& named_at) {
  std::error_code error;
  const auto file = std::filesystem::canonical(path, error);
  const auto folder = std::filesystem::canonical(scenario_dir.empty() ? "." : scenario_dir, error);
  const auto rest = file.lexically_relative(folder);
  const bool inside = !error && !rest.empty() && *rest.begin() != "..";
  if (inside || is_model_file(path)) return read_model_file(path);
  try {
    return read_model_file(path);
  } catch (const InputError&) {
    throw InputError(named_at, "model file '" + relative +
                                   "' is outside the scenario's folder and is not a TaskNet "
                                   "model file");
  }
}

// Replaces the robot variable Rx by `robot` (the spelling templates use).
std::string with_robot(const std::string& text, const std::string& robot) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text.compare(i, 2, "Rx") == 0) {
      out += robot;
      ++i;
    } else {
      out += text[i];
    }
  }
  return out;
}

// A name with Rx stands for each robot's (RxMidField: R1MidField, R2MidField, ...).
std::vector<std::string> for_every_robot(const std::string& name,
                                         const std::vector<std::string>& robots) {
  if (name.find("Rx") == std::string::npos) return {name};
  std::vector<std::string> out;
  for (const std::string& r : robots.empty() ? std::vector<std::string>{"R1"} : robots)
    out.push_back(with_robot(name, r));
  return out;
}

}  // namespace

// sum(Rx: e), all(Rx: c) and any(Rx: c) in a measure, written once for every team size: the sum,
// conjunction or disjunction of e (c) for each robot, Rx standing for the robot.
std::string expand_over_robots(const std::string& text, const std::vector<std::string>& robots,
                               const SourceLocation& where) {
  static const std::vector<std::pair<std::string, std::string>> forms = {
      {"sum(Rx:", " + "}, {"all(Rx:", " && "}, {"any(Rx:", " || "}};
  const std::vector<std::string> team = robots.empty() ? std::vector<std::string>{"R1"} : robots;
  std::string out = text;
  for (;;) {
    std::size_t at = std::string::npos;
    std::string joiner, head;
    for (const auto& [form, join] : forms)
      if (std::size_t p = out.find(form); p != std::string::npos && p < at) {
        at = p;
        joiner = join;
        head = form;
      }
    if (at == std::string::npos) return out;
    // The body runs to the parenthesis that closes the form.
    std::size_t end = at + head.size();
    int depth = 1;
    for (; end < out.size() && depth > 0; ++end) {
      if (out[end] == '(') ++depth;
      if (out[end] == ')') --depth;
    }
    if (depth != 0)
      throw InputError(
          where, "in measure '" + text + "': '" + head.substr(0, 3) + "(Rx: ...)' is not closed");
    std::string body = out.substr(at + head.size(), end - 1 - at - head.size());
    body.erase(0, body.find_first_not_of(' '));
    body.erase(body.find_last_not_of(' ') + 1);
    std::string expanded;
    for (const std::string& r : team)
      expanded += (expanded.empty() ? "" : joiner) + "(" + with_robot(body, r) + ")";
    out = out.substr(0, at) + "(" + expanded + ")" + out.substr(end);
  }
}

bool is_scenario_file(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return (ext == ".yaml" || ext == ".yml") && yaml_format_line(path) == kFormat;
}

namespace {

using TemplateInstances = std::map<std::string, std::vector<std::string>>;  // template → instances
using ValueTable = std::map<std::string, std::pair<double, SourceLocation>>;

void read_header(const std::string& file, const std::string& path, MapReader& top, Scenario& s) {
  const std::string format = top.optional_string("format").value_or("");
  if (format != kFormat)
    throw InputError(location_of(file, top.get("format")),
                     "a scenario needs 'format: " + std::string(kFormat) + "'");
  s.name = top.optional_string("name").value_or(std::filesystem::path(path).stem().string());
  s.description = top.optional_string("description").value_or("");
  s.source = top.optional_string("source").value_or("");
  top.allow("variants");
  top.allow("selected_variants");
  // Written by tasknet identify: the original's rate overrides the identified models replace.
  if (YAML::Node r = top.get("replaced_rates"); r.IsDefined())
    if (!r.IsSequence())
      throw InputError(location_of(file, r), "'replaced_rates' must be a list of MODEL.TRANSITION");
  if (YAML::Node a = top.get("assumptions"); a.IsDefined()) {
    if (!a.IsSequence())
      throw InputError(location_of(file, a), "'assumptions' must be a list of text");
    for (const auto& item : a) s.assumptions.push_back(scalar_string(file, item, "an assumption"));
  }
}

// Robots: names or a count.
// A robot's name becomes part of place and transition ids, DDS topics and file names (its trace,
// its log): letters, digits and '_', starting with a letter, so that none of them can leave a run
// directory or be read as two names.
void check_robot_name(const std::string& name, const SourceLocation& where) {
  constexpr std::size_t kMaxLength = 32;
  const bool letters = !name.empty() && std::isalpha(static_cast<unsigned char>(name[0])) &&
                       std::all_of(name.begin(), name.end(), [](char c) {
                         return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                       });
  if (!letters || name.size() > kMaxLength)
    throw InputError(where, "robot name '" + name +
                                "' must be a letter followed by letters, digits or '_', at most " +
                                std::to_string(kMaxLength) +
                                " characters (it names places, topics and files)");
}

void read_robots(const std::string& file, MapReader& top, Scenario& s) {
  const YAML::Node robots = top.get("robots");
  s.written_at["robots"] = robots.IsDefined() ? location_of(file, robots) : top.where();
  if (!robots.IsDefined() || robots.IsNull()) {
    s.robots = {};
  } else if (robots.IsScalar()) {
    const long long n = scalar_integer(file, robots, "'robots'");
    // A count from --set robots=N is the command line's, not the file's first line.
    const bool from_set = std::any_of(s.overrides.begin(), s.overrides.end(),
                                      [](const auto& o) { return o.rfind("robots=", 0) == 0; });
    if (n < 1 || n > 64)
      throw InputError(from_set ? kSetOption : location_of(file, robots),
                       "'robots' must be between 1 and 64");
    for (long long i = 1; i <= n; ++i) s.robots.push_back("R" + std::to_string(i));
  } else if (robots.IsSequence()) {
    std::set<std::string> seen;
    for (const auto& r : robots) {
      const std::string name = scalar_string(file, r, "a robot name");
      check_robot_name(name, location_of(file, r));
      if (!seen.insert(name).second)
        throw InputError(location_of(file, r), "robot '" + name + "' is listed twice");
      s.robots.push_back(name);
    }
  } else {
    throw InputError(location_of(file, robots), "'robots' must be a count or a list of names");
  }
}

// The model files, as written (templates not yet instantiated).
std::vector<Model> read_model_files(const std::string& file, const std::string& path,
                                    MapReader& top, Scenario& s) {
  const YAML::Node models = top.required("models");
  s.written_at["models"] = location_of(file, models);
  if (!models.IsSequence())
    throw InputError(location_of(file, models), "'models' must be a list of model files");
  const auto dir = std::filesystem::path(path).parent_path();
  std::vector<Model> templates;
  for (const auto& item : models) {
    const std::string relative = scalar_string(file, item, "a model file");
    const std::string model_path = (dir / relative).lexically_normal().string();
    if (!std::filesystem::exists(model_path))
      throw InputError(location_of(file, item), "model file '" + relative + "' does not exist");
    if (!std::filesystem::is_regular_file(model_path))
      throw InputError(location_of(file, item),
                       "model file '" + relative + "' is not a regular file");
    for (Model& m : read_models_of_scenario(model_path, relative, dir, location_of(file, item)))
      templates.push_back(std::move(m));
    s.model_files.push_back(model_path);
  }
  return templates;
}

// Rate and weight overrides, by template or instance name.
std::pair<ValueTable, ValueTable> read_rates_and_weights(const std::string& file, MapReader& top) {
  ValueTable rates, weights;
  for (const char* key : {"rates", "weights"}) {
    YAML::Node node = top.get(key);
    if (!node.IsDefined() || node.IsNull()) continue;
    MapReader m(file, node, std::string("'") + key + "'");
    for (const auto& [name, value] : m.entries())
      (std::string(key) == "rates" ? rates : weights)[name] = {
          scalar_double(file, value, "'" + name + "'"), location_of(file, value)};
  }
  return {rates, weights};
}

// " (did you mean MODEL.T?)" for a MODEL.TRANSITION key close to one of the models' (instances:
// R1PassBallToR2.s1).
std::string nearest_transition(const std::vector<Model>& models, const std::string& key) {
  std::vector<std::string> names;
  for (const Model& m : models)
    for (TransitionIndex t = 0; t < m.net.transition_count(); ++t)
      names.push_back(m.name + "." + m.net.transition(t).id);
  const std::string best = nearest_name(key, names);
  return best.empty() ? "" : " (did you mean " + best + "?)";
}

// " (RxCatchBall is identified: …)" for a template key whose instances are identified models
// (an identified scenario holds instances only, with the runs' events as transitions).
std::string identified_note(const std::vector<Model>& models,
                            const std::vector<std::string>& robots, const std::string& key) {
  const std::string model = key.substr(0, key.rfind('.'));
  if (model.rfind("Rx", 0) != 0) return "";
  std::string names;
  for (const std::string& r : robots)
    for (const Model& m : models)
      if (m.identified && m.name == r + model.substr(2))
        names += (names.empty() ? "" : ", ") + m.name;
  if (names.empty()) return "";
  return "; " + model + " is identified here (" + names +
         "): its transitions are the events the runs showed, s1, s2, … in the identified models' "
         "file";
}

// Every template instantiated for the robots, with the overrides applied; an override that
// names no transition is an error.
// A file of instances only (an identified scenario's) still takes a template's key: RxCatchBall.s1
// stands for R1CatchBall.s1, R2CatchBall.s1, … (in a name, "!Rx" for every other robot) where
// those models exist and none of them is identified. Returns the table with such keys added
// (the template key itself counts as used when any was).
ValueTable with_instance_keys(const std::vector<Model>& models,
                              const std::vector<std::string>& robots, const ValueTable& table,
                              std::set<std::string>& used) {
  std::map<std::string, const Model*> by_name;
  for (const Model& m : models) by_name[m.name] = &m;
  ValueTable out = table;
  for (const auto& [key, value] : table) {
    const std::size_t dot = key.rfind('.');
    const std::string model = key.substr(0, dot);
    if (dot == std::string::npos || by_name.count(model) || model.rfind("Rx", 0) != 0) continue;
    std::vector<const Model*> instances;
    for (const std::string& r : robots) {
      const std::string own = r + model.substr(2);
      const std::size_t other = own.find("!Rx");
      std::vector<std::string> names;
      if (other == std::string::npos)
        names.push_back(own);
      else
        for (const std::string& o : robots)
          if (o != r) names.push_back(own.substr(0, other) + o + own.substr(other + 3));
      for (const std::string& n : names)
        if (const auto it = by_name.find(n); it != by_name.end()) instances.push_back(it->second);
    }
    if (instances.empty() || std::any_of(instances.begin(), instances.end(),
                                         [](const Model* m) { return m->identified; }))
      continue;
    for (const Model* m : instances) out.emplace(m->name + key.substr(dot), value);
    used.insert(key);
  }
  return out;
}

TemplateInstances instantiate_models(const std::vector<Model>& templates,
                                     const ValueTable& given_rates, const ValueTable& given_weights,
                                     Scenario& s) {
  std::set<std::string> used;
  const std::vector<std::string> team =
      s.robots.empty() ? std::vector<std::string>{"R1"} : s.robots;
  const ValueTable rates = with_instance_keys(templates, team, given_rates, used);
  const ValueTable weights = with_instance_keys(templates, team, given_weights, used);
  std::set<std::string> names;
  TemplateInstances instances_of;
  for (const Model& t : templates) {
    const Model valued = with_values(t, rates, weights, used);
    std::vector<std::string> robot_names =
        s.robots.empty() ? std::vector<std::string>{"R1"} : s.robots;
    if (is_template(valued) && s.robots.empty())
      throw InputError(t.origin,
                       "model '" + t.name + "' is a template; the scenario needs 'robots'");
    for (Model& instance : instantiate(valued, robot_names)) {
      Model m = with_values(instance, rates, weights, used);
      if (!names.insert(m.name).second)
        throw InputError(m.origin, "two models are named '" + m.name + "'");
      instances_of[t.name].push_back(m.name);
      s.template_of[m.name] = t.name;
      check_model_rules(m);
      s.request.models.push_back(std::move(m));
    }
  }
  for (const char* kind : {"rates", "weights"})
    for (const auto& [key, value] : std::string(kind) == "rates" ? rates : weights) {
      if (used.count(key)) continue;
      // A --set gives the command line as the place, not the file it was laid over.
      const std::string set = std::string(kind) + "." + key + "=";
      const bool from_set = std::any_of(s.overrides.begin(), s.overrides.end(),
                                        [&](const std::string& o) { return o.rfind(set, 0) == 0; });
      throw InputError(from_set ? SourceLocation{"--set", 0} : value.second,
                       "'" + (from_set ? std::string(kind) + "." : std::string()) + key +
                           "' names no transition of any model (expected " +
                           (from_set ? std::string(kind) + "." : std::string()) +
                           "MODEL.TRANSITION)" + nearest_transition(s.request.models, key) +
                           identified_note(s.request.models, s.robots, key));
    }
  return instances_of;
}

// A model name or a list of them under `key`; a template stands for its instances.
std::vector<std::string> read_model_names(const std::string& file, MapReader& top, const char* key,
                                          const TemplateInstances& instances_of,
                                          const Scenario& s) {
  std::vector<std::string> out;
  std::set<std::string> names;
  for (const Model& m : s.request.models) names.insert(m.name);
  YAML::Node node = top.get(key);
  if (!node.IsDefined() || node.IsNull()) return out;
  std::vector<YAML::Node> items;
  if (node.IsScalar())
    items.push_back(node);
  else if (node.IsSequence())
    for (const auto& n : node) items.push_back(n);
  else
    throw InputError(location_of(file, node),
                     std::string("'") + key + "' must be a model name or a list of them");
  for (const YAML::Node& n : items) {
    const std::string name = scalar_string(file, n, std::string("a name in '") + key + "'");
    const auto it = instances_of.find(name);
    const std::vector<std::string> concrete =
        it != instances_of.end() ? it->second : std::vector<std::string>{name};
    for (const std::string& c : concrete) {
      if (!names.count(c)) {
        std::vector<std::string> known(names.begin(), names.end());
        for (const auto& [template_name, instances] : instances_of) known.push_back(template_name);
        const std::string near = nearest_name(c, known);
        throw InputError(
            location_of(file, n),
            "no model named '" + c + "'" + (near.empty() ? "" : " (did you mean " + near + "?)"));
      }
      out.push_back(c);
    }
  }
  return out;
}

void read_initial_predicates(const std::string& file, MapReader& top, Scenario& s) {
  s.written_at["initial"] = top.where();
  if (YAML::Node initial = top.get("initial"); initial.IsDefined() && !initial.IsNull()) {
    s.written_at["initial"] = location_of(file, initial);
    if (!initial.IsSequence())
      throw InputError(location_of(file, initial), "'initial' must be a list of predicates");
    for (const auto& item : initial) {
      std::string name = scalar_string(file, item, "an initial predicate");
      const PlaceLabel l = parse_place_label(name);
      if (l.kind == PlaceKind::kPredicate) name = l.name;
      if (name.rfind("NOT_", 0) == 0)
        throw InputError(location_of(file, item),
                         "initial predicate '" + name +
                             "': list the true predicates only; NOT_ places are completed");
      // RxSeeBall: the predicate of every robot of the team (as in templates).
      for (const std::string& instance : for_every_robot(name, s.robots)) {
        s.request.true_predicates.insert(instance);
        s.request.initial_at.emplace(instance, location_of(file, item));
      }
    }
  }
}

void read_communication(const std::string& file, MapReader& top, Scenario& s) {
  if (YAML::Node comm = top.get("comm"); comm.IsDefined() && !comm.IsNull()) {
    s.written_at["comm"] = location_of(file, comm);
    s.request.comm.defaults = read_comm(file, comm, "'comm'");
    if (YAML::Node per = comm["messages"]; per.IsDefined()) {
      MapReader m(file, per, "'comm.messages'");
      for (const auto& [message, node] : m.entries()) {
        YAML::Node merged = clone_keeping_lines(comm);
        merged.remove("messages");
        overlay(merged, node);
        // What the entry and the defaults give together is the entry's: said at its line.
        mark_as_written_at(merged, location_of(file, node));
        s.request.comm.per_message[message] =
            read_comm(file, merged, "'comm.messages." + message + "'");
        s.written_at["comm.messages." + message] = location_of(file, node);
      }
    }
  }
}

// labels: {NAME: CONDITION}; rewards: {NAME: {state: CONDITION or E[expr], transitions: {ID: V}}}.
void read_labels_and_rewards(const std::string& file, MapReader& top, Scenario& s) {
  if (YAML::Node labels = top.get("labels"); labels.IsDefined() && !labels.IsNull()) {
    MapReader m(file, labels, "'labels'");
    for (const auto& [name, node] : m.entries()) {
      s.labels.emplace_back(
          name, expand_over_robots(scalar_string(file, node, "label '" + name + "'"), s.robots,
                                   location_of(file, node)));
      s.written_at["labels." + name] = location_of(file, node);
    }
  }
  if (YAML::Node rewards = top.get("rewards"); rewards.IsDefined() && !rewards.IsNull()) {
    MapReader m(file, rewards, "'rewards'");
    for (const auto& [name, node] : m.entries()) {
      MapReader r(file, node, "reward '" + name + "'");
      Scenario::Reward reward;
      reward.name = name;
      reward.where = location_of(file, node);
      if (auto state = r.optional_string("state"))
        reward.state = expand_over_robots(*state, s.robots, location_of(file, r.get("state")));
      if (YAML::Node t = r.get("transitions"); t.IsDefined() && !t.IsNull()) {
        MapReader impulses(file, t, "reward '" + name + "' transitions");
        for (const auto& [id, value] : impulses.entries()) {
          const double v = scalar_double(file, value, "the impulse of '" + id + "'");
          if (!std::isfinite(v))
            throw InputError(location_of(file, value),
                             "the impulse of '" + id + "' must be finite");
          // Rx: the transition of every robot.
          if (id.find("Rx") != std::string::npos && !s.robots.empty())
            for (const std::string& robot : s.robots) {
              std::string each = id;
              for (std::size_t at; (at = each.find("Rx")) != std::string::npos;)
                each.replace(at, 2, robot);
              reward.impulses.emplace_back(each, v);
            }
          else
            reward.impulses.emplace_back(id, v);
        }
      }
      r.finish();
      if (reward.state.empty() && reward.impulses.empty())
        throw InputError(reward.where,
                         "reward '" + name + "' has neither 'state' nor 'transitions'");
      s.rewards.push_back(std::move(reward));
    }
  }
}

void read_measures_and_queries(const std::string& file, MapReader& top, Scenario& s) {
  if (YAML::Node measures = top.get("measures"); measures.IsDefined() && !measures.IsNull()) {
    MapReader m(file, measures, "'measures'");
    for (const auto& [name, node] : m.entries()) {
      s.measures.emplace_back(
          name, expand_over_robots(scalar_string(file, node, "measure '" + name + "'"), s.robots,
                                   location_of(file, node)));
      s.written_at["measures." + name] = location_of(file, node);
    }
  }
  if (YAML::Node queries = top.get("queries"); queries.IsDefined() && !queries.IsNull()) {
    if (!queries.IsSequence())
      throw InputError(location_of(file, queries),
                       "'queries' must be a list of CSL queries, e.g. - P=? [F<=5 pass_success]");
    for (const auto& item : queries) {
      const SourceLocation where = location_of(file, item);
      const std::string text = scalar_string(file, item, "a query");
      if (text.find('[') != std::string::npos && text.find(']') == std::string::npos)
        throw InputError(where, "query '" + text +
                                    "' ends before its ']': in YAML ' #' starts a comment; "
                                    "quote the query");
      s.queries.emplace_back(expand_over_robots(text, s.robots, where), where);
    }
  }
  if (auto times = top.optional_string("times"))
    s.times = parse_time_grid(*times, location_of(file, top.get("times")));
}

// The episodes of runs and of the data collection experiment.
void read_episodes(const std::string& file, MapReader& top, const TemplateInstances& instances_of,
                   Scenario& s) {
  if (YAML::Node ep = top.get("episodes"); ep.IsDefined() && !ep.IsNull()) {
    MapReader m(file, ep, "'episodes'");
    s.episodes.start = m.optional_string("start").value_or("");
    s.episodes.end = m.optional_string("end").value_or("");
    s.written_at["episodes.start"] = location_of(file, m.get("start"));
    s.written_at["episodes.end"] = location_of(file, m.get("end"));
    if (YAML::Node actions = m.get("actions"); actions.IsDefined()) {
      if (!actions.IsSequence())
        throw InputError(location_of(file, actions),
                         "'episodes.actions' must be a list of action models");
      for (const auto& a : actions) {
        const std::string name = scalar_string(file, a, "an action name");
        bool found = false;
        for (const Model& model : s.request.models)
          found = found || (model.name == name && model.kind == ModelKind::kAction);
        if (!found)
          throw InputError(location_of(file, a),
                           "'episodes.actions': no action model named '" + name + "'");
        s.episodes.actions.push_back(name);
      }
    }
    if (YAML::Node predicates = m.get("predicates"); predicates.IsDefined()) {
      if (!predicates.IsSequence())
        throw InputError(location_of(file, predicates),
                         "'episodes.predicates' must be a list of predicate names");
      for (const auto& item : predicates) {
        const std::string name = scalar_string(file, item, "a predicate name");
        if (std::find(s.episodes.predicates.begin(), s.episodes.predicates.end(), name) !=
            s.episodes.predicates.end())
          throw InputError(location_of(file, item),
                           "'episodes.predicates': '" + name + "' is listed twice");
        s.episodes.predicates.push_back(name);
        s.episodes.predicate_locations.push_back(location_of(file, item));
      }
    }
    if (YAML::Node kept = m.get("environment"); kept.IsDefined()) {
      if (!kept.IsSequence())
        throw InputError(location_of(file, kept),
                         "'episodes.environment' must be a list of environment models");
      for (const auto& item : kept) {
        const std::string name = scalar_string(file, item, "an environment model");
        std::vector<std::string> concrete =
            instances_of.count(name) ? instances_of.at(name) : std::vector<std::string>{name};
        for (const std::string& c : concrete) {
          bool found = false;
          for (const Model& model : s.request.models)
            found = found || (model.name == c && model.kind == ModelKind::kEnvironment);
          if (!found)
            throw InputError(location_of(file, item),
                             "'episodes.environment': no environment model named '" + name + "'");
          s.episodes.environment.push_back(c);
        }
      }
    }
    m.finish();
  }
}

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  YamlDocument doc = load_yaml_file(path);
  Scenario s;
  s.file = path;
  if (!doc.root.IsMap()) throw InputError({path, 1}, "a scenario must be a mapping");
  for (const std::string& o : overrides) {
    apply_override(doc.root, o);
    s.overrides.push_back(o);
  }
  const std::string& file = doc.file;
  MapReader top(file, doc.root, "the scenario");
  read_header(file, path, top, s);
  read_robots(file, top, s);
  const std::vector<Model> templates = read_model_files(file, path, top, s);
  const auto [rates, weights] = read_rates_and_weights(file, top);
  const TemplateInstances instances_of = instantiate_models(templates, rates, weights, s);
  s.request.environment = read_model_names(file, top, "environment", instances_of, s);
  s.request.base_tasks = read_model_names(file, top, "base", instances_of, s);
  if (s.request.base_tasks.empty())
    throw InputError(top.where(), "the scenario needs 'base': the task(s) to analyse");
  s.request.robots = s.robots;
  read_initial_predicates(file, top, s);
  read_communication(file, top, s);
  read_labels_and_rewards(file, top, s);
  read_measures_and_queries(file, top, s);
  read_episodes(file, top, instances_of, s);
  s.request.origin = {file, 1};
  top.finish();
  return s;
}

namespace {

// A per-message entry for a kind no Send or Recv names would change nothing: most likely a typo.
template <typename WrittenAt>
void check_message_kinds(const CommSettings& comm, const std::set<std::string>& kinds,
                         WrittenAt written_at) {
  for (const auto& [message, model] : comm.per_message) {
    if (kinds.count(message)) continue;
    std::string names;
    for (const std::string& k : kinds) names += (names.empty() ? "" : ", ") + k;
    throw InputError(written_at("comm.messages." + message),
                     "'comm.messages." + message + "': no communication action sends '" + message +
                         "' (" +
                         (names.empty() ? std::string("the scenario sends no message")
                                        : "message kinds: " + names) +
                         ")");
  }
}

}  // namespace

ScenarioNet build_scenario(const Scenario& s) {
  const auto started = std::chrono::steady_clock::now();
  ScenarioNet out;
  out.expanded = expand(s.request);
  auto written_at = [&](const std::string& key) {
    const auto it = s.written_at.find(key);
    return it == s.written_at.end() ? SourceLocation{s.file, 0} : it->second;
  };
  check_message_kinds(s.request.comm, out.expanded.message_kinds, written_at);
  for (const auto& [name, definition] : s.measures)
    out.measures.push_back(
        parse_measure(name, definition, out.expanded.net, written_at("measures." + name)));
  out.names.measures = out.measures;
  for (const auto& [name, condition] : s.labels) {
    Measure m = parse_measure(name, condition, out.expanded.net, written_at("labels." + name));
    if (m.kind != MeasureKind::kProbability)
      throw InputError(written_at("labels." + name), "label '" + name + "' must be a condition");
    out.names.labels.push_back(std::move(m));
  }
  for (const Scenario::Reward& r : s.rewards) {
    RewardStructure structure{r.name, {}};
    if (!r.state.empty()) {
      Measure state = parse_measure(r.name, r.state, out.expanded.net, r.where);
      if (state.kind != MeasureKind::kProbability && state.kind != MeasureKind::kExpectation)
        throw InputError(r.where, "reward '" + r.name +
                                      "': 'state' is a condition or E[expr], accumulating at its "
                                      "value in each marking");
      structure.terms.emplace_back(std::move(state), 1.0);
    }
    for (const auto& [id, value] : r.impulses) {
      // The expansion copies a task transition once per marking of the actions it leaves
      // (ID~1, ID~2, ...): the impulse is paid at each copy's firing.
      const Net& net = out.expanded.net;
      bool found = false;
      for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
        const std::string& each = net.transition(t).id;
        if (each != id && each.rfind(id + "~", 0) != 0) continue;
        found = true;
        structure.terms.emplace_back(
            parse_measure(r.name + "." + each, "T(" + each + ")", net, r.where), value);
      }
      if (!found)
        throw InputError(r.where, "reward '" + r.name + "': no transition '" + id +
                                      "' in the expanded net (tasknet expand lists them)");
    }
    out.names.rewards.push_back(std::move(structure));
  }
  for (const auto& [text, where] : s.queries)
    out.queries.push_back(parse_query(text, out.expanded.net, where, out.names));
  // Episode conditions must make sense on the composed net.
  for (const auto& [key, condition] :
       {std::pair{"episodes.start", &s.episodes.start}, std::pair{"episodes.end", &s.episodes.end}})
    if (!condition->empty() &&
        !Expression::parse(*condition, out.expanded.net, written_at(key)).is_condition())
      throw InputError(written_at(key),
                       "episode condition '" + *condition + "' is a number, not a condition");
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

namespace {

// Check 1: each predicate has both places, and they form a P-invariant holding one token.
Verdict predicate_pairs_verdict(const Net& net, const Marking& m0) {
  Verdict v{"every predicate pair is a P-invariant (Def. 2.4.2)", true, ""};
  std::map<std::string, std::pair<int, int>> pairs;
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    const PlaceLabel& l = net.place(p).parsed;
    if (l.kind != PlaceKind::kPredicate) continue;
    auto& pair = pairs.try_emplace(l.name, -1, -1).first->second;
    (l.negated ? pair.second : pair.first) = static_cast<int>(p);
  }
  for (const auto& [name, pair] : pairs) {
    if (pair.first < 0 || pair.second < 0) {
      v.holds = false;
      v.detail = "predicate '" + name + "' has only one of its two places";
      break;
    }
    std::vector<std::int64_t> w(net.place_count(), 0);
    w[pair.first] = w[pair.second] = 1;
    if (!is_p_invariant(net, w) || m0[pair.first] + m0[pair.second] != 1) {
      v.holds = false;
      v.detail =
          "predicate '" + name + "': #p." + name + " + #p.NOT_" + name + " is not constant 1";
      break;
    }
  }
  return v;
}

// Why a robot's action places `places`, with the communication actions of `groups` that `mask`
// chooses, are not a P-invariant with one token; empty when they are one.
std::string why_not_one_action(const Net& net, const Marking& m0,
                               const std::vector<PlaceIndex>& places,
                               const std::vector<std::vector<PlaceIndex>>& groups,
                               std::size_t mask) {
  std::vector<std::int64_t> w(net.place_count(), 0);
  for (PlaceIndex p : places) w[p] = 1;
  for (std::size_t g = 0; g < groups.size(); ++g)
    if (mask >> g & 1)
      for (PlaceIndex p : groups[g]) w[p] = 1;
  std::int64_t initial = 0;
  for (PlaceIndex p = 0; p < net.place_count(); ++p) initial += w[p] * m0[p];
  std::string why;
  for (const Transition& t : net.transitions()) {
    std::int64_t change = 0;
    for (const Arc& a : t.inputs) change -= w[a.place] * a.multiplicity;
    for (const Arc& a : t.outputs) change += w[a.place] * a.multiplicity;
    if (change != 0) {
      why = "transition '" + t.id + "' changes the number of running actions by " +
            std::to_string(change);
      break;
    }
  }
  if (why.empty() && initial != 1) why = std::to_string(initial) + " actions run initially";
  return why;
}

// Check 2 for one robot: the first choice of its communication actions (`groups`) that makes its
// actions a P-invariant with one token, or why the choice of none does not.
Verdict robot_actions_verdict(const Net& net, const Marking& m0, const std::string& robot,
                              const std::vector<PlaceIndex>& places,
                              const std::vector<std::vector<PlaceIndex>>& groups) {
  Verdict v{"the actions of " + (robot.empty() ? std::string("the robot") : robot) +
                " form a P-invariant",
            false, ""};
  const std::size_t choices = groups.size() < 12 ? std::size_t{1} << groups.size() : 1;
  for (std::size_t mask = 0; mask < choices && !v.holds; ++mask) {
    const std::string why = why_not_one_action(net, m0, places, groups, mask);
    if (why.empty()) {
      v.holds = true;
      v.detail.clear();
      for (std::size_t g = 0; g < groups.size(); ++g)
        v.detail += (v.detail.empty() ? "" : "; ") + net.place(groups[g].front()).id +
                    (mask >> g & 1 ? " is one of its actions" : " runs beside its actions");
    } else if (mask == 0) {
      v.detail = why;
    }
  }
  return v;
}

// Check 2: one action at a time per robot. A communication action (its m. place and the stages
// its token moves through, §4.3) either is the robot's one action (R2 sending "ready") or runs
// beside one (R1 listening while it dribbles): the check looks for the choice that makes the
// robot's actions a P-invariant with one token.
void add_robot_actions_verdicts(const ExpandedNet& e, const Marking& m0,
                                std::vector<Verdict>& out) {
  const Net& net = e.net;
  std::map<std::string, std::vector<PlaceIndex>> actions;
  std::map<std::string, std::vector<std::vector<PlaceIndex>>>
      comm;  // robot → its comm actions' places
  for (PlaceIndex p = 0; p < net.place_count(); ++p)
    if (net.place(p).parsed.kind == PlaceKind::kAction)
      actions[e.place_origin[p].robot].push_back(p);
  for (const auto& [macro, stages] : e.comm_stages) {
    std::vector<PlaceIndex> group = {macro};
    group.insert(group.end(), stages.begin(), stages.end());
    comm[e.place_origin[macro].robot].push_back(group);
  }
  for (const auto& [robot, places] : actions)
    out.push_back(robot_actions_verdict(net, m0, robot, places, comm[robot]));
}

// Check 3: no place but a counter holds more than one token.
Verdict safeness_verdict(const Net& net, const QualitativeReport& logic) {
  Verdict v{"the net is safe, counters excepted (Prop. 5.1.1)", true, ""};
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    if (net.place(p).parsed.kind == PlaceKind::kCounter) continue;
    if (logic.place_bounds[p] > 1) {
      v.holds = false;
      v.detail = "place '" + net.place(p).id + "' holds up to " +
                 std::to_string(logic.place_bounds[p]) + " tokens";
      break;
    }
  }
  return v;
}

}  // namespace

std::vector<Verdict> thesis_checks(const ExpandedNet& e, const QualitativeReport* logic) {
  const Net& net = e.net;
  std::vector<Verdict> out;
  const Marking m0 = net.initial_marking();
  out.push_back(predicate_pairs_verdict(net, m0));
  add_robot_actions_verdicts(e, m0, out);
  if (logic) out.push_back(safeness_verdict(net, *logic));
  return out;
}

}  // namespace tasknet::analysis
