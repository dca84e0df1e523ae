#include "tasknet/analysis/mdp.hpp"

#include <umfpack.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>

namespace tasknet::analysis {

namespace {

constexpr std::uint32_t kNone = 0xFFFFFFFFu;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr std::size_t kMaxCombinations = 65536;
constexpr int kMaxRounds = 10000;
// A choice replaces the policy's only when it betters the value by more than this (relative
// beyond 1): the exact solves agree with themselves to rounding, far below it.
constexpr double kImprovement = 1e-12;
// Beyond kDirectSolveLimit unknowns a policy's system is solved by Gauss-Seidel sweeps instead of
// LU: the LU's fill-reducing ordering alone takes minutes there, and its factors outgrow the
// memory (four-robot coordinated soccer). The sweeps stop when no value changes by more than
// kSweepPrecision (relative); an improvement must then better a value by kIterativeImprovement,
// well above what such a stop leaves, so that near-ties do not make policies alternate.
constexpr double kSweepPrecision = 1e-12;
constexpr double kIterativeImprovement = 1e-9;
constexpr int kMaxSweeps = 100000;

struct Builder {
  const StateSpace& g;
  std::vector<std::uint32_t> decision_of;
  Mdp m;
  MarkingBuffer marking;
  std::vector<TransitionIndex> fired;
  std::vector<double> weight;

  void entry(StateIndex target, double p, TransitionIndex t) {
    m.entry_target.push_back(target);
    m.entry_probability.push_back(p);
    m.entry_transition.push_back(t);
  }
  void end_choice() {
    m.entry_start.push_back(m.entry_target.size());
    m.pick_start.push_back(m.picks.size());
  }
  void end_state() { m.choice_start.push_back(m.entry_start.size() - 1); }

  void tangible(StateIndex s, std::span<const StateIndex> succ) {
    double total = 0;
    for (std::size_t k = 0; k < succ.size(); ++k)
      if (succ[k] != s) total += weight[k];
    if (total > 0) {
      for (std::size_t k = 0; k < succ.size(); ++k)
        if (succ[k] != s) entry(succ[k], weight[k] / total, fired[k]);
      end_choice();
      m.sojourn[s] = 1 / total;
    }
  }

