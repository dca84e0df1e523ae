#pragma once
// The reachability graph of a net. Two firing rules:
//  - GSPN: immediate transitions pre-empt exponential ones; among enabled immediates only those of
//    the highest priority may fire (chosen by weight); a marking with an enabled immediate is
//    vanishing, otherwise tangible; a tangible marking with nothing enabled is a deadlock.
//  - P/T (untimed): every locally enabled transition may fire; timing and priorities are ignored.
//    This is the Model Checking Contest's rule.
// Markings are stored bit-packed or, in a wide net whose markings mark few of its places, as the
// list of their marked places (MarkingStore); successor lists are stored in the order of the
// firing transitions' indices, so the transition of an edge is recovered from its source marking
// instead of being stored.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "tasknet/analysis/detail/mapped_array.hpp"
#include "tasknet/analysis/net.hpp"
#include "tasknet/analysis/sparse.hpp"

namespace tasknet::analysis {

using StateIndex = std::uint32_t;
inline constexpr StateIndex kNoState = 0xFFFFFFFFu;

enum class StateKind : std::uint8_t { kTangible, kVanishing, kDeadlock };
enum class FiringRule { kGspn, kPlaceTransition };

// How the immediate transitions of a vanishing marking are explored (GSPN rule).
//  - kAll: every enabled immediate transition of the highest priority P, as the definition says.
//  - kOneOrder: only one group of them. Until no transition of priority P or higher is enabled,
//    only such transitions fire; two enabled ones are in one group when what may follow them
//    until then (transitions of priority ≥ P whose input, test or inhibitor places something
//    that may follow changes) can touch the same places — one changing a place the other reads
//    or changes. Groups apart fire without affecting one another, so the tangible markings a
//    vanishing marking leads to, their probabilities and the expected firings of every immediate
//    transition do not depend on which group fires first. The vanishing markings of the other
//    orders are never visited.
enum class Interleavings { kAll, kOneOrder };

struct ExplorationProgress {
  std::uint64_t states = 0;
  std::uint64_t edges = 0;
  std::uint64_t frontier = 0;  // discovered but not yet expanded
  double seconds = 0;
  std::size_t bytes = 0;
  std::uint64_t tangible = 0;  // of the expanded states: tangible ones and deadlocks
};

class Symmetry;

// How markings are kept.
//  - kBitPacked: every place a field as wide as its count needs: a marking costs the whole net.
//  - kMarkedPlaces: the marked places and their counts, one word each, so a marking costs its
//    marked places, not the net: 300,000 places in a chain take 8 bytes, not 37 KB. A net whose
//    every transition puts back as many tokens as it takes has as many slots as tokens; in other
//    nets the slots are doubled when a marking needs more (one state at a time: such a net is
//    explored on one thread), and past a quarter of the packed words the fields take over.
//  - kAutomatic: marked places where that takes at most a quarter of the bit-packed words.
enum class MarkingStore { kAutomatic, kBitPacked, kMarkedPlaces };

struct ExplorationOptions {
  FiringRule rule = FiringRule::kGspn;
  std::uint64_t max_states = 0;  // 0: no limit
  // Stop (kMemoryLimit) once the markings, their index and edges take more bytes (0: no limit).
  std::size_t max_bytes = 0;
  std::function<void(const ExplorationProgress&)> progress;  // called about twice a second
  const std::atomic<bool>* cancel = nullptr;
  // Keep one canonical marking per orbit of this group (symmetry.hpp). Used only where the
  // reduction is exact: a net whose places are all structurally bounded.
  std::shared_ptr<const Symmetry> symmetry;
  // Threads of the exploration (0: one per core). The states are numbered the same on any
  // number; a net with a place that is not structurally bounded is explored on one.
  unsigned threads = 0;
  Interleavings interleavings = Interleavings::kAll;
  MarkingStore store = MarkingStore::kAutomatic;
};

// Layout of packed markings, a fixed number of words each.
//  - Bit-packed: each place gets a field as wide as the largest count seen.
//  - Marked places (MarkingStore::kMarkedPlaces): one word per slot, (place << 32 | count) for
//    each marked place in increasing place order, then empty slots (all ones): one layout per
//    marking, so equal markings are equal words.
class MarkingCodec {
 public:
  MarkingCodec() = default;
  explicit MarkingCodec(std::vector<std::uint8_t> widths);
  // The marked-places layout for markings of at most `slots` marked places.
  static MarkingCodec marked_places(std::size_t places, std::size_t slots);

