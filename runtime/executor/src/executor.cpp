#include "tasknet/executor/executor.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>

#include "tasknet/analysis/firing.hpp"

namespace tasknet::runtime {

namespace {
// An immediate cycle in a plan would never settle; the analyser reports it as a vanishing loop.
constexpr std::size_t kMaxFiringsPerSettle = 100000;
}  // namespace

Executor::Executor(const PlanProgram& program, std::uint64_t seed)
    : program_(program),
      owned_(program.owned_predicates()),
      marking_(program.net().initial_marking()),
      rng_(seed) {
  counters_.fired.assign(program.net().transition_count(), 0);
  counters_.action_time.assign(program.actions().size(), 0.0);
  waiting_.assign(program.sends().size(), 0);
}

void Executor::reset(double time) {
  marking_ = program_.net().initial_marking();
  time_ = time;
  next_filter_time_.reset();
  next_filter_transition_.reset();
  last_active_.clear();
  last_commanded_.clear();
  waiting_.assign(program_.sends().size(), 0);
}

void Executor::account_time(double time) {
  if (time > time_) {
    const double dt = time - time_;
    const auto& actions = program_.actions();
    for (std::size_t i = 0; i < actions.size(); ++i)
      if (marking_[actions[i].place] > 0) counters_.action_time[i] += dt;
    time_ = time;
  }
}

bool Executor::set_predicate(const PredicatePlaces& p, bool value) {
  const analysis::Tokens v = value ? 1 : 0;
  bool changed = marking_[p.positive] != v;
  marking_[p.positive] = v;
  if (p.negative) {
    changed = changed || marking_[*p.negative] != 1 - v;
    marking_[*p.negative] = 1 - v;
  }
  return changed;
}

std::vector<PredicateChange> Executor::set_world(
    double time, const std::vector<std::pair<std::string, bool>>& values) {
  account_time(time);
  std::vector<PredicateChange> changes;
  const auto& world = program_.world_predicates();
  for (const auto& [name, value] : values) {
    // World predicates are few (tens); a linear scan beats building an index per update.
    for (const PredicatePlaces& p : world) {
      if (p.name != name) continue;
      if (set_predicate(p, value))
        changes.push_back({name, value, PredicateChange::Source::kWorld});
      break;
    }
  }
  if (!changes.empty()) {
    draw_filter_event();
    for (ExecutorObserver* o : observers_) o->on_predicates(time, changes);
  } else if (!next_filter_time_ && !program_.perception_transitions().empty()) {
    draw_filter_event();
  }
  return changes;
}

void Executor::deliver(double time, const Link& link) {
  account_time(time);
  const bool changed = marking_[link.predicate] == 0;
  marking_[link.predicate] = 1;
  if (link.negated) marking_[*link.negated] = 0;
  if (changed) {
    const std::vector<PredicateChange> c{
        {program_.net().place(link.predicate).parsed.name, true, PredicateChange::Source::kComm}};
    for (ExecutorObserver* o : observers_) o->on_predicates(time, c);
  }
}

bool Executor::end_send(double time, const Link& link, bool delivered) {
  account_time(time);
  const auto& sends = program_.sends();
  const auto i = static_cast<std::size_t>(&link - sends.data());
  assert(i < sends.size() && link.rendezvous);
  const bool sent_before = marking_[link.predicate] > 0;
  if (!analysis::end_rendezvous(marking_, link, delivered)) return false;
  if (waiting_[i] > 0) --waiting_[i];
  const std::optional<TransitionIndex> said = delivered ? link.delivered : link.lost;
  for (ExecutorObserver* o : observers_) {
    if (said) o->on_fired(time, *said);
    if (delivered && !sent_before)
      o->on_predicates(time, {{program_.net().place(link.predicate).parsed.name, true,
                               PredicateChange::Source::kComm}});
  }
  return true;
}

bool Executor::set_peer(double time, const std::string& peer, bool lost) {
  account_time(time);
  for (const analysis::PeerPredicate& p : program_.peers()) {
    if (p.peer != peer || !set_predicate(p.places, lost)) continue;
    const std::vector<PredicateChange> c{{p.places.name, lost, PredicateChange::Source::kLiveness}};
    for (ExecutorObserver* o : observers_) o->on_predicates(time, c);
    return true;
  }
  return false;
}

void Executor::draw_filter_event() {
  next_filter_time_.reset();
  next_filter_transition_.reset();
  const auto next =
      analysis::race(program_.net(), program_.perception_transitions(), marking_, rng_);
  if (!next) return;
  next_filter_time_ = time_ + next->delay;
  next_filter_transition_ = next->transition;
}

std::vector<PredicateChange> Executor::advance_perception(double time) {
  std::vector<PredicateChange> changes;
  const analysis::Net& net = program_.net();
  while (next_filter_time_ && *next_filter_time_ <= time) {
    account_time(*next_filter_time_);
    const TransitionIndex t = *next_filter_transition_;
    const Marking before = marking_;
    marking_ = net.fire(t, marking_);
    for (const auto& a : net.transition(t).outputs) {
      const auto& l = net.place(a.place).parsed;
      if (before[a.place] == 0 && marking_[a.place] > 0)
        changes.push_back({l.name, !l.negated, PredicateChange::Source::kObservation});
    }
    for (ExecutorObserver* o : observers_) o->on_predicates(time_, changes);
    draw_filter_event();
  }
  account_time(time);
  if (!next_filter_time_ && !program_.perception_transitions().empty()) draw_filter_event();
  return changes;
}

Effects Executor::settle(double time) {
  account_time(time);
  ++counters_.settles;
  Effects effects;
  const analysis::Net& net = program_.net();
  std::vector<analysis::Tokens> listening_before;
  for (const Link& l : program_.receives()) listening_before.push_back(marking_[l.place]);
  for (std::size_t firings = 0;; ++firings) {
    if (firings == kMaxFiringsPerSettle)
      throw std::runtime_error("the plan of " + program_.robot() +
                               " does not settle: " + std::to_string(kMaxFiringsPerSettle) +
                               " immediate firings without rest");
    const std::optional<TransitionIndex> next =
        analysis::choose_immediate(net, program_.transitions(), marking_, rng_);
    if (!next) break;
    const TransitionIndex chosen = *next;
    marking_ = net.fire(chosen, marking_);
    ++counters_.fired[chosen];
    effects.fired.push_back(chosen);
    const auto& sends = program_.sends();
    for (std::size_t i = 0; i < sends.size(); ++i) {
      const Link& l = sends[i];
      if (!l.rendezvous) {
        // The message is the network's from now on: the comm library carries it.
        for (; marking_[l.place] > 0; --marking_[l.place]) effects.sends.push_back(&l);
        continue;
      }
      // A rendezvous: the message stays in the Send; the comm library says when it ends.
      analysis::Tokens in_send = 0;
      for (PlaceIndex stage : l.stages) in_send += marking_[stage];
      for (; waiting_[i] < in_send; ++waiting_[i]) effects.sends.push_back(&l);
      waiting_[i] = std::min(waiting_[i], in_send);
    }
    for (ExecutorObserver* o : observers_) o->on_fired(time, chosen);
  }
  const auto& receives = program_.receives();
  for (std::size_t i = 0; i < receives.size(); ++i) {
    const bool was = listening_before[i] > 0, is = marking_[receives[i].place] > 0;
    if (was != is) effects.listening.emplace_back(&receives[i], is);
  }
  for (ExecutorObserver* o : observers_) o->on_settled(time, effects);
  notify_actions();
  return effects;
}

std::vector<std::string> Executor::active_actions() const {
  std::vector<std::string> out;
  for (const ActionPlace& a : program_.actions())
    if (marking_[a.place] > 0) out.push_back(a.name);
  return out;
}

std::vector<std::string> Executor::active_action_places() const {
  std::vector<std::string> out;
  for (const ActionPlace& a : program_.actions())
    if (marking_[a.place] > 0) out.push_back(program_.net().place(a.place).id);
  return out;
}

std::vector<std::string> Executor::held_predicates() const {
  std::vector<std::string> out;
  for (const analysis::PredicatePlaces& p : owned_)
    if (marking_[p.positive] > 0) out.push_back(p.name);
  return out;
}

std::vector<std::string> Executor::commanded_actions() const {
  std::vector<std::string> out;
  for (const ActionPlace& a : program_.actions()) {
    if (marking_[a.place] == 0) continue;
    bool holds = true;
    for (PlaceIndex c : a.running_conditions) holds = holds && marking_[c] > 0;
    if (holds) out.push_back(a.name);
  }
  return out;
}

void Executor::notify_actions() {
  std::vector<std::string> active = active_actions(), commanded = commanded_actions();
  if (active == last_active_ && commanded == last_commanded_) return;
  last_active_ = active;
  last_commanded_ = commanded;
  for (ExecutorObserver* o : observers_) o->on_actions(time_, last_active_, last_commanded_);
}

}  // namespace tasknet::runtime
