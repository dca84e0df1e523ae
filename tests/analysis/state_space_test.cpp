#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

#include "tasknet/analysis/export.hpp"
#include "tasknet/analysis/invariants.hpp"
#include "test_nets.hpp"

namespace tasknet::analysis {
namespace {

TEST(StateSpace, UnboundedNetGivesAPumpingWitness) {
  const Net net = testing::net_from_yaml(R"(
places: {a: 1, b: 0, heap: 0}
transitions:
  ab: {rate: 1, in: [a], out: [b]}
  ba: {rate: 1, in: [b], out: [a, heap]}
)");
  const ExplorationResult r = explore(net);
  ASSERT_EQ(r.status, ExplorationStatus::kUnbounded);
  ASSERT_TRUE(r.unbounded);
  EXPECT_EQ(net.place(r.unbounded->place).id, "heap");
  // Replaying prefix then pump from the initial marking covers the prefix marking strictly.
  Marking m = net.initial_marking();
  for (TransitionIndex t : r.unbounded->prefix) m = net.fire(t, m);
  Marking pumped = m;
  for (TransitionIndex t : r.unbounded->pump) {
    ASSERT_TRUE(net.locally_enabled(t, pumped));
    pumped = net.fire(t, pumped);
  }
  for (PlaceIndex p = 0; p < m.size(); ++p) EXPECT_GE(pumped[p], m[p]);
  EXPECT_GT(pumped[r.unbounded->place], m[r.unbounded->place]);
}

TEST(StateSpace, CoverabilityTreeMarksOmega) {
  const Net net = testing::net_from_yaml(R"(
places: {a: 1, b: 0, heap: 0}
transitions:
  ab: {rate: 1, in: [a], out: [b]}
  ba: {rate: 1, in: [b], out: [a, heap]}
)");
  const CoverabilityTree tree = coverability_tree(net);
  EXPECT_FALSE(tree.truncated);
  EXPECT_EQ(tree.place_bounds[*net.find_place("a")], 1u);
  EXPECT_EQ(tree.place_bounds[*net.find_place("b")], 1u);
  EXPECT_EQ(tree.place_bounds[*net.find_place("heap")], kOmega);
  EXPECT_TRUE(tree.deadlocks.empty());
}

TEST(StateSpace, PackedMarkingsGrowFieldsWhenNeeded) {
  // Not conservative and no semiflow bounds "pile": its field must widen past 8 bits.
  const Net net = testing::net_from_yaml(R"(
places: {fuel: 300, pile: 0}
transitions:
  burn: {rate: 1, in: [fuel], out: [pile]}
  spark: {rate: 1, in: {fuel: 2}, out: [pile]}
)");
  const ExplorationResult r = explore(net);
  ASSERT_EQ(r.status, ExplorationStatus::kComplete);
  EXPECT_EQ(r.graph.max_tokens_per_place()[*net.find_place("pile")], 300u);
  const auto found = r.graph.find(Marking{0, 300});
  ASSERT_TRUE(found);
  EXPECT_EQ(r.graph.kind(*found), StateKind::kDeadlock);
  EXPECT_FALSE(r.graph.find(Marking{1, 1}));
}

TEST(StateSpace, GspnKindsAndPriorityFiltering) {
  const Net net = testing::net_from_yaml(R"(
places: {A: 1, V: 0, B: 0, C: 0}
transitions:
  go: {rate: 1, in: [A], out: [V]}
  high: {weight: 1, priority: 2, in: [V], out: [B]}
  low: {weight: 1, priority: 1, in: [V], out: [C]}
)");
  ExplorationOptions gspn;
  const ExplorationResult g = explore(net, gspn);
  EXPECT_EQ(g.graph.size(), 3u);
  EXPECT_EQ(g.graph.vanishing_count(), 1u);
  EXPECT_EQ(g.graph.deadlock_count(), 1u);
  ExplorationOptions pt;
  pt.rule = FiringRule::kPlaceTransition;
  const ExplorationResult p = explore(net, pt);
  EXPECT_EQ(p.graph.size(), 4u);  // untimed: both branches fire
  EXPECT_EQ(p.graph.vanishing_count(), 0u);
}

// t and u are enabled together and touch no common place, but t enables y, which competes with u
// for c: by the definition u wins c first half of the time, and y gets it in half of the rest, so
// d is reached with probability 1/4 (firing t first would give 1/2). v then w, in a part of their
// own, fire in any order with them. Both tangible outcomes return with rate 1, so the share of
// time in d is 1/4.
constexpr const char* kConfusedChoice = R"(
places: {a: 1, b: 0, c: 1, d: 0, e: 0, f: 1, h: 0, g: 0}
transitions:
  t: {weight: 1, in: [a], out: [b]}
  u: {weight: 1, in: [c], out: [e]}
  y: {weight: 1, in: [b, c], out: [d]}
  v: {weight: 1, in: [f], out: [h]}
  w: {weight: 1, in: [h], out: [g]}
  back_d: {rate: 1, in: [d], out: [a, c]}
  back_be: {rate: 1, in: [b, e], out: [a, c]}
  again: {rate: 2, in: [g], out: [f]}
)";

TEST(StateSpace, OneOrderOfIndependentImmediatesKeepsTheDefinitionsProbabilities) {
  const Net net = testing::net_from_yaml(kConfusedChoice);
  const std::vector<std::string> measures = {"in_d=#d > 0", "y=T(y)", "v=T(v)"};
  auto run = [&](Interleavings order) {
    AnalysisRequest request;
    for (const auto& m : measures) request.measures.push_back(parse_measure_assignment(m, net));
    request.solver.method = LinearMethod::kDirect;
    request.exploration.interleavings = order;
    request.times = {0.5};
    request.transient.epsilon = 1e-13;
    return analyse(net, request);
  };
  const AnalysisResult all = run(Interleavings::kAll);
  const AnalysisResult one = run(Interleavings::kOneOrder);
  ASSERT_TRUE(all.steady && one.steady);
  EXPECT_EQ(one.graph.tangible_count(), all.graph.tangible_count());
  // From the start, v and w are interleaved with t, u and y in every way by the definition, and
  // fire after them here: the markings with h and one of [a c], [b c], [a e] are never visited.
  EXPECT_EQ(one.graph.vanishing_count() + 3, all.graph.vanishing_count());
  // Direct solves of a handful of states: round-off only.
  EXPECT_NEAR(testing::measure(one, "in_d").steady[0], 0.25, 1e-12);
  EXPECT_NEAR(testing::measure(all, "in_d").steady[0], 0.25, 1e-12);
  for (const char* name : {"in_d", "y", "v"}) {
    EXPECT_NEAR(testing::measure(one, name).steady[0], testing::measure(all, name).steady[0], 1e-12)
        << name;
    EXPECT_NEAR(testing::measure(one, name).transient[0][0],
                testing::measure(all, name).transient[0][0], 1e-12)
        << name;
  }
}

TEST(StateSpace, ZeroWeightImmediateNeverFires) {
  const Net net = testing::net_from_yaml(R"(
places: {A: 1, B: 0, C: 0}
transitions:
  never: {weight: 0, in: [A], out: [B]}
  always: {weight: 1, in: [A], out: [C]}
)");
  const ExplorationResult r = explore(net);
  EXPECT_EQ(r.graph.size(), 2u);
  EXPECT_TRUE(r.graph.find(Marking{0, 0, 1}));
}

TEST(StateSpace, ShortestDeadlockSequence) {
  const Net net = testing::net_from_yaml(R"(
places: {s: 1, m: 0, far: 0, end: 0}
transitions:
  short: {rate: 1, in: [s], out: [end]}
  detour: {rate: 1, in: [s], out: [m]}
  on: {rate: 1, in: [m], out: [far]}
  back: {rate: 1, in: [far], out: [s]}
)");
  const ExplorationResult r = explore(net);
  const QualitativeReport q = qualitative(r.graph);
  EXPECT_EQ(q.deadlocks, 1u);
  ASSERT_EQ(q.deadlock_sequence.size(), 1u);
  EXPECT_EQ(net.transition(q.deadlock_sequence[0]).id, "short");
  EXPECT_FALSE(q.reversible);
  EXPECT_FALSE(q.all_live());
}

TEST(StateSpace, NumbersEachBreadthFirstLevelInMarkingOrder) {
  const Net net = read_net_file(testing::data_dir() + "/mcc/FMS-PT-00002/model.pnml");
  const ExplorationResult r = explore(net);
  const StateSpace& g = r.graph;
  ASSERT_GT(g.size(), 100u);
  // Distances from the initial marking, by a breadth-first search of our own.
  std::vector<std::uint32_t> level(g.size(), UINT32_MAX);
  std::vector<StateIndex> queue{0};
  level[0] = 0;
  for (std::size_t h = 0; h < queue.size(); ++h)
    for (StateIndex t : g.successors(queue[h]))
      if (level[t] == UINT32_MAX) {
        level[t] = level[queue[h]] + 1;
        queue.push_back(t);
      }
  std::vector<std::uint64_t> key(g.codec().words()), previous;
  std::size_t levels = 1;
  for (StateIndex s = 1; s < g.size(); ++s) {
    ASSERT_LE(level[s - 1], level[s]) << "state " << s;
    ASSERT_EQ(level[g.parent(s)] + 1, level[s]) << "state " << s;
    const Marking m = g.marking(s);
    g.codec().encode(m.data(), key.data());
    if (level[s] == level[s - 1]) {
      // Highest word first: the numeric order of the packed marking.
      EXPECT_TRUE(std::lexicographical_compare(previous.rbegin(), previous.rend(), key.rbegin(),
                                               key.rend()))
          << "state " << s;
    } else {
      ++levels;
    }
    previous = key;
  }
  EXPECT_GT(levels, 5u);
  // Every marking is still found under its own number.
  for (StateIndex s = 0; s < g.size(); ++s) ASSERT_EQ(g.find(g.marking(s)), s);
}

// The counts two explorations of one net must agree on, whatever their states' numbers.
void expect_same_counts(const StateSpace& one, const StateSpace& two) {
  ASSERT_EQ(one.size(), two.size());
  ASSERT_EQ(one.edge_count(), two.edge_count());
  EXPECT_EQ(one.tangible_count(), two.tangible_count());
  EXPECT_EQ(one.deadlock_count(), two.deadlock_count());
  EXPECT_EQ(one.max_tokens_per_place(), two.max_tokens_per_place());
  EXPECT_EQ(one.max_tokens_per_marking(), two.max_tokens_per_marking());
  EXPECT_EQ(one.transitions_fired(), two.transitions_fired());
  EXPECT_EQ(one.represented_markings(), two.represented_markings());
}

// The states, their kinds, parents and successor lists are the same whether the exploration
// ran on one thread (state by state) or on two (a level at a time): the solvers see one chain.
void expect_same_graph(const StateSpace& one, const StateSpace& two) {
  expect_same_counts(one, two);
  if (::testing::Test::HasFatalFailure()) return;
  std::vector<Tokens> a(one.net().place_count()), b(a.size());
  for (StateIndex s = 0; s < one.size(); ++s) {
    one.marking(s, a.data());
    two.marking(s, b.data());
    ASSERT_EQ(a, b) << "state " << s;
    ASSERT_EQ(one.kind(s), two.kind(s)) << "state " << s;
    ASSERT_EQ(one.parent(s), two.parent(s)) << "state " << s;
    const auto x = one.successors(s), y = two.successors(s);
    ASSERT_TRUE(std::equal(x.begin(), x.end(), y.begin(), y.end())) << "state " << s;
  }
}

ExplorationResult explore_on(const Net& net, unsigned threads, FiringRule rule) {
  ExplorationOptions options;
  options.threads = threads;
  options.rule = rule;
  return explore(net, options);
}

TEST(StateSpace, TwoThreadsNumberTheStatesAsOneDoes) {
  // Kanban N = 5 (2,546,432 markings) fills a table large enough to be split into the regions
  // the threads insert into; FMS has immediate transitions (vanishing markings).
  for (const char* model : {"Kanban-PT-00005", "FMS-PT-00002", "Philosophers-PT-000010"}) {
    SCOPED_TRACE(model);
    const Net net = read_net_file(testing::data_dir() + "/mcc/" + model + "/model.pnml");
    for (FiringRule rule : {FiringRule::kGspn, FiringRule::kPlaceTransition}) {
      if (rule == FiringRule::kPlaceTransition && std::string(model) == "Kanban-PT-00005")
        continue;  // the same net under both rules: once is enough at this size
      const ExplorationResult one = explore_on(net, 1, rule);
      const ExplorationResult two = explore_on(net, 2, rule);
      ASSERT_EQ(one.status, ExplorationStatus::kComplete);
      ASSERT_EQ(two.status, ExplorationStatus::kComplete);
      expect_same_graph(one.graph, two.graph);
    }
  }
}

TEST(StateSpace, StopsAtItsMemoryLimitOnOneThreadAndOnTwo) {
  // A token walking a chain of 3,000 places: 3,000 markings of 47 words each (1.1 MB packed).
  std::string text = "places: {p0: 1";
  for (int i = 1; i < 3000; ++i) text += ", p" + std::to_string(i) + ": 0";
  text += "}\ntransitions:\n";
  for (int i = 0; i + 1 < 3000; ++i)
    text += "  t" + std::to_string(i) + ": {rate: 1, in: [p" + std::to_string(i) + "], out: [p" +
            std::to_string(i + 1) + "]}\n";
  const Net net = testing::net_from_yaml(text);
  for (unsigned threads : {1u, 2u}) {
    SCOPED_TRACE(threads);
    ExplorationOptions options;
    options.threads = threads;
    options.store = MarkingStore::kBitPacked;  // the list of marked places takes 1 word
    options.max_bytes = 256 << 10;
    const ExplorationResult stopped = explore(net, options);
    EXPECT_EQ(stopped.status, ExplorationStatus::kMemoryLimit);
    // Stopped as soon as the limit was passed (by a marking, or by a doubling of the index),
    // well before the end.
    EXPECT_GT(stopped.graph.memory_bytes(), options.max_bytes);
    EXPECT_LT(stopped.graph.size(), 1000u);
    options.max_bytes = 64 << 20;
    const ExplorationResult whole = explore(net, options);
    EXPECT_EQ(whole.status, ExplorationStatus::kComplete);
    EXPECT_EQ(whole.graph.size(), 3000u);
  }
}

// A token walking a chain of `places` places.
Net chain_net(int places) {
  std::string text = "places: {p0: 1";
  for (int i = 1; i < places; ++i) text += ", p" + std::to_string(i) + ": 0";
  text += "}\ntransitions:\n";
  for (int i = 0; i + 1 < places; ++i)
    text += "  t" + std::to_string(i) + ": {rate: 1, in: [p" + std::to_string(i) + "], out: [p" +
            std::to_string(i + 1) + "]}\n";
  return testing::net_from_yaml(text);
}

ExplorationResult explore_stored(const Net& net, MarkingStore store, unsigned threads,
                                 FiringRule rule = FiringRule::kGspn) {
  ExplorationOptions options;
  options.store = store;
  options.threads = threads;
  options.rule = rule;
  return explore(net, options);
}

// The same markings, kinds and edges, whatever the states' numbers (each layout orders a
// breadth-first level by its own words).
void expect_same_markings(const StateSpace& packed, const StateSpace& listed) {
  expect_same_counts(packed, listed);
  if (::testing::Test::HasFatalFailure()) return;
  std::vector<StateIndex> in_listed(packed.size());
  for (StateIndex s = 0; s < packed.size(); ++s) {
    const Marking m = packed.marking(s);
    const auto t = listed.find(m);
    ASSERT_TRUE(t) << "state " << s;
    ASSERT_EQ(listed.marking(*t), m) << "state " << s;
    in_listed[s] = *t;
  }
  for (StateIndex s = 0; s < packed.size(); ++s) {
    const StateIndex t = in_listed[s];
    ASSERT_EQ(packed.kind(s), listed.kind(t)) << "state " << s;
    ASSERT_EQ(packed.firing_transitions(s), listed.firing_transitions(t)) << "state " << s;
    const auto x = packed.successors(s), y = listed.successors(t);
    ASSERT_EQ(x.size(), y.size()) << "state " << s;
    for (std::size_t k = 0; k < x.size(); ++k) ASSERT_EQ(in_listed[x[k]], y[k]) << "state " << s;
    // A shortest path either way: the same length, and it leads to the marking.
    const auto path = listed.path_to(t);
    ASSERT_EQ(path.size(), packed.path_to(s).size()) << "state " << s;
    Marking walked = listed.net().initial_marking();
    for (TransitionIndex u : path) walked = listed.net().fire(u, walked);
    ASSERT_EQ(walked, listed.marking(t)) << "state " << s;
  }
}

// A random net with tests, inhibitors, immediate transitions of several priorities and several
// tokens per place; `conserving`: each transition moves its input tokens to as many output places,
// else it may take or give one token more.
Net random_net(std::mt19937_64& rng, bool conserving) {
  std::uniform_int_distribution<int> places_of(4, 9), coin(0, 3), level(0, 2);
  const int places = places_of(rng);
  std::uniform_int_distribution<int> pick(0, places - 1);
  std::string text = "places: {";
  for (int p = 0; p < places; ++p)
    text += (p ? ", p" : "p") + std::to_string(p) + ": " + std::to_string(coin(rng) % 3);
  text += "}\ntransitions:\n";
  auto list = [](std::vector<int> ps) {
    std::string out = "[";
    for (std::size_t i = 0; i < ps.size(); ++i) out += (i ? ", p" : "p") + std::to_string(ps[i]);
    return out + "]";
  };
  for (int t = 0, n = 3 * places; t < n; ++t) {
    std::vector<int> in{pick(rng)}, out{pick(rng)};
    if (coin(rng) == 0) {
      in.push_back(pick(rng));
      out.push_back(pick(rng));
    }
    if (!conserving && coin(rng) == 0) (coin(rng) % 2 ? in : out).push_back(pick(rng));
    text += "  t" + std::to_string(t) + ": {";
    text += coin(rng) == 0 ? "weight: 1, priority: " + std::to_string(level(rng)) : "rate: 1";
    text += ", in: " + list(in) + ", out: " + list(out);
    if (coin(rng) == 0) text += ", test: " + list({pick(rng)});
    if (coin(rng) == 0) text += ", inhibit: {p" + std::to_string(pick(rng)) + ": 2}";
    text += "}\n";
  }
  return testing::net_from_yaml(text);
}

TEST(StateSpace, MarkedPlacesGiveTheGraphOfBitPacking) {
  // Random conservative nets under both firing rules, on one thread and on two, and one where a
  // transition fills a place before the one it empties (in place order) while every token has a
  // slot of its own.
  std::vector<Net> nets;
  nets.push_back(testing::net_from_yaml(R"(
places: {x: 0, a: 1, b: 1, c: 0}
transitions:
  fill_x: {rate: 1, in: [b], out: [x]}
  swap: {rate: 2, in: [x, a], out: [c, b]}
  back: {weight: 1, in: [c], out: [a]}
)"));
  std::mt19937_64 rng(23);
  while (nets.size() < 40) nets.push_back(random_net(rng, true));
  std::size_t states = 0;
  for (std::size_t k = 0; k < nets.size(); ++k) {
    SCOPED_TRACE("net " + std::to_string(k));
    const Net& net = nets[k];
    for (FiringRule rule : {FiringRule::kGspn, FiringRule::kPlaceTransition}) {
      const ExplorationResult packed = explore_stored(net, MarkingStore::kBitPacked, 1, rule);
      ASSERT_EQ(packed.status, ExplorationStatus::kComplete);
      ASSERT_FALSE(packed.graph.codec().lists_marked_places());
      states += packed.graph.size();
      for (unsigned threads : {1u, 2u}) {
        const ExplorationResult listed =
            explore_stored(net, MarkingStore::kMarkedPlaces, threads, rule);
        ASSERT_EQ(listed.status, ExplorationStatus::kComplete);
        ASSERT_TRUE(listed.graph.codec().lists_marked_places());
        expect_same_markings(packed.graph, listed.graph);
      }
    }
  }
  EXPECT_GT(states, 2000u);  // the nets are not trivial
}

// Without conservation the marked places may outgrow their slots: more are added, and past a
// quarter of the packed words the packed fields take over; unboundedness is still found.
TEST(StateSpace, MarkedPlacesGrowWhereTokensAreNotConserved) {
  std::mt19937_64 rng(29);
  int complete = 0, unbounded = 0;
  for (int k = 0; k < 60; ++k) {
    SCOPED_TRACE("net " + std::to_string(k));
    const Net net = random_net(rng, false);
    ExplorationOptions options;
    options.max_states = 100000;
    options.store = MarkingStore::kBitPacked;
    const ExplorationResult packed = explore(net, options);
    options.store = MarkingStore::kMarkedPlaces;
    const ExplorationResult listed = explore(net, options);
    ASSERT_EQ(packed.status, listed.status);
    if (listed.status == ExplorationStatus::kUnbounded) {
      ++unbounded;
      // Each layout numbers a level in its own order, so the first witness may differ: both
      // must pump their place.
      for (const ExplorationResult* r : {&packed, &listed}) {
        ASSERT_TRUE(r->unbounded);
        Marking m = net.initial_marking();
        for (TransitionIndex t : r->unbounded->prefix) m = net.fire(t, m);
        Marking pumped = m;
        for (TransitionIndex t : r->unbounded->pump) {
          ASSERT_TRUE(net.locally_enabled(t, pumped));
          pumped = net.fire(t, pumped);
        }
        for (PlaceIndex p = 0; p < m.size(); ++p) ASSERT_GE(pumped[p], m[p]);
        ASSERT_GT(pumped[r->unbounded->place], m[r->unbounded->place]);
      }
    } else if (listed.status == ExplorationStatus::kComplete) {
      ++complete;
      expect_same_markings(packed.graph, listed.graph);
    }
  }
  EXPECT_GE(complete, 10);
  EXPECT_GE(unbounded, 10);
  // A token that marks every place it leaves: 2, 4 and 8 slots, then the packed fields.
  std::string text = "places: {p0: 1";
  for (int i = 1; i < 1000; ++i) text += ", p" + std::to_string(i) + ": 0";
  text += "}\ntransitions:\n";
  for (int i = 0; i + 2 < 1000; i += 2)
    text += "  t" + std::to_string(i) + ": {rate: 1, in: [p" + std::to_string(i) + "], out: [p" +
            std::to_string(i + 1) + ", p" + std::to_string(i + 2) + "]}\n";
  const Net trail = testing::net_from_yaml(text);
  ExplorationOptions options;
  options.store = MarkingStore::kBitPacked;
  const ExplorationResult packed = explore(trail, options);
  options.store = MarkingStore::kAutomatic;
  const ExplorationResult automatic = explore(trail, options);
  ASSERT_EQ(automatic.status, ExplorationStatus::kComplete);
  EXPECT_FALSE(automatic.graph.codec().lists_marked_places());
  expect_same_markings(packed.graph, automatic.graph);
}

TEST(StateSpace, AWideNetCostsItsTokensNotItsPlaces) {
  // 20,000 places: bit-packed, a marking takes 313 words (50 MB for the graph); as marked
  // places one.
  const Net net = chain_net(20000);
  for (unsigned threads : {1u, 2u}) {
    SCOPED_TRACE(threads);
    const ExplorationResult r = explore_stored(net, MarkingStore::kAutomatic, threads);
    ASSERT_EQ(r.status, ExplorationStatus::kComplete);
    const StateSpace& g = r.graph;
    EXPECT_TRUE(g.codec().lists_marked_places());
    EXPECT_EQ(g.codec().words(), 1u);
    EXPECT_LT(g.memory_bytes(), std::size_t{20000} * 64);
    ASSERT_EQ(g.size(), 20000u);
    EXPECT_EQ(g.deadlock_count(), 1u);
    StateIndex end = 0;
    while (g.kind(end) != StateKind::kDeadlock) ++end;
    EXPECT_EQ(g.tokens(end, *net.find_place("p19999")), 1u);
    EXPECT_EQ(g.tokens(end, *net.find_place("p0")), 0u);
    const auto path = g.path_to(end);
    ASSERT_EQ(path.size(), 19999u);
    EXPECT_EQ(net.transition(path.back()).id, "t19998");
  }
}

// covers() skips equal words; it must say what comparing place by place says, in both layouts.
TEST(MarkingCodec, CoversAsComparingEveryPlaceSays) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> width(1, 9), small(0, 2), places_of(1, 200);
  for (int trial = 0; trial < 3000; ++trial) {
    const int n = places_of(rng);
    std::vector<std::uint8_t> widths(n);
    for (auto& w : widths) w = static_cast<std::uint8_t>(width(rng) + 1);
    const MarkingCodec packed(widths), listed = MarkingCodec::marked_places(n, n);
    // Mostly equal markings that differ in a few places, so that most words are equal.
    std::vector<Tokens> a(n), b(n);
    for (int p = 0; p < n; ++p) a[p] = b[p] = small(rng) == 0 ? small(rng) : 0;
    std::uniform_int_distribution<int> place(0, n - 1);
    for (int k = small(rng); k >= 0; --k) a[place(rng)] = small(rng) + 1;
    for (int k = small(rng); k > 0; --k) b[place(rng)] = small(rng);
    bool expected = true;
    std::optional<PlaceIndex> first_more;
    for (int p = 0; p < n; ++p) {
      if (a[p] < b[p]) expected = false;
      if (a[p] > b[p] && !first_more) first_more = p;
    }
    for (const MarkingCodec* codec : {&packed, &listed}) {
      std::vector<std::uint64_t> x(codec->words()), y(codec->words());
      codec->encode(a.data(), x.data());
      codec->encode(b.data(), y.data());
      std::optional<PlaceIndex> more;
      ASSERT_EQ(codec->covers(x.data(), y.data(), more), expected) << "trial " << trial;
      if (expected) ASSERT_EQ(more, first_more) << "trial " << trial;
    }
  }
}

TEST(Invariants, SemiflowsOfAMutex) {
  const Net net = testing::net_from_yaml(R"(
places: {idle1: 1, crit1: 0, idle2: 1, crit2: 0, lock: 1}
transitions:
  enter1: {rate: 1, in: [idle1, lock], out: [crit1]}
  leave1: {rate: 1, in: [crit1], out: [idle1, lock]}
  enter2: {rate: 1, in: [idle2, lock], out: [crit2]}
  leave2: {rate: 1, in: [crit2], out: [idle2, lock]}
)");
  const SemiflowResult p = p_semiflows(net);
  ASSERT_TRUE(p.complete);
  // idle1+crit1, idle2+crit2, crit1+crit2+lock.
  EXPECT_EQ(p.flows.size(), 3u);
  for (const Semiflow& f : p.flows) {
    std::vector<std::int64_t> w(net.place_count(), 0);
    for (const auto& [i, v] : f) w[i] = v;
    EXPECT_TRUE(is_p_invariant(net, w));
  }
  const auto bounds = structural_bounds(net, p);
  for (const auto& b : bounds) EXPECT_EQ(b, 1u);
  const SemiflowResult t = t_semiflows(net);
  EXPECT_EQ(t.flows.size(), 2u);  // enter1+leave1, enter2+leave2
}

TEST(Invariants, NotAnInvariant) {
  const Net net = testing::net_from_yaml(
      "places: {a: 1, b: 0}\ntransitions:\n  t: {rate: 1, in: [a], out: {b: 2}}\n");
  EXPECT_FALSE(is_p_invariant(net, {1, 1}));
  EXPECT_TRUE(is_p_invariant(net, {2, 1}));
}

}  // namespace
}  // namespace tasknet::analysis

