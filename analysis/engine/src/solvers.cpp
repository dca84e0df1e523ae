#include "tasknet/analysis/solvers.hpp"

#include <umfpack.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <type_traits>

namespace tasknet::analysis {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Systems this large are swept as two blocks (two threads); smaller ones are plain Gauss–Seidel.
constexpr std::size_t kTwoBlockMinimum = std::size_t{1} << 16;

bool cancelled(const std::atomic<bool>* flag) {
  return flag && flag->load(std::memory_order_relaxed);
}

// The system x·(D − R) = b: R's rows are `rows` (entries (j, r_ij), self-loops ignored),
// D = diag(d). Steady states solve it with b = 0 and Σx = 1; expected times with b = π0.
struct System {
  const SparseRows& rows;
  const double* diagonal;  // indexed by local row
};

// y = x·R (the probability flow into every state).
void flow(const System& s, const std::vector<double>& x, std::vector<double>& y) {
  const std::size_t n = s.rows.rows();
  y.assign(n, 0.0);
  s.rows.with_values([&](auto values) {
    const std::uint32_t* cols = s.rows.cols();
    for (std::size_t i = 0; i < n; ++i) {
      const double xi = x[i];
      if (xi == 0.0) continue;
      const std::uint64_t end = s.rows.row_end(i);
      for (std::uint64_t e = s.rows.row_begin(i); e < end; ++e) {
        const std::uint32_t j = cols[e];
        if (j != i) y[j] += xi * values(e);
      }
    }
  });
}

// 1-norm of x·(D − R) − b given y = x·R.
double residual_from_flow(const System& s, const std::vector<double>& x,
                          const std::vector<double>& y, const std::vector<double>* b) {
  double r = 0;
  const std::size_t n = x.size();
  for (std::size_t j = 0; j < n; ++j)
    r += std::fabs(x[j] * s.diagonal[j] - y[j] - (b ? (*b)[j] : 0.0));
  return r;
}

double residual(const System& s, const std::vector<double>& x, const std::vector<double>* b) {
  std::vector<double> y;
  flow(s, x, y);
  return residual_from_flow(s, x, y, b);
}

double normalise(std::vector<double>& x) {
  const double sum = std::accumulate(x.begin(), x.end(), 0.0);
  if (sum > 0)
    for (double& v : x) v /= sum;
  return sum;
}

// The 1-norm of the right-hand side that residuals are relative to (1 for the homogeneous system).
double rhs_norm(const std::vector<double>* b) {
  if (!b) return 1.0;
  double norm = 0;
  for (double v : *b) norm += std::fabs(v);
  return norm == 0 ? 1.0 : norm;
}

// Between two sweeps of an iteration: a progress report about twice a second, and whether the
// caller asked to stop.
class SweepWatch {
 public:
  SweepWatch(const std::function<void(const SolverProgress&)>& progress,
             const std::atomic<bool>* cancel, std::string phase)
      : progress_(progress), cancel_(cancel), phase_(std::move(phase)) {}

  bool stop_after(std::size_t iteration, double residual) {
    if (progress_ && Clock::now() - last_report_ > std::chrono::milliseconds(500)) {
      last_report_ = Clock::now();
      progress_({phase_, iteration, residual, since(started_)});
    }
    return cancelled(cancel_);
  }

