// Conformance of execution and analysis: robots' executors, the GSPN world and the network run
// together in one process, on the thesis scenarios of §6.1 and §6.2, in long seeded runs; every
// settled team marking (world predicates, every robot's plan state, perception and messages in
// flight) must be a reachable marking of the analysed net.
#include <gtest/gtest.h>

#include <memory>
#include <random>
#include <unordered_set>

#include "tasknet/analysis/firing.hpp"
#include "tasknet/analysis/state_space.hpp"
#include "tasknet/executor/executor.hpp"
#include "tasknet/framework/plan.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/sim_ode/gspn_world.hpp"

namespace tasknet::runtime {
namespace {

using analysis::Role;

struct Team {
  analysis::Scenario scenario;
  analysis::ScenarioNet net;
  std::vector<PlanProgram> programs;
};

struct Run {
  std::size_t checked = 0;
  std::size_t intermediate = 0;
  std::size_t steps = 0;
  std::size_t fired = 0;
  std::size_t episodes = 0;
  std::vector<std::string> unreachable;
};

// Checks a robot's state in the middle of its settle. Robots settle one after another while the
// analysed net interleaves all plans by their global priorities, so a team marking with one robot
// half-way is not a marking of the net; what must hold is that this robot's plan state, its
// communication predicates and the world's predicates it sees are together the projection of a
// reachable marking.
class IntermediateCheck : public ExecutorObserver {
 public:
  IntermediateCheck(const analysis::StateSpace& graph, const Executor& ex, Run& run)
      : ex_(ex), run_(run) {
    const PlanProgram& p = ex.program();
    places_ = p.robot_places();
    auto add = [&](const PredicatePlaces& q) {
      places_.push_back(q.positive);
      if (q.negative) places_.push_back(*q.negative);
    };
    for (const auto& q : p.world_predicates()) add(q);
    for (const auto& q : p.observation_predicates()) add(q);
    for (const auto* links : {&p.sends(), &p.receives()})
      for (const Link& l : *links) {
        places_.push_back(l.predicate);
        if (l.negated) places_.push_back(*l.negated);
      }
    Marking m(p.net().place_count());
    for (analysis::StateIndex s = 0; s < graph.size(); ++s) {
      graph.marking(s, m.data());
      reachable_.insert(project(m));
    }
  }
  void on_fired(double, TransitionIndex t) override {
    ++run_.intermediate;
    if (!reachable_.count(project(ex_.marking())) && run_.unreachable.size() < 5)
      run_.unreachable.push_back("after " + ex_.program().net().transition(t).id + " of " +
                                 ex_.program().robot());
  }

 private:
  std::string project(const Marking& m) const {
    std::string key;
    key.reserve(places_.size());
    for (PlaceIndex q : places_) key.push_back(static_cast<char>(m[q]));
    return key;
  }
  const Executor& ex_;
  Run& run_;
  std::vector<PlaceIndex> places_;
  std::unordered_set<std::string> reachable_;
};

// One team marking: the world's marking with the robots' parts copied in.
class Harness {
 public:
  Harness(const Team& team, std::uint64_t seed)
      : team_(team),
        net_(team.net.expanded.net),
        world_(team.scenario, team.net.expanded, seed),
        rng_(seed + 1) {
    for (std::size_t i = 0; i < team.programs.size(); ++i)
      executors_.emplace_back(team.programs[i], seed + 10 + i);
    for (TransitionIndex t = 0; t < net_.transition_count(); ++t)
      if (team.net.expanded.transition_origin[t].role == Role::kCommNetwork) network_.push_back(t);
  }

  void watch(const analysis::StateSpace& graph, Run& run) {
    for (auto& ex : executors_)
      checks_.push_back(std::make_unique<IntermediateCheck>(graph, ex, run));
    for (std::size_t i = 0; i < executors_.size(); ++i)
      executors_[i].add_observer(checks_[i].get());
  }

  void reset() {
    world_.reset();
    for (auto& e : executors_) e.reset(0);
    settle(0);
  }

