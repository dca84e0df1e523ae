#include "tasknet/statistical/simulate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "pieces.hpp"
#include "plan.hpp"
#include "runners.hpp"
#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"
#include "tasknet/statistical/intervals.hpp"

namespace tasknet::analysis {

using namespace statistical;

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Paths are drawn and merged in slices of this many (the stopping rule looks after each slice):
// fixed, so that the paths used never depend on the number of threads.
constexpr std::uint64_t kSlicePaths = 512;
constexpr std::uint64_t kMinPathsBeforeStopping = 2 * kSlicePaths;
constexpr int kMaxRounds = 48;
// Batches are added up to about 1 GiB of their state (a batch keeps its marking and enabled
// transitions, some 16 bytes per place and transition), between 4096 and 65536 of them.
std::size_t max_batches(const Net& net) {
  const std::size_t bytes = 16 * (net.place_count() + net.transition_count()) + 256;
  return std::clamp<std::size_t>((std::size_t{1} << 30) / bytes, 4096, 65536);
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

// ------------------------------------------------------------------------------ estimates

struct Estimator {
  double confidence;
  bool chernoff;  // proportions: the Hoeffding interval of the paths used
  double z() const { return normal_critical(confidence); }

  Estimate proportion(double k, double n, std::uint64_t undecided) const {
    Estimate e;
    e.samples = static_cast<std::uint64_t>(n);
    e.undecided = undecided;
    if (n <= 0) return e;
    e.value = k / n;
    if (chernoff) {
      const double eps = std::sqrt(std::log(2 / (1 - confidence)) / (2 * n));
      e.low = std::max(0.0, e.value - eps);
      e.high = std::min(1.0, (k + static_cast<double>(undecided)) / n + eps);
    } else {
      e.low = wilson_interval(k, n, confidence).low;
      e.high = wilson_interval(k + static_cast<double>(undecided), n, confidence).high;
    }
    return e;
  }

  Estimate mean(const Tally& t) const {
    Estimate e;
    e.samples = static_cast<std::uint64_t>(t.n);
    e.undecided = t.undecided;
    if (t.never > 0) {
      e.value = e.low = e.high = kInfinity;
      e.infinite = true;
      e.samples += t.never;
      return e;
    }
    if (t.n <= 0) return e;
    e.value = t.mean();
    const double half = z() * std::sqrt(t.variance() / t.n);
    e.low = e.value - half;
    e.high = t.undecided > 0 ? kInfinity : e.value + half;  // cut paths: a lower bound
    return e;
  }

  Estimate slot(const Tally& t, SlotKind kind) const {
    if (kind == SlotKind::kProportion) return proportion(t.sum, t.n, t.undecided);
    Estimate e = mean(t);
    if (kind == SlotKind::kFraction) {
      e.low = std::max(0.0, e.low);
      e.high = std::min(1.0, e.high);
    }
    return e;
  }

  // Batch means: one value per batch, Student t with batches − 1 degrees of freedom.
  Estimate batches(const std::vector<double>& values, SlotKind kind) const {
    Estimate e;
    Tally t;
    for (double v : values) t.add(v);
    e.samples = values.size();
    e.value = t.mean();
    const double half =
        student_t_quantile(1 - (1 - confidence) / 2, t.n - 1) * std::sqrt(t.variance() / t.n);
    e.low = e.value - half;
    e.high = e.value + half;
    if (kind != SlotKind::kMean) {
      e.low = std::max(0.0, e.low);
      e.high = std::min(1.0, e.high);
    }
    return e;
  }
};

// Narrow enough: probabilities ± width, other values ± width·max(1, |value|); an infinite mean
// time needs no more paths; undecided paths are not the paths' fault (the horizon's).
bool narrow_enough(const Estimate& e, SlotKind kind, double width) {
  if (e.infinite) return true;
  // With undecided paths the interval's upper end is the horizon's: judge the decided side.
  const double half = e.undecided > 0 ? e.value - e.low : e.half_width();
  const double target = kind == SlotKind::kMean ? width * std::max(1.0, std::fabs(e.value)) : width;
  return half <= target;
}

// The largest half-width over all slots of the paths so far, and whether all are narrow enough.
struct WidthCheck {
  double worst = 0;
  bool narrow = true;
};
WidthCheck check_paths(const Accumulator& acc, const PathPlan& plan, const Estimator& est,
                       double width) {
  WidthCheck w;
  for (std::size_t i = 0; i < plan.slots.size(); ++i) {
    if (plan.hidden[i]) continue;  // a term of a sum: the sum is judged
    const Estimate e = est.slot(acc.tallies[i], plan.slots[i]);
    if (!e.infinite) w.worst = std::max(w.worst, e.half_width());
    w.narrow = w.narrow && narrow_enough(e, plan.slots[i], width);
  }
  for (const Histogram& h : acc.histograms)
    for (const auto& [k, count] : h) {
      const Estimate e = est.proportion(count, static_cast<double>(acc.paths), 0);
      w.worst = std::max(w.worst, e.half_width());
      w.narrow = w.narrow && narrow_enough(e, SlotKind::kProportion, width);
    }
  return w;
}

// ------------------------------------------------------------------------------ paths

// How many paths at most: the fixed number, the Chernoff–Hoeffding bound's, or the limit of the
// sequential rule.
std::uint64_t planned_paths(const SimulationOptions& o) {
  if (o.paths) return *o.paths;
  if (o.bound == WidthBound::kChernoff) return chernoff_hoeffding_paths(o.width, o.confidence);
  return o.max_paths;
}

// Slice `slice` of the transient paths: paths slice·kSlicePaths onwards, `planned` at most.
Accumulator run_slice(TransientPath& path, const PathPlan& plan, const SimulationOptions& o,
                      std::uint64_t slice, std::uint64_t planned,
                      const std::atomic<bool>* stop = nullptr) {
  Accumulator acc;
  acc.tallies.resize(plan.slots.size());
  acc.histograms.resize(plan.histograms);
  const std::uint64_t end = std::min(planned, (slice + 1) * kSlicePaths);
  for (std::uint64_t i = slice * kSlicePaths; i < end; ++i) {
    path.run(o.seed, i, acc);
    if (stop && stop->load(std::memory_order_relaxed)) break;
  }
  return acc;
}

// Remote answers come in rounds: the sequential rule's first asks for this many slices, each
// next one for twice as many.
constexpr std::uint64_t kFirstRemoteSlices = 16;

class PathPhase {
 public:
  PathPhase(const Net& net, const Plan& plan, const SimulationOptions& o, unsigned threads,
            Clock::time_point started)
      : net_(net), plan_(plan), o_(o), threads_(threads), started_(started) {}

  struct Outcome {
    Accumulator total;
    bool narrow = true;
    bool cancelled = false;
    std::string error;
    bool needs_horizon = false;
    std::string method;
  };

  Outcome run(const Estimator& est) {
    Outcome out;
    const bool sequential = !o_.paths && o_.bound == WidthBound::kWilson;
    const std::uint64_t planned = planned_paths(o_);
    slices_ = (planned + kSlicePaths - 1) / kSlicePaths;
    planned_ = planned;
    out.total = empty_accumulator();
    if (o_.remote) {
      run_remote(est, sequential, out);
      out.narrow = check_paths(out.total, plan_.paths, est, o_.width).narrow;
      out.method = method_text(sequential, out.total.paths);
      return out;
    }
    std::vector<std::thread> workers;
    for (unsigned i = 0; i < threads_; ++i) workers.emplace_back([this] { work(); });
    {
      std::unique_lock lock(mutex_);
      auto last_progress = Clock::now();
      while (merged_ < slices_) {
        ready_.wait_for(lock, std::chrono::milliseconds(200),
                        [&] { return !error_.empty() || done_.count(merged_) > 0; });
        if (!error_.empty()) break;
        if (o_.cancel && o_.cancel->load()) {
          out.cancelled = true;
          break;
        }
        bool enough = false;
        while (!enough && done_.count(merged_)) {
          out.total.merge(done_[merged_]);
          done_.erase(merged_++);
          if (sequential && out.total.paths >= kMinPathsBeforeStopping)
            enough = check_paths(out.total, plan_.paths, est, o_.width).narrow;
        }
        ready_.notify_all();  // workers may go further ahead now
        if (o_.progress && Clock::now() - last_progress > std::chrono::milliseconds(500)) {
          last_progress = Clock::now();
          SimulationProgress p{"paths",
                               out.total.paths,
                               out.total.events,
                               0,
                               check_paths(out.total, plan_.paths, est, o_.width).worst,
                               seconds_since(started_)};
          lock.unlock();
          o_.progress(p);
          lock.lock();
        }
        if (enough) break;
      }
      stop_ = true;
      stop_flag_ = true;
      out.error = error_;
      out.needs_horizon = needs_horizon_;
    }
    ready_.notify_all();
    for (std::thread& t : workers) t.join();
    out.narrow = check_paths(out.total, plan_.paths, est, o_.width).narrow;
    out.method = method_text(sequential, out.total.paths);
    return out;
  }

 private:
  Accumulator empty_accumulator() const {
    Accumulator a;
    a.tallies.resize(plan_.paths.slots.size());
    a.histograms.resize(plan_.paths.histograms);
    return a;
  }

  void work() {
    TransientPath path(plan_, o_.horizon, o_.max_path_events);
    const std::uint64_t ahead = 2 * threads_ + 2;  // slices drawn beyond the merged ones
    for (;;) {
      std::uint64_t slice;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return stop_ || next_ < merged_ + ahead; });
        if (stop_ || next_ >= slices_) return;
        slice = next_++;
      }
      Accumulator acc;
      try {
        acc = run_slice(path, plan_.paths, o_, slice, planned_, &stop_flag_);
        if (stop_flag_.load(std::memory_order_relaxed)) return;
      } catch (const SimulationStop& e) {
        std::lock_guard lock(mutex_);
        if (error_.empty()) {
          error_ = e.what();
          needs_horizon_ = e.needs_horizon;
        }
        stop_ = true;
        stop_flag_ = true;
        ready_.notify_all();
        return;
      }
      {
        std::lock_guard lock(mutex_);
        done_.emplace(slice, std::move(acc));
      }
      ready_.notify_all();
    }
  }

  // The slices drawn elsewhere, merged in order with the sequential rule checked after each, as
  // here; rounds of slices until the rule is met or every planned slice is merged.
  void run_remote(const Estimator& est, bool sequential, Outcome& out) {
    std::uint64_t merged = 0;
    for (std::uint64_t round = 0; merged < slices_; ++round) {
      const std::uint64_t want =
          sequential
              ? std::min(slices_ - merged, kFirstRemoteSlices << std::min<std::uint64_t>(round, 20))
              : slices_ - merged;
      std::vector<std::string> pieces;
      for (std::uint64_t i = merged; i < merged + want; ++i) pieces.push_back(path_piece(i));
      const std::vector<std::string> answers = o_.remote(pieces);
      if (answers.size() < pieces.size()) {
        out.cancelled = true;
        return;
      }
      for (const std::string& answer : answers) {
        if (is_error(answer)) {
          const PieceError e = decode_error(answer);
          out.error = e.message;
          out.needs_horizon = e.needs_horizon;
          return;
        }
        out.total.merge(decode_accumulator(answer));
        ++merged;
        if (sequential && out.total.paths >= kMinPathsBeforeStopping &&
            check_paths(out.total, plan_.paths, est, o_.width).narrow)
          return;
      }
      if (o_.progress)
        o_.progress({"paths", out.total.paths, out.total.events, 0,
                     check_paths(out.total, plan_.paths, est, o_.width).worst,
                     seconds_since(started_)});
    }
  }

  std::string method_text(bool sequential, std::uint64_t paths) const {
    const std::string n = std::to_string(paths) + " paths";
    if (o_.paths) return n + " (a fixed number)";
    if (o_.bound == WidthBound::kChernoff)
      return n + ", fixed in advance by the Chernoff–Hoeffding bound for ±" + number_text(o_.width);
    (void)sequential;
    return n + ", added " + std::to_string(kSlicePaths) +
           " at a time until every half-width is at most ±" + number_text(o_.width);
  }

  const Net& net_;
  const Plan& plan_;
  const SimulationOptions& o_;
  unsigned threads_;
  Clock::time_point started_;
  std::uint64_t slices_ = 0, planned_ = 0;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::map<std::uint64_t, Accumulator> done_;
  std::uint64_t next_ = 0, merged_ = 0;
  bool stop_ = false;
  std::atomic<bool> stop_flag_{false};
  std::string error_;
  bool needs_horizon_ = false;
};

