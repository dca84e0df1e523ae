#pragma once
// The net: an immutable value, built once by NetBuilder (which validates it). The marking is a
// separate value (Marking); nothing in a Net changes while it is analysed or executed.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "tasknet/analysis/label.hpp"
#include "tasknet/core/diagnostic.hpp"

namespace tasknet::analysis {

using PlaceIndex = std::uint32_t;
using TransitionIndex = std::uint32_t;
using Tokens = std::uint32_t;
using Marking = std::vector<Tokens>;

struct Arc {
  PlaceIndex place = 0;
  Tokens multiplicity = 1;
  friend bool operator==(const Arc&, const Arc&) = default;
};

enum class Timing { kExponential, kImmediate };
// Single-server: the rate is λ whatever the enabling degree; infinite-server: λ·degree.
enum class Server { kSingle, kInfinite };

struct Place {
  std::string id;     // unique; what arcs and measures refer to
  std::string label;  // thesis label (defaults to id); decides the place kind
  PlaceLabel parsed;
  Tokens initial = 0;
  SourceLocation origin;
};

struct Transition {
  std::string id;
  std::string label;
  Timing timing = Timing::kExponential;
  double rate = 1.0;  // exponential only
  Server server = Server::kSingle;
  double weight = 1.0;  // immediate only; weight 0 means the transition never fires
  int priority = 0;     // immediate only; higher fires first
  // Immediate only: the name of the decision this transition is an alternative of (empty: none).
  // The weights decide the choice as usual; `tasknet optimise` leaves the choice among a
  // decision's enabled alternatives open and finds the best one (docs/optimise.md).
  std::string decision;
  std::vector<Arc> inputs;      // consumed
  std::vector<Arc> outputs;     // produced
  std::vector<Arc> inhibitors;  // enabled only while #p < multiplicity
  std::vector<Arc> tests;       // read arcs: need #p >= multiplicity, consume nothing
  SourceLocation origin;

  bool immediate() const { return timing == Timing::kImmediate; }
};

class Net {
 public:
  Net() = default;

  const std::string& name() const { return name_; }
  std::span<const Place> places() const { return places_; }
  std::span<const Transition> transitions() const { return transitions_; }
  const Place& place(PlaceIndex p) const { return places_[p]; }
  const Transition& transition(TransitionIndex t) const { return transitions_[t]; }
  std::size_t place_count() const { return places_.size(); }
  std::size_t transition_count() const { return transitions_.size(); }

  std::optional<PlaceIndex> find_place(std::string_view id) const;
  std::optional<TransitionIndex> find_transition(std::string_view id) const;
  Marking initial_marking() const;

  bool has_immediate_transitions() const;
  bool has_inhibitor_arcs() const;

  // The firing rule, compiled when the net is built: the one definition of enabling, intensity
  // and firing that the state space, the statistical engine, the GSPN world and the executor use.
  //
  // True when transition t may fire in marking m, ignoring priorities and other transitions:
  // every input and test place holds its multiplicity, every inhibitor place holds fewer.
  bool locally_enabled(TransitionIndex t, const Tokens* m) const;
  bool locally_enabled(TransitionIndex t, const Marking& m) const {
    return locally_enabled(t, m.data());
  }
  // Enabling degree (how many times t could fire concurrently); 0 when not enabled.
  Tokens enabling_degree(TransitionIndex t, const Tokens* m) const;
  Tokens enabling_degree(TransitionIndex t, const Marking& m) const {
    return enabling_degree(t, m.data());
  }
  // The rate (exponential: λ, or λ·degree for an infinite server) or weight (immediate) with
  // which an enabled t leaves m.
  double intensity(TransitionIndex t, const Tokens* m) const;
  // Whether t can ever fire: an immediate transition of weight 0 never does.
  bool can_fire(TransitionIndex t) const {
    return transitions_[t].weight > 0 || !transitions_[t].immediate();
  }
  // The immediate transitions that can fire, highest priority first (index order within a level).
  std::span<const TransitionIndex> immediates_by_priority() const {
    return immediates_by_priority_;
  }
  // The marking after firing t (which must be enabled), or in place.
  Marking fire(TransitionIndex t, const Marking& m) const;
  void fire_in_place(TransitionIndex t, Tokens* m) const;
  // The conditions of enabling that read place p, one per (transition, p): the transition needs
  // #p >= tokens (its input and test arcs on p, merged), or, for an inhibitor, #p < tokens. A
  // transition is locally enabled exactly when all of its conditions hold (the incremental form
  // of locally_enabled the statistical engine keeps up to date firing by firing).
  struct Condition {
    TransitionIndex transition;
    Tokens tokens;
    bool inhibitor;
    bool holds(Tokens marked) const { return inhibitor ? marked < tokens : marked >= tokens; }
  };
  std::span<const Condition> conditions_on(PlaceIndex p) const {
    return {conditions_.data() + condition_start_[p], conditions_.data() + condition_start_[p + 1]};
  }
  // How many conditions transition t has (its needs and inhibitors).
  std::uint32_t condition_count(TransitionIndex t) const {
    const Compiled& c = compiled_[t];
    return (c.end_need - c.first_need) + (c.end_inhibit - c.first_inhibit);
  }