  void vanishing(std::span<const StateIndex> succ) {
    double total = 0;
    for (double w : weight) total += w;
    if (!std::isfinite(total))
      throw std::runtime_error(
          "the weights of the immediate transitions enabled together add up "
          "to more than the largest number (about 1.8e308)");
    // The decisions with two or more alternatives enabled here, and their firings.
    std::vector<std::pair<std::uint32_t, std::vector<std::size_t>>> open;
    for (std::size_t k = 0; k < fired.size(); ++k) {
      const std::uint32_t d = decision_of[fired[k]];
      if (d == kNone) continue;
      auto it = std::find_if(open.begin(), open.end(), [&](const auto& o) { return o.first == d; });
      if (it == open.end())
        open.push_back({d, {k}});
      else
        it->second.push_back(k);
    }
    std::erase_if(open, [](const auto& o) { return o.second.size() < 2; });
    std::size_t combinations = 1;
    for (const auto& o : open) {
      combinations *= o.second.size();
      if (combinations > kMaxCombinations)
        throw std::runtime_error("a marking offers more than " + std::to_string(kMaxCombinations) +
                                 " combinations of decisions");
    }
    if (combinations > 1) ++m.decision_states;
    std::vector<double> w(weight.size());
    for (std::size_t combo = 0; combo < combinations; ++combo) {
      w = weight;
      std::size_t rest = combo;
      for (const auto& [d, members] : open) {
        const std::size_t chosen = members[rest % members.size()];
        rest /= members.size();
        double together = 0;
        for (std::size_t k : members) together += weight[k], w[k] = 0;
        w[chosen] = together;
        m.picks.emplace_back(d, fired[chosen]);
      }
      for (std::size_t k = 0; k < succ.size(); ++k)
        if (w[k] > 0) entry(succ[k], w[k] / total, fired[k]);
      end_choice();
    }
  }
};

// The choices' states and, per state, the entries that lead to it (by choice).
struct Reverse {
  std::vector<StateIndex> state_of;    // per choice
  std::vector<std::uint64_t> start;    // per state, into from
  std::vector<std::uint64_t> choices;  // choices with an entry into the state
  explicit Reverse(const Mdp& m) {
    const std::size_t n = m.states();
    state_of.resize(m.entry_start.size() - 1);
    for (StateIndex s = 0; s < n; ++s)
      for (std::uint64_t c = m.choice_start[s]; c < m.choice_start[s + 1]; ++c) state_of[c] = s;
    start.assign(n + 1, 0);
    for (StateIndex t : m.entry_target) ++start[t + 1];
    for (std::size_t s = 0; s < n; ++s) start[s + 1] += start[s];
    choices.resize(m.entry_target.size());
    std::vector<std::uint64_t> cursor(start.begin(), start.end() - 1);
    for (std::uint64_t c = 0; c + 1 < m.entry_start.size(); ++c)
      for (std::uint64_t e = m.entry_start[c]; e < m.entry_start[c + 1]; ++e)
        choices[cursor[m.entry_target[e]]++] = c;
  }
};

// The states from which some policy never reaches `target` (a greatest fixed point): those
// outside it, absorbing states, `avoid` states, and states with a choice that stays in the set.
// `stay`: per state of the set, such a choice (kNone where none is needed).
std::vector<std::uint8_t> never_reach(const Mdp& m, const Reverse& r,
                                      const std::vector<std::uint8_t>& target,
                                      const std::vector<std::uint8_t>& avoid,
                                      std::vector<std::uint32_t>& stay) {
  const std::size_t n = m.states();
  std::vector<std::uint8_t> in(n);
  std::vector<std::uint32_t> outside(m.entry_start.size() - 1, 0);  // per choice: entries out
  std::vector<std::uint32_t> good(n, 0);  // per state: choices with every entry inside
  std::deque<StateIndex> removed;
  for (StateIndex s = 0; s < n; ++s) in[s] = !target[s];
  for (StateIndex s = 0; s < n; ++s)
    for (std::uint64_t c = m.choice_start[s]; c < m.choice_start[s + 1]; ++c) {
      for (std::uint64_t e = m.entry_start[c]; e < m.entry_start[c + 1]; ++e)
        outside[c] += in[m.entry_target[e]] ? 0 : 1;
      good[s] += outside[c] == 0 ? 1 : 0;
    }
  auto pinned = [&](StateIndex s) { return (!avoid.empty() && avoid[s]) || m.choices(s) == 0; };
  for (StateIndex s = 0; s < n; ++s)
    if (in[s] && !pinned(s) && good[s] == 0) in[s] = 0, removed.push_back(s);
  while (!removed.empty()) {
    const StateIndex s = removed.front();
    removed.pop_front();
    for (std::uint64_t k = r.start[s]; k < r.start[s + 1]; ++k) {
      const std::uint64_t c = r.choices[k];
      const StateIndex u = r.state_of[c];
      if (outside[c]++ == 0 && --good[u] == 0 && in[u] && !pinned(u))
        in[u] = 0, removed.push_back(u);
    }
  }
  stay.assign(n, kNone);
  for (StateIndex s = 0; s < n; ++s) {
    if (!in[s] || pinned(s)) continue;
    for (std::uint64_t c = m.choice_start[s]; c < m.choice_start[s + 1]; ++c)
      if (outside[c] == 0) {
        stay[s] = static_cast<std::uint32_t>(c - m.choice_start[s]);
        break;
      }
  }
  return in;
}

// The states from which some policy reaches `target` with probability 1, and such a policy
// (per state of the set that is not a target: a choice into the set that brings it closer).
std::vector<std::uint8_t> reach_surely(const Mdp& m, const Reverse& r,
                                       const std::vector<std::uint8_t>& target,
                                       std::vector<std::uint32_t>& attract) {
  const std::size_t n = m.states();
  std::vector<std::uint8_t> u(n, 1), reached(n);
  std::vector<std::uint8_t> inside(m.entry_start.size() - 1);
  for (bool changed = true; changed;) {
    for (std::uint64_t c = 0; c < inside.size(); ++c) {
      inside[c] = 1;
      for (std::uint64_t e = m.entry_start[c]; e < m.entry_start[c + 1]; ++e)
        if (!u[m.entry_target[e]]) inside[c] = 0;
    }
    attract.assign(n, kNone);
    std::deque<StateIndex> queue;
    for (StateIndex s = 0; s < n; ++s) {
      reached[s] = target[s] && u[s];
      if (reached[s]) queue.push_back(s);
    }
    while (!queue.empty()) {
      const StateIndex t = queue.front();
      queue.pop_front();
      for (std::uint64_t k = r.start[t]; k < r.start[t + 1]; ++k) {
        const std::uint64_t c = r.choices[k];
        const StateIndex s = r.state_of[c];
        if (reached[s] || !u[s] || !inside[c]) continue;
        reached[s] = 1;
        attract[s] = static_cast<std::uint32_t>(c - m.choice_start[s]);
        queue.push_back(s);
      }
    }
    changed = reached != u;
    u = reached;
  }
  return u;
}

// The vanishing states that decide nothing (one choice, no time, no fixed value) are not unknowns
// of a policy's system: each is replaced by where its immediate firings lead — a distribution
// over the states kept, found once, since no policy changes it — plus what is earned on the way
// (impulses). With every interleaving of simultaneous immediates explored, these are most of a
// net's markings. States on a cycle of such states (immediate firings that return in zero time)
// are kept as unknowns, as is one whose distribution would pass kMaxClosure states.
class Elimination {
 public:
  static constexpr std::size_t kMaxClosure = 32;