// ------------------------------------------------------------------------------ batches

// Runs job(i) for i in [0, n) on `threads` threads; the first SimulationStop's message, if any.
// The calling thread waits, calling `tick` about every 100 ms.
template <class Job>
std::string parallel_for(std::size_t n, unsigned threads, const Job& job,
                         const std::function<void()>& tick) {
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::condition_variable finished;
  std::size_t done = 0;
  std::string error;
  const unsigned workers_wanted = static_cast<unsigned>(std::min<std::size_t>(threads, n));
  std::vector<std::thread> workers;
  for (unsigned w = 0; w < workers_wanted; ++w)
    workers.emplace_back([&] {
      for (std::size_t i; (i = next++) < n;) {
        std::string failure;
        try {
          job(i);
        } catch (const SimulationStop& e) {
          failure = e.what();
          next = n;
        }
        std::lock_guard lock(mutex);
        if (error.empty()) error = failure;
        ++done;
        finished.notify_all();
      }
    });
  {
    std::unique_lock lock(mutex);
    while (done < n && error.empty()) {
      if (finished.wait_for(lock, std::chrono::milliseconds(100),
                            [&] { return done >= n || !error.empty(); }))
        break;
      lock.unlock();
      if (tick) tick();
      lock.lock();
    }
  }
  for (std::thread& t : workers) t.join();
  return error;
}