 private:
  const std::function<void(const SolverProgress&)>& progress_;
  const std::atomic<bool>* cancel_;
  std::string phase_;
  Clock::time_point started_ = Clock::now(), last_report_ = Clock::now();
};

void mark_cancelled(SolveReport& report) {
  report.converged = false;
  report.has_value = false;
  report.message = "cancelled";
}

// Gauss–Seidel / SOR in its scatter form over rows of R (or Jacobi). The flow y = x·R is kept
// up to date as components change, so one sweep reads every row once. With b == nullptr it is
// the homogeneous steady-state system, normalised to sum 1 after every sweep.
SolveReport iterate(const System& s, const std::vector<double>* b, std::vector<double>& x,
                    const SolverOptions& options, bool jacobi, const std::string& system) {
  const auto started = Clock::now();
  SolveReport report;
  report.system = system;
  // The search needs the column-wise sweep's estimate; the scatter sweep does plain Gauss–Seidel.
  const double omega = options.adaptive_relaxation && !jacobi ? 1.0 : options.relaxation;
  report.relaxation = omega;
  report.method = jacobi ? "Jacobi" : (omega == 1.0 ? "Gauss-Seidel" : "SOR");
  const std::size_t n = s.rows.rows();
  const double b_norm = rhs_norm(b);
  std::vector<double> y;
  flow(s, x, y);
  SweepWatch watch(options.progress, options.cancel, system);
  std::size_t since_refresh = 0;
  std::size_t check_every = 1, since_check = 0;
  // The homogeneous system is scale-free: x is normalised only when the residual is measured.
  auto measured_residual = [&]() {
    if (!b) {
      const double sum = normalise(x);
      if (sum > 0)
        for (double& v : y) v /= sum;
    }
    return residual_from_flow(s, x, y, b) / b_norm;
  };
  s.rows.with_values([&](auto values) {
    const std::uint32_t* cols = s.rows.cols();
    for (std::size_t it = 1; it <= options.max_iterations; ++it) {
      if (jacobi) {
        for (std::size_t j = 0; j < n; ++j)
          if (s.diagonal[j] != 0)
            x[j] = (1 - omega) * x[j] + omega * ((b ? (*b)[j] : 0.0) + y[j]) / s.diagonal[j];
        flow(s, x, y);
      } else {
        for (std::size_t j = 0; j < n; ++j) {
          const double d = s.diagonal[j];
          if (d == 0) continue;  // an absorbing state: fixed by the normalisation
          const double delta = omega * (((b ? (*b)[j] : 0.0) + y[j]) / d - x[j]);
          if (delta == 0.0) continue;
          x[j] += delta;
          const std::uint64_t end = s.rows.row_end(j);
          for (std::uint64_t e = s.rows.row_begin(j); e < end; ++e) {
            const std::uint32_t k = cols[e];
            if (k != j) y[k] += delta * values(e);
          }
        }
        // Rounding accumulates in the running flow; recompute it now and then.
        if (++since_refresh == 64) {
          since_refresh = 0;
          flow(s, x, y);
        }
      }
      report.iterations = it;
      if (++since_check < check_every) continue;
      since_check = 0;
      report.residual = measured_residual();
      if (report.residual <= options.tolerance) {
        flow(s, x, y);  // confirm against a freshly computed flow
        report.residual = measured_residual();
        if (report.residual <= options.tolerance) return;
      }
      // Measuring costs a pass over the vectors: far from the target, measure less often.
      check_every = report.residual > 1e4 * options.tolerance
                        ? 8
                        : (report.residual > 1e2 * options.tolerance ? 2 : 1);
      if (watch.stop_after(it, report.residual)) return mark_cancelled(report);
    }
    report.residual = measured_residual();
    report.converged = report.residual <= options.tolerance;
    if (!report.converged)
      report.message =
          "no convergence after " + std::to_string(options.max_iterations) + " iterations";
  });
  report.seconds = since(started);
  return report;
}

// Finds the SOR factor as the sweeps go. The residual estimate of each sweep gives the contraction
// per sweep over a window; ω rises by a step per window while that improves. A short window
// flatters an ω just past the optimum — the mode it destabilises grows slowly — so at the first
// window that is clearly worse (or does not contract) the search settles two steps below it; after
// that, a window over which the estimate grows takes ω down a step.
class RelaxationSearch {
 public:
  explicit RelaxationSearch(bool enabled, double fixed)
      : enabled_(enabled), omega_(enabled ? 1.0 : fixed) {}
  double omega() const { return omega_; }
  bool searching() const { return enabled_ && !settled_; }
  // An ω above 1 made the iteration blow up: plain Gauss–Seidel from here on.
  bool give_up() {
    if (!enabled_ || steps_ == 0) return false;
    set_steps(0);
    settled_ = true;
    return true;
  }

  void observe(double estimate) {
    if (!enabled_ || !(estimate > 0)) return;
    if (++sweeps_ <= kBurnIn) return;  // the fast modes die out first and flatter any ω
    if (window_sweeps_++ == 0) {
      window_start_ = estimate;
      return;
    }
    const int window = settled_ ? kWatchWindow : kClimbWindow;
    if (window_sweeps_ <= window) return;
    const double rate = std::pow(estimate / window_start_, 1.0 / window);
    window_sweeps_ = 0;
    if (settled_) {
      if (rate >= 1.0) set_steps(steps_ - 1);
      return;
    }
    if (rate >= 1.0 || (best_rate_ > 0 && rate > best_rate_ + kMargin) ||
        1.0 + (steps_ + 1) * kStep > kMaximum) {
      set_steps(steps_ - 2);
      settled_ = true;
      return;
    }
    best_rate_ = std::min(best_rate_ > 0 ? best_rate_ : rate, rate);
    set_steps(steps_ + 1);
  }

 private:
  // ω = 1 + steps · kStep, counted rather than summed so that it prints as it is meant.
  void set_steps(int steps) {
    steps_ = std::max(0, steps);
    omega_ = 1.0 + steps_ * kStep;
  }

  static constexpr int kBurnIn = 16, kClimbWindow = 8, kWatchWindow = 16;
  static constexpr double kStep = 0.05, kMargin = 0.02, kMaximum = 1.9;
  bool enabled_;
  double omega_;
  bool settled_ = false;
  int steps_ = 0, sweeps_ = 0, window_sweeps_ = 0;
  double window_start_ = 0, best_rate_ = 0;
};

std::string format_factor(double omega) {
  char text[16];
  std::snprintf(text, sizeof text, "%.2f", omega);
  return text;
}

// The rows of a column-wise sweep: large systems in two blocks holding half the entries each, run
// on two threads when the machine has two cores; smaller ones in one block.
struct RowBlocks {
  explicit RowBlocks(const SparseRows& by_target) {
    const std::size_t n = by_target.rows();
    two = n >= kTwoBlockMinimum;
    parallel = two && std::thread::hardware_concurrency() >= 2;
    const std::uint64_t* starts = by_target.row_starts();
    const std::size_t half =
        two ? static_cast<std::size_t>(
                  std::lower_bound(starts, starts + n, by_target.entries() / 2) - starts)
            : n;
    lo[0] = 0;
    hi[0] = lo[1] = half;
    hi[1] = n;
  }
  // work(k) for every block k.
  template <class Work>
  void run(Work&& work) const {
    if (!two) {
      work(0);
    } else if (!parallel) {
      work(0);
      work(1);
    } else {
      std::thread other([&] { work(0); });
      work(1);
      other.join();
    }
  }

