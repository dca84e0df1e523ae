#include "plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tasknet/core/diagnostic.hpp"

namespace tasknet::analysis::statistical {

double Tally::variance() const {
  if (n < 2) return 0;
  const double m = sum / n;
  return std::max(0.0, (sum_squares - n * m * m) / (n - 1));
}

void Accumulator::merge(const Accumulator& o) {
  if (tallies.size() < o.tallies.size()) tallies.resize(o.tallies.size());
  for (std::size_t i = 0; i < o.tallies.size(); ++i) tallies[i].merge(o.tallies[i]);
  if (histograms.size() < o.histograms.size()) histograms.resize(o.histograms.size());
  for (std::size_t i = 0; i < o.histograms.size(); ++i)
    for (const auto& [k, w] : o.histograms[i]) histograms[i][k] += w;
  events += o.events;
  paths += o.paths;
}

int Watched::add(const Expression& e) {
  for (std::size_t i = 0; i < expressions_.size(); ++i)
    if (expressions_[i] == &e) return static_cast<int>(i);
  expressions_.push_back(&e);
  return static_cast<int>(expressions_.size() - 1);
}

void Watched::finish(const Net& net) {
  std::vector<std::vector<std::uint32_t>> by_place(net.place_count());
  for (std::uint32_t i = 0; i < expressions_.size(); ++i)
    for (PlaceIndex p : expressions_[i]->places()) by_place[p].push_back(i);
  watcher_start_.assign(net.place_count() + 1, 0);
  watchers_.clear();
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    watcher_start_[p] = static_cast<std::uint32_t>(watchers_.size());
    watchers_.insert(watchers_.end(), by_place[p].begin(), by_place[p].end());
  }
  watcher_start_[net.place_count()] = static_cast<std::uint32_t>(watchers_.size());
}

void Watched::reset(Values& v) const {
  v.value.assign(expressions_.size(), 0.0);
  v.dirty.assign(expressions_.size(), 0);
  v.pending.clear();
  v.fresh = false;
}

void Watched::refresh(Values& v, const Tokens* marking, std::span<const PlaceIndex> changed) const {
  if (!v.fresh) {
    for (std::size_t i = 0; i < expressions_.size(); ++i)
      v.value[i] = expressions_[i]->evaluate(marking);
    v.fresh = true;
    return;
  }
  for (PlaceIndex p : changed)
    for (std::uint32_t k = watcher_start_[p]; k < watcher_start_[p + 1]; ++k) {
      const std::uint32_t i = watchers_[k];
      if (!v.dirty[i]) {
        v.dirty[i] = 1;
        v.pending.push_back(i);
      }
    }
  for (std::uint32_t i : v.pending) {
    v.value[i] = expressions_[i]->evaluate(marking);
    v.dirty[i] = 0;
  }
  v.pending.clear();
}

namespace {

class PlanBuilder {
 public:
  PlanBuilder(const Net& net, const SimulationRequest& request) : net_(net), request_(request) {}

  Plan build() {
    make_grid();
    for (const Measure& m : request_.measures) add_measure(m);
    for (const Query& q : request_.queries) add_query(q);
    plan_.paths.at.resize(plan_.paths.grid.size());
    for (const auto& [grid, sample] : samples_) plan_.paths.at[grid].push_back(sample);
    plan_.watched.finish(net_);
    return std::move(plan_);
  }

 private:
  void make_grid() {
    std::vector<double> grid = request_.times;
    for (const Query& q : request_.queries)
      if (q.kind == Query::Kind::kReward && q.reward_path == Query::RewardPath::kInstant)
        grid.push_back(*q.bound);
    std::sort(grid.begin(), grid.end());
    grid.erase(std::unique(grid.begin(), grid.end()), grid.end());
    plan_.paths.grid = grid;
    for (double t : request_.times) plan_.layout.time_index.push_back(grid_index(t));
    if (!grid.empty()) plan_.paths.end_time = grid.back();
  }

  std::size_t grid_index(double t) const {
    const auto& g = plan_.paths.grid;
    return static_cast<std::size_t>(std::lower_bound(g.begin(), g.end(), t) - g.begin());
  }

  int path_slot(SlotKind kind, bool hidden = false) {
    plan_.paths.slots.push_back(kind);
    plan_.paths.hidden.push_back(hidden);
    return static_cast<int>(plan_.paths.slots.size() - 1);
  }
  int batch_slot(SlotKind kind, bool hidden = false) {
    plan_.batches.slots.push_back(kind);
    plan_.batches.hidden.push_back(hidden);
    return static_cast<int>(plan_.batches.slots.size() - 1);
  }

