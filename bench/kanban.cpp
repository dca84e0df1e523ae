// The foundation benchmark: Kanban-PT-00005 (2,546,432 markings, 24,460,016 edges) with every
// rate 1 — state space, CTMC, steady-state P(#P1 > 0) to a 1-norm residual ≤ 1e-10, and the
// transient P(#P1 = 0) at t = 10. Prints its figures and the ratio to the baseline of the issue
// (PRISM 4.x: 26 s wall and 265 MB on this machine class for the steady-state number).
//
// Usage: bench_kanban [model.pnml] [relaxation | auto] [exploration threads, 0: one per core]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "tasknet/analysis/analyse.hpp"
#include "tasknet/analysis/net_io.hpp"

using namespace tasknet::analysis;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
static double peak_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

int main(int argc, char** argv) {
  const std::string model =
      argc > 1 ? argv[1]
               : std::string(TASKNET_SOURCE_DIR) + "/tests/data/mcc/Kanban-PT-00005/model.pnml";
  const std::string factor = argc > 2 ? argv[2] : "1.35";  // or "auto": the solver searches ω
  const unsigned threads = argc > 3 ? static_cast<unsigned>(std::stoul(argv[3])) : 0;  // 0: all
  const bool adaptive = factor == "auto";
  const double relaxation = adaptive ? 1.0 : std::stod(factor);
  const auto total = Clock::now();
  const Net net = read_net_file(model);

  AnalysisRequest request;
  request.measures.push_back(parse_measure_assignment("p1=#P1 > 0", net));
  request.semiflows = false;
  request.keep_graph = false;
  request.solver.method = LinearMethod::kGaussSeidel;
  request.solver.relaxation = relaxation;
  request.solver.adaptive_relaxation = adaptive;
  request.solver.tolerance = 1e-10;
  request.exploration.threads = threads;
  const AnalysisResult r = analyse(net, request);
  const double steady_wall = since(total);
  const double steady_peak = peak_mib();
  if (!r.steady || !r.steady->converged()) {
    std::fprintf(stderr, "bench_kanban: the steady-state solve did not converge\n");
    return 1;
  }
  const SolveReport& solve = r.steady->solves.back();
  const double states = static_cast<double>(r.graph.size());
  std::printf("model                 %s\n", net.name().c_str());
  std::printf("markings              %zu (edges %llu)\n", r.graph.size(),
              static_cast<unsigned long long>(r.graph.edge_count()));
  std::printf(
      "exploration           %.2f s on %u thread%s, %.2f M markings/s, %.1f bytes/marking (graph "
      "incl. edges)\n",
      r.exploration_seconds, threads ? threads : std::thread::hardware_concurrency(),
      (threads ? threads : std::thread::hardware_concurrency()) == 1 ? "" : "s",
      states / r.exploration_seconds / 1e6, static_cast<double>(r.graph_bytes) / states);
  std::printf("logic + classes       %.2f s + %.2f s\n", r.qualitative_seconds, r.classes_seconds);
  std::printf("CTMC                  %.2f s, %zu extra bytes (rates share the graph's lists)\n",
              r.ctmc_seconds, r.chain->memory_bytes());
  std::printf(
      "solver                %s (ω = %.2f), %zu iterations, %.2f s, residual ‖πQ‖₁ = %.3g\n",
      solve.method.c_str(), solve.relaxation, solve.iterations, solve.seconds, solve.residual);
  std::printf("P(#P1 > 0)            %.12f\n", r.measures[0].steady[0]);
  const double steady_peak_mb =
      steady_peak * 1.048576;  // the figures are in MB (10^6 bytes)
  std::printf("steady state total    %.2f s wall, peak %.0f MiB = %.0f MB\n", steady_wall,
              steady_peak, steady_peak_mb);
  std::printf(
      "vs PRISM 4.x (26 s, 265 MB): %.2fx faster, %.2fx the memory (target: 5x, under 300 MB)\n",
      26.0 / steady_wall, steady_peak_mb / 265.0);

  const auto transient_started = Clock::now();
  AnalysisRequest t;
  t.measures.push_back(parse_measure_assignment("p1empty=#P1 == 0", net));
  t.semiflows = false;
  t.qualitative = false;
  t.steady = false;
  t.keep_graph = false;
  t.times = {10.0};
  t.transient.epsilon = 1e-10;
  const AnalysisResult tr = analyse(net, t);
  std::printf(
      "transient P(#P1 = 0) at t = 10: %.12f (%zu uniformisation steps in %.2f s, error ≤ %.0e), "
      "%.2f s wall "
      "incl. state space\n",
      tr.measures[0].transient[0][0], tr.curves->steps, tr.curves->seconds, tr.curves->error_bound,
      since(transient_started));
  return 0;
}