  Elimination(const Mdp& m, const MdpObjective& o, const std::vector<std::uint8_t>& fixed)
      : m_(m), o_(o), slot_(m.states(), kNone), position_(m.states(), kNone) {
    const std::size_t n = m.states();
    std::vector<std::uint8_t> candidate(n, 0);
    for (StateIndex s = 0; s < n; ++s)
      candidate[s] = !fixed[s] && m.choices(s) == 1 && m.sojourn[s] == 0 &&
                     (o.state_reward.empty() || o.state_reward[s] == 0);
    for (StateIndex s : successors_first(candidate)) close(s);
  }

  bool eliminated(StateIndex s) const { return slot_[s] != kNone; }
  std::size_t count() const { return constant_.size(); }

  // s's value from the kept states' values: constant + Σ weight · value[state].
  std::span<const std::pair<StateIndex, double>> closure(StateIndex s) const {
    const std::uint32_t k = slot_[s];
    return {pairs_.data() + start_[k], pairs_.data() + start_[k + 1]};
  }
  double constant(StateIndex s) const { return constant_[slot_[s]]; }

  void fill(std::vector<double>& value) const {
    for (StateIndex s = 0; s < m_.states(); ++s) {
      if (!eliminated(s)) continue;
      double v = constant(s);
      for (const auto& [k, w] : closure(s)) v += w * value[k];
      value[s] = v;
    }
  }