namespace tasknet::analysis {
namespace {

// Large nets find their enabled transitions through per-place watch lists; the answer must be
// the definition's, in index order: the enabled immediate transitions of the highest enabled
// priority, or else every enabled timed one. 90 random transitions (past the size from which
// the lists are used) over 12 places and a random place named like an action (watched first),
// checked on 2,000 random markings.
TEST(FiringPolicy, WatchListsGiveTheEnabledTransitionsOfTheDefinition) {
  std::mt19937_64 rng(17);
  constexpr int kPlaces = 12, kTransitions = 90;
  auto place = [](int p) { return p == 0 ? std::string("a.Act") : "p" + std::to_string(p); };
  std::string text = "format: tasknet-net/1\nname: random\nplaces: {";
  for (int p = 0; p < kPlaces; ++p) text += (p ? ", " : "") + place(p) + ": 0";
  text += "}\ntransitions:\n";
  std::uniform_int_distribution<int> pick(0, kPlaces - 1), coin(0, 3), level(0, 2);
  for (int t = 0; t < kTransitions; ++t) {
    text += "  t" + std::to_string(t) + ": {";
    text += coin(rng) == 0 ? "rate: 1" : "weight: 1, priority: " + std::to_string(level(rng));
    std::vector<std::string> in, test;
    for (int k = 0, n = coin(rng); k < n; ++k) (coin(rng) ? in : test).push_back(place(pick(rng)));
    std::sort(in.begin(), in.end());
    in.erase(std::unique(in.begin(), in.end()), in.end());
    auto list = [](const std::vector<std::string>& names) {
      std::string out = "[";
      for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
      return out + "]";
    };
    text += ", in: " + list(in) + ", out: [" + place(pick(rng)) + "]";
    if (!test.empty()) text += ", test: " + list(test);
    if (coin(rng) == 0) text += ", inhibit: {" + place(pick(rng)) + ": 1}";
    text += "}\n";
  }
  const Net net = testing::net_from_yaml(text);
  const FiringPolicy policy(net, FiringRule::kGspn);
  // One buffer for every trial: each decode clears what the previous one marked.
  const MarkingCodec listed = MarkingCodec::marked_places(kPlaces, kPlaces);
  MarkingBuffer buffer(listed);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Tokens> m(kPlaces);
    for (Tokens& x : m) x = static_cast<Tokens>(coin(rng) == 0 ? 2 : coin(rng) % 2);
    std::vector<TransitionIndex> got;
    const bool vanishing = policy.enabled(m.data(), got);
    // The same from the list of marked places.
    std::vector<std::uint64_t> key(listed.words());
    listed.encode(m.data(), key.data());
    buffer.decode(listed, key.data());
    ASSERT_EQ(buffer.tokens(), m) << "trial " << trial;
    std::vector<TransitionIndex> from_list;
    ASSERT_EQ(policy.enabled(buffer, from_list), vanishing) << "trial " << trial;
    ASSERT_EQ(from_list, got) << "trial " << trial;
    std::vector<TransitionIndex> immediate, timed;
    int top = std::numeric_limits<int>::min();
    for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
      if (!net.locally_enabled(t, m)) continue;
      if (net.transition(t).immediate()) {
        top = std::max(top, net.transition(t).priority);
        immediate.push_back(t);
      } else {
        timed.push_back(t);
      }
    }
    std::erase_if(immediate, [&](TransitionIndex t) { return net.transition(t).priority != top; });
    ASSERT_EQ(vanishing, !immediate.empty()) << "trial " << trial;
    ASSERT_EQ(got, immediate.empty() ? timed : immediate) << "trial " << trial;
  }
}

}  // namespace
}  // namespace tasknet::analysis