class BatchPhase {
 public:
  BatchPhase(const Net& net, const Plan& plan, const SimulationOptions& o, unsigned threads,
             Clock::time_point started)
      : net_(net), plan_(plan), o_(o), threads_(threads), started_(started) {}

  struct Outcome {
    std::vector<std::vector<double>> slots;      // [batch][slot]
    std::vector<std::vector<Histogram>> shares;  // [batch][histogram]
    double length = 0, mean_warm_up = 0;
    std::uint64_t events = 0;
    bool narrow = true, cancelled = false;
    std::string error;
  };

  Outcome run(const Estimator& est) {
    if (o_.remote) return run_remote(est);
    Outcome out;
    paths_.clear();
    out.error = add_batches(o_.batches);
    if (!out.error.empty()) return out;
    const double warm_up = mean_warm_up();
    double length = o_.batch_time ? *o_.batch_time : (warm_up > 0 ? 10 * warm_up : 1.0);
    // Each round doubles the batches' length or their number (RoundRule).
    RoundRule rule;
    for (int round = 0;; ++round) {
      length_ = length;
      out.error = parallel_for(
          paths_.size(), threads_, [&](std::size_t i) { paths_[i].observe_until(length); },
          [&] { report("batches"); });
      if (!out.error.empty()) return out;
      out.length = length;
      out.mean_warm_up = mean_warm_up();
      collect(out);
      if (o_.cancel && o_.cancel->load()) {
        out.cancelled = true;
        break;
      }
      const Widest widest = widest_interval(out, est);
      out.narrow = widest.narrow;
      const NextRound next = rule.next(widest, paths_.size(), round, o_, max_batches(net_));
      if (next == NextRound::kStop) break;
      if (next == NextRound::kLonger) {
        length *= 2;
      } else if (out.error = add_batches(paths_.size()); !out.error.empty()) {
        return out;
      }
    }
    return out;
  }