  bool two = false, parallel = false;
  std::size_t lo[2] = {0, 0}, hi[2] = {0, 0};  // block 1 is empty with one block
};

// Σ_i x_i r_ij over row j of R stored by column, with four partial sums: one running sum would
// make every entry wait for the addition before it.
template <bool kSkipSelfLoops, class Values>
inline double inflow(const std::uint32_t* cols, Values values, std::uint64_t e, std::uint64_t end,
                     const double* x, std::size_t j) {
  double f0 = 0, f1 = 0, f2 = 0, f3 = 0;
  auto term = [&](std::uint64_t k) {
    const std::uint32_t i = cols[k];
    if constexpr (kSkipSelfLoops)
      return i == j ? 0.0 : x[i] * values(k);
    else
      return x[i] * values(k);
  };
  for (; e + 4 <= end; e += 4) {
    f0 += term(e);
    f1 += term(e + 1);
    f2 += term(e + 2);
    f3 += term(e + 3);
  }
  for (; e < end; ++e) f0 += term(e);
  return (f0 + f1) + (f2 + f3);
}

// Gauss–Seidel / SOR in its gather form over R stored by column (row j of `by_target` lists the
// entries (i, r_ij)): a sweep only reads other components, which the processor can overlap, where
// the scatter form must update a flow vector at scattered places. Large systems are cut into two
// blocks of rows swept at the same time, each on its own copy of x: a block sees its own new
// values and the other block's values of the previous sweep, and the copies exchange halves
// afterwards — Gauss–Seidel inside a block, Jacobi between the two, and the same numbers whether
// the blocks run in parallel or one after the other.
SolveReport iterate_by_target(const SparseRows& by_target, const double* diagonal,
                              const std::vector<double>* b, std::vector<double>& x,
                              const SolverOptions& options, const std::string& system) {
  const auto started = Clock::now();
  SolveReport report;
  report.system = system;
  const std::size_t n = by_target.rows();
  const RowBlocks blocks(by_target);
  const bool two_blocks = blocks.two;
  const auto& lo = blocks.lo;
  const auto& hi = blocks.hi;
  RelaxationSearch relaxation(options.adaptive_relaxation, options.relaxation);
  double omega = relaxation.omega();
  const double b_norm = rhs_norm(b);
  const std::uint64_t* starts = by_target.row_starts();
  std::vector<double> copy;
  if (two_blocks) copy = x;
  double* block_x[2] = {x.data(), two_blocks ? copy.data() : x.data()};
  const bool self_loops = by_target.has_self_loops();
  const double* rhs = b ? b->data() : nullptr;
  const std::uint32_t* cols = by_target.cols();

  auto run = [&](auto skip_self_loops, auto values) {
    constexpr bool kSkip = decltype(skip_self_loops)::value;
    // Σ|residual| of each row just before its update, and Σx after: a running estimate of the
    // residual that costs nothing extra; the true residual is measured when it says to.
    double estimate[2] = {0, 0}, mass[2] = {0, 0};
    auto sweep = [&](int k) {
      double* xs = block_x[k];
      double r = 0, m = 0;
      for (std::size_t j = lo[k]; j < hi[k]; ++j) {
        const double d = diagonal[j];
        if (d == 0) {  // an absorbing state: fixed by the normalisation
          m += xs[j];
          continue;
        }
        const double residual_j = xs[j] * d -
                                  inflow<kSkip>(cols, values, starts[j], starts[j + 1], xs, j) -
                                  (rhs ? rhs[j] : 0.0);
        r += std::fabs(residual_j);
        xs[j] -= omega * residual_j / d;
        m += xs[j];
      }
      estimate[k] = r;
      mass[k] = m;
    };
    auto exchange = [&](int k) {
      // Block k's new values go to the other block's copy.
      double* from = block_x[k];
      double* to = block_x[1 - k];
      std::copy(from + lo[k], from + hi[k], to + lo[k]);
    };
    auto true_residual = [&]() {
      double part[2] = {0, 0};
      auto measure = [&](int k) {
        double r = 0;
        for (std::size_t j = lo[k]; j < hi[k]; ++j)
          r += std::fabs(x[j] * diagonal[j] -
                         inflow<kSkip>(cols, values, starts[j], starts[j + 1], x.data(), j) -
                         (rhs ? rhs[j] : 0.0));
        part[k] = r;
      };
      blocks.run(measure);
      return (part[0] + part[1]) / b_norm;
    };
    auto scale = [&](double factor) {
      for (double* xs : block_x) {
        for (std::size_t j = 0; j < n; ++j) xs[j] *= factor;
        if (!two_blocks) break;
      }
    };
    SweepWatch watch(options.progress, options.cancel, system);
    // The estimate runs ahead of the true residual by a factor learnt at every measurement.
    double ratio = 1.0;
    for (std::size_t it = 1; it <= options.max_iterations; ++it) {
      blocks.run(sweep);
      if (two_blocks) blocks.run(exchange);
      report.iterations = it;
      const double total_mass = mass[0] + mass[1];
      double estimated = (estimate[0] + estimate[1]) / b_norm;
      relaxation.observe(estimated / (b ? 1.0 : total_mass));
      omega = relaxation.omega();
      if (!b) {
        // The homogeneous system is scale-free: keep the sum near 1, and compare scaled residuals.
        if (!(total_mass > 0)) {
          if (relaxation.give_up()) {  // start again, the search's ω being the cause
            for (double* xs : block_x) std::fill(xs, xs + n, 1.0 / static_cast<double>(n));
            omega = relaxation.omega();
            continue;
          }
          report.converged = false;
          report.has_value = false;
          report.message = "the iterate lost all its mass (try a smaller relaxation factor)";
          return;
        }
        estimated /= total_mass;
        if (total_mass < 0.5 || total_mass > 2) scale(1 / total_mass);
      }
      if (estimated * ratio <= options.tolerance || it % 64 == 0) {
        if (!b) scale(1 / std::accumulate(x.begin(), x.end(), 0.0));
        report.residual = true_residual();
        if (report.residual <= options.tolerance) return;
        if (estimated > 0) ratio = std::clamp(report.residual / estimated, 1e-3, 1e3);
      } else {
        report.residual = estimated * ratio;
      }
      if (watch.stop_after(it, report.residual)) return mark_cancelled(report);
    }
    if (!b) scale(1 / std::accumulate(x.begin(), x.end(), 0.0));
    report.residual = true_residual();
    report.converged = report.residual <= options.tolerance;
    if (!report.converged)
      report.message =
          "no convergence after " + std::to_string(options.max_iterations) + " iterations";
  };
  by_target.with_values([&](auto values) {
    if (self_loops)
      run(std::true_type{}, values);
    else
      run(std::false_type{}, values);
  });
  report.relaxation = omega;
  report.method =
      std::string(omega == 1.0 && !options.adaptive_relaxation ? "Gauss-Seidel" : "SOR") +
      " by column" + (two_blocks ? " in 2 blocks" : "") +
      (options.adaptive_relaxation ? ", ω found " + format_factor(omega) : "");
  report.seconds = since(started);
  return report;
}

// Solves x·(D − R) = rhs with UMFPACK: A = (D − R)^T in compressed columns is exactly R's rows
// (negated) plus the diagonal. For the homogeneous steady-state system (`pinned`), the last
// unknown is fixed to 1 and its equation dropped — a replaced row of ones would be dense and ruin
// the fill-reducing ordering — and the caller normalises.
SolveReport direct(const System& s, const std::vector<double>& rhs, std::vector<double>& x,
                   bool pinned, const std::string& system) {
  const auto started = Clock::now();
  SolveReport report;
  report.system = system;
  report.method = "UMFPACK LU";
  const std::size_t n = s.rows.rows();
  const std::size_t m = pinned ? n - 1 : n;  // unknowns solved for
  std::vector<int> ap(m + 1, 0), ai;
  std::vector<double> ax, b(rhs.begin(), rhs.begin() + static_cast<std::ptrdiff_t>(m));
  std::vector<std::pair<int, double>> column;
  s.rows.with_values([&](auto values) {
    for (std::size_t i = 0; i < n; ++i) {
      if (pinned && i == n - 1) {
        // x_{n-1} = 1 moves its column to the right-hand side: b_j = r_{n-1, j}.
        for (std::uint64_t e = s.rows.row_begin(i); e < s.rows.row_end(i); ++e)
          if (s.rows.col(e) < m) b[s.rows.col(e)] += values(e);
        continue;
      }
      column.clear();
      column.emplace_back(static_cast<int>(i), s.diagonal[i]);
      for (std::uint64_t e = s.rows.row_begin(i); e < s.rows.row_end(i); ++e)
        if (s.rows.col(e) != i && s.rows.col(e) < m)
          column.emplace_back(static_cast<int>(s.rows.col(e)), -values(e));
      std::sort(column.begin(), column.end());
      // Merge duplicate entries (two transitions between the same pair of states).
      std::size_t w = 0;
      for (std::size_t k = 0; k < column.size(); ++k) {
        if (w > 0 && column[w - 1].first == column[k].first)
          column[w - 1].second += column[k].second;
        else
          column[w++] = column[k];
      }
      column.resize(w);
      for (const auto& [row, v] : column) {
        ai.push_back(row);
        ax.push_back(v);
      }
      ap[i + 1] = static_cast<int>(ai.size());
    }
  });
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  umfpack_di_defaults(control);
  void* symbolic = nullptr;
  void* numeric = nullptr;
  const int mi = static_cast<int>(m);
  int status = UMFPACK_OK;
  x.assign(n, 0.0);
  if (m > 0) {
    status = umfpack_di_symbolic(mi, mi, ap.data(), ai.data(), ax.data(), &symbolic, control, info);
    if (status == UMFPACK_OK)
      status =
          umfpack_di_numeric(ap.data(), ai.data(), ax.data(), symbolic, &numeric, control, info);
    if (symbolic) umfpack_di_free_symbolic(&symbolic);
    if (status == UMFPACK_OK)
      status = umfpack_di_solve(UMFPACK_A, ap.data(), ai.data(), ax.data(), x.data(), b.data(),
                                numeric, control, info);
    if (numeric) umfpack_di_free_numeric(&numeric);
  }
  if (pinned) x[n - 1] = 1.0;
  report.iterations = 1;
  if (status != UMFPACK_OK) {
    report.converged = false;
    report.has_value = false;
    report.message = status == UMFPACK_WARNING_singular_matrix
                         ? "the matrix is singular"
                         : "UMFPACK failed with status " + std::to_string(status);
  }
  report.seconds = since(started);
  return report;
}

// work(R by column) with R the caller's sole-owned matrix `rows`, which it gets back by rows (each
// row's entries in column order). Generators from a breadth-first exploration mostly point forward
// by at most a level; the read orders follow that, so neither turn needs both matrices in full.
template <class Work>
auto by_column(SparseRows& rows, Work&& work) {
  SparseRows by_target = SparseRows::transpose(std::move(rows), SparseRows::ReadOrder::kIncreasing);
  auto result = work(static_cast<const SparseRows&>(by_target));
  rows = SparseRows::transpose(std::move(by_target), SparseRows::ReadOrder::kDecreasing);
  return result;
}

// Gauss–Seidel (or Jacobi) on x·(D − R) = b, R given by rows. `owned`, when set, is R itself and
// may be consumed: a matrix only the solver holds (a restricted copy, or the chain's generator
// lent for the solve) is turned around and swept by column, and given back by rows afterwards
// (the entries of each row then in column order). Otherwise the sweep runs in the scatter form.
SolveReport gauss_seidel(SparseRows* owned, const SparseRows& rows, const double* diagonal,
                         const std::vector<double>* b, std::vector<double>& x,
                         const SolverOptions& options, const std::string& what) {
  const bool jacobi = options.method == LinearMethod::kJacobi;
  if (!jacobi && owned && owned->sole_owner()) {
    return by_column(*owned, [&](const SparseRows& by_target) {
      return iterate_by_target(by_target, diagonal, b, x, options, what);
    });
  }
  return iterate(System{rows, diagonal}, b, x, options, jacobi, what);
}

bool use_direct(const SolverOptions& o, std::size_t n) {
  return o.method == LinearMethod::kDirect ||
         (o.method == LinearMethod::kAuto && n <= o.direct_limit);
}

// Auto mode falls back to LU when the iteration stalls (not when it was cancelled).
bool fall_back(const SolverOptions& o, const SolveReport& r, std::size_t n) {
  return o.method == LinearMethod::kAuto && !r.converged && r.message != "cancelled" &&
         n <= o.fallback_limit;
}

// Auto mode replaces an LU solve whose factors lost their accuracy by Gauss–Seidel, which keeps
// it (each sweep divides by a state's own rate).
bool lost_accuracy(const SolverOptions& o, const SolveReport& r) {
  return o.method == LinearMethod::kAuto && !r.converged && r.has_value;
}

// The states outside closed classes, ascending.
std::vector<std::uint32_t> transient_states(std::size_t n, const ClassStructure& classes) {
  std::vector<std::uint32_t> transient;
  for (std::uint32_t i = 0; i < n; ++i)
    if (!classes.classes[classes.class_of[i]].closed) transient.push_back(i);
  return transient;
}

// The initial probability of the states outside closed classes.
double transient_initial_mass(const Ctmc& chain, const ClassStructure& classes) {
  double transient_mass = 0;
  for (const auto& [i, p] : chain.initial)
    if (!classes.classes[classes.class_of[i]].closed) transient_mass += p;
  return transient_mass;
}

// π0 restricted to the transient states (in their order).
std::vector<double> transient_initial(const Ctmc& chain,
                                      const std::vector<std::uint32_t>& transient) {
  std::vector<double> b(transient.size(), 0.0);
  for (const auto& [i, p] : chain.initial) {
    auto it = std::lower_bound(transient.begin(), transient.end(), i);
    if (it != transient.end() && *it == i) b[static_cast<std::size_t>(it - transient.begin())] += p;
  }
  return b;
}

// LU is backward stable: its residual is a rounding error of the system's own size. One far
// larger (rates 1e30 beside rates of 1: the factors lose every digit) means the values are not a
// solution; the solve then says so instead of passing them on as converged.
void check_direct_accuracy(const System& s, const std::vector<double>& x,
                           const std::vector<double>* b, double raw_residual, SolveReport& report) {
  double scale = b ? std::accumulate(b->begin(), b->end(), 0.0,
                                     [](double a, double v) { return a + std::fabs(v); })
                   : 0.0;
  for (std::size_t j = 0; j < x.size(); ++j) scale += 2 * std::fabs(x[j]) * s.diagonal[j];
  if (raw_residual <= 1e-8 * scale) return;
  report.converged = false;
  char text[160];
  std::snprintf(text, sizeof text,
                "LU lost its accuracy (residual %.3g where rounding allows %.3g): the rates "
                "differ too much in size; try --method gauss-seidel",
                raw_residual, 1e-8 * scale);
  report.message = text;
}

SolveReport direct_expected_times(const System& s, const std::vector<double>& b,
                                  std::vector<double>& tau, double transient_mass,
                                  const std::string& what) {
  SolveReport report = direct(s, b, tau, false, what);
  if (report.converged) {
    const double raw = residual(s, tau, &b);
    report.residual = raw / std::max(transient_mass, 1e-300);
    check_direct_accuracy(s, tau, &b, raw, report);
  }
  return report;
}

// Solves τ·(−Q_TT) = π0_T; an iteration that Auto mode replaces by LU is recorded in `solves`
// (superseded) before the LU solve. `owned` as for gauss_seidel.
SolveReport solve_expected_times(const System& s, SparseRows* owned, const std::vector<double>& b,
                                 std::vector<double>& tau, double transient_mass,
                                 const SolverOptions& options, const std::string& what,
                                 std::vector<SolveReport>& solves) {
  const std::size_t m = b.size();
  if (use_direct(options, m)) {
    SolveReport lu = direct_expected_times(s, b, tau, transient_mass, what);
    if (!lost_accuracy(options, lu)) return lu;
    lu.superseded = true;
    solves.push_back(lu);
    tau.assign(m, 0.0);
    return gauss_seidel(owned, s.rows, s.diagonal, &b, tau, options, what);
  }
  SolveReport report = gauss_seidel(owned, s.rows, s.diagonal, &b, tau, options, what);
  if (fall_back(options, report, m)) {
    report.superseded = true;
    solves.push_back(report);
    report = direct_expected_times(s, b, tau, transient_mass, what);
  }
  return report;
}

// Flow into each closed class: Σ_i τ_i q_ij over edges i (transient) → j (closed).
void add_absorption_flow(const Ctmc& chain, const ClassStructure& classes,
                         const std::vector<std::uint32_t>& transient,
                         const std::vector<double>& tau, std::vector<double>& class_probability) {
  chain.rates.with_values([&](auto values) {
    for (std::size_t k = 0; k < transient.size(); ++k) {
      const std::uint32_t i = transient[k];
      for (std::uint64_t e = chain.rates.row_begin(i); e < chain.rates.row_end(i); ++e) {
        const std::uint32_t c = classes.class_of[chain.rates.col(e)];
        if (classes.classes[c].closed) class_probability[c] += tau[k] * values(e);
      }
    }
  });
}

// The expected time in each transient state, the mean time to absorption and the flow from the
// transient states into each closed class.
void solve_transient_part(const Ctmc& chain, Ctmc* lent, const ClassStructure& classes,
                          const SolverOptions& options, const std::vector<std::uint32_t>& transient,
                          double transient_mass, SteadyState& out) {
  const std::size_t n = chain.size();
  // τ·(−Q_TT) = π0_T: expected time in each transient state.
  const bool whole = transient.size() == n;
  SparseRows restricted;
  if (!whole) restricted = chain.rates.restricted(transient);
  const SparseRows& rows = whole ? chain.rates : restricted;
  std::vector<double> diagonal(transient.size()), tau(transient.size(), 0.0);
  for (std::size_t k = 0; k < transient.size(); ++k) diagonal[k] = chain.exit_rate[transient[k]];
  const std::vector<double> b = transient_initial(chain, transient);
  System s{rows, diagonal.data()};
  const std::string what =
      "expected time in " + std::to_string(transient.size()) + " transient states";
  const SolveReport report =
      solve_expected_times(s, whole ? (lent ? &lent->rates : nullptr) : &restricted, b, tau,
                           transient_mass, options, what, out.solves);
  out.solves.push_back(report);
  double total_time = 0;
  out.expected_time.assign(n, 0.0);
  for (std::size_t k = 0; k < transient.size(); ++k) {
    out.expected_time[transient[k]] = tau[k];
    total_time += tau[k];
  }
  out.mean_time_to_absorption = total_time;
  add_absorption_flow(chain, classes, transient, tau, out.class_probability);
}

// The closed classes' initial probability (added to the flow into them from transient states).
void add_initial_closed_mass(const Ctmc& chain, const ClassStructure& classes,
                             std::vector<double>& class_probability) {
  for (const auto& [i, p] : chain.initial) {
    const std::uint32_t c = classes.class_of[i];
    if (classes.classes[c].closed) class_probability[c] += p;
  }
}

SolveReport direct_steady_state(const System& s, std::size_t m, std::vector<double>& x,
                                const std::string& what) {
  const std::vector<double> rhs(m, 0.0);
  SolveReport report = direct(s, rhs, x, true, what);
  if (report.converged) {
    normalise(x);
    report.residual = residual(s, x, nullptr);
    check_direct_accuracy(s, x, nullptr, report.residual, report);
  }
  return report;
}

// Solves x·(D − R) = 0, Σx = 1 for a closed class of `m` states; an iteration that Auto mode
// replaces by LU is recorded in `solves` (superseded) before the LU solve.
SolveReport solve_class_steady_state(const System& s, SparseRows* owned, std::size_t m,
                                     std::vector<double>& x, const SolverOptions& options,
                                     const std::string& what, std::vector<SolveReport>& solves) {
  if (use_direct(options, m)) {
    SolveReport lu = direct_steady_state(s, m, x, what);
    if (!lost_accuracy(options, lu)) return lu;
    lu.superseded = true;
    solves.push_back(lu);
  }
  x.assign(m, 1.0 / static_cast<double>(m));
  SolveReport report = gauss_seidel(owned, s.rows, s.diagonal, nullptr, x, options, what);
  if (fall_back(options, report, m)) {
    report.superseded = true;
    solves.push_back(report);
    report = direct_steady_state(s, m, x, what);
  }
  return report;
}

// The steady state inside closed class `k` (of more than one state), reached with `probability`.
void solve_closed_class(const Ctmc& chain, Ctmc* lent, const ChainClass& k, double probability,
                        const SolverOptions& options, SteadyState& out) {
  const std::size_t n = chain.size();
  const bool whole = k.states.size() == n;
  SparseRows restricted;
  std::vector<double> diagonal;
  if (!whole) {
    restricted = chain.rates.restricted(k.states);
    diagonal.resize(k.states.size());
    for (std::size_t i = 0; i < k.states.size(); ++i) diagonal[i] = chain.exit_rate[k.states[i]];
  }
  const SparseRows& rows = whole ? chain.rates : restricted;
  System s{rows, whole ? chain.exit_rate.data() : diagonal.data()};
  const std::string what =
      "steady state of a closed class of " + std::to_string(k.states.size()) + " states";
  // An irreducible chain is solved in place in the result vector.
  std::vector<double> local;
  std::vector<double>& x = whole ? out.distribution : local;
  const SolveReport report =
      solve_class_steady_state(s, whole ? (lent ? &lent->rates : nullptr) : &restricted,
                               k.states.size(), x, options, what, out.solves);
  out.solves.push_back(report);
  if (whole) {
    for (double& v : x) v *= probability;
  } else {
    for (std::size_t i = 0; i < k.states.size(); ++i)
      out.distribution[k.states[i]] = probability * x[i];
  }
}

}  // namespace

