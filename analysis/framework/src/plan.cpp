#include "tasknet/framework/plan.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include "tasknet/analysis/firing.hpp"
#include "tasknet/core/diagnostic.hpp"

namespace tasknet::analysis {

std::string robot_of_name(const std::string& name, const std::vector<std::string>& robots,
                          const std::string& inherited) {
  std::string best;
  for (const std::string& r : robots)
    if (name.rfind(r, 0) == 0 && r.size() > best.size() && name.size() > r.size() &&
        !std::isdigit(static_cast<unsigned char>(name[r.size()])))
      best = r;
  return best.empty() ? inherited : best;
}

std::vector<PredicatePlaces> predicates_of(const Net& net) {
  std::map<std::string, PredicatePlaces> by_name;
  std::vector<std::string> order;
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    const auto& l = net.place(p).parsed;
    if (l.kind != PlaceKind::kPredicate) continue;
    auto [it, fresh] = by_name.try_emplace(l.name);
    if (fresh) {
      it->second.name = l.name;
      order.push_back(l.name);
    }
    if (l.negated)
      it->second.negative = p;
    else
      it->second.positive = p;
  }
  std::vector<PredicatePlaces> out;
  for (const std::string& n : order) {
    // A predicate only ever used negated still has a positive place after Alg. 5.1.1.
    out.push_back(by_name[n]);
  }
  return out;
}

std::vector<PredicatePlaces> PlanProgram::owned_predicates() const {
  std::vector<PredicatePlaces> out = observation_predicates_;
  for (const auto* links : {&sends_, &receives_})
    for (const Link& l : *links)
      out.push_back({net().place(l.predicate).parsed.name, l.predicate, l.negated});
  for (const PeerPredicate& p : peers_) out.push_back(p.places);
  return out;
}

std::vector<std::string> PlanProgram::messages() const {
  std::set<std::string> kinds;
  for (const Link& l : sends_) kinds.insert(l.message);
  for (const Link& l : receives_) kinds.insert(l.message);
  return {kinds.begin(), kinds.end()};
}

bool end_rendezvous(Marking& marking, const Link& link, bool delivered) {
  for (PlaceIndex stage : link.stages) {
    if (marking[stage] == 0) continue;
    --marking[stage];
    ++marking[link.done];
    if (delivered) {
      marking[link.predicate] = 1;
      if (link.negated) marking[*link.negated] = 0;
    }
    return true;
  }
  return false;
}

PlanProgram PlanProgram::build(const Scenario& scenario, const ExpandedNet& expanded,
                               const std::string& robot) {
  return build(scenario, std::make_shared<const ExpandedNet>(expanded), robot);
}

PlanProgram PlanProgram::build(const Scenario& scenario,
                               std::shared_ptr<const ExpandedNet> expanded,
                               const std::string& robot) {
  PlanProgram program;
  program.expanded_ = std::move(expanded);
  program.robot_ = robot;
  program.team_ = scenario.robots.empty() ? std::vector<std::string>{"R1"} : scenario.robots;
  if (std::find(program.team_.begin(), program.team_.end(), robot) == program.team_.end()) {
    std::string list;
    for (const std::string& r : program.team_) list += (list.empty() ? "" : ", ") + r;
    throw InputError({scenario.file, 0}, "no robot '" + robot + "' in scenario '" + scenario.name +
                                             "'; its robots are " + list);
  }
  // With one robot, everything named for no robot is its own (the §6.1 and §7.3 models are
  // untagged).
  const bool single = program.team_.size() == 1;
  const std::vector<PredicatePlaces> predicates = predicates_of(program.net());
  PredicatesByName by_name;
  for (const auto& p : predicates) by_name[p.name] = &p;
  program.own_transitions(single);
  std::set<PlaceIndex> comm = program.find_links(by_name);
  comm.merge(program.find_peers(predicates));
  const std::set<PlaceIndex> observed = program.find_perception(by_name);
  program.sort_predicates(predicates, comm, observed);
  program.find_actions(scenario, by_name, single);
  program.collect_robot_places();
  return program;
}