 private:
  // `count` more batches, each started from its own stream and warmed up.
  std::string add_batches(std::size_t count) {
    const std::size_t first = paths_.size();
    for (std::size_t i = 0; i < count; ++i) paths_.emplace_back(plan_);
    return parallel_for(
        count, threads_,
        [&](std::size_t i) {
          paths_[first + i].start(o_.seed, first + i);
          paths_[first + i].warm_up(o_.warm_up_events, o_.warm_up_time);
        },
        [&] { report("batches: warming up"); });
  }

  double mean_warm_up() const {
    double sum = 0;
    for (const BatchPath& p : paths_) sum += p.warm_up_time();
    return paths_.empty() ? 0 : sum / static_cast<double>(paths_.size());
  }

  // run() with the batches drawn elsewhere: each round's pieces replay a batch from its start
  // through every length it has been observed until here (the same calls, so the same values),
  // the warm-ups first; the rounds decide as run() does.
  Outcome run_remote(const Estimator& est) {
    Outcome out;
    std::vector<std::size_t> joined(o_.batches, 0);  // the round each batch joined in
    std::vector<double> lengths;                     // each round's length
    std::vector<BatchAnswer> answers;
    if (!ask(joined, lengths, answers, out)) return out;  // the warm-ups
    const double warm_up = mean_warm_up(answers);
    double length = o_.batch_time ? *o_.batch_time : (warm_up > 0 ? 10 * warm_up : 1.0);
    RoundRule rule;
    for (int round = 0;; ++round) {
      lengths.push_back(length);
      if (!ask(joined, lengths, answers, out)) return out;
      out.length = length;
      out.mean_warm_up = mean_warm_up(answers);
      out.slots.clear();
      out.shares.clear();
      out.events = 0;
      for (const BatchAnswer& a : answers) {
        out.slots.push_back(a.slots);
        out.shares.push_back(a.shares);
        out.events += a.events;
      }
      const Widest widest = widest_interval(out, est);
      out.narrow = widest.narrow;
      const NextRound next = rule.next(widest, joined.size(), round, o_, max_batches(net_));
      if (next == NextRound::kStop) break;
      if (next == NextRound::kLonger)
        length *= 2;
      else
        joined.resize(joined.size() * 2, lengths.size());  // from the next round on
    }
    return out;
  }