bool SteadyState::converged() const {
  return std::all_of(solves.begin(), solves.end(),
                     [](const SolveReport& r) { return r.converged || r.superseded; });
}

bool SteadyState::has_value() const {
  return std::all_of(solves.begin(), solves.end(),
                     [](const SolveReport& r) { return r.has_value || r.superseded; });
}

SteadyState solve_steady_state(const Ctmc& chain, Ctmc* lent, const ClassStructure& classes,
                               const SolverOptions& options) {
  SteadyState out;
  const std::size_t n = chain.size();
  out.distribution.assign(n, 0.0);
  out.class_probability.assign(classes.classes.size(), 0.0);

  // 1. How likely each closed class is to be reached (absorption probabilities).
  const std::vector<std::uint32_t> transient = transient_states(n, classes);
  const double transient_mass = transient_initial_mass(chain, classes);
  if (!transient.empty() && transient_mass > 0)
    solve_transient_part(chain, lent, classes, options, transient, transient_mass, out);
  add_initial_closed_mass(chain, classes, out.class_probability);

  // 2. The steady state inside every closed class that can be reached.
  for (std::size_t c = 0; c < classes.classes.size(); ++c) {
    const ChainClass& k = classes.classes[c];
    if (!k.closed || out.class_probability[c] <= 0) continue;
    if (k.states.size() == 1) {
      out.distribution[k.states[0]] = out.class_probability[c];
      continue;
    }
    solve_closed_class(chain, lent, k, out.class_probability[c], options, out);
  }
  return out;
}