  std::size_t words() const { return words_; }
  std::size_t places() const { return widths_.size(); }
  bool lists_marked_places() const { return listed_; }
  std::uint8_t width(PlaceIndex p) const { return widths_[p]; }
  Tokens max_value(PlaceIndex p) const { return listed_ ? kMaxListed : limits_[p]; }
  const std::vector<std::uint8_t>& widths() const { return widths_; }

  Tokens get(const std::uint64_t* packed, PlaceIndex p) const {
    if (listed_) return get_listed(packed, p);
    return static_cast<Tokens>((packed[word_[p]] >> shift_[p]) & mask_[p]);
  }
  // With the marked-places layout, a new marked place needs an empty slot: a firing lowers its
  // counts before it raises others (FiringPolicy's changes are in that order).
  void set(std::uint64_t* packed, PlaceIndex p, Tokens value) const {
    if (listed_) return set_listed(packed, p, value);
    std::uint64_t& w = packed[word_[p]];
    w = (w & ~(mask_[p] << shift_[p])) | (std::uint64_t{value} << shift_[p]);
  }
  void encode(const Tokens* marking, std::uint64_t* packed) const;
  void decode(const std::uint64_t* packed, Tokens* marking) const;
  // Whether marking `a` holds at least the tokens of `b` in every place; `more` is then the
  // first place where it holds more (none when they are equal). Words that are equal are
  // skipped whole.
  bool covers(const std::uint64_t* a, const std::uint64_t* b,
              std::optional<PlaceIndex>& more) const;

  static constexpr std::uint64_t kEmptySlot = ~std::uint64_t{0};

 private:
  static constexpr Tokens kMaxListed = 0xFFFFFFFFu;
  Tokens get_listed(const std::uint64_t* packed, PlaceIndex p) const;
  void set_listed(std::uint64_t* packed, PlaceIndex p, Tokens value) const;

  bool listed_ = false;
  std::vector<std::uint8_t> widths_;
  std::vector<std::uint32_t> word_;
  std::vector<PlaceIndex> word_start_;  // per word (+1): its first place
  std::vector<std::uint8_t> shift_;
  std::vector<std::uint64_t> mask_;
  std::vector<Tokens> limits_;
  std::size_t words_ = 0;
};

// Decodes packed markings one after another into one buffer. With the marked-places layout a
// decode clears only the places the previous marking held, so it costs the marking's tokens, not
// the net's places; marked() then lists the marked places.
class MarkingBuffer {
 public:
  explicit MarkingBuffer(const MarkingCodec& codec);
  // `codec` has the layout the buffer was made for.
  void decode(const MarkingCodec& codec, const std::uint64_t* packed);
  const Tokens* data() const { return tokens_.data(); }
  const std::vector<Tokens>& tokens() const { return tokens_; }
  // The marked places, in increasing order; only with the marked-places layout.
  std::span<const PlaceIndex> marked() const { return marked_; }
  bool lists_marked_places() const { return listed_; }
  std::uint64_t token_sum() const;

 private:
  bool listed_;
  std::vector<Tokens> tokens_;
  std::vector<PlaceIndex> marked_;
};

// The transitions that may fire in a marking under a firing rule, in index order.
class FiringPolicy {
 public:
  FiringPolicy(const Net& net, FiringRule rule, Interleavings interleavings = Interleavings::kAll);
  // Appends the transitions that may fire in m; returns true when m is vanishing (GSPN rule).
  bool enabled(const Tokens* m, std::vector<TransitionIndex>& out) const;
  // The same; with the marked-places layout only the transitions its marked places watch are
  // looked at.
  bool enabled(const MarkingBuffer& m, std::vector<TransitionIndex>& out) const;
  // The rate (exponential) or weight (immediate) with which t leaves marking m.
  double intensity(TransitionIndex t, const Tokens* m) const;
  FiringRule rule() const { return rule_; }
  Interleavings interleavings() const { return interleavings_; }
  const Net& net() const { return *net_; }