  // One round of remote pieces, a batch each; false (the outcome says why) when they stopped.
  bool ask(const std::vector<std::size_t>& joined, const std::vector<double>& lengths,
           std::vector<BatchAnswer>& answers, Outcome& out) {
    std::vector<std::string> pieces;
    for (std::size_t i = 0; i < joined.size(); ++i)
      pieces.push_back(batch_piece(
          i, std::vector<double>(
                 lengths.begin() + static_cast<std::ptrdiff_t>(std::min(joined[i], lengths.size())),
                 lengths.end())));
    const std::vector<std::string> texts = o_.remote(pieces);
    if (texts.size() < pieces.size()) {
      out.cancelled = true;
      return false;
    }
    answers.clear();
    for (const std::string& t : texts) {
      if (is_error(t)) {
        out.error = decode_error(t).message;
        return false;
      }
      answers.push_back(decode_batch(t));
    }
    if (o_.progress) {
      std::uint64_t events = 0;
      for (const BatchAnswer& a : answers) events += a.events;
      o_.progress({"batches", answers.size(), events, lengths.empty() ? 0 : lengths.back(), 0,
                   seconds_since(started_)});
    }
    return true;
  }

  static double mean_warm_up(const std::vector<BatchAnswer>& answers) {
    double sum = 0;
    for (const BatchAnswer& a : answers) sum += a.warm_up_time;
    return answers.empty() ? 0 : sum / static_cast<double>(answers.size());
  }

  // The interval furthest from narrow enough: which one, and the spread of its batches.
  struct Widest {
    bool narrow = true;
    std::string key;
    double ratio = 0, spread = 0;
  };
  // After a round: stop (narrow enough, a fixed length, or the last round), double the number of
  // batches (doubling their length did not shrink the widest interval's spread: the batches end in
  // different closed classes, or the chain ends), or double their length.
  enum class NextRound { kStop, kMoreBatches, kLonger };
  struct RoundRule {
    Widest last;
    bool lengthened = false;
    NextRound next(const Widest& widest, std::size_t batches, int round, const SimulationOptions& o,
                   std::size_t most) {
      if (o.batch_time || widest.narrow || round == kMaxRounds) return NextRound::kStop;
      const bool stuck = lengthened && widest.key == last.key && widest.spread > 0.67 * last.spread;
      last = widest;
      lengthened = !(stuck && batches * 2 <= most);
      return lengthened ? NextRound::kLonger : NextRound::kMoreBatches;
    }
  };