 private:
  // The candidates in an order where each comes after the candidates it leads to; those on a
  // cycle among candidates are left out (Tarjan's strongly connected components, iteratively).
  std::vector<StateIndex> successors_first(const std::vector<std::uint8_t>& candidate) const {
    const std::size_t n = m_.states();
    std::vector<std::uint32_t> order(n, kNone), low(n, 0);
    std::vector<std::uint8_t> on_stack(n, 0);
    std::vector<StateIndex> stack, result;
    std::vector<std::pair<StateIndex, std::uint64_t>> frames;  // state, next entry
    std::uint32_t counter = 0;
    for (StateIndex root = 0; root < n; ++root) {
      if (!candidate[root] || order[root] != kNone) continue;
      frames.push_back({root, m_.entry_start[m_.choice_start[root]]});
      order[root] = low[root] = counter++;
      stack.push_back(root), on_stack[root] = 1;
      while (!frames.empty()) {
        auto& [s, e] = frames.back();
        const std::uint64_t end = m_.entry_start[m_.choice_start[s] + 1];
        if (e < end) {
          const StateIndex t = m_.entry_target[e++];
          if (!candidate[t]) continue;
          if (order[t] == kNone) {
            order[t] = low[t] = counter++;
            stack.push_back(t), on_stack[t] = 1;
            frames.push_back({t, m_.entry_start[m_.choice_start[t]]});
          } else if (on_stack[t]) {
            low[s] = std::min(low[s], order[t]);
          }
          continue;
        }
        const StateIndex done = s;
        frames.pop_back();
        if (!frames.empty())
          low[frames.back().first] = std::min(low[frames.back().first], low[done]);
        if (low[done] != order[done]) continue;
        std::size_t size = 0;
        StateIndex member;
        do {
          member = stack.back();
          stack.pop_back(), on_stack[member] = 0, ++size;
        } while (member != done);
        if (size == 1 && !self_loop(done)) result.push_back(done);
      }
    }
    return result;
  }

  bool self_loop(StateIndex s) const {
    const std::uint64_t c = m_.choice_start[s];
    for (std::uint64_t e = m_.entry_start[c]; e < m_.entry_start[c + 1]; ++e)
      if (m_.entry_target[e] == s) return true;
    return false;
  }

  void close(StateIndex s) {
    const std::uint64_t c = m_.choice_start[s];
    double constant = 0;
    scratch_.clear();
    auto add = [&](StateIndex k, double w) {
      if (position_[k] == kNone) {
        position_[k] = static_cast<std::uint32_t>(scratch_.size());
        scratch_.push_back({k, w});
      } else {
        scratch_[position_[k]].second += w;
      }
    };
    struct Reset {  // position_ is all kNone again however close() returns
      Elimination& e;
      ~Reset() {
        for (const auto& x : e.scratch_) e.position_[x.first] = kNone;
      }
    } reset{*this};
    for (std::uint64_t e = m_.entry_start[c]; e < m_.entry_start[c + 1]; ++e) {
      const StateIndex t = m_.entry_target[e];
      const double p = m_.entry_probability[e];
      if (!o_.impulse.empty()) constant += p * o_.impulse[m_.entry_transition[e]];
      if (!eliminated(t)) {
        add(t, p);
        continue;
      }
      constant += p * this->constant(t);
      for (const auto& [k, w] : closure(t)) add(k, p * w);
      if (scratch_.size() > kMaxClosure) return;  // kept as an unknown
    }
    slot_[s] = static_cast<std::uint32_t>(constant_.size());
    constant_.push_back(constant);
    if (start_.empty()) start_.push_back(0);
    pairs_.insert(pairs_.end(), scratch_.begin(), scratch_.end());
    start_.push_back(pairs_.size());
  }

  const Mdp& m_;
  const MdpObjective& o_;
  std::vector<std::uint32_t> slot_;  // per state: its closure, or kNone when kept
  std::vector<double> constant_;
  std::vector<std::uint64_t> start_;
  std::vector<std::pair<StateIndex, double>> pairs_;
  std::vector<std::pair<StateIndex, double>> scratch_;
  std::vector<std::uint32_t> position_;  // per state: its place in scratch_, or kNone
};

class Solver {
 public:
  Solver(const Mdp& m, const MdpObjective& o, bool maximise, const std::atomic<bool>* cancel,
         std::size_t direct_limit)
      : m_(m), o_(o), max_(maximise), cancel_(cancel), direct_limit_(direct_limit), r_(m) {}