  // Brings every part to rest: world immediates, then each robot on the world's predicates.
  void settle(double t) {
    for (int round = 0; round < 100; ++round) {
      bool changed = !world_.settle().empty();
      changed = fire_network_immediates() || changed;
      for (std::size_t i = 0; i < executors_.size(); ++i) {
        Executor& ex = executors_[i];
        const PlanProgram& p = ex.program();
        std::vector<std::pair<std::string, bool>> values;
        for (const auto& w : p.world_predicates())
          values.emplace_back(w.name, world_.marking()[w.positive] > 0);
        ex.set_world(t, values);
        for (const Link& r : p.receives())
          if (world_.marking()[r.predicate] > 0 && ex.marking()[r.predicate] == 0) ex.deliver(t, r);
        const Effects e = ex.settle(t);
        fired_ += e.fired.size();
        for (const Link* s : e.sends) world_.set_tokens(s->place, world_.marking()[s->place] + 1);
        changed = copy_robot(ex) || changed;
      }
      if (!changed) return;
    }
    FAIL() << "the team does not settle";
  }

  bool copy_robot(const Executor& ex) {
    const PlanProgram& p = ex.program();
    bool changed = false;
    auto copy = [&](PlaceIndex q) {
      if (world_.marking()[q] != ex.marking()[q]) {
        world_.set_tokens(q, ex.marking()[q]);
        changed = true;
      }
    };
    for (PlaceIndex q : p.robot_places()) copy(q);
    for (const auto& o : p.observation_predicates()) {
      copy(o.positive);
      if (o.negative) copy(*o.negative);
    }
    for (const Link& l : p.sends()) {
      copy(l.predicate);
      if (l.negated) copy(*l.negated);
    }
    for (const Link& l : p.receives()) {
      copy(l.predicate);
      if (l.negated) copy(*l.negated);
    }
    return changed;
  }

  bool fire_network_immediates() {
    bool any = false;
    for (TransitionIndex t : network_)
      while (net_.transition(t).immediate() && net_.locally_enabled(t, world_.marking())) {
        fire_in_world(t);
        any = true;
      }
    return any;
  }

  void fire_in_world(TransitionIndex t) {
    const Marking next = net_.fire(t, world_.marking());
    for (PlaceIndex q = 0; q < next.size(); ++q) world_.set_tokens(q, next[q]);
  }

  // One event of the race between the world, the network and the robots' perception filters.
  // Returns false when nothing can happen any more.
  bool step() {
    const double now = world_.time();
    std::optional<sim_ode::WorldEvent> world_next = world_.draw_next();
    std::vector<TransitionIndex> timed;
    for (TransitionIndex t : network_)
      if (!net_.transition(t).immediate()) timed.push_back(t);
    const std::optional<analysis::RaceOutcome> network_next =
        analysis::race(net_, timed, world_.marking(), rng_);
    std::optional<double> network_time;
    if (network_next) network_time = now + network_next->delay;
    std::optional<std::pair<double, std::size_t>> perception;
    for (std::size_t i = 0; i < executors_.size(); ++i)
      if (auto t = executors_[i].next_perception_event();
          t && (!perception || *t < perception->first))
        perception = std::make_pair(*t, i);
    double best = std::numeric_limits<double>::infinity();
    int which = -1;
    if (world_next && world_next->time < best) best = world_next->time, which = 0;
    if (network_time && *network_time < best) best = *network_time, which = 1;
    if (perception && perception->first < best) best = perception->first, which = 2;
    if (which < 0) return false;
    if (which == 0) {
      world_.advance(best, world_next->transition);
    } else if (which == 1) {
      world_.advance(best);
      const TransitionIndex chosen = network_next->transition;
      fire_in_world(chosen);
    } else {
      world_.advance(best);
      Executor& ex = executors_[perception->second];
      ex.advance_perception(best);
      copy_robot(ex);
    }
    settle(best);
    return true;
  }