  Widest widest_interval(const Outcome& out, const Estimator& est) const {
    Widest w;
    auto consider = [&](const std::string& key, const std::vector<double>& values, SlotKind kind) {
      const Estimate e = est.batches(values, kind);
      w.narrow = w.narrow && narrow_enough(e, kind, o_.width);
      const double target =
          kind == SlotKind::kMean ? o_.width * std::max(1.0, std::fabs(e.value)) : o_.width;
      if (e.half_width() / target <= w.ratio) return;
      Tally t;
      for (double v : values) t.add(v);
      w.ratio = e.half_width() / target;
      w.key = key;
      w.spread = t.variance();
    };
    for (std::size_t s = 0; s < plan_.batches.slots.size(); ++s) {
      if (plan_.batches.hidden[s]) continue;
      std::vector<double> v;
      for (const auto& b : out.slots) v.push_back(b[s]);
      consider("slot " + std::to_string(s), v, plan_.batches.slots[s]);
    }
    for (std::size_t h = 0; h < plan_.batches.histograms; ++h)
      for (const auto& [k, values] : histogram_rows(out, h))
        consider("histogram " + std::to_string(h) + " " + std::to_string(k), values,
                 SlotKind::kProportion);
    return w;
  }

  void collect(Outcome& out) const {
    out.slots.assign(paths_.size(), {});
    out.shares.assign(paths_.size(), {});
    out.events = 0;
    for (std::size_t i = 0; i < paths_.size(); ++i) {
      paths_[i].averages(out.slots[i], out.shares[i]);
      out.events += paths_[i].events();
    }
  }

  void report(const char* phase) {
    if (!o_.progress || Clock::now() - last_progress_ < std::chrono::milliseconds(500)) return;
    last_progress_ = Clock::now();
    std::uint64_t events = 0;
    for (const BatchPath& p : paths_)
      events += p.events();  // racy reads of a counter: display only
    o_.progress({phase, paths_.size(), events, length_, 0, seconds_since(started_)});
  }

 public:
  // Per value of histogram h: its share in every batch (0 where a batch never saw it).
  static std::map<long long, std::vector<double>> histogram_rows(const Outcome& out,
                                                                 std::size_t h) {
    std::map<long long, std::vector<double>> rows;
    for (const auto& batch : out.shares)
      for (const auto& [k, w] : batch[h]) rows[k];
    for (auto& [k, values] : rows)
      for (const auto& batch : out.shares) {
        const auto it = batch[h].find(k);
        values.push_back(it == batch[h].end() ? 0.0 : it->second);
      }
    return rows;
  }

 private:
  const Net& net_;
  const Plan& plan_;
  const SimulationOptions& o_;
  unsigned threads_;
  Clock::time_point started_;
  std::vector<BatchPath> paths_;
  double length_ = 0;
  Clock::time_point last_progress_ = Clock::now();
};

// ------------------------------------------------------------------------------ results