  // The compiled form: per transition, ranges into the flat arrays below.
  struct Compiled {
    std::uint32_t first_need, end_need;  // into need_places / need_tokens (inputs and tests)
    std::uint32_t first_inhibit, end_inhibit;
    std::uint32_t first_delta, end_delta;  // into delta_places / delta_tokens
  };
  const Compiled& compiled(TransitionIndex t) const { return compiled_[t]; }
  std::span<const PlaceIndex> need_places() const { return need_place_; }
  std::span<const Tokens> need_tokens() const { return need_tokens_; }
  std::span<const PlaceIndex> delta_places() const { return delta_place_; }
  std::span<const std::int64_t> delta_tokens() const { return delta_tokens_; }

 private:
  friend class NetBuilder;
  void compile();

  std::string name_;
  std::vector<Place> places_;
  std::vector<Transition> transitions_;
  std::unordered_map<std::string, PlaceIndex> place_by_id_;
  std::unordered_map<std::string, TransitionIndex> transition_by_id_;
  std::vector<Compiled> compiled_;
  std::vector<PlaceIndex> need_place_;
  std::vector<Tokens> need_tokens_;
  std::vector<PlaceIndex> inhibit_place_;
  std::vector<Tokens> inhibit_tokens_;
  std::vector<PlaceIndex> delta_place_;
  std::vector<std::int64_t> delta_tokens_;
  std::vector<TransitionIndex> immediates_by_priority_;
  std::vector<std::uint32_t> condition_start_;
  std::vector<Condition> conditions_;
};

// The decisions of a net read as written (transitions sharing a `decision` name): each has two or
// more alternatives, and all of them take a token from one common place — otherwise they are
// never in conflict and there is nothing to decide. Throws InputError at the transition.
void check_decisions(const Net& net, const std::string& context = {});

// A decision's name as a net file may write it: not empty, without spaces, control characters,
// ',', '=' or '~' (the characters of --set keys and of queries).
bool is_decision_name(std::string_view name);

// Builds a Net; every problem is an InputError naming the source location of the element.
class NetBuilder {
 public:
  explicit NetBuilder(std::string name, SourceLocation origin = {});

  // Throws on a duplicate id.
  PlaceIndex add_place(std::string id, Tokens initial, SourceLocation origin,
                       std::optional<std::string> label = std::nullopt);
  TransitionIndex add_transition(Transition transition);  // arcs may be added later
  std::optional<PlaceIndex> find_place(std::string_view id) const;
  std::optional<TransitionIndex> find_transition(std::string_view id) const;

  enum class ArcKind { kInput, kOutput, kInhibitor, kTest };
  void add_arc(TransitionIndex t, ArcKind kind, PlaceIndex p, Tokens multiplicity,
               const SourceLocation& origin);

  std::size_t place_count() const { return net_.places_.size(); }
  Transition& transition(TransitionIndex t) { return net_.transitions_[t]; }

  // Validates rates, weights and arcs and returns the finished net.
  Net build() &&;
  // The same, accepting a net without places (an empty model such as the StandBy action).
  Net build_allow_empty() &&;

 private:
  Net finish(bool allow_empty);

  Net net_;
  SourceLocation origin_;
};

}  // namespace tasknet::analysis