  const Marking& marking() const { return world_.marking(); }
  std::size_t fired() const { return fired_; }

 private:
  const Team& team_;
  const analysis::Net& net_;
  sim_ode::GspnWorld world_;
  std::vector<Executor> executors_;
  std::vector<TransitionIndex> network_;
  std::mt19937_64 rng_;
  std::size_t fired_ = 0;
  std::vector<std::unique_ptr<IntermediateCheck>> checks_;
};

Team load_team(const std::string& file, const std::vector<std::string>& sets) {
  Team team;
  team.scenario =
      analysis::load_scenario(std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/" + file, sets);
  team.net = analysis::build_scenario(team.scenario);
  const std::vector<std::string> robots =
      team.scenario.robots.empty() ? std::vector<std::string>{"R1"} : team.scenario.robots;
  team.programs.reserve(robots.size());
  for (const std::string& r : robots)
    team.programs.push_back(PlanProgram::build(team.scenario, team.net.expanded, r));
  return team;
}

Run conformance_run(const std::string& file, const std::vector<std::string>& sets, int episodes,
                    int steps_per_episode, std::uint64_t seed) {
  const Team team = load_team(file, sets);
  const analysis::ExplorationResult explored = analysis::explore(team.net.expanded.net);
  EXPECT_EQ(explored.status, analysis::ExplorationStatus::kComplete);
  Run run;
  Harness harness(team, seed);
  harness.watch(explored.graph, run);
  auto check = [&] {
    ++run.checked;
    if (!explored.graph.find(harness.marking()) && run.unreachable.size() < 5) {
      std::string marked;
      for (PlaceIndex p = 0; p < harness.marking().size(); ++p)
        if (harness.marking()[p]) marked += " " + team.net.expanded.net.place(p).id;
      run.unreachable.push_back(marked);
    }
  };
  for (int e = 0; e < episodes; ++e) {
    harness.reset();
    ++run.episodes;
    check();
    for (int s = 0; s < steps_per_episode && harness.step(); ++s) {
      ++run.steps;
      check();
    }
  }
  run.fired = harness.fired();
  return run;
}

void expect_conformance(const std::string& file, const std::vector<std::string>& sets, int episodes,
                        int steps) {
  const Run run = conformance_run(file, sets, episodes, steps, 2026);
  EXPECT_TRUE(run.unreachable.empty())
      << file << ": unreachable team marking:" << run.unreachable.front();
  // The run must have done something worth checking.
  EXPECT_GT(run.steps, static_cast<std::size_t>(episodes));
  EXPECT_GT(run.fired, static_cast<std::size_t>(episodes));
  std::printf(
      "%s: %zu episodes, %zu events, %zu plan firings; %zu settled and %zu intermediate markings "
      "checked\n",
      file.c_str(), run.episodes, run.steps, run.fired, run.checked, run.intermediate);
}

TEST(Conformance, ScoreGoalShootFirst) {
  expect_conformance("score_goal.yaml", {}, 200, 300);
}
TEST(Conformance, ScoreGoalUncontrolledBall) {
  expect_conformance("score_goal_uncontrolled_ball.yaml", {}, 200, 300);
}
TEST(Conformance, ScoreGoalObservedWithErrors) {
  expect_conformance("score_goal_observation.yaml", {"observation=errors"}, 200, 300);
}
TEST(Conformance, PassDeterministicEnvironment) {
  expect_conformance("pass.yaml", {}, 500, 100);
}
TEST(Conformance, PassProbabilisticEnvironment) {
  expect_conformance("pass_probabilistic.yaml", {}, 500, 100);
}
TEST(Conformance, CoordinatedSoccerCaseA) {
  expect_conformance("coordinated_soccer.yaml", {"case=A"}, 20, 2000);
}
TEST(Conformance, CoordinatedSoccerCaseC) {
  expect_conformance("coordinated_soccer.yaml", {"case=C"}, 20, 2000);
}

}  // namespace
}  // namespace tasknet::runtime