void fill_measures(const Net& net, const SimulationRequest& request, const Plan& plan,
                   const PathPhase::Outcome* paths, const BatchPhase::Outcome* batches,
                   const Estimator& est, SimulationResult& r) {
  (void)net;
  for (std::size_t m = 0; m < request.measures.size(); ++m) {
    SimulatedMeasure out;
    out.measure = request.measures[m];
    const Layout::MeasureSlots& slots = plan.layout.measures[m];
    if (out.measure.kind != MeasureKind::kDistribution) {
      if (paths && !slots.transient.empty()) {
        out.transient.emplace_back();
        for (int s : slots.transient)
          out.transient[0].push_back(est.slot(paths->total.tallies[static_cast<std::size_t>(s)],
                                              plan.paths.slots[static_cast<std::size_t>(s)]));
      }
      if (paths && slots.average >= 0)
        out.average = est.slot(paths->total.tallies[static_cast<std::size_t>(slots.average)],
                               plan.paths.slots[static_cast<std::size_t>(slots.average)]);
      if (batches && slots.steady >= 0) {
        std::vector<double> v;
        for (const auto& b : batches->slots) v.push_back(b[static_cast<std::size_t>(slots.steady)]);
        out.steady.push_back(
            est.batches(v, plan.batches.slots[static_cast<std::size_t>(slots.steady)]));
      }
      r.measures.push_back(std::move(out));
      continue;
    }
    // A distribution: one row per value seen anywhere.
    std::set<long long> ks;
    if (paths)
      for (int h : slots.transient_histogram)
        for (const auto& [k, c] : paths->total.histograms[static_cast<std::size_t>(h)])
          ks.insert(k);
    std::map<long long, std::vector<double>> steady_rows;
    if (batches && slots.steady_histogram >= 0) {
      steady_rows =
          BatchPhase::histogram_rows(*batches, static_cast<std::size_t>(slots.steady_histogram));
      for (const auto& [k, v] : steady_rows) ks.insert(k);
    }
    for (long long k : ks) {
      out.values.push_back(k);
      if (paths && !slots.transient_histogram.empty()) {
        std::vector<Estimate> row;
        for (int h : slots.transient_histogram) {
          const Histogram& hist = paths->total.histograms[static_cast<std::size_t>(h)];
          const auto it = hist.find(k);
          row.push_back(est.proportion(it == hist.end() ? 0.0 : it->second,
                                       static_cast<double>(paths->total.paths), 0));
        }
        out.transient.push_back(std::move(row));
      }
      if (batches && slots.steady_histogram >= 0) {
        const auto it = steady_rows.find(k);
        out.steady.push_back(est.batches(
            it == steady_rows.end() ? std::vector<double>(batches->slots.size(), 0.0) : it->second,
            SlotKind::kProportion));
      }
    }
    r.measures.push_back(std::move(out));
  }
}

void fill_queries(const SimulationRequest& request, const Plan& plan,
                  const PathPhase::Outcome* paths, const BatchPhase::Outcome* batches,
                  const Estimator& est, SimulationResult& r) {
  for (std::size_t q = 0; q < request.queries.size(); ++q) {
    SimulatedQuery out;
    out.query = request.queries[q];
    const Layout::QuerySlot& where = plan.layout.queries[q];
    const auto slot = static_cast<std::size_t>(where.slot);
    if (where.batch && batches) {
      std::vector<double> v;
      for (const auto& b : batches->slots) v.push_back(b[slot]);
      out.estimate = est.batches(v, plan.batches.slots[slot]);
      out.interval = "batch means (Student t)";
    } else if (!where.batch && paths) {
      out.estimate = est.slot(paths->total.tallies[slot], plan.paths.slots[slot]);
      out.interval = plan.paths.slots[slot] == SlotKind::kProportion
                         ? (est.chernoff ? "Chernoff–Hoeffding" : "Wilson")
                         : "normal approximation";
    }
    // A comparison holds when the whole interval is on its side, fails when the whole interval is
    // on the other; otherwise these paths cannot tell.
    if (out.query.compare != Query::Compare::kNone) {
      const bool low = compare_holds(out.query, out.estimate.low);
      const bool high = compare_holds(out.query, out.estimate.high);
      if (low == high) out.holds = low;
    }
    r.queries.push_back(std::move(out));
  }
}

}  // namespace

void check_simulation_options(const SimulationOptions& o) {
  if (!(o.confidence > 0 && o.confidence < 1))
    throw InputError({"--confidence", 0}, "must be a number in (0, 1), such as 0.99; not " +
                                              format_double(o.confidence));
  if (!(o.width > 0 && o.width < 1))
    throw InputError({"--width", 0},
                     "must be a number in (0, 1), such as 0.001; not " + format_double(o.width));
  if (o.paths && *o.paths == 0) throw InputError({"--paths", 0}, "must be at least 1");
  if (o.horizon && !(std::isfinite(*o.horizon) && *o.horizon > 0))
    throw InputError({"--horizon", 0},
                     "must be a finite time > 0; not " + format_double(*o.horizon));
  if (o.batches < 2)
    throw InputError({"--batches", 0}, "must be at least 2 (an interval needs two batches)");
  if (o.warm_up_time && !(std::isfinite(*o.warm_up_time) && *o.warm_up_time >= 0))
    throw InputError({"--warm-up", 0},
                     "must be a finite time >= 0; not " + format_double(*o.warm_up_time));
  if (o.batch_time && !(std::isfinite(*o.batch_time) && *o.batch_time > 0))
    throw InputError({"--batch-time", 0},
                     "must be a finite time > 0; not " + format_double(*o.batch_time));
  if (o.max_path_events == 0) throw InputError({"--max-path-events", 0}, "must be at least 1");
}