  MdpSolution run() {
    const auto start = std::chrono::steady_clock::now();
    MdpSolution out;
    const std::size_t n = m_.states();
    out.value.assign(n, 0.0);
    out.choice.assign(n, Mdp::kNoChoice);
    fixed_.assign(n, 0);
    if (o_.kind == MdpObjective::Kind::kReach)
      fix_reach(out);
    else
      fix_reward(out);
    for (StateIndex s = 0; s < n; ++s)
      if (!fixed_[s] && out.choice[s] == Mdp::kNoChoice) out.choice[s] = first_allowed(s, out);
    elimination_.emplace(m_, o_, fixed_);
    out.eliminated = elimination_->count();
    for (;;) {
      if (cancel_ && cancel_->load()) {
        out.cancelled = true;
        break;
      }
      if (++out.rounds > kMaxRounds)
        throw std::runtime_error("policy iteration did not settle in " +
                                 std::to_string(kMaxRounds) + " rounds");
      evaluate(out);
      iterative_ = out.iterative;
      if (!improve(out)) break;
    }
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }

 private:
  bool reward() const { return o_.kind == MdpObjective::Kind::kReward; }

  void fix_reach(MdpSolution& out) {
    const std::size_t n = m_.states();
    for (StateIndex s = 0; s < n; ++s) {
      if (o_.target[s]) {
        out.value[s] = 1, fixed_[s] = 1;
      } else if ((!o_.avoid.empty() && o_.avoid[s]) || m_.choices(s) == 0) {
        fixed_[s] = 1;
      }
    }
    if (max_) return;
    // Where some policy avoids the target for ever, the minimum is 0: such a policy is kept there.
    std::vector<std::uint32_t> stay;
    const std::vector<std::uint8_t> never = never_reach(m_, r_, o_.target, o_.avoid, stay);
    for (StateIndex s = 0; s < n; ++s)
      if (never[s] && !fixed_[s]) fixed_[s] = 1, out.choice[s] = stay[s];
  }

  void fix_reward(MdpSolution& out) {
    const std::size_t n = m_.states();
    for (StateIndex s = 0; s < n; ++s)
      if (o_.target[s]) fixed_[s] = 1;
    std::vector<std::uint8_t> infinite(n, 0);
    if (!max_) {
      // The minimum is finite exactly where some policy reaches the target surely; the policy
      // that attracts there is the first one evaluated (every later one stays proper).
      std::vector<std::uint32_t> attract;
      const std::vector<std::uint8_t> sure = reach_surely(m_, r_, o_.target, attract);
      for (StateIndex s = 0; s < n; ++s) {
        infinite[s] = !sure[s];
        if (!fixed_[s] && sure[s]) out.choice[s] = attract[s];
      }
    } else {
      // The maximum is infinite wherever some policy can miss the target: from where the states
      // some policy never leaves without the target can be reached.
      std::vector<std::uint32_t> stay;
      // The policy there is a witness: it stays where the target can be missed, or heads there.
      infinite = never_reach(m_, r_, o_.target, {}, stay);
      std::deque<StateIndex> queue;
      for (StateIndex s = 0; s < n; ++s)
        if (infinite[s]) queue.push_back(s), out.choice[s] = stay[s];
      while (!queue.empty()) {
        const StateIndex t = queue.front();
        queue.pop_front();
        for (std::uint64_t k = r_.start[t]; k < r_.start[t + 1]; ++k) {
          const std::uint64_t c = r_.choices[k];
          const StateIndex s = r_.state_of[c];
          if (infinite[s] || o_.target[s]) continue;
          infinite[s] = 1, queue.push_back(s);
          out.choice[s] = static_cast<std::uint32_t>(c - m_.choice_start[s]);
        }
      }
    }
    for (StateIndex s = 0; s < n; ++s)
      if (infinite[s] && !o_.target[s]) fixed_[s] = 1, out.value[s] = kInfinity;
  }

  // A choice may be taken when its value can be finite (minimum reward: every entry finite).
  bool allowed(std::uint64_t c, const MdpSolution& out) const {
    if (!reward() || max_) return true;
    for (std::uint64_t e = m_.entry_start[c]; e < m_.entry_start[c + 1]; ++e)
      if (std::isinf(out.value[m_.entry_target[e]])) return false;
    return true;
  }

  std::uint32_t first_allowed(StateIndex s, const MdpSolution& out) const {
    for (std::uint64_t c = m_.choice_start[s]; c < m_.choice_start[s + 1]; ++c)
      if (allowed(c, out)) return static_cast<std::uint32_t>(c - m_.choice_start[s]);
    return Mdp::kNoChoice;
  }

