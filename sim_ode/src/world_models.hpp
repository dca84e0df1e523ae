#pragma once
// The two worlds behind tasknet-sim, seen the same way by its episode loop: the GSPN world
// (the scenario's own environment and action models) and the ODE field.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "tasknet/framework/plan.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/sim_ode/field.hpp"
#include "tasknet/sim_ode/gspn_world.hpp"

namespace tasknet::sim_ode {

class WorldModel {
 public:
  virtual ~WorldModel() = default;
  virtual void reset() = 0;
  // What a robot reported: its marked action places and its commanded actions.
  virtual void set_robot(const std::string& robot, const std::vector<std::string>& active_places,
                         const std::vector<std::string>& commanded) = 0;
  // Zero-time consequences (world immediates); the names of what happened.
  virtual std::vector<std::string> settle() = 0;
  // The time of the world's next own event from `now`, or none.
  virtual std::optional<double> next_time(double now) = 0;
  // Moves to `time`; `own` says the time is the world's own next event (then it happens).
  virtual std::vector<std::string> advance(double time, bool own) = 0;
  virtual std::vector<std::pair<std::string, bool>> predicates() const = 0;
  // The net marking the scenario's measures and end condition are evaluated on.
  virtual const analysis::Marking& marking() const = 0;
  // Whether a long stretch without change ends an episode (the ODE field never dead-locks).
  virtual bool stalls() const = 0;
  virtual nlohmann::json statistics() const = 0;
};

class GspnWorldModel final : public WorldModel {
 public:
  GspnWorldModel(const analysis::Scenario& scenario, const analysis::ExpandedNet& expanded,
                 std::uint64_t seed)
      : world_(scenario, expanded, seed) {}
  void reset() override {
    world_.reset();
    pending_.reset();
  }
  void set_robot(const std::string& robot, const std::vector<std::string>& active,
                 const std::vector<std::string>&) override {
    world_.set_active(robot, active);
  }
  std::vector<std::string> settle() override { return names(world_.settle()); }
  std::optional<double> next_time(double) override {
    pending_ = world_.draw_next();
    if (!pending_) return std::nullopt;
    return pending_->time;
  }
  std::vector<std::string> advance(double time, bool own) override {
    if (own && pending_) {
      world_.advance(time, pending_->transition);
      return {world_.net().transition(pending_->transition).id};
    }
    world_.advance(time);
    return {};
  }
  std::vector<std::pair<std::string, bool>> predicates() const override {
    return world_.predicates();
  }
  const analysis::Marking& marking() const override { return world_.marking(); }
  bool stalls() const override { return false; }
  nlohmann::json statistics() const override {
    nlohmann::json rates = nlohmann::json::object();
    for (analysis::TransitionIndex t = 0; t < world_.net().transition_count(); ++t)
      if (world_.owns(t) && world_.exposure()[t] > 0)
        rates[world_.net().transition(t).id] = {{"firings", world_.firings()[t]},
                                                {"exposure", world_.exposure()[t]}};
    return {{"transitions", rates}};
  }

