#pragma once
// The GSPN world (docs/world.md): world predicates evolve by firing the environment and action
// models of the scenario's expanded net — exponential clocks in simulated time, action
// transitions enabled while a robot runs that action — as a seeded discrete-event simulation.
// Robots' plans, perception filters and the network are not the world's; the world only sees
// which action places each robot has marked. No I/O: the world process drives it.

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "tasknet/framework/plan.hpp"
#include "tasknet/framework/scenario.hpp"

namespace tasknet::sim_ode {

using analysis::Marking;
using analysis::PlaceIndex;
using analysis::TransitionIndex;

struct WorldEvent {
  double time = 0;
  TransitionIndex transition = 0;
};

class GspnWorld {
 public:
  GspnWorld(const analysis::Scenario& scenario, const analysis::ExpandedNet& expanded,
            std::uint64_t seed);

  const std::vector<std::string>& robots() const { return robots_; }
  // Back to the initial marking at time 0 (a new episode); counters are kept.
  void reset();
  // Marks exactly the listed action places (place ids) of `robot`; throws InputError on an id
  // that is not one of its action places.
  void set_active(const std::string& robot, const std::vector<std::string>& places);
  // Fires enabled world immediates (highest priority first, weighted) until none is; returns them.
  std::vector<TransitionIndex> settle();
  // Draws the next exponential world event from now (memoryless: redrawn at every decision).
  std::optional<WorldEvent> draw_next();
  // Moves time to `time` (exposure accounting) and fires `t` if given.
  void advance(double time, std::optional<TransitionIndex> t = std::nullopt);

  std::vector<std::pair<std::string, bool>> predicates() const;
  const Marking& marking() const { return marking_; }
  // Sets a place directly (harnesses that also play the robots).
  void set_tokens(PlaceIndex p, analysis::Tokens tokens) { marking_[p] = tokens; }
  double time() const { return time_; }
  const analysis::Net& net() const { return *net_; }
  bool owns(TransitionIndex t) const { return owned_[t]; }
  // Per transition: firings and simulated time enabled, over all episodes (rate estimates).
  const std::vector<std::uint64_t>& firings() const { return firings_; }
  const std::vector<double>& exposure() const { return exposure_; }

 private:
  const analysis::Net* net_;
  std::vector<std::string> robots_;
  std::vector<bool> owned_;
  std::vector<TransitionIndex> immediates_;    // owned, highest priority first
  std::vector<TransitionIndex> exponentials_;  // owned
  std::vector<analysis::PredicatePlaces> predicates_;
  std::vector<std::vector<PlaceIndex>> action_places_;  // per robot
  Marking marking_;
  double time_ = 0;
  std::mt19937_64 rng_;
  std::vector<std::uint64_t> firings_;
  std::vector<double> exposure_;
};

}  // namespace tasknet::sim_ode