SteadyState steady_state_within(const Ctmc& chain, const ClassStructure& classes, std::size_t c,
                                const SolverOptions& options) {
  assert(c < classes.classes.size());
  const ChainClass& k = classes.classes[c];
  SteadyState out;
  out.distribution.assign(chain.size(), 0.0);
  out.class_probability.assign(classes.classes.size(), 0.0);
  out.class_probability[c] = 1.0;
  if (k.states.size() == 1) {
    out.distribution[k.states[0]] = 1.0;
    return out;
  }
  // The exits are cut: each state's diagonal is its rate to the class's other states alone.
  SparseRows rows = chain.rates.restricted(k.states);
  std::vector<double> diagonal(k.states.size(), 0.0);
  rows.with_values([&](auto values) {
    for (std::size_t i = 0; i < k.states.size(); ++i)
      for (std::uint64_t e = rows.row_begin(i); e < rows.row_end(i); ++e)
        if (rows.col(e) != i) diagonal[i] += values(e);
  });
  System s{rows, diagonal.data()};
  const std::string what =
      "steady state of a class of " + std::to_string(k.states.size()) + " states, its exits cut";
  std::vector<double> x;
  const SolveReport report =
      solve_class_steady_state(s, &rows, k.states.size(), x, options, what, out.solves);
  out.solves.push_back(report);
  for (std::size_t i = 0; i < k.states.size() && i < x.size(); ++i)
    out.distribution[k.states[i]] = x[i];
  return out;
}

