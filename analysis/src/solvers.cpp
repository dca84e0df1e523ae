#include "tasknet/analysis/solvers.hpp"

#include <umfpack.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <numeric>

namespace tasknet::analysis {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

bool cancelled(const std::atomic<bool>* flag) { return flag && flag->load(std::memory_order_relaxed); }

// The system x·(D − R) = b over rows of R^T (row j: entries (i, r_ij)), D = diag(d).
struct System {
  const SparseRows& rows;
  const double* diagonal;  // indexed by local row
};

// 1-norm of x·(D − R) − b.
double residual(const System& s, const std::vector<double>& x, const std::vector<double>* b) {
  return s.rows.with_values([&](auto values) {
    double r = 0;
    const std::size_t n = s.rows.rows();
    for (std::size_t j = 0; j < n; ++j) {
      double acc = x[j] * s.diagonal[j];
      for (std::uint64_t e = s.rows.row_begin(j); e < s.rows.row_end(j); ++e) acc -= x[s.rows.col(e)] * values(e);
      if (b) acc -= (*b)[j];
      r += std::fabs(acc);
    }
    return r;
  });
}

void normalise(std::vector<double>& x) {
  const double sum = std::accumulate(x.begin(), x.end(), 0.0);
  if (sum > 0)
    for (double& v : x) v /= sum;
}

// Gauss–Seidel / SOR (or Jacobi) on x·(D − R) = b; with b == nullptr the homogeneous steady-state
// system, normalised to sum 1 after every sweep.
SolveReport iterate(const System& s, const std::vector<double>* b, std::vector<double>& x,
                    const SolverOptions& options, bool jacobi, const std::string& system) {
  const auto started = Clock::now();
  SolveReport report;
  report.system = system;
  report.method = jacobi ? "Jacobi" : (options.relaxation == 1.0 ? "Gauss-Seidel" : "SOR");
  const std::size_t n = s.rows.rows();
  const double omega = options.relaxation;
  double b_norm = 1.0;
  if (b) {
    b_norm = 0;
    for (double v : *b) b_norm += std::fabs(v);
    if (b_norm == 0) b_norm = 1;
  }
  std::vector<double> previous;
  if (jacobi) previous.resize(n);
  std::size_t check_every = 1;
  auto last_progress = Clock::now();
  s.rows.with_values([&](auto values) {
    for (std::size_t it = 1; it <= options.max_iterations; ++it) {
      if (jacobi) previous = x;
      const std::vector<double>& source = jacobi ? previous : x;
      double change = 0;
      for (std::size_t j = 0; j < n; ++j) {
        double acc = b ? (*b)[j] : 0.0;
        for (std::uint64_t e = s.rows.row_begin(j); e < s.rows.row_end(j); ++e)
          acc += source[s.rows.col(e)] * values(e);
        const double d = s.diagonal[j];
        if (d == 0) continue;  // an absorbing state on its own: fixed by normalisation
        const double updated = (1 - omega) * x[j] + omega * acc / d;
        change = std::max(change, std::fabs(updated - x[j]));
        x[j] = updated;
      }
      if (!b) normalise(x);
      report.iterations = it;
      if (it % check_every == 0 || change == 0) {
        report.residual = residual(s, x, b) / b_norm;
        if (report.residual <= options.tolerance) return;
        // The residual costs a sweep; check less often while far from the target.
        check_every = report.residual > 1e3 * options.tolerance ? std::min<std::size_t>(check_every * 2, 16) : 1;
      }
      if (options.progress && Clock::now() - last_progress > std::chrono::milliseconds(500)) {
        last_progress = Clock::now();
        options.progress({system, it, report.residual, since(started)});
      }
      if (cancelled(options.cancel)) {
        report.converged = false;
        report.message = "cancelled";
        return;
      }
    }
    report.residual = residual(s, x, b) / b_norm;
    if (report.residual > options.tolerance) {
      report.converged = false;
      report.message = "no convergence after " + std::to_string(options.max_iterations) +
                       " iterations (residual " + std::to_string(report.residual) + ")";
    }
  });
  report.seconds = since(started);
  return report;
}

// Solves M^T x = rhs with UMFPACK, where column j of M holds the entries of row j of `s.rows`
// (i, r_ij) negated, plus d_j on the diagonal — i.e. M^T = D − R^T as used by x·(D − R) = b.
// When `normalisation_column` is set, that column of M is replaced by ones (Σx = rhs[col]).
SolveReport direct(const System& s, const std::vector<double>& rhs, std::vector<double>& x,
                   std::optional<std::size_t> normalisation_column, const std::string& system) {
  const auto started = Clock::now();
  SolveReport report;
  report.system = system;
  report.method = "UMFPACK LU";
  const std::size_t n = s.rows.rows();
  std::vector<int> ap(n + 1, 0), ai;
  std::vector<double> ax;
  std::vector<std::pair<int, double>> column;
  s.rows.with_values([&](auto values) {
    for (std::size_t j = 0; j < n; ++j) {
      column.clear();
      if (normalisation_column && *normalisation_column == j) {
        for (std::size_t i = 0; i < n; ++i) column.emplace_back(static_cast<int>(i), 1.0);
      } else {
        column.emplace_back(static_cast<int>(j), s.diagonal[j]);
        for (std::uint64_t e = s.rows.row_begin(j); e < s.rows.row_end(j); ++e)
          column.emplace_back(static_cast<int>(s.rows.col(e)), -values(e));
        std::sort(column.begin(), column.end());
        // Merge duplicate entries (two transitions between the same pair of states).
        std::size_t w = 0;
        for (std::size_t r = 0; r < column.size(); ++r) {
          if (w > 0 && column[w - 1].first == column[r].first) column[w - 1].second += column[r].second;
          else column[w++] = column[r];
        }
        column.resize(w);
      }
      for (const auto& [i, v] : column) {
        ai.push_back(i);
        ax.push_back(v);
      }
      ap[j + 1] = static_cast<int>(ai.size());
    }
  });
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  umfpack_di_defaults(control);
  void* symbolic = nullptr;
  void* numeric = nullptr;
  const int ni = static_cast<int>(n);
  int status = umfpack_di_symbolic(ni, ni, ap.data(), ai.data(), ax.data(), &symbolic, control, info);
  if (status == UMFPACK_OK)
    status = umfpack_di_numeric(ap.data(), ai.data(), ax.data(), symbolic, &numeric, control, info);
  if (symbolic) umfpack_di_free_symbolic(&symbolic);
  if (status == UMFPACK_OK) {
    x.assign(n, 0.0);
    status = umfpack_di_solve(UMFPACK_At, ap.data(), ai.data(), ax.data(), x.data(), rhs.data(),
                              numeric, control, info);
  }
  if (numeric) umfpack_di_free_numeric(&numeric);
  report.iterations = 1;
  if (status != UMFPACK_OK) {
    report.converged = false;
    report.message = status == UMFPACK_WARNING_singular_matrix
                         ? "the matrix is singular"
                         : "UMFPACK failed with status " + std::to_string(status);
  }
  report.seconds = since(started);
  return report;
}

bool use_direct(const SolverOptions& o, std::size_t n) {
  return o.method == LinearMethod::kDirect || (o.method == LinearMethod::kAuto && n <= o.direct_limit);
}

}  // namespace

