// Decision latency of the plan executor: a world predicate update in → the commanded actions out
// (set_world + settle + commanded_actions), without DDS. The updates are the real ones of the
// §6.2.2 three-robot coordinated soccer: the GSPN world runs the scenario's environment and action
// models and every robot's executor answers each of its updates. Prints median and p99 per robot
// and overall; exits non-zero when the median misses the target (50 µs).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tasknet/executor/executor.hpp"
#include "tasknet/framework/plan.hpp"
#include "tasknet/framework/scenario.hpp"
#include "tasknet/sim_ode/gspn_world.hpp"

using namespace tasknet;
using Clock = std::chrono::steady_clock;

namespace {

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  const std::string variant = argc > 1 ? argv[1] : "case=C";
  const long events = argc > 2 ? std::atol(argv[2]) : 200000;
  const analysis::Scenario scenario = analysis::load_scenario(
      std::string(TASKNET_SOURCE_DIR) + "/configs/thesis/coordinated_soccer.yaml", {variant});
  const analysis::ScenarioNet net = analysis::build_scenario(scenario);
  std::vector<analysis::PlanProgram> programs;
  for (const std::string& r : scenario.robots)
    programs.push_back(analysis::PlanProgram::build(scenario, net.expanded, r));
  std::vector<runtime::Executor> executors;
  for (std::size_t i = 0; i < programs.size(); ++i) executors.emplace_back(programs[i], 100 + i);
  sim_ode::GspnWorld world(scenario, net.expanded, 7);
  std::vector<std::vector<double>> latency(programs.size());
  std::vector<double> firing_updates;  // the updates on which the plan fired something
  std::vector<std::pair<std::string, bool>> values;
  std::size_t fired = 0;
  double t = 0;
  for (long e = 0; e < events; ++e) {
    world.settle();
    for (std::size_t i = 0; i < executors.size(); ++i) {
      runtime::Executor& ex = executors[i];
      values.clear();
      for (const auto& p : programs[i].world_predicates())
        values.emplace_back(p.name, world.marking()[p.positive] > 0);
      const auto start = Clock::now();
      ex.advance_perception(t);
      ex.set_world(t, values);
      const runtime::Effects effects = ex.settle(t);
      const std::vector<std::string> commanded = ex.commanded_actions();
      const auto stop = Clock::now();
      latency[i].push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      fired += effects.fired.size();
      if (!effects.fired.empty()) firing_updates.push_back(latency[i].back());
      if (commanded.size() > programs[i].actions().size())
        std::abort();  // keeps the call observable
      world.set_active(scenario.robots[i], ex.active_action_places());
    }
    world.settle();
    // The next event: the world's, or the earliest perception event of a robot.
    const auto next = world.draw_next();
    double robot_next = -1;
    for (const auto& ex : executors)
      if (auto p = ex.next_perception_event(); p && (robot_next < 0 || *p < robot_next))
        robot_next = *p;
    if (!next && robot_next < 0) break;
    if (next && (robot_next < 0 || next->time <= robot_next)) {
      t = next->time;
      world.advance(t, next->transition);
    } else {
      t = robot_next;
      world.advance(t);
    }
  }
  std::vector<double> all;
  std::printf(
      "executor decision latency, coordinated_soccer %s, %ld world events, %zu plan firings\n",
      variant.c_str(), events, fired);
  for (std::size_t i = 0; i < latency.size(); ++i) {
    std::printf("  %s: %zu updates, %zu own transitions: median %.2f us, p99 %.2f us\n",
                scenario.robots[i].c_str(), latency[i].size(), programs[i].transitions().size(),
                percentile(latency[i], 0.5), percentile(latency[i], 0.99));
    all.insert(all.end(), latency[i].begin(), latency[i].end());
  }
  const double median = percentile(all, 0.5), p99 = percentile(all, 0.99);
  std::printf("  updates that fired transitions (%zu): median %.2f us, p99 %.2f us\n",
              firing_updates.size(), percentile(firing_updates, 0.5),
              percentile(firing_updates, 0.99));
  std::printf("  all: median %.2f us, p99 %.2f us (target: median <= 50 us)\n", median, p99);
  return median <= 50 ? 0 : 1;
}