SteadyState steady_state(const Ctmc& chain, const ClassStructure& classes,
                         const SolverOptions& options) {
  return solve_steady_state(chain, nullptr, classes, options);
}

SteadyState steady_state_borrowing(Ctmc& chain, const ClassStructure& classes,
                                   const SolverOptions& options) {
  return solve_steady_state(chain, &chain, classes, options);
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

namespace {

// Uniformisation, one matrix–vector product per step: by column (`by_target`, R stored by column:
// each component of the next vector gathers its inflow, two blocks on two threads, the same
// numbers on one core) or, without it, scattering over the chain's rows.
// Uniformisation takes about λ·t steps: a chain whose fastest rate is far above its time horizon
// (a rate of 1e12 against t = 20) would run for days, and λ·t past a double's range gives NaN.
// Refused with the numbers instead; the message says what to change.
constexpr double kMaxUniformisedSteps = 1e9;

void check_uniformisation(double lambda, double time) {
  const double steps = lambda * time;
  if (std::isfinite(steps) && steps <= kMaxUniformisedSteps) return;
  char text[320];
  std::snprintf(text, sizeof text,
                "the transient solution at t = %g needs about %.3g uniformised steps (the fastest "
                "exit rate %.3g × t), more than %.0e: the chain is too stiff for this horizon; "
                "lower the fastest rates (or measure time in a larger unit) or ask a steady-state "
                "question",
                time, steps, lambda / 1.02, kMaxUniformisedSteps);
  throw std::runtime_error(text);
}

TransientCurves uniformise(const Ctmc& chain, const SparseRows* by_target,
                           const std::vector<std::vector<double>>& rewards,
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
  if (!times.empty()) check_uniformisation(lambda, *std::max_element(times.begin(), times.end()));
  for (double t : times) {
    weights.push_back(poisson_weights(lambda * t, options.epsilon));
    steps = std::max(steps, weights.back().right);
  }
  // dots[r][k] = E[reward r after k uniformised steps].
  std::vector<std::vector<double>> dots(rewards.size());
  std::vector<double> v = chain.initial_distribution(), next(n);
  auto record = [&]() {
    for (std::size_t r = 0; r < rewards.size(); ++r) {
      double d = 0;
      for (std::size_t i = 0; i < n; ++i) d += v[i] * rewards[r][i];
      dots[r].push_back(d);
    }
  };
  record();
  std::vector<double> keep(n);
  for (std::size_t i = 0; i < n; ++i) keep[i] = 1.0 - chain.exit_rate[i] / lambda;
  const double inv_lambda = 1.0 / lambda;
  SweepWatch watch(options.progress, options.cancel, "transient (uniformisation)");
  // step() makes next = v·(I + Q/λ) and returns Σ|next − v|.
  auto take_steps = [&](auto step) {
    for (std::size_t k = 1; k <= steps; ++k) {
      const double change = step();
      v.swap(next);
      record();
      out.steps = k;
      if (change < options.epsilon * 1e-3) {
        out.steady_after = k;
        return;
      }
      if (watch.stop_after(k, change)) {
        out.cancelled = true;
        return;
      }
    }
  };
  if (by_target) {
    const RowBlocks blocks(*by_target);
    const std::uint64_t* starts = by_target->row_starts();
    const std::uint32_t* cols = by_target->cols();
    auto gathering = [&](auto skip_self_loops, auto values) {
      constexpr bool kSkip = decltype(skip_self_loops)::value;
      take_steps([&] {
        double part[2] = {0, 0};
        blocks.run([&](int b) {
          double change = 0;
          for (std::size_t j = blocks.lo[b]; j < blocks.hi[b]; ++j) {
            next[j] = v[j] * keep[j] + inv_lambda * inflow<kSkip>(cols, values, starts[j],
                                                                  starts[j + 1], v.data(), j);
            change += std::fabs(next[j] - v[j]);
          }
          part[b] = change;
        });
        return part[0] + part[1];
      });
    };
    const bool self_loops = by_target->has_self_loops();
    by_target->with_values([&](auto values) {
      if (self_loops)
        gathering(std::true_type{}, values);
      else
        gathering(std::false_type{}, values);
    });
  } else {
    const std::uint32_t* cols = chain.rates.cols();
    chain.rates.with_values([&](auto values) {
      take_steps([&] {
        for (std::size_t j = 0; j < n; ++j) next[j] = v[j] * keep[j];
        for (std::size_t i = 0; i < n; ++i) {
          const double vi = v[i] * inv_lambda;
          if (vi == 0.0) continue;
          const std::uint64_t end = chain.rates.row_end(i);
          for (std::uint64_t e = chain.rates.row_begin(i); e < end; ++e) {
            const std::uint32_t j = cols[e];
            if (j != i) next[j] += vi * values(e);
          }
        }
        double change = 0;
        for (std::size_t j = 0; j < n; ++j) change += std::fabs(next[j] - v[j]);
        return change;
      });
    });
  }
  out.values.assign(rewards.size(), std::vector<double>(times.size(), 0.0));
  out.cumulative = out.values;
  for (std::size_t r = 0; r < rewards.size(); ++r) {
    for (std::size_t ti = 0; ti < times.size(); ++ti) {
      const PoissonWeights& w = weights[ti];
      // E[r(X_t)] = sum_k P(N = k) d_k, and the integral over [0, t] is
      // (1/lambda) sum_k P(N > k) d_k, N ~ Poisson(lambda t), d_k the reward after k steps.
      double value = 0, integral = 0, at_most_k = 0;
      for (std::size_t k = 0; k <= w.right; ++k) {
        const double d = dots[r][std::min(k, dots[r].size() - 1)];
        if (k >= w.left) {
          value += w.weights[k - w.left] * d;
          at_most_k += w.weights[k - w.left];
        }
        integral += std::max(0.0, 1.0 - at_most_k) * d;
      }
      out.values[r][ti] = value;
      out.cumulative[r][ti] = integral / lambda;
    }
  }
  out.error_bound = options.epsilon;
  out.seconds = since(started);
  return out;
}

}  // namespace

TransientCurves transient(const Ctmc& chain, const std::vector<std::vector<double>>& rewards,
                          const std::vector<double>& times, const TransientOptions& options) {
  return uniformise(chain, nullptr, rewards, times, options);
}

TransientCurves transient_borrowing(Ctmc& chain, const std::vector<std::vector<double>>& rewards,
                                    const std::vector<double>& times,
                                    const TransientOptions& options) {
  if (!chain.rates.sole_owner()) return uniformise(chain, nullptr, rewards, times, options);
  return by_column(chain.rates, [&](const SparseRows& by_target) {
    return uniformise(chain, &by_target, rewards, times, options);
  });
}

std::vector<double> transient_distribution(const Ctmc& chain, double time, double epsilon) {
  const std::size_t n = chain.size();
  double max_exit = 0;
  for (double q : chain.exit_rate) max_exit = std::max(max_exit, q);
  const double lambda = max_exit > 0 ? max_exit * 1.02 : 1.0;
  check_uniformisation(lambda, time);
  const PoissonWeights w = poisson_weights(lambda * time, epsilon);
  std::vector<double> v = chain.initial_distribution(), next(n), result(n, 0.0);
  auto accumulate = [&](std::size_t k) {
    if (k < w.left) return;
    const double weight = w.weights[k - w.left];
    for (std::size_t i = 0; i < n; ++i) result[i] += weight * v[i];
  };
  accumulate(0);
  chain.rates.with_values([&](auto values) {
    for (std::size_t k = 1; k <= w.right; ++k) {
      for (std::size_t j = 0; j < n; ++j) next[j] = v[j] * (1.0 - chain.exit_rate[j] / lambda);
      for (std::size_t i = 0; i < n; ++i) {
        if (v[i] == 0.0) continue;
        for (std::uint64_t e = chain.rates.row_begin(i); e < chain.rates.row_end(i); ++e)
          if (chain.rates.col(e) != i) next[chain.rates.col(e)] += v[i] * values(e) / lambda;
      }
      v.swap(next);
      accumulate(k);
    }
  });
  return result;
}

}  // namespace tasknet::analysis