bool SteadyState::converged() const {
  return std::all_of(solves.begin(), solves.end(), [](const SolveReport& r) { return r.converged; });
}

SteadyState steady_state(const Ctmc& chain, const ClassStructure& classes, const SolverOptions& options) {
  SteadyState out;
  const std::size_t n = chain.size();
  out.distribution.assign(n, 0.0);
  out.expected_time.assign(n, 0.0);
  out.class_probability.assign(classes.classes.size(), 0.0);

  // 1. How likely each closed class is to be reached (absorption probabilities).
  std::vector<std::uint32_t> transient;
  for (std::uint32_t i = 0; i < n; ++i)
    if (!classes.classes[classes.class_of[i]].closed) transient.push_back(i);
  double transient_mass = 0;
  for (std::uint32_t i : transient) transient_mass += chain.initial[i];
  if (!transient.empty() && transient_mass > 0) {
    // τ·(−Q_TT) = π0_T: expected time in each transient state.
    const bool whole = transient.size() == n;
    SparseRows restricted;
    if (!whole) restricted = chain.incoming.restricted(transient);
    const SparseRows& rows = whole ? chain.incoming : restricted;
    std::vector<double> diagonal(transient.size()), b(transient.size()), tau(transient.size(), 0.0);
    for (std::size_t k = 0; k < transient.size(); ++k) {
      diagonal[k] = chain.exit_rate[transient[k]];
      b[k] = chain.initial[transient[k]];
    }
    System s{rows, diagonal.data()};
    const std::string what = "expected time in " + std::to_string(transient.size()) + " transient states";
    SolveReport report;
    if (use_direct(options, transient.size())) {
      report = direct(s, b, tau, std::nullopt, what);
      if (report.converged) {
        report.residual = residual(s, tau, &b) / std::max(transient_mass, 1e-300);
      }
    } else {
      report = iterate(s, &b, tau, options, options.method == LinearMethod::kJacobi, what);
    }
    out.solves.push_back(report);
    double total_time = 0;
    for (std::size_t k = 0; k < transient.size(); ++k) {
      out.expected_time[transient[k]] = tau[k];
      total_time += tau[k];
    }
    out.mean_time_to_absorption = total_time;
    // Flow into each closed class: Σ_i τ_i q_ij over edges i (transient) → j (closed).
    std::vector<double> tau_full(n, 0.0);
    for (std::size_t k = 0; k < transient.size(); ++k) tau_full[transient[k]] = tau[k];
    chain.incoming.with_values([&](auto values) {
      for (std::uint32_t j = 0; j < n; ++j) {
        const std::uint32_t c = classes.class_of[j];
        if (!classes.classes[c].closed) continue;
        for (std::uint64_t e = chain.incoming.row_begin(j); e < chain.incoming.row_end(j); ++e)
          out.class_probability[c] += tau_full[chain.incoming.col(e)] * values(e);
      }
    });
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t c = classes.class_of[i];
    if (classes.classes[c].closed) out.class_probability[c] += chain.initial[i];
  }

  // 2. The steady state inside every closed class that can be reached.
  for (std::size_t c = 0; c < classes.classes.size(); ++c) {
    const ChainClass& k = classes.classes[c];
    if (!k.closed || out.class_probability[c] <= 0) continue;
    if (k.states.size() == 1) {
      out.distribution[k.states[0]] = out.class_probability[c];
      continue;
    }
    const bool whole = k.states.size() == n;
    SparseRows restricted;
    if (!whole) restricted = chain.incoming.restricted(k.states);
    const SparseRows& rows = whole ? chain.incoming : restricted;
    std::vector<double> diagonal(k.states.size());
    for (std::size_t i = 0; i < k.states.size(); ++i) diagonal[i] = chain.exit_rate[k.states[i]];
    System s{rows, diagonal.data()};
    const std::string what = "steady state of a closed class of " + std::to_string(k.states.size()) + " states";
    std::vector<double> x;
    SolveReport report;
    if (use_direct(options, k.states.size())) {
      std::vector<double> rhs(k.states.size(), 0.0);
      rhs.back() = 1.0;
      report = direct(s, rhs, x, k.states.size() - 1, what);
      if (report.converged) {
        normalise(x);
        report.residual = residual(s, x, nullptr);
      }
    } else {
      x.assign(k.states.size(), 1.0 / static_cast<double>(k.states.size()));
      report = iterate(s, nullptr, x, options, options.method == LinearMethod::kJacobi, what);
    }
    out.solves.push_back(report);
    for (std::size_t i = 0; i < k.states.size(); ++i)
      out.distribution[k.states[i]] = out.class_probability[c] * x[i];
  }
  return out;
}

