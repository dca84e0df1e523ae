// The statistical engine's speed: paths and firings per second on Kanban-PT-00005 (the property
// PRISM's simulator is compared on, bench/simulate_vs_prism.sh) and on the five-robot coordinated
// soccer (case B, the steady state by batch means), each on one thread and on two.
//
//   build/bench/bench_simulate [KANBAN_PATHS] [SOCCER_BATCH_TIME]
#include "tasknet/statistical/simulate.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

#include "tasknet/analysis/net_io.hpp"
#include "tasknet/framework/scenario.hpp"

using namespace tasknet::analysis;

namespace {

struct Run {
  double seconds;
  std::uint64_t paths, events;
  double value;
};

Run timed(const Net& net, const SimulationRequest& request, SimulationOptions options) {
  const auto start = std::chrono::steady_clock::now();
  const SimulationResult r = simulate(net, request, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!r.error.empty()) {
    std::fprintf(stderr, "bench_simulate: %s\n", r.error.c_str());
    std::exit(1);
  }
  const double value =
      !r.queries.empty() ? r.queries[0].estimate.value : r.measures.back().steady[0].value;
  return {seconds, r.paths, r.events, value};
}

void report(const char* what, const Run& one, const Run& two) {
  for (const auto& [run, label] : {std::pair{&one, "1 thread: "}, std::pair{&two, "2 threads:"}}) {
    std::printf("%s, %s %.3f s, ", what, label, run->seconds);
    if (run->paths > 0) std::printf("%.0f paths/s, ", run->paths / run->seconds);
    std::printf("%.2f M firings/s (value %.6f)\n", run->events / run->seconds / 1e6, run->value);
  }
  std::printf("%s, 2 threads over 1: %.2fx\n", what, one.seconds / two.seconds);
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t paths = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 400000;
  const double batch_time = argc > 2 ? std::strtod(argv[2], nullptr) : 20000;
  const std::string source = TASKNET_SOURCE_DIR;

  // Kanban: P=? [F<=10 #P1 = 0], every rate 1, a fixed number of paths.
  const Net kanban = read_net_file(source + "/tests/data/mcc/Kanban-PT-00005/model.pnml");
  SimulationRequest reach;
  reach.steady = false;
  reach.queries.push_back(parse_query("P=? [F<=10 #P1 = 0]", kanban));
  SimulationOptions o;
  o.paths = paths;
  o.threads = 1;
  const Run k1 = timed(kanban, reach, o);
  o.threads = 2;
  const Run k2 = timed(kanban, reach, o);
  std::printf("Kanban-PT-00005, P=? [F<=10 #P1 = 0], %llu paths, %.1f firings per path\n",
              static_cast<unsigned long long>(paths), static_cast<double>(k1.events) / k1.paths);
  report("kanban", k1, k2);

  // The five-robot soccer, case B: its measures in the long run, 32 batches of fixed length.
  const Scenario scenario =
      load_scenario(source + "/configs/thesis/coordinated_soccer.yaml", {"case=B", "robots=5"});
  const ScenarioNet soccer = build_scenario(scenario);
  SimulationRequest steady;
  steady.measures = soccer.measures;
  SimulationOptions s;
  s.batch_time = batch_time;
  s.threads = 1;
  const Run s1 = timed(soccer.expanded.net, steady, s);
  s.threads = 2;
  const Run s2 = timed(soccer.expanded.net, steady, s);
  std::printf("soccer, 5 robots, case B (%zu places, %zu transitions), 32 batches of %.0f\n",
              soccer.expanded.net.place_count(), soccer.expanded.net.transition_count(),
              batch_time);
  report("soccer", s1, s2);
  return 0;
}