  std::uint64_t chosen(StateIndex s, const MdpSolution& out) const {
    return m_.choice_start[s] + out.choice[s];
  }

  // Maximum probability: under the policy, the free states that cannot reach the target are 0
  // (the system there would be singular: they never leave their class).
  std::vector<std::uint8_t> reaching(const MdpSolution& out) const {
    const std::size_t n = m_.states();
    std::vector<std::uint8_t> can(n, 0);
    std::deque<StateIndex> queue;
    for (StateIndex s = 0; s < n; ++s)
      if (o_.target[s]) can[s] = 1, queue.push_back(s);
    while (!queue.empty()) {
      const StateIndex t = queue.front();
      queue.pop_front();
      for (std::uint64_t k = r_.start[t]; k < r_.start[t + 1]; ++k) {
        const std::uint64_t c = r_.choices[k];
        const StateIndex s = r_.state_of[c];
        if (can[s] || fixed_[s] || chosen(s, out) != c) continue;
        can[s] = 1, queue.push_back(s);
      }
    }
    return can;
  }

  void evaluate(MdpSolution& out) {
    const std::size_t n = m_.states();
    std::vector<std::uint8_t> can;
    if (!reward()) can = reaching(out);
    std::vector<std::uint32_t> index(n, kNone);
    std::vector<StateIndex> unknown;
    for (StateIndex s = 0; s < n; ++s) {
      if (fixed_[s] || elimination_->eliminated(s)) continue;
      if (!reward() && !can[s]) {
        out.value[s] = 0;
        continue;
      }
      index[s] = static_cast<std::uint32_t>(unknown.size());
      unknown.push_back(s);
    }
    if (reward()) check_proper(out, index);
    // The system (I − P_UU) v_U = b row by row; UMFPACK reads the rows as the columns of the
    // transpose and solves with it transposed back (UMFPACK_At).
    std::vector<int> start{0}, index_of;
    std::vector<double> value, b(unknown.size(), 0.0);
    std::vector<std::pair<int, double>> row;
    for (std::uint32_t i = 0; i < unknown.size(); ++i) {
      const StateIndex s = unknown[i];
      row.assign(1, {static_cast<int>(i), 1.0});
      const std::uint64_t c = chosen(s, out);
      if (reward()) b[i] += o_.state_reward[s];
      auto add = [&](StateIndex t, double p) {
        if (index[t] != kNone)
          row.emplace_back(static_cast<int>(index[t]), -p);
        else
          b[i] += p * out.value[t];
      };
      for (std::uint64_t e = m_.entry_start[c]; e < m_.entry_start[c + 1]; ++e) {
        const StateIndex t = m_.entry_target[e];
        const double p = m_.entry_probability[e];
        if (reward() && !o_.impulse.empty()) b[i] += p * o_.impulse[m_.entry_transition[e]];
        if (!elimination_->eliminated(t)) {
          add(t, p);
          continue;
        }
        b[i] += p * elimination_->constant(t);
        for (const auto& [k, w] : elimination_->closure(t)) add(k, p * w);
      }
      std::sort(row.begin(), row.end());
      for (std::size_t k = 0; k < row.size(); ++k) {
        if (k > 0 && row[k].first == row[k - 1].first) {
          value.back() += row[k].second;
          continue;
        }
        index_of.push_back(row[k].first);
        value.push_back(row[k].second);
      }
      start.push_back(static_cast<int>(index_of.size()));
    }
    std::vector<double> x(unknown.size(), 0.0);
    if (unknown.size() > direct_limit_) {
      out.iterative = true;
      // From the last policy's values: a policy differs from the last in few states.
      for (std::uint32_t i = 0; i < unknown.size(); ++i)
        x[i] = std::isfinite(out.value[unknown[i]]) ? out.value[unknown[i]] : 0.0;
      out.sweeps += sweep(start, index_of, value, b, x);
    } else if (!unknown.empty()) {
      solve_transposed(start, index_of, value, b, x);
    }
    for (std::uint32_t i = 0; i < unknown.size(); ++i) out.value[unknown[i]] = x[i];
    elimination_->fill(out.value);
  }

