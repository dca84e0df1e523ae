#pragma once
// Numerical solutions of a CTMC: steady state per closed class weighted by absorption
// probabilities (the chains of robot tasks are reducible: goals are absorbing), the expected
// time spent in transient states (fundamental matrix, §A.6.1.4, by one sparse solve — never a
// dense inverse), and transient distributions by uniformisation with Poisson truncation.

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tasknet/analysis/ctmc.hpp"

namespace tasknet::analysis {

enum class LinearMethod { kAuto, kDirect, kGaussSeidel, kJacobi };

struct SolverProgress {
  std::string phase;
  std::size_t iteration = 0;
  double residual = 0;
  double seconds = 0;
};

struct SolverOptions {
  LinearMethod method = LinearMethod::kAuto;
  double tolerance = 1e-12;  // on the 1-norm residual of the normalised solution
  std::size_t max_iterations = 200000;
  double relaxation = 1.0;  // SOR factor for Gauss–Seidel
  // Search ω instead (column-wise sweeps; the scatter sweep then uses ω = 1): from 1 upwards while
  // the contraction per sweep improves, settling below the first ω that does worse.
  bool adaptive_relaxation = false;
  // auto: LU (UMFPACK) up to this many unknowns, Gauss–Seidel beyond — LU fill-in grows fast on
  // these chains — and LU after all when Gauss–Seidel stalls, up to fallback_limit unknowns.
  std::size_t direct_limit = 2000;
  std::size_t fallback_limit = 300000;
  std::function<void(const SolverProgress&)> progress;
  const std::atomic<bool>* cancel = nullptr;
};

// Outcome of one linear solve: expected failures are values, not exceptions.
struct SolveReport {
  std::string system;       // what was solved, e.g. "steady state of class 3 (120 states)"
  std::string method;       // "UMFPACK LU", "Gauss-Seidel", ...
  double relaxation = 1.0;  // the SOR factor used last (the one found, when searched)
  bool converged = true;
  std::size_t iterations = 0;
  double residual = 0;  // 1-norm
  double seconds = 0;
  std::string message;      // why it did not converge, if it did not
  bool superseded = false;  // a later solve of the same system replaced this one
  // false: the solve left no value at all (a failed factorisation, an iterate that lost its mass,
  // a cancelled solve), not merely an unconverged one.
  bool has_value = true;
};

struct SteadyState {
  std::vector<double> distribution;       // per tangible state; 0 on transient states
  std::vector<double> class_probability;  // per class of the ClassStructure (0 for open ones)
  std::vector<double> expected_time;      // per tangible state: time spent there before
                                          // reaching a closed class (0 for recurrent ones)
  std::optional<double> mean_time_to_absorption;  // set when there are transient states
  std::vector<SolveReport> solves;
  bool converged() const;
  bool has_value() const;  // every solve that counts left a value (converged or not)
};

SteadyState steady_state(const Ctmc& chain, const ClassStructure& classes,
                         const SolverOptions& options = {});
// The same, allowed to borrow the chain's generator during the solve. When the chain is the only
// owner of its generator's arrays, Gauss–Seidel sweeps the generator stored by column — built
// from those arrays as they are released, so memory does not double — which is several times
// faster on large chains; the chain gets its generator back afterwards, each row's entries then
// in column order. Same results within the solver's tolerance.
SteadyState steady_state_borrowing(Ctmc& chain, const ClassStructure& classes,
                                   const SolverOptions& options = {});

// The steady state of class `c` alone, its exits cut: the chain restricted to the class's states
// with the rates that leave it dropped — for a chain whose absorbing states come from too little
// data, the long-run behaviour it would have without them (thesis §7.3.4.2). 0 outside the
// class; class_probability is 1 for `c`; no absorption times.
SteadyState steady_state_within(const Ctmc& chain, const ClassStructure& classes, std::size_t c,
                                const SolverOptions& options = {});

// Poisson(λ) probabilities on [left, right] whose outside mass is at most epsilon.
struct PoissonWeights {
  std::size_t left = 0;
  std::size_t right = 0;
  std::vector<double> weights;  // weights[k - left], summing to 1
};
PoissonWeights poisson_weights(double lambda, double epsilon);

struct TransientOptions {
  double epsilon = 1e-10;  // truncation error bound per time point (probability mass)
  std::function<void(const SolverProgress&)> progress;
  const std::atomic<bool>* cancel = nullptr;
};

struct TransientCurves {
  std::vector<double> times;
  std::vector<std::vector<double>> values;  // values[reward][time] = E[reward at time]
  // cumulative[reward][time] = E[integral of the reward over [0, time]] (PRISM's C<=t)
  std::vector<std::vector<double>> cumulative;
  double uniformisation_rate = 0;
  std::size_t steps = 0;                    // matrix–vector products
  std::optional<std::size_t> steady_after;  // the iterates stopped changing after this step
  double error_bound = 0;                   // per value, times max |reward|
  double seconds = 0;
  bool cancelled = false;
};

// E[r(X_t)] for every reward vector r and every time t, in one pass over the uniformised chain.
TransientCurves transient(const Ctmc& chain, const std::vector<std::vector<double>>& rewards,
                          const std::vector<double>& times, const TransientOptions& options = {});

// The same, borrowing the chain's generator as steady_state_borrowing does: each step then gathers
// by column, on two threads for large chains.
TransientCurves transient_borrowing(Ctmc& chain, const std::vector<std::vector<double>>& rewards,
                                    const std::vector<double>& times,
                                    const TransientOptions& options = {});

// The whole distribution at one time (tests and small models).
std::vector<double> transient_distribution(const Ctmc& chain, double time, double epsilon = 1e-12);

}  // namespace tasknet::analysis