 private:
  std::vector<std::string> names(const std::vector<analysis::TransitionIndex>& ts) const {
    std::vector<std::string> out;
    for (auto t : ts) out.push_back(world_.net().transition(t).id);
    return out;
  }
  GspnWorld world_;
  std::optional<WorldEvent> pending_;
};

class OdeWorldModel final : public WorldModel {
 public:
  OdeWorldModel(const analysis::Scenario& scenario, const analysis::ExpandedNet& expanded,
                const FieldConfig& config, std::uint64_t seed, double period,
                std::vector<std::string>& warnings)
      : scenario_(scenario), net_(expanded.net), field_(config, seed), period_(period) {
    robots_ = scenario.robots.empty() ? std::vector<std::string>{"R1"} : scenario.robots;
    // One robot: the §6.1/§7.3 models name its predicates without a tag (HasBall, NearOwnGoal).
    single_ = robots_.size() == 1;
    // The world's predicates are the net's predicates that no robot owns.
    std::set<analysis::PlaceIndex> robot_owned;
    for (const std::string& r : robots_) {
      const analysis::PlanProgram p = analysis::PlanProgram::build(scenario, expanded, r);
      for (const auto& o : p.observation_predicates()) robot_owned.insert(o.positive);
      for (const auto& l : p.sends()) robot_owned.insert(l.predicate);
      for (const auto& l : p.receives()) robot_owned.insert(l.predicate);
      std::vector<analysis::PlaceIndex> places;
      for (const auto& a : p.actions()) places.push_back(a.place);
      action_places_.push_back(places);
    }
    field_.reset(setup());
    const auto computed = field_.predicates(single_);
    for (const auto& p : analysis::predicates_of(net_)) {
      if (robot_owned.count(p.positive)) continue;
      if (computed.count(p.name))
        predicates_.push_back(p);
      else
        missing_.push_back(p.name);
    }
    if (!missing_.empty()) {
      std::string list;
      for (const auto& m : missing_) list += " " + m;
      warnings.push_back("the ODE field computes no predicate named:" + list +
                         " (they keep their initial values)");
    }
    reset();
  }

  void reset() override {
    field_.reset(setup());
    goal_since_ = -1;
    marking_ = net_.initial_marking();
    refresh();
  }
  void set_robot(const std::string& robot, const std::vector<std::string>& active,
                 const std::vector<std::string>& commanded) override {
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      if (robots_[i] != robot) continue;
      for (analysis::PlaceIndex p : action_places_[i])
        marking_[p] =
            std::find(active.begin(), active.end(), net_.place(p).id) != active.end() ? 1 : 0;
    }
    field_.command(robot, commanded);
  }
  std::vector<std::string> settle() override { return {}; }
  std::optional<double> next_time(double now) override { return now + period_; }
  std::vector<std::string> advance(double time, bool) override {
    std::vector<std::string> events;
    field_.run_until(time);
    // A scored ball goes back to the centre a second later (the thesis's BallReset).
    if (goal_since_ >= 0 && time - goal_since_ >= 1.0) {
      field_.place_ball({0, 0});
      goal_since_ = -1;
      events.push_back("ball reset");
    }
    if (field_.goal() != 0 && goal_since_ < 0) {
      goal_since_ = time;
      events.push_back(field_.goal() > 0 ? "goal" : "own goal");
      ++goals_[field_.goal() > 0 ? 0 : 1];
    }
    refresh();
    return events;
  }
  std::vector<std::pair<std::string, bool>> predicates() const override {
    std::vector<std::pair<std::string, bool>> out;
    for (const auto& p : predicates_) out.emplace_back(p.name, marking_[p.positive] > 0);
    return out;
  }
  const analysis::Marking& marking() const override { return marking_; }
  bool stalls() const override { return true; }
  nlohmann::json statistics() const override {
    return {{"goals", goals_[0]}, {"own_goals", goals_[1]}, {"steps", field_.steps()}};
  }
  const Field& field() const { return field_; }

 private:
  FieldSetup setup() const {
    return setup_from_predicates(field_.config(), robots_, scenario_.request.true_predicates,
                                 single_);
  }
  void refresh() {
    const auto values = field_.predicates(single_);
    for (const auto& p : predicates_) {
      const bool v = values.at(p.name);
      marking_[p.positive] = v ? 1 : 0;
      if (p.negative) marking_[*p.negative] = v ? 0 : 1;
    }
  }

  const analysis::Scenario& scenario_;
  const analysis::Net& net_;
  Field field_;
  double period_;
  std::vector<std::string> robots_;
  bool single_ = false;
  std::vector<std::vector<analysis::PlaceIndex>> action_places_;
  std::vector<analysis::PredicatePlaces> predicates_;
  std::vector<std::string> missing_;
  analysis::Marking marking_;
  double goal_since_ = -1;
  std::uint64_t goals_[2] = {0, 0};
};

}  // namespace tasknet::sim_ode