  // A value at one sample time: the expression's, or a transition's firing rate.
  int sample(const Measure& m, std::size_t grid, std::optional<SlotKind> kind = std::nullopt) {
    using Kind = PathPlan::Sample::Kind;
    if (m.kind == MeasureKind::kThroughput) {
      const int slot = path_slot(SlotKind::kMean);
      const bool immediate = net_.transition(m.transition).immediate();
      samples_.push_back(
          {grid, {immediate ? Kind::kImmediateRate : Kind::kRate, -1, m.transition, slot}});
      return slot;
    }
    const int slot = path_slot(kind.value_or(
        m.kind == MeasureKind::kProbability ? SlotKind::kProportion : SlotKind::kMean));
    samples_.push_back({grid, {Kind::kValue, plan_.watched.add(*m.expression), 0, slot}});
    return slot;
  }

  // A long-run value: the expression's time average, or a transition's throughput.
  int long_run(const Measure& m) {
    if (m.kind == MeasureKind::kThroughput) {
      const int slot = batch_slot(SlotKind::kMean);
      plan_.batches.rates.push_back(
          {m.transition, net_.transition(m.transition).immediate(), slot});
      return slot;
    }
    const int slot =
        batch_slot(m.kind == MeasureKind::kProbability ? SlotKind::kProportion : SlotKind::kMean);
    plan_.batches.values.push_back({plan_.watched.add(*m.expression), slot});
    return slot;
  }

  void add_measure(const Measure& m) {
    Layout::MeasureSlots slots;
    for (double t : request_.times) {
      const std::size_t g = grid_index(t);
      if (m.kind == MeasureKind::kDistribution) {
        const int h = static_cast<int>(plan_.paths.histograms++);
        samples_.push_back(
            {g, {PathPlan::Sample::Kind::kHistogram, plan_.watched.add(*m.expression), 0, h}});
        slots.transient_histogram.push_back(h);
      } else {
        slots.transient.push_back(sample(m, g));
      }
    }
    if (request_.average_until && m.kind != MeasureKind::kDistribution) {
      PathPlan::Cumulative c;
      if (m.kind == MeasureKind::kThroughput)
        c.transition = m.transition;
      else
        c.watched = plan_.watched.add(*m.expression);
      c.bound = *request_.average_until;
      c.scale = 1 / c.bound;
      c.slot =
          path_slot(m.kind == MeasureKind::kProbability ? SlotKind::kFraction : SlotKind::kMean);
      plan_.paths.end_time = std::max(plan_.paths.end_time, c.bound);
      plan_.paths.cumulative.push_back(c);
      slots.average = c.slot;
    }
    if (request_.steady) {
      if (m.kind == MeasureKind::kDistribution) {
        slots.steady_histogram = static_cast<int>(plan_.batches.histograms++);
        plan_.batches.shares.push_back({plan_.watched.add(*m.expression), slots.steady_histogram});
      } else {
        slots.steady = long_run(m);
      }
    }
    plan_.layout.measures.push_back(std::move(slots));
  }

  void add_query(const Query& q) {
    if (q.filter != Query::Filter::kNone)
      throw InputError({"--query", 0}, "'" + q.text +
                                           "': a filter needs the value from every marking, "
                                           "which paths from the initial one do not give: use "
                                           "the exact analysis (--engine exact)");
    Layout::QuerySlot where;
    switch (q.kind) {
      case Query::Kind::kReach: {
        PathPlan::Reach r;
        if (q.hold) r.hold = plan_.watched.add(*q.hold);
        r.target = plan_.watched.add(*q.target);
        r.negate_target = r.complement = q.globally;
        r.lower = q.lower;
        r.upper = q.upper;
        r.slot = path_slot(SlotKind::kProportion);
        if (r.bounded())
          plan_.paths.end_time = std::max(plan_.paths.end_time, r.upper);
        else
          plan_.paths.has_unbounded = true;
        plan_.paths.reach.push_back(r);
        where.slot = r.slot;
        break;
      }
      case Query::Kind::kCondition:  // only inside a filter, refused above
        throw std::logic_error("a condition query outside a filter");
      case Query::Kind::kNext: {
        where.slot = path_slot(SlotKind::kProportion);
        plan_.paths.nexts.push_back({plan_.watched.add(*q.target), where.slot});
        break;
      }
      case Query::Kind::kMeanTime: {
        const int slot = path_slot(SlotKind::kMean);
        plan_.paths.mean_times.push_back({plan_.watched.add(*q.target), slot});
        plan_.paths.has_unbounded = true;
        where.slot = slot;
        break;
      }
      case Query::Kind::kSteady: {
        where.batch = true;
        where.slot = batch_slot(SlotKind::kProportion);
        plan_.batches.values.push_back({plan_.watched.add(*q.target), where.slot});
        break;
      }
      case Query::Kind::kReward:
        where = add_reward(q);
        break;
    }
    plan_.layout.queries.push_back(where);
  }