  // Gauss-Seidel on the rows of (I - P_UU) v_U = b; the number of sweeps.
  int sweep(const std::vector<int>& start, const std::vector<int>& index,
            const std::vector<double>& value, const std::vector<double>& b,
            std::vector<double>& x) const {
    for (int n = 1; n <= kMaxSweeps; ++n) {
      if (cancel_ && cancel_->load()) return n;
      double change = 0;
      for (std::size_t i = 0; i < b.size(); ++i) {
        double sum = b[i], diagonal = 0;
        for (int k = start[i]; k < start[i + 1]; ++k) {
          if (static_cast<std::size_t>(index[k]) == i)
            diagonal = value[k];
          else
            sum -= value[k] * x[index[k]];
        }
        const double next = sum / diagonal;
        if (next != x[i]) change = std::max(change, std::abs(next - x[i]) / std::abs(next));
        x[i] = next;
      }
      if (change <= kSweepPrecision) return n;
    }
    throw std::runtime_error("a policy's values did not settle in " + std::to_string(kMaxSweeps) +
                             " Gauss-Seidel sweeps (" + std::to_string(b.size()) + " unknowns)");
  }

  static void solve_transposed(const std::vector<int>& start, const std::vector<int>& index,
                               const std::vector<double>& value, const std::vector<double>& b,
                               std::vector<double>& x) {
    double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
    umfpack_di_defaults(control);
    void* symbolic = nullptr;
    void* numeric = nullptr;
    const int n = static_cast<int>(b.size());
    int status = umfpack_di_symbolic(n, n, start.data(), index.data(), value.data(), &symbolic,
                                     control, info);
    if (status == UMFPACK_OK)
      status = umfpack_di_numeric(start.data(), index.data(), value.data(), symbolic, &numeric,
                                  control, info);
    if (symbolic) umfpack_di_free_symbolic(&symbolic);
    if (status == UMFPACK_OK)
      status = umfpack_di_solve(UMFPACK_At, start.data(), index.data(), value.data(), x.data(),
                                b.data(), numeric, control, info);
    if (numeric) umfpack_di_free_numeric(&numeric);
    if (status == UMFPACK_ERROR_out_of_memory)
      throw std::runtime_error("the linear system of a policy (" + std::to_string(n) +
                               " unknowns) does not fit in memory when factorised");
    if (status != UMFPACK_OK)
      throw std::runtime_error(
          "the linear system of a policy could not be solved (UMFPACK status " +
          std::to_string(status) + (status == UMFPACK_WARNING_singular_matrix ? ": singular" : "") +
          ")");
  }

  // Minimum reward: a policy must reach the target surely; one that loops without it costs
  // nothing in zero time (a decision between immediate transitions that leads back to itself).
  void check_proper(const MdpSolution& out, const std::vector<std::uint32_t>& index) const {
    if (max_) return;
    const std::vector<std::uint8_t> can = reaching(out);
    for (StateIndex s = 0; s < m_.states(); ++s)
      if (index[s] != kNone && !can[s])
        throw std::runtime_error(
            "a policy loops for ever without reaching the target at no cost (a cycle of "
            "decisions in zero time, or of transitions that earn no reward): the minimum is "
            "not reached by a policy that ends");
  }

  bool better(double candidate, double current) const {
    const double margin =
        (iterative_ ? kIterativeImprovement : kImprovement) * std::max(1.0, std::abs(current));
    return max_ ? candidate > current + margin : candidate < current - margin;
  }

  bool improve(MdpSolution& out) {
    bool changed = false;
    for (StateIndex s = 0; s < m_.states(); ++s) {
      if (fixed_[s] || m_.choices(s) < 2) continue;
      double best = out.value[s];
      std::uint32_t pick = out.choice[s];
      for (std::uint64_t c = m_.choice_start[s]; c < m_.choice_start[s + 1]; ++c) {
        if (!allowed(c, out)) continue;
        const double q = choice_value(m_, o_, out.value, c);
        if (better(q, best)) best = q, pick = static_cast<std::uint32_t>(c - m_.choice_start[s]);
      }
      if (pick != out.choice[s]) out.choice[s] = pick, changed = true;
    }
    return changed;
  }