  using Compiled = Net::Compiled;
  const Compiled& compiled(TransitionIndex t) const { return net_->compiled(t); }
  // The net's changes per transition (Compiled's delta ranges), removals first: a marking kept
  // as its list of marked places then never holds more of them during a firing than before and
  // after it.
  std::span<const PlaceIndex> delta_places() const { return delta_place_; }
  std::span<const std::int64_t> delta_tokens() const { return delta_tokens_; }

 private:
  bool locally_enabled(TransitionIndex t, const Tokens* m) const {
    return net_->locally_enabled(t, m);
  }
  bool enabled_by_scan(const Tokens* m, std::vector<TransitionIndex>& out) const;
  bool keep_highest_immediates(std::vector<TransitionIndex>& out, std::size_t start) const;
  void build_watch_lists(const Net& net);
  void order_removals_first(const Net& net);
  void build_dependencies(const Net& net);
  void keep_one_group(std::vector<TransitionIndex>& out, std::size_t start) const;

  const Net* net_;
  std::vector<PlaceIndex> delta_place_;
  std::vector<std::int64_t> delta_tokens_;
  FiringRule rule_;
  Interleavings interleavings_;
  // kOneOrder: per priority level (highest first) and pair of immediate transitions (by their
  // position in immediates_by_priority_), whether they may interfere (a bit matrix per level).
  static constexpr std::uint32_t kNotImmediate = 0xFFFFFFFFu;
  std::vector<std::uint32_t> immediate_index_;
  std::vector<int> level_priority_;
  std::size_t pair_words_ = 0;
  std::vector<std::uint64_t> interferes_;
  std::vector<TransitionIndex> immediates_by_priority_;  // highest priority first
  std::vector<TransitionIndex> timed_;
  // Large nets: each transition that may fire is watched by one place it needs (an action or
  // task place where it has one: rarely marked), so that a marking checks only the transitions
  // of its marked places instead of every transition.
  bool indexed_ = false;
  std::vector<PlaceIndex> watch_place_;     // places watching at least one transition
  std::vector<std::uint32_t> watch_entry_;  // per place: its entry in watch_place_, or ~0
  std::vector<std::uint32_t> watch_start_;  // per entry of watch_place_ (+1): into watched_
  std::vector<TransitionIndex> watched_;
  std::vector<TransitionIndex> unwatched_;    // those that need no token
  std::vector<std::uint8_t> gspn_immediate_;  // per transition
};

class StateSpace {
 public:
  StateSpace() = default;
  StateSpace(StateSpace&&) = default;
  StateSpace& operator=(StateSpace&&) = default;

  const Net& net() const { return *net_; }
  FiringRule rule() const { return rule_; }
  std::size_t size() const { return kinds_.size(); }
  std::uint64_t edge_count() const { return edge_count_; }
  std::size_t tangible_count() const { return tangible_; }
  std::size_t vanishing_count() const { return size() - tangible_; }
  std::size_t deadlock_count() const { return deadlocks_; }
  StateIndex initial() const { return 0; }

  StateKind kind(StateIndex s) const { return static_cast<StateKind>(kinds_[s]); }
  Marking marking(StateIndex s) const;
  void marking(StateIndex s, Tokens* out) const { codec_.decode(packed(s), out); }
  // Into a buffer that decodes markings one after another (cheaper in a wide net).
  void marking(StateIndex s, MarkingBuffer& out) const { out.decode(codec_, packed(s)); }
  Tokens tokens(StateIndex s, PlaceIndex p) const { return codec_.get(packed(s), p); }
  std::optional<StateIndex> find(const Marking& m) const;

  bool has_edges() const { return row_start_ != nullptr; }
  std::span<const StateIndex> successors(StateIndex s) const {
    return {targets_->data() + (*row_start_)[s], targets_->data() + (*row_start_)[s + 1]};
  }
  std::span<const std::uint64_t> row_starts() const {
    return {row_start_->data(), row_start_->size()};
  }
  std::span<const StateIndex> targets() const { return {targets_->data(), targets_->size()}; }
  // The successor lists as shareable arrays (a CTMC without vanishing markings uses them as the
  // structure of its generator).
  std::shared_ptr<const RowStarts> shared_row_starts() const { return row_start_; }
  std::shared_ptr<const Columns> shared_targets() const { return targets_; }
  // Transitions that fire from s, aligned with successors(s).
  std::vector<TransitionIndex> firing_transitions(StateIndex s) const;
  // The same into caller-owned buffers (no allocation in loops over all states).
  void firing_transitions(StateIndex s, std::vector<Tokens>& marking,
                          std::vector<TransitionIndex>& out) const;
  void firing_transitions(StateIndex s, MarkingBuffer& marking,
                          std::vector<TransitionIndex>& out) const;