PoissonWeights poisson_weights(double lambda, double epsilon) {
  PoissonWeights w;
  if (lambda <= 0) {
    w.weights = {1.0};
    return w;
  }
  const auto mode = static_cast<std::size_t>(std::floor(lambda));
  // Unnormalised weights relative to the mode; geometric bounds on both tails.
  std::vector<double> down{1.0}, up;
  double total = 1.0;
  std::size_t left = mode;
  for (double current = 1.0; left > 0;) {
    const double ratio = static_cast<double>(left) / lambda;  // w_{left-1} = w_left · left/λ
    const double tail = ratio < 1 ? current * ratio / (1 - ratio) : HUGE_VAL;
    if (tail <= epsilon / 4 * total) break;
    current *= ratio;
    --left;
    down.push_back(current);
    total += current;
  }
  std::size_t right = mode;
  for (double current = 1.0;;) {
    const double ratio = lambda / static_cast<double>(right + 1);
    const double tail = ratio < 1 ? current * ratio / (1 - ratio) : HUGE_VAL;
    if (tail <= epsilon / 4 * total) break;
    current *= ratio;
    ++right;
    up.push_back(current);
    total += current;
  }
  w.left = left;
  w.right = right;
  w.weights.reserve(right - left + 1);
  for (auto it = down.rbegin(); it != down.rend(); ++it) w.weights.push_back(*it / total);
  for (double v : up) w.weights.push_back(v / total);
  return w;
}