SimulationResult simulate(const Net& net, const SimulationRequest& request,
                          const SimulationOptions& options) {
  check_simulation_options(options);
  const Clock::time_point started = Clock::now();
  const Plan plan = make_plan(net, request);
  SimulationResult r;
  r.confidence = options.confidence;
  r.threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  const Estimator est{options.confidence, options.bound == WidthBound::kChernoff};
  std::optional<PathPhase::Outcome> paths;
  std::optional<BatchPhase::Outcome> batches;
  if (!plan.paths.empty()) {
    paths = PathPhase(net, plan, options, r.threads, started).run(est);
    r.paths = paths->total.paths;
    r.events += paths->total.events;
    r.path_method = paths->method;
    r.width_reached = paths->narrow;
    r.cancelled = paths->cancelled;
    r.error = paths->error;
    r.needs_horizon = paths->needs_horizon;
  }
  if (!plan.batches.empty() && r.error.empty() && !r.cancelled) {
    batches = BatchPhase(net, plan, options, r.threads, started).run(est);
    r.batches = static_cast<unsigned>(batches->slots.size());
    r.batch_time = batches->length;
    r.mean_warm_up = batches->mean_warm_up;
    r.events += batches->events;
    r.width_reached = r.width_reached && batches->narrow;
    r.cancelled = batches->cancelled;
    r.error = batches->error;
    r.batch_method = "batch means over " + std::to_string(r.batches) +
                     " independent paths (Student t, " + std::to_string(r.batches - 1) +
                     " degrees of freedom), each observed for " + number_text(batches->length) +
                     " after a warm-up of " +
                     (options.warm_up_time ? number_text(*options.warm_up_time)
                                           : std::to_string(options.warm_up_events) + " firings") +
                     " (" + number_text(batches->mean_warm_up) + " on average)";
  }
  r.seconds = seconds_since(started);
  if (!r.error.empty()) return r;
  fill_measures(net, request, plan, paths ? &*paths : nullptr, batches ? &*batches : nullptr, est,
                r);
  fill_queries(request, plan, paths ? &*paths : nullptr, batches ? &*batches : nullptr, est, r);
  return r;
}

struct SimulationPieces::State {
  const Net& net;
  Plan plan;
  SimulationOptions options;
  std::uint64_t planned;
};

SimulationPieces::SimulationPieces(const Net& net, const SimulationRequest& request,
                                   const SimulationOptions& options) {
  check_simulation_options(options);
  SimulationOptions own = options;
  own.remote = nullptr;
  own.progress = nullptr;
  own.cancel = nullptr;
  state_.reset(new State{net, make_plan(net, request), own, planned_paths(options)});
}

SimulationPieces::~SimulationPieces() = default;

std::string SimulationPieces::run(const std::string& piece) const {
  const State& s = *state_;
  std::istringstream in(piece);
  std::string kind;
  std::uint64_t index = 0;
  in >> kind >> index;
  if (!in || (kind != "paths" && kind != "batch"))
    throw InputError({"--slurm-task", 0}, "'" + piece + "' is not a piece of a simulation");
  try {
    if (kind == "paths") {
      TransientPath path(s.plan, s.options.horizon, s.options.max_path_events);
      return encode(run_slice(path, s.plan.paths, s.options, index, s.planned));
    }
    BatchPath batch(s.plan);
    batch.start(s.options.seed, index);
    batch.warm_up(s.options.warm_up_events, s.options.warm_up_time);
    for (std::string length; in >> length;)
      batch.observe_until(std::strtod(length.c_str(), nullptr));
    BatchAnswer a;
    a.warm_up_time = batch.warm_up_time();
    a.events = batch.events();
    batch.averages(a.slots, a.shares);
    return encode(a);
  } catch (const SimulationStop& e) {
    return encode(PieceError{e.what(), e.needs_horizon});
  }
}

}  // namespace tasknet::analysis