  // One term of a reward on the path: a state reward's value or an impulse's transition.
  PathPlan::Term term(const Measure& m, double weight) {
    PathPlan::Term t;
    t.weight = weight;
    if (m.kind == MeasureKind::kThroughput)
      t.transition = m.transition;
    else
      t.watched = plan_.watched.add(*m.expression);
    return t;
  }

  // The slot of one term of a reward, for the reward's path.
  int term_slot(const Query& q, const Measure& m, bool hidden) {
    switch (q.reward_path) {
      case Query::RewardPath::kCumulative: {
        PathPlan::Cumulative c;
        const PathPlan::Term t = term(m, 1);
        c.watched = t.watched;
        c.transition = t.transition;
        c.bound = *q.bound;
        c.slot = path_slot(SlotKind::kMean, hidden);
        plan_.paths.end_time = std::max(plan_.paths.end_time, c.bound);
        plan_.paths.cumulative.push_back(c);
        return c.slot;
      }
      case Query::RewardPath::kInstant: {
        // A reward's expected rate is a mean, whatever its values.
        const int slot = sample(m, grid_index(*q.bound), SlotKind::kMean);
        plan_.paths.hidden[static_cast<std::size_t>(slot)] = hidden;
        return slot;
      }
      default: {  // kLongRun
        const int slot = long_run(m);
        // A reward's long-run average is a mean, whatever its values.
        plan_.batches.slots[static_cast<std::size_t>(slot)] = SlotKind::kMean;
        plan_.batches.hidden[static_cast<std::size_t>(slot)] = hidden;
        return slot;
      }
    }
  }

  Layout::QuerySlot add_reward(const Query& q) {
    const RewardStructure& reward = *q.reward;
    for (const auto& [m, w] : reward.terms)
      if (m.kind == MeasureKind::kDistribution)
        throw InputError({"--query", 0}, "'" + q.text + "': the reward '" + m.name +
                                             "' is a distribution; a reward is a condition, "
                                             "E[expr] or T(transition)");
    Layout::QuerySlot where;
    where.batch = q.reward_path == Query::RewardPath::kLongRun;
    if (q.reward_path == Query::RewardPath::kReach) {
      PathPlan::RewardUntil r;
      for (const auto& [m, w] : reward.terms) r.terms.push_back(term(m, w));
      r.target = plan_.watched.add(*q.target);
      r.slot = path_slot(SlotKind::kMean);
      plan_.paths.reward_until.push_back(r);
      plan_.paths.has_unbounded = true;
      where.slot = r.slot;
      return where;
    }
    const bool alone = reward.terms.size() == 1 && reward.terms.front().second == 1;
    if (alone) {
      where.slot = term_slot(q, reward.terms.front().first, false);
      return where;
    }
    // A structure of several terms: each term a hidden slot, the structure their weighted sum.
    PathPlan::Sum sum;
    for (const auto& [m, w] : reward.terms) sum.parts.emplace_back(term_slot(q, m, true), w);
    sum.slot = where.batch ? batch_slot(SlotKind::kMean) : path_slot(SlotKind::kMean);
    (where.batch ? plan_.batches.sums : plan_.paths.sums).push_back(sum);
    where.slot = sum.slot;
    return where;
  }

  const Net& net_;
  const SimulationRequest& request_;
  Plan plan_;
  std::vector<std::pair<std::size_t, PathPlan::Sample>> samples_;
};

}  // namespace

Plan make_plan(const Net& net, const SimulationRequest& request) {
  Plan plan = PlanBuilder(net, request).build();
  plan.index = std::make_shared<const FiringIndex>(net);
  return plan;
}

}  // namespace tasknet::analysis::statistical