  // Shortest firing sequence from the initial marking (breadth-first tree).
  StateIndex parent(StateIndex s) const { return parent_[s]; }
  std::vector<TransitionIndex> path_to(StateIndex s) const;

  const std::vector<Tokens>& max_tokens_per_place() const { return max_per_place_; }
  // Per transition: whether it fires on some edge of the graph.
  const std::vector<bool>& transitions_fired() const { return fired_; }
  std::uint64_t max_tokens_per_marking() const { return max_per_marking_; }
  const MarkingCodec& codec() const { return codec_; }
  const FiringPolicy& policy() const { return policy_.value(); }
  // How the immediate transitions of vanishing markings were explored.
  Interleavings interleavings() const {
    return policy_ ? policy_->interleavings() : Interleavings::kAll;
  }

  // Symmetry reduction: the group whose orbits the states are (null: every marking is a state),
  // how many markings and tangible markings the states stand for, or why the requested group was
  // not used.
  const Symmetry* symmetry() const { return symmetry_.get(); }
  double represented_markings() const { return represented_; }
  double represented_tangible() const { return represented_tangible_; }
  const std::string& symmetry_refusal() const { return symmetry_refusal_; }

  std::size_t memory_bytes() const;
  // Drops the marking → state index; find() then returns nothing.
  void release_index() { table_.release(); }
  // Drops the graph's hold on its successor lists (a CTMC sharing them keeps them alive);
  // markings stay available.
  void release_edges();

 private:
  friend class Explorer;
  std::vector<TransitionIndex> path_through_orbits(const std::vector<StateIndex>& chain) const;
  bool successor(const std::uint64_t* from, const Tokens* m, TransitionIndex t,
                 std::uint64_t* next) const;
  const std::uint64_t* packed(StateIndex s) const {
    return packed_.data() + std::size_t{s} * codec_.words();
  }

  const Net* net_ = nullptr;
  FiringRule rule_ = FiringRule::kGspn;
  std::optional<FiringPolicy> policy_;
  MarkingCodec codec_;
  detail::MappedArray<std::uint64_t> packed_;
  detail::MappedArray<std::uint8_t> kinds_;
  detail::MappedArray<StateIndex> parent_;
  std::shared_ptr<RowStarts> row_start_;
  std::shared_ptr<Columns> targets_;
  // Open addressing; an entry is (hash tag << 32 | state index), empty when the index is kNoState.
  detail::MappedArray<std::uint64_t> table_;
  std::uint64_t edge_count_ = 0;
  std::size_t tangible_ = 0;
  std::shared_ptr<const Symmetry> symmetry_;
  double represented_ = 0, represented_tangible_ = 0;
  std::string symmetry_refusal_;
  std::size_t deadlocks_ = 0;
  std::vector<Tokens> max_per_place_;
  std::vector<bool> fired_;
  std::uint64_t max_per_marking_ = 0;
};

struct UnboundedWitness {
  PlaceIndex place = 0;                 // a place that grows without bound
  std::vector<TransitionIndex> prefix;  // from the initial marking to the smaller marking
  std::vector<TransitionIndex> pump;    // repeating it adds tokens and removes none
};

enum class ExplorationStatus { kComplete, kUnbounded, kCancelled, kLimitReached, kMemoryLimit };

struct ExplorationResult {
  ExplorationStatus status = ExplorationStatus::kComplete;
  StateSpace graph;  // complete only when status is kComplete
  std::optional<UnboundedWitness> unbounded;
  double seconds = 0;
};

// A default for ExplorationOptions::max_bytes: three quarters of the machine's memory, or half
// of the process's address-space or data limit (ulimit -v / -d) where that is lower (the arrays
// reserve more address space than they fill).
std::size_t automatic_memory_budget();

// The net must outlive the result.
ExplorationResult explore(const Net& net, const ExplorationOptions& options = {});

}  // namespace tasknet::analysis