  const Mdp& m_;
  const MdpObjective& o_;
  bool max_;
  const std::atomic<bool>* cancel_;
  std::size_t direct_limit_;
  Reverse r_;
  std::vector<std::uint8_t> fixed_;
  std::optional<Elimination> elimination_;
  bool iterative_ = false;
};

}  // namespace

Mdp build_mdp(const StateSpace& g, const std::vector<Decision>& decisions,
              const MdpLimits& limits) {
  Builder b{g,  std::vector<std::uint32_t>(g.net().transition_count(), kNone),
            {}, MarkingBuffer(g.codec()),
            {}, {}};
  for (std::uint32_t d = 0; d < decisions.size(); ++d)
    for (TransitionIndex t : decisions[d].alternatives) {
      if (b.decision_of.at(t) != kNone)
        throw std::invalid_argument("transition '" + g.net().transition(t).id +
                                    "' is an alternative of two decisions");
      b.decision_of[t] = d;
    }
  Mdp& m = b.m;
  m.choice_start.reserve(g.size() + 1);
  m.choice_start.push_back(0);
  m.entry_start.push_back(0);
  m.pick_start.push_back(0);
  m.sojourn.assign(g.size(), 0.0);
  for (StateIndex s = 0; s < g.size(); ++s) {
    if ((s & 4095) == 0) {
      if (limits.cancel && limits.cancel->load()) {
        m.cancelled = true;
        return std::move(b.m);
      }
      const std::size_t bytes =
          m.entry_target.size() * (sizeof(StateIndex) + sizeof(double) + sizeof(TransitionIndex)) +
          m.picks.size() * 16;
      if (limits.max_bytes > 0 && bytes > limits.max_bytes)
        throw std::runtime_error("the decision process passed its memory limit of " +
                                 std::to_string(limits.max_bytes >> 20) + " MiB after " +
                                 std::to_string(s) + " of " + std::to_string(g.size()) +
                                 " markings (" + std::to_string(m.entry_target.size()) +
                                 " entries of choices)");
    }
    const StateKind kind = g.kind(s);
    if (kind != StateKind::kDeadlock) {
      g.firing_transitions(s, b.marking, b.fired);
      b.weight.resize(b.fired.size());
      for (std::size_t k = 0; k < b.fired.size(); ++k)
        b.weight[k] = g.policy().intensity(b.fired[k], b.marking.data());
      if (kind == StateKind::kTangible)
        b.tangible(s, g.successors(s));
      else
        b.vanishing(g.successors(s));
    }
    b.end_state();
  }
  return std::move(b.m);
}

MdpSolution solve_mdp(const Mdp& mdp, const MdpObjective& objective, bool maximise,
                      const std::atomic<bool>* cancel, std::size_t direct_limit) {
  return Solver(mdp, objective, maximise, cancel, direct_limit).run();
}

double choice_value(const Mdp& m, const MdpObjective& o, const std::vector<double>& value,
                    std::uint64_t c) {
  const bool reward = o.kind == MdpObjective::Kind::kReward;
  // The state of choice c: the last state whose first choice is at or before c.
  const auto it = std::upper_bound(m.choice_start.begin(), m.choice_start.end(), c);
  const std::size_t s = static_cast<std::size_t>(it - m.choice_start.begin()) - 1;
  double q = reward ? o.state_reward[s] : 0.0;
  for (std::uint64_t e = m.entry_start[c]; e < m.entry_start[c + 1]; ++e) {
    const double p = m.entry_probability[e];
    q += p * value[m.entry_target[e]];
    if (reward && !o.impulse.empty()) q += p * o.impulse[m.entry_transition[e]];
  }
  return q;
}

}  // namespace tasknet::analysis