TransientCurves transient(const Ctmc& chain, const std::vector<std::vector<double>>& rewards,
                          const std::vector<double>& times, const TransientOptions& options) {
  const auto started = Clock::now();
  TransientCurves out;
  out.times = times;
  const std::size_t n = chain.size();
  double max_exit = 0;
  for (double q : chain.exit_rate) max_exit = std::max(max_exit, q);
  // With no transitions at all any positive rate gives P = I.
  const double lambda = max_exit > 0 ? max_exit * 1.02 : 1.0;
  out.uniformisation_rate = lambda;
  std::vector<PoissonWeights> weights;
  std::size_t steps = 0;
  for (double t : times) {
    weights.push_back(poisson_weights(lambda * t, options.epsilon));
    steps = std::max(steps, weights.back().right);
  }
  // dots[r][k] = E[reward r after k uniformised steps].
  std::vector<std::vector<double>> dots(rewards.size());
  std::vector<double> v = chain.initial, next(n);
  auto record = [&]() {
    for (std::size_t r = 0; r < rewards.size(); ++r) {
      double d = 0;
      for (std::size_t i = 0; i < n; ++i) d += v[i] * rewards[r][i];
      dots[r].push_back(d);
    }
  };
  record();
  auto last_progress = Clock::now();
  chain.incoming.with_values([&](auto values) {
    for (std::size_t k = 1; k <= steps; ++k) {
      double change = 0;
      for (std::size_t j = 0; j < n; ++j) {
        double acc = v[j] * (1.0 - chain.exit_rate[j] / lambda);
        double in = 0;
        for (std::uint64_t e = chain.incoming.row_begin(j); e < chain.incoming.row_end(j); ++e)
          in += v[chain.incoming.col(e)] * values(e);
        acc += in / lambda;
        next[j] = acc;
        change += std::fabs(acc - v[j]);
      }
      v.swap(next);
      record();
      out.steps = k;
      if (change < options.epsilon * 1e-3) {
        out.steady_after = k;
        break;
      }
      if (options.progress && Clock::now() - last_progress > std::chrono::milliseconds(500)) {
        last_progress = Clock::now();
        options.progress({"transient (uniformisation)", k, change, since(started)});
      }
      if (cancelled(options.cancel)) {
        out.cancelled = true;
        break;
      }
    }
  });
  out.values.assign(rewards.size(), std::vector<double>(times.size(), 0.0));
  for (std::size_t r = 0; r < rewards.size(); ++r) {
    for (std::size_t ti = 0; ti < times.size(); ++ti) {
      const PoissonWeights& w = weights[ti];
      double value = 0;
      for (std::size_t k = w.left; k <= w.right; ++k) {
        const std::size_t idx = std::min(k, dots[r].size() - 1);
        value += w.weights[k - w.left] * dots[r][idx];
      }
      out.values[r][ti] = value;
    }
  }
  out.error_bound = options.epsilon;
  out.seconds = since(started);
  return out;
}

std::vector<double> transient_distribution(const Ctmc& chain, double time, double epsilon) {
  const std::size_t n = chain.size();
  double max_exit = 0;
  for (double q : chain.exit_rate) max_exit = std::max(max_exit, q);
  const double lambda = max_exit > 0 ? max_exit * 1.02 : 1.0;
  const PoissonWeights w = poisson_weights(lambda * time, epsilon);
  std::vector<double> v = chain.initial, next(n), result(n, 0.0);
  auto accumulate = [&](std::size_t k) {
    if (k < w.left) return;
    const double weight = w.weights[k - w.left];
    for (std::size_t i = 0; i < n; ++i) result[i] += weight * v[i];
  };
  accumulate(0);
  chain.incoming.with_values([&](auto values) {
    for (std::size_t k = 1; k <= w.right; ++k) {
      for (std::size_t j = 0; j < n; ++j) {
        double in = 0;
        for (std::uint64_t e = chain.incoming.row_begin(j); e < chain.incoming.row_end(j); ++e)
          in += v[chain.incoming.col(e)] * values(e);
        next[j] = v[j] * (1.0 - chain.exit_rate[j] / lambda) + in / lambda;
      }
      v.swap(next);
      accumulate(k);
    }
  });
  return result;
}

}  // namespace tasknet::analysis