// Own transitions: immediates of the robot's tasks (and team-level tasks) and comm actions.
void PlanProgram::own_transitions(bool single) {
  const Net& net = expanded_->net;
  const auto& t_origin = expanded_->transition_origin;
  auto mine = [&](const std::string& owner) { return owner == robot_ || owner.empty() || single; };
  owned_.assign(net.transition_count(), false);
  for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
    const auto& o = t_origin[t];
    const bool plan = (o.role == Role::kTask && mine(o.robot)) ||
                      (o.role == Role::kCommAction && (o.robot == robot_ || single));
    if (plan && net.transition(t).immediate() && net.transition(t).weight > 0) {
      owned_[t] = true;
      transitions_.push_back(t);
    }
  }
  sort_by_priority(net, transitions_);
}

// Communication links of this robot: a counter <robot>To<peer>_<message> with its Sent
// predicate, or <robot>Recv<peer>_<message> with its Got predicate.
std::set<PlaceIndex> PlanProgram::find_links(const PredicatesByName& predicates) {
  const Net& net = expanded_->net;
  std::set<PlaceIndex> comm_predicates;
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    const auto& l = net.place(p).parsed;
    if (l.kind != PlaceKind::kCounter) continue;
    for (const std::string& peer : team_) {
      if (peer == robot_) continue;
      for (const char* verb : {"To", "Recv"}) {
        const std::string head = robot_ + verb + peer + "_";
        if (l.name.rfind(head, 0) != 0) continue;
        Link link;
        link.message = l.name.substr(head.size());
        link.peer = peer;
        link.place = p;
        const bool send = std::string(verb) == "To";
        auto it = predicates.find(robot_ + (send ? "Sent" : "Got") + peer + "_" + link.message);
        if (it == predicates.end()) continue;  // a counter of another kind
        link.predicate = it->second->positive;
        link.negated = it->second->negative;
        comm_predicates.insert(it->second->positive);
        if (it->second->negative) comm_predicates.insert(*it->second->negative);
        (send ? sends_ : receives_).push_back(link);
      }
    }
  }
  for (const ExpandedNet::RendezvousSend& r : expanded_->rendezvous_sends) {
    if (r.sender != robot_) continue;
    const auto it = predicates.find(robot_ + "Sent" + r.receiver + "_" + r.message);
    if (it == predicates.end()) throw std::logic_error("a rendezvous Send without its Sent");
    Link link;
    link.message = r.message;
    link.peer = r.receiver;
    link.place = r.sending;
    link.predicate = it->second->positive;
    link.negated = it->second->negative;
    link.rendezvous = true;
    link.stages = r.stages;
    link.done = r.done;
    link.delivered = net.find_transition(r.delivered);
    if (!r.lost.empty()) link.lost = net.find_transition(r.lost);
    comm_predicates.insert(it->second->positive);
    if (it->second->negative) comm_predicates.insert(*it->second->negative);
    sends_.push_back(link);
  }
  return comm_predicates;
}

std::optional<std::pair<std::string, std::string>> peer_predicate(
    const std::string& name, const std::vector<std::string>& team) {
  // Split at each "Lost" rather than trying every pair of robots: the team's square times every
  // predicate was most of a sixty-robot launch's start.
  auto member = [&](const std::string& r) {
    return std::find(team.begin(), team.end(), r) != team.end();
  };
  for (auto at = name.find("Lost"); at != std::string::npos; at = name.find("Lost", at + 1)) {
    std::string robot = name.substr(0, at), peer = name.substr(at + 4);
    if (robot != peer && member(robot) && member(peer))
      return std::make_pair(std::move(robot), std::move(peer));
  }
  return std::nullopt;
}

// Peer predicates: this robot's are its own; every robot's are no world predicate. Returns the
// places of all.
std::set<PlaceIndex> PlanProgram::find_peers(const std::vector<PredicatePlaces>& predicates) {
  std::set<PlaceIndex> places;
  for (const PredicatePlaces& p : predicates) {
    const auto owner = peer_predicate(p.name, team_);
    if (!owner) continue;
    places.insert(p.positive);
    if (p.negative) places.insert(*p.negative);
    if (owner->first == robot_) peers_.push_back({owner->second, p});
  }
  return places;
}

// Observation models: environment models writing only predicates named <robot><predicate>. Their
// exponential transitions are the robot's perception filters; returns the places they write.
std::set<PlaceIndex> PlanProgram::find_perception(const PredicatesByName& predicates) {
  const Net& net = expanded_->net;
  const auto& t_origin = expanded_->transition_origin;
  std::map<std::string, std::vector<TransitionIndex>> environment_models;
  for (TransitionIndex t = 0; t < net.transition_count(); ++t)
    if (t_origin[t].role == Role::kEnvironment)
      environment_models[t_origin[t].instance].push_back(t);
  std::set<PlaceIndex> observation_places;
  auto observed_by = [&](const std::string& name) -> std::string {
    for (const std::string& r : team_)
      if (name.size() > r.size() && name.rfind(r, 0) == 0 &&
          predicates.count(name.substr(r.size())))
        return r;
    return {};
  };
  for (const auto& [model, ts] : environment_models) {
    std::string observer;
    bool observation = !ts.empty();
    for (TransitionIndex t : ts) {
      for (const auto& a : net.transition(t).outputs) {
        const auto& l = net.place(a.place).parsed;
        const std::string who =
            l.kind == PlaceKind::kPredicate ? observed_by(l.name) : std::string();
        if (who.empty() || (!observer.empty() && who != observer)) observation = false;
        observer = who;
      }
    }
    if (!observation || observer != robot_) continue;
    for (TransitionIndex t : ts) {
      if (!net.transition(t).immediate()) perception_.push_back(t);
      for (const auto& a : net.transition(t).outputs) observation_places.insert(a.place);
    }
  }
  return observation_places;
}

// Every predicate but the communication ones is the world's or the robot's own observation.
void PlanProgram::sort_predicates(const std::vector<PredicatePlaces>& predicates,
                                  const std::set<PlaceIndex>& comm,
                                  const std::set<PlaceIndex>& observed) {
  for (const auto& p : predicates) {
    if (comm.count(p.positive)) continue;
    const bool observation =
        observed.count(p.positive) || (p.negative && observed.count(*p.negative));
    (observation ? observation_predicates_ : world_predicates_).push_back(p);
  }
}

// Action places of the robot and their running-conditions (from the action models).
void PlanProgram::find_actions(const Scenario& scenario, const PredicatesByName& predicates,
                               bool single) {
  const Net& net = expanded_->net;
  const auto& p_origin = expanded_->place_origin;
  std::map<std::string, const Model*> action_models;
  for (const auto& m : scenario.request.models)
    if (m.kind == ModelKind::kAction) action_models[m.name] = &m;
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    const auto& l = net.place(p).parsed;
    const auto& o = p_origin[p];
    if (l.kind != PlaceKind::kAction || l.negated || o.role != Role::kTask) continue;
    if (net.place(p).label.rfind("NOT_", 0) == 0 || l.name.rfind("NOT_", 0) == 0) continue;
    if (!single && robot_of_name(l.name, team_, o.robot) != robot_) continue;
    ActionPlace a;
    a.place = p;
    a.name = l.name;
    if (auto it = action_models.find(l.name); it != action_models.end()) {
      for (const auto& mp : it->second->net.places()) {
        if (!mp.parsed.running_condition) continue;
        const auto pit = predicates.find(mp.parsed.name);
        if (pit == predicates.end()) continue;
        if (mp.parsed.negated) {
          if (pit->second->negative) a.running_conditions.push_back(*pit->second->negative);
        } else {
          a.running_conditions.push_back(pit->second->positive);
        }
      }
    }
    actions_.push_back(a);
  }
}

// The robot's plan state: non-predicate places its transitions touch, except messages in
// flight (the network's), and its action places.
void PlanProgram::collect_robot_places() {
  const Net& net = expanded_->net;
  std::set<PlaceIndex> flight;
  for (const Link& l : sends_)
    if (!l.rendezvous) flight.insert(l.place);
  std::set<PlaceIndex> places;
  for (TransitionIndex t : transitions_) {
    const auto& tr = net.transition(t);
    for (const auto* arcs : {&tr.inputs, &tr.outputs, &tr.tests, &tr.inhibitors})
      for (const auto& a : *arcs)
        if (net.place(a.place).parsed.kind != PlaceKind::kPredicate && !flight.count(a.place))
          places.insert(a.place);
  }
  for (const auto& a : actions_) places.insert(a.place);
  robot_places_.assign(places.begin(), places.end());
}

}  // namespace tasknet::analysis
