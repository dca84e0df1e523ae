#include "tasknet/analysis/state_space.hpp"

#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cassert>
#include <chrono>
#include <cstring>
#include <limits>
#include <thread>

#include "tasknet/analysis/invariants.hpp"
#include "tasknet/analysis/symmetry.hpp"

namespace tasknet::analysis {

// ---------------------------------------------------------------------------------------------
// MarkingCodec

MarkingCodec::MarkingCodec(std::vector<std::uint8_t> widths) : widths_(std::move(widths)) {
  const std::size_t n = widths_.size();
  word_.resize(n);
  shift_.resize(n);
  mask_.resize(n);
  limits_.resize(n);
  std::size_t word = 0, bit = 0;
  for (std::size_t p = 0; p < n; ++p) {
    const unsigned w = widths_[p];
    assert(w >= 1 && w <= 32);
    if (bit + w > 64) {
      ++word;
      bit = 0;
    }
    if (word_start_.size() == word) word_start_.push_back(static_cast<PlaceIndex>(p));
    word_[p] = static_cast<std::uint32_t>(word);
    shift_[p] = static_cast<std::uint8_t>(bit);
    mask_[p] = (w == 64) ? ~std::uint64_t{0} : ((std::uint64_t{1} << w) - 1);
    limits_[p] = static_cast<Tokens>(mask_[p]);
    bit += w;
  }
  words_ = n == 0 ? 1 : word + 1;
  word_start_.resize(words_, static_cast<PlaceIndex>(n));
  word_start_.push_back(static_cast<PlaceIndex>(n));
}

bool MarkingCodec::covers(const std::uint64_t* a, const std::uint64_t* b,
                          std::optional<PlaceIndex>& more) const {
  more.reset();
  if (listed_) {
    std::size_t i = 0;
    for (std::size_t j = 0; j < words_ && b[j] != kEmptySlot; ++j) {
      const std::uint64_t place = b[j] >> 32;
      for (; i < words_ && a[i] != kEmptySlot && (a[i] >> 32) < place; ++i)
        if (!more) more = static_cast<PlaceIndex>(a[i] >> 32);
      if (i == words_ || a[i] == kEmptySlot || (a[i] >> 32) != place ||
          static_cast<Tokens>(a[i]) < static_cast<Tokens>(b[j]))
        return false;
      if (!more && static_cast<Tokens>(a[i]) > static_cast<Tokens>(b[j]))
        more = static_cast<PlaceIndex>(place);
      ++i;
    }
    if (!more && i < words_ && a[i] != kEmptySlot) more = static_cast<PlaceIndex>(a[i] >> 32);
    return true;
  }
  for (std::size_t w = 0; w < words_; ++w) {
    if (a[w] == b[w]) continue;
    for (PlaceIndex p = word_start_[w]; p < word_start_[w + 1]; ++p) {
      const Tokens x = get(a, p), y = get(b, p);
      if (x < y) return false;
      if (x > y && !more) more = p;
    }
  }
  return true;
}

MarkingCodec MarkingCodec::marked_places(std::size_t places, std::size_t slots) {
  MarkingCodec codec;
  codec.listed_ = true;
  codec.widths_.assign(places, 32);
  codec.words_ = std::max<std::size_t>(1, slots);
  return codec;
}

void MarkingCodec::encode(const Tokens* marking, std::uint64_t* packed) const {
  if (listed_) {
    std::fill(packed, packed + words_, kEmptySlot);
    std::size_t slot = 0;
    for (std::size_t p = 0; p < widths_.size(); ++p) {
      if (marking[p] == 0) continue;
      assert(slot < words_);
      packed[slot++] = (std::uint64_t{p} << 32) | marking[p];
    }
    return;
  }
  std::fill(packed, packed + words_, 0);
  for (std::size_t p = 0; p < widths_.size(); ++p)
    packed[word_[p]] |= std::uint64_t{marking[p]} << shift_[p];
}

void MarkingCodec::decode(const std::uint64_t* packed, Tokens* marking) const {
  if (listed_) {
    std::fill(marking, marking + widths_.size(), 0);
    for (std::size_t slot = 0; slot < words_ && packed[slot] != kEmptySlot; ++slot)
      marking[packed[slot] >> 32] = static_cast<Tokens>(packed[slot]);
    return;
  }
  for (std::size_t p = 0; p < widths_.size(); ++p)
    marking[p] = static_cast<Tokens>((packed[word_[p]] >> shift_[p]) & mask_[p]);
}

Tokens MarkingCodec::get_listed(const std::uint64_t* packed, PlaceIndex p) const {
  const std::uint64_t key = std::uint64_t{p} << 32;
  const std::uint64_t* it = std::lower_bound(packed, packed + words_, key);
  return it != packed + words_ && (*it >> 32) == p ? static_cast<Tokens>(*it) : 0;
}

void MarkingCodec::set_listed(std::uint64_t* packed, PlaceIndex p, Tokens value) const {
  const std::uint64_t key = std::uint64_t{p} << 32;
  std::uint64_t* end = packed + words_;
  std::uint64_t* it = std::lower_bound(packed, end, key);
  if (it != end && (*it >> 32) == p) {
    if (value != 0) {
      *it = key | value;
    } else {
      std::copy(it + 1, end, it);
      end[-1] = kEmptySlot;
    }
  } else if (value != 0) {
    assert(end[-1] == kEmptySlot);  // the explorer adds slots before a marking needs them
    std::copy_backward(it, end - 1, end);
    *it = key | value;
  }
}

// ---------------------------------------------------------------------------------------------
// MarkingBuffer

MarkingBuffer::MarkingBuffer(const MarkingCodec& codec)
    : listed_(codec.lists_marked_places()), tokens_(codec.places(), 0) {}

void MarkingBuffer::decode(const MarkingCodec& codec, const std::uint64_t* packed) {
  assert(codec.lists_marked_places() == listed_ && codec.places() == tokens_.size());
  if (!listed_) {
    codec.decode(packed, tokens_.data());
    return;
  }
  for (PlaceIndex p : marked_) tokens_[p] = 0;
  marked_.clear();
  for (std::size_t slot = 0; slot < codec.words() && packed[slot] != MarkingCodec::kEmptySlot;
       ++slot) {
    const auto p = static_cast<PlaceIndex>(packed[slot] >> 32);
    tokens_[p] = static_cast<Tokens>(packed[slot]);
    marked_.push_back(p);
  }
}

std::uint64_t MarkingBuffer::token_sum() const {
  std::uint64_t sum = 0;
  if (listed_) {
    for (PlaceIndex p : marked_) sum += tokens_[p];
  } else {
    for (Tokens v : tokens_) sum += v;
  }
  return sum;
}

// ---------------------------------------------------------------------------------------------
// FiringPolicy

FiringPolicy::FiringPolicy(const Net& net, FiringRule rule, Interleavings interleavings)
    : net_(&net), rule_(rule), interleavings_(interleavings) {
  order_removals_first(net);
  for (TransitionIndex t = 0; t < net.transition_count(); ++t)
    if (rule != FiringRule::kGspn || !net.transition(t).immediate()) timed_.push_back(t);
  if (rule == FiringRule::kGspn) {
    const auto immediates = net.immediates_by_priority();
    immediates_by_priority_.assign(immediates.begin(), immediates.end());
  }
  build_watch_lists(net);
  if (rule_ == FiringRule::kGspn && interleavings_ == Interleavings::kOneOrder)
    build_dependencies(net);
}

void FiringPolicy::order_removals_first(const Net& net) {
  const auto places = net.delta_places();
  const auto tokens = net.delta_tokens();
  delta_place_.reserve(places.size());
  delta_tokens_.reserve(tokens.size());
  for (TransitionIndex t = 0; t < net.transition_count(); ++t) {
    const Compiled& c = net.compiled(t);
    for (const bool removals : {true, false})
      for (std::uint32_t i = c.first_delta; i < c.end_delta; ++i)
        if ((tokens[i] < 0) == removals) {
          delta_place_.push_back(places[i]);
          delta_tokens_.push_back(tokens[i]);
        }
  }
}

// For each priority level P of the immediate transitions and each pair of immediate
// transitions y, z: whether what may follow y and what may follow z until no transition of
// priority ≥ P is enabled can touch the same places. What may follow y is y and every immediate
// transition of priority ≥ P whose read places (input, test, inhibitor) something that may follow
// changes; two such sets touch when one changes a place the other reads or changes.
void FiringPolicy::build_dependencies(const Net& net) {
  const std::size_t n = net.transition_count();
  const std::size_t places = net.place_count();
  immediate_index_.assign(n, kNotImmediate);
  for (std::size_t i = 0; i < immediates_by_priority_.size(); ++i)
    immediate_index_[immediates_by_priority_[i]] = static_cast<std::uint32_t>(i);
  const std::size_t count = immediates_by_priority_.size();
  std::vector<std::vector<PlaceIndex>> writes(count), reads(count);
  std::vector<std::vector<std::uint32_t>> readers(places);
  for (std::uint32_t i = 0; i < count; ++i) {
    const TransitionIndex t = immediates_by_priority_[i];
    const Compiled& c = net.compiled(t);
    for (std::uint32_t k = c.first_delta; k < c.end_delta; ++k)
      writes[i].push_back(net.delta_places()[k]);
    const Transition& tr = net.transition(t);
    for (const auto* arcs : {&tr.inputs, &tr.tests, &tr.inhibitors})
      for (const Arc& a : *arcs) {
        reads[i].push_back(a.place);
        if (readers[a.place].empty() || readers[a.place].back() != i) readers[a.place].push_back(i);
      }
  }
  const std::size_t words = (places + 63) / 64;
  auto set_bit = [](std::vector<std::uint64_t>& bits, std::size_t k) {
    bits[k / 64] |= std::uint64_t{1} << (k % 64);
  };
  for (std::uint32_t i = 0; i < count; ++i) {
    const int priority = net.transition(immediates_by_priority_[i]).priority;
    if (level_priority_.empty() || level_priority_.back() != priority)
      level_priority_.push_back(priority);
  }
  pair_words_ = (count + 63) / 64;
  // The pairs cost count² · words per level: a net with thousands of immediate transitions is
  // explored in every order instead.
  if (static_cast<double>(count) * static_cast<double>(count) * static_cast<double>(words) *
          static_cast<double>(level_priority_.size()) >
      4e9)
    return;
  interferes_.assign(level_priority_.size() * count * pair_words_, 0);
  std::vector<std::uint32_t> queue;
  std::vector<std::uint8_t> seen(count);
  for (std::size_t level = 0; level < level_priority_.size(); ++level) {
    const int priority = level_priority_[level];
    // The places each closure changes and reads, as bit sets.
    std::vector<std::vector<std::uint64_t>> changed(count, std::vector<std::uint64_t>(words, 0));
    std::vector<std::vector<std::uint64_t>> touched(count, std::vector<std::uint64_t>(words, 0));
    for (std::uint32_t y = 0; y < count; ++y) {
      std::fill(seen.begin(), seen.end(), 0);
      queue.assign(1, y);
      seen[y] = 1;
      for (std::size_t q = 0; q < queue.size(); ++q) {
        const std::uint32_t x = queue[q];
        for (PlaceIndex p : writes[x]) {
          set_bit(changed[y], p);
          set_bit(touched[y], p);
          for (std::uint32_t r : readers[p])
            if (!seen[r] && net.transition(immediates_by_priority_[r]).priority >= priority) {
              seen[r] = 1;
              queue.push_back(r);
            }
        }
        for (PlaceIndex p : reads[x]) set_bit(touched[y], p);
      }
    }
    for (std::uint32_t y = 0; y < count; ++y)
      for (std::uint32_t z = 0; z < count; ++z) {
        bool meet = false;
        for (std::size_t w = 0; w < words && !meet; ++w)
          meet = (changed[y][w] & touched[z][w]) || (changed[z][w] & touched[y][w]);
        if (meet)
          interferes_[(level * count + y) * pair_words_ + z / 64] |= std::uint64_t{1} << (z % 64);
      }
  }
}

// The enabled immediate transitions out[start…] (sorted, all of the highest enabled priority P)
// reduced to the group of the first: until no transition of priority P or higher is enabled only
// such transitions fire, and enabled transitions are joined when what may follow them until then
// can touch the same places (build_dependencies). Groups that stay apart neither enable, disable
// nor change the choices of one another, each makes its choices with its own weights whichever
// fires first, so firing this group first gives the distribution of what follows that the
// definition's interleavings give (immediate weights do not depend on the marking).
void FiringPolicy::keep_one_group(std::vector<TransitionIndex>& out, std::size_t start) const {
  if (interferes_.empty() || out.size() - start < 2) return;
  const int priority = net_->transition(out[start]).priority;
  std::size_t level = 0;
  while (level_priority_[level] != priority) ++level;
  const std::size_t count = immediates_by_priority_.size();
  auto meet = [&](TransitionIndex a, TransitionIndex b) {
    const std::uint32_t y = immediate_index_[a], z = immediate_index_[b];
    return (interferes_[(level * count + y) * pair_words_ + z / 64] >> (z % 64)) & 1;
  };
  // Grow the first transition's group: anything meeting a member joins (a few dozen at most).
  const std::size_t end = out.size();
  std::size_t kept = start + 1;
  for (bool grown = true; grown;) {
    grown = false;
    for (std::size_t i = kept; i < end; ++i)
      for (std::size_t j = start; j < kept; ++j)
        if (meet(out[i], out[j])) {
          std::swap(out[i], out[kept++]);
          grown = true;
          break;
        }
  }
  out.resize(kept);
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(start), out.end());
}

void FiringPolicy::build_watch_lists(const Net& net) {
  // Small nets are scanned: the lists would cost more than they save.
  constexpr std::size_t kIndexedFrom = 64;
  if (net.transition_count() < kIndexedFrom) return;
  indexed_ = true;
  gspn_immediate_.assign(net.transition_count(), 0);
  for (TransitionIndex t : immediates_by_priority_) gspn_immediate_[t] = 1;
  std::vector<std::vector<TransitionIndex>> by_place(net.place_count());
  auto watch = [&](TransitionIndex t) {
    const Compiled& c = net.compiled(t);
    if (c.first_need == c.end_need) {
      unwatched_.push_back(t);
      return;
    }
    const auto need = net.need_places();
    PlaceIndex chosen = need[c.first_need];
    for (std::uint32_t i = c.first_need; i < c.end_need; ++i)
      if (net.place(need[i]).parsed.kind != PlaceKind::kPredicate) {
        chosen = need[i];
        break;
      }
    by_place[chosen].push_back(t);
  };
  for (TransitionIndex t : immediates_by_priority_) watch(t);
  for (TransitionIndex t : timed_) watch(t);
  watch_start_.push_back(0);
  watch_entry_.assign(net.place_count(), ~std::uint32_t{0});
  for (PlaceIndex p = 0; p < net.place_count(); ++p) {
    if (by_place[p].empty()) continue;
    watch_entry_[p] = static_cast<std::uint32_t>(watch_place_.size());
    watch_place_.push_back(p);
    watched_.insert(watched_.end(), by_place[p].begin(), by_place[p].end());
    watch_start_.push_back(static_cast<std::uint32_t>(watched_.size()));
  }
}

// The same transitions, in the same order (by index), as enabled_by_scan.
bool FiringPolicy::enabled(const Tokens* m, std::vector<TransitionIndex>& out) const {
  if (!indexed_) return enabled_by_scan(m, out);
  const std::size_t start = out.size();
  for (std::size_t k = 0; k < watch_place_.size(); ++k) {
    if (m[watch_place_[k]] == 0) continue;
    for (std::uint32_t i = watch_start_[k]; i < watch_start_[k + 1]; ++i)
      if (locally_enabled(watched_[i], m)) out.push_back(watched_[i]);
  }
  for (TransitionIndex t : unwatched_)
    if (locally_enabled(t, m)) out.push_back(t);
  return keep_highest_immediates(out, start);
}

bool FiringPolicy::enabled(const MarkingBuffer& buffer, std::vector<TransitionIndex>& out) const {
  if (!indexed_ || !buffer.lists_marked_places()) return enabled(buffer.data(), out);
  const Tokens* m = buffer.data();
  const std::size_t start = out.size();
  for (PlaceIndex p : buffer.marked()) {
    const std::uint32_t k = watch_entry_[p];
    if (k == ~std::uint32_t{0}) continue;
    for (std::uint32_t i = watch_start_[k]; i < watch_start_[k + 1]; ++i)
      if (locally_enabled(watched_[i], m)) out.push_back(watched_[i]);
  }
  for (TransitionIndex t : unwatched_)
    if (locally_enabled(t, m)) out.push_back(t);
  return keep_highest_immediates(out, start);
}

// Of the transitions from `start` on: the immediate ones of the highest enabled priority level
// when there are any (one group of them under kOneOrder), in index order; true then (vanishing).
bool FiringPolicy::keep_highest_immediates(std::vector<TransitionIndex>& out,
                                           std::size_t start) const {
  bool vanishing = false;
  int level = 0;
  for (std::size_t i = start; i < out.size(); ++i) {
    if (!gspn_immediate_[out[i]]) continue;
    const int priority = net_->transition(out[i]).priority;
    level = vanishing ? std::max(level, priority) : priority;
    vanishing = true;
  }
  if (vanishing)
    out.erase(std::remove_if(out.begin() + static_cast<std::ptrdiff_t>(start), out.end(),
                             [&](TransitionIndex t) {
                               return !gspn_immediate_[t] || net_->transition(t).priority != level;
                             }),
              out.end());
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(start), out.end());
  if (vanishing) keep_one_group(out, start);
  return vanishing;
}

bool FiringPolicy::enabled_by_scan(const Tokens* m, std::vector<TransitionIndex>& out) const {
  const std::size_t start = out.size();
  const std::size_t n = immediates_by_priority_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const TransitionIndex t = immediates_by_priority_[i];
    if (!locally_enabled(t, m)) continue;
    // The highest enabled priority level: take every enabled immediate of that level.
    const int level = net_->transition(t).priority;
    out.push_back(t);
    for (std::size_t j = i + 1; j < n; ++j) {
      const TransitionIndex u = immediates_by_priority_[j];
      if (net_->transition(u).priority != level) break;
      if (locally_enabled(u, m)) out.push_back(u);
    }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(start), out.end());
    keep_one_group(out, start);
    return true;
  }
  for (TransitionIndex t : timed_)
    if (locally_enabled(t, m)) out.push_back(t);
  return false;
}

double FiringPolicy::intensity(TransitionIndex t, const Tokens* m) const {
  return net_->intensity(t, m);
}

// ---------------------------------------------------------------------------------------------
// StateSpace

Marking StateSpace::marking(StateIndex s) const {
  Marking m(net_->place_count());
  codec_.decode(packed(s), m.data());
  return m;
}

namespace {

inline std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

inline std::uint64_t hash_words(const std::uint64_t* w, std::size_t n) {
  std::uint64_t h = 0x9e3779b97f4a7c15ULL * (n + 1);
  for (std::size_t i = 0; i < n; ++i) h = mix64(h ^ w[i]);
  return h;
}

// Probing stays inside one region of the table (64 regions once it is large), so that threads
// may insert into different regions at once without meeting.
constexpr std::size_t kRegions = 64;
constexpr std::size_t kRegionedFrom = std::size_t{1} << 20;

inline std::size_t region_mask(std::size_t capacity) {
  return (capacity >= kRegionedFrom ? capacity / kRegions : capacity) - 1;
}

// Where a probe starts: in a large table the hash's top six bits choose the region, whatever the
// table's size, so the thread that owns a region is known before the table grows.
inline std::size_t home_slot(std::uint64_t hash, std::size_t capacity) {
  if (capacity < kRegionedFrom) return hash & (capacity - 1);
  const std::size_t region_size = capacity / kRegions;
  return (hash >> 58) * region_size + (hash & (region_size - 1));
}

inline std::size_t next_slot(std::size_t slot, std::size_t region) {
  return (slot & ~region) | ((slot + 1) & region);
}

std::uint8_t bits_for(std::uint64_t value) {
  return static_cast<std::uint8_t>(std::max<int>(1, std::bit_width(value)));
}

}  // namespace

std::optional<StateIndex> StateSpace::find(const Marking& marking) const {
  if (marking.size() != net_->place_count() || table_.empty()) return std::nullopt;
  Marking m = marking;
  if (symmetry_) {
    Symmetry::Scratch scratch;
    symmetry_->canonicalize(m.data(), scratch);
  }
  std::vector<std::uint64_t> key(codec_.words());
  for (PlaceIndex p = 0; p < m.size(); ++p)
    if (m[p] > codec_.max_value(p)) return std::nullopt;
  if (codec_.lists_marked_places() &&
      static_cast<std::size_t>(std::count_if(m.begin(), m.end(), [](Tokens v) { return v; })) >
          codec_.words())
    return std::nullopt;  // more marked places than any state has
  codec_.encode(m.data(), key.data());
  const std::size_t region = region_mask(table_.size());
  const std::uint64_t h = hash_words(key.data(), key.size());
  for (std::size_t slot = home_slot(h, table_.size());; slot = next_slot(slot, region)) {
    const std::uint64_t entry = table_[slot];
    const auto s = static_cast<StateIndex>(entry);
    if (s == kNoState) return std::nullopt;
    if ((entry >> 32) == (h >> 32) && std::memcmp(packed(s), key.data(), key.size() * 8) == 0)
      return s;
  }
}

void StateSpace::firing_transitions(StateIndex s, std::vector<Tokens>& m,
                                    std::vector<TransitionIndex>& out) const {
  m.resize(net_->place_count());
  codec_.decode(packed(s), m.data());
  out.clear();
  policy_->enabled(m.data(), out);
}

void StateSpace::firing_transitions(StateIndex s, MarkingBuffer& m,
                                    std::vector<TransitionIndex>& out) const {
  m.decode(codec_, packed(s));
  out.clear();
  policy_->enabled(m, out);
}

std::vector<TransitionIndex> StateSpace::firing_transitions(StateIndex s) const {
  std::vector<Tokens> m(net_->place_count());
  codec_.decode(packed(s), m.data());
  std::vector<TransitionIndex> out;
  policy_->enabled(m.data(), out);
  return out;
}

std::vector<TransitionIndex> StateSpace::path_to(StateIndex s) const {
  std::vector<StateIndex> chain;
  for (StateIndex x = s; x != kNoState; x = parent_[x]) chain.push_back(x);
  std::reverse(chain.begin(), chain.end());
  if (symmetry_) return path_through_orbits(chain);
  std::vector<TransitionIndex> path, fired;
  MarkingBuffer m(codec_);
  std::vector<std::uint64_t> next(codec_.words());
  for (std::size_t i = 1; i < chain.size(); ++i) {
    const StateIndex from = chain[i - 1], to = chain[i];
    firing_transitions(from, m, fired);
    for (TransitionIndex t : fired) {
      if (!successor(packed(from), m.data(), t, next.data())) continue;
      if (std::memcmp(next.data(), packed(to), next.size() * 8) == 0) {
        path.push_back(t);
        break;
      }
    }
  }
  return path;
}

// The packed marking after firing t from `from` (decoded in m); false when a count would not fit.
bool StateSpace::successor(const std::uint64_t* from, const Tokens* m, TransitionIndex t,
                           std::uint64_t* next) const {
  std::memcpy(next, from, codec_.words() * 8);
  const FiringPolicy::Compiled& c = policy_->compiled(t);
  for (std::uint32_t i = c.first_delta; i < c.end_delta; ++i) {
    const PlaceIndex p = policy_->delta_places()[i];
    const std::int64_t v = static_cast<std::int64_t>(m[p]) + policy_->delta_tokens()[i];
    if (v > codec_.max_value(p)) return false;
    codec_.set(next, p, static_cast<Tokens>(v));
  }
  return true;
}

// The states are orbits: follow the real markings from the initial one, at each step the
// transition whose successor lies in the next orbit of the chain.
std::vector<TransitionIndex> StateSpace::path_through_orbits(
    const std::vector<StateIndex>& chain) const {
  std::vector<TransitionIndex> path;
  Marking actual = net_->initial_marking();
  Symmetry::Scratch scratch;
  std::vector<TransitionIndex> fired;
  std::vector<std::uint64_t> key(codec_.words());
  for (std::size_t i = 1; i < chain.size(); ++i) {
    fired.clear();
    policy_->enabled(actual.data(), fired);
    for (TransitionIndex t : fired) {
      Marking after = net_->fire(t, actual);
      Marking canonical = after;
      symmetry_->canonicalize(canonical.data(), scratch);
      codec_.encode(canonical.data(), key.data());
      if (std::memcmp(key.data(), packed(chain[i]), key.size() * 8) == 0) {
        path.push_back(t);
        actual = std::move(after);
        break;
      }
    }
  }
  return path;
}

std::size_t StateSpace::memory_bytes() const {
  return packed_.bytes() + kinds_.bytes() + parent_.bytes() +
         (row_start_ ? row_start_->bytes() : 0) + (targets_ ? targets_->bytes() : 0) +
         table_.bytes();
}

void StateSpace::release_edges() {
  row_start_.reset();
  targets_.reset();
}

// ---------------------------------------------------------------------------------------------
// Explorer

class Explorer {
 public:
  Explorer(const Net& net, const ExplorationOptions& options) : net_(net), options_(options) {
    graph_.net_ = &net;
    graph_.rule_ = options.rule;
    graph_.policy_.emplace(net, options.rule, options.interleavings);
    const std::size_t n = net.place_count();
    std::vector<std::uint8_t> widths(n);
    const Marking m0 = net.initial_marking();
    // Structural bounds size the fields exactly; other places start small and grow on overflow.
    // A net whose every transition puts back as many tokens as it takes is bounded by its token
    // count, with no semiflow computation.
    const bool conservative =
        std::all_of(net.transitions().begin(), net.transitions().end(), [](const Transition& t) {
          std::uint64_t in = 0, out = 0;
          for (const Arc& a : t.inputs) in += a.multiplicity;
          for (const Arc& a : t.outputs) out += a.multiplicity;
          return in == out;
        });
    std::vector<std::optional<std::uint64_t>> bounds(n);
    std::uint64_t total = 0;
    for (Tokens v : m0) total += v;
    if (conservative) {
      bounds.assign(n, total);
      // Tighter per-place bounds from semiflows still help the packing: they are cheap on nets of
      // this size (about 0.1 s for the six-robot soccer), and a place bounded only by the token
      // count would take bits for every token of the net.
      if (n <= 1000) {
        const auto tight = structural_bounds(net, p_semiflows(net, 2000));
        for (PlaceIndex p = 0; p < n; ++p)
          if (tight[p] && *tight[p] < *bounds[p]) bounds[p] = tight[p];
      }
    } else {
      bounds = structural_bounds(net, p_semiflows(net, 2000));
    }
    unbounded_candidate_.assign(n, true);
    for (PlaceIndex p = 0; p < n; ++p) {
      if (bounds[p] && *bounds[p] <= 0xFFFFFFFFu) {
        widths[p] = bits_for(*bounds[p]);
        unbounded_candidate_[p] = false;
      } else {
        widths[p] = std::max<std::uint8_t>(2, bits_for(m0[p]));
      }
    }
    packed_widths_ = widths;
    const auto marked = static_cast<std::size_t>(
        std::count_if(m0.begin(), m0.end(), [](Tokens v) { return v != 0; }));
    graph_.codec_ = layout(std::move(widths), conservative, total, marked, options.store);
    // Without conservation the marked places may outgrow their slots: more are added as needed
    // (one state at a time), and past a quarter of the packed words the fields take over.
    slots_grow_ = graph_.codec_.lists_marked_places() && !conservative;
    graph_.max_per_place_.assign(n, 0);
    graph_.fired_.assign(net.transition_count(), false);
    any_candidate_ = std::find(unbounded_candidate_.begin(), unbounded_candidate_.end(), true) !=
                     unbounded_candidate_.end();
    // Orbits of markings that may grow without bound would need a Karp–Miller check on orbits.
    if (options.symmetry && !options.symmetry->trivial()) {
      if (any_candidate_)
        graph_.symmetry_refusal_ = "not every place of the net is structurally bounded";
      else
        graph_.symmetry_ = options.symmetry;
    }
  }

  // Bit-packed, or the marked places where, unless asked for, that takes at most a quarter of
  // the words: as many slots as the net has `tokens` where it conserves them (their count then
  // bounds the marked places), else twice the initially `marked` places to start with.
  static MarkingCodec layout(std::vector<std::uint8_t> widths, bool conservative,
                             std::uint64_t tokens, std::size_t marked, MarkingStore store) {
    MarkingCodec packed(std::move(widths));
    if (store == MarkingStore::kBitPacked) return packed;
    const std::uint64_t wanted = conservative ? tokens : 2 * std::uint64_t{marked};
    const auto slots = static_cast<std::size_t>(
        std::max<std::uint64_t>(1, std::min<std::uint64_t>(wanted, packed.places())));
    if (store == MarkingStore::kAutomatic && slots * 4 > packed.words()) return packed;
    return MarkingCodec::marked_places(packed.places(), slots);
  }

  // The state or memory limit the exploration has passed, if any.
  std::optional<ExplorationStatus> over_limit() const {
    if (options_.max_states && graph_.kinds_.size() > options_.max_states)
      return ExplorationStatus::kLimitReached;
    if (options_.max_bytes && graph_.memory_bytes() > options_.max_bytes)
      return ExplorationStatus::kMemoryLimit;
    return std::nullopt;
  }

  // About twice a second: how far the exploration is, `next` the first state not yet expanded.
  // `tangible`: the expanded states that are tangible or deadlocks.
  void report_progress(std::chrono::steady_clock::time_point started,
                       std::chrono::steady_clock::time_point& last_report, StateIndex next,
                       std::size_t tangible) {
    const auto now = std::chrono::steady_clock::now();
    if (!options_.progress || now - last_report <= std::chrono::milliseconds(500)) return;
    last_report = now;
    options_.progress({graph_.kinds_.size(), graph_.edge_count_, graph_.kinds_.size() - next,
                       std::chrono::duration<double>(now - started).count(), graph_.memory_bytes(),
                       tangible});
  }

  // State 0: the initial marking (canonical under the symmetry), with empty edge lists.
  void add_initial_state() {
    const Marking m0 = net_.initial_marking();
    std::vector<std::uint64_t> key(graph_.codec_.words());
    Marking start = m0;
    if (graph_.symmetry_) graph_.symmetry_->canonicalize(start.data(), scratch_);
    graph_.codec_.encode(start.data(), key.data());
    resize_table(1 << 12);
    insert(key.data(), hash_words(key.data(), key.size()), kNoState);
    graph_.max_per_place_.assign(m0.begin(), m0.end());
    std::uint64_t total = 0;
    for (Tokens v : m0) total += v;
    graph_.max_per_marking_ = total;
    if (any_candidate_) least_sum_.assign(1, total);
    graph_.row_start_ = std::make_shared<RowStarts>();
    graph_.targets_ = std::make_shared<Columns>();
    graph_.row_start_->push_back(0);
  }

  // After a refused allocation: the states found so far, for their count and size only.
  ExplorationResult out_of_memory() {
    ExplorationResult result;
    result.status = ExplorationStatus::kMemoryLimit;
    result.graph = std::move(graph_);
    return result;
  }

  ExplorationResult run() {
    const unsigned threads =
        options_.threads ? options_.threads : std::max(1u, std::thread::hardware_concurrency());
    // Widening and the Karp–Miller check need markings one at a time.
    if (threads > 1 && !any_candidate_ && !slots_grow_) return run_levels(threads);
    const auto started = std::chrono::steady_clock::now();
    ExplorationResult result;
    std::vector<std::uint64_t> key(graph_.codec_.words());
    add_initial_state();

    MarkingBuffer m(graph_.codec_);
    std::vector<TransitionIndex> fire;
    std::vector<StateIndex> successors;
    auto last_report = started;
    // Breadth-first levels: [level_begin, level_end) is being expanded.
    StateIndex level_begin = 0, level_end = 1;
    for (StateIndex s = 0; s < graph_.kinds_.size(); ++s) {
      if (s == level_end) {
        order_level(level_begin, level_end);
        level_begin = level_end;
        level_end = static_cast<StateIndex>(graph_.kinds_.size());
      }
      // Every state: in a wide net one state may take a millisecond, and Ctrl-C is heard within
      // one.
      if (options_.cancel && options_.cancel->load(std::memory_order_relaxed)) {
        result.status = ExplorationStatus::kCancelled;
        break;
      }
      if ((s & 4095) == 0) report_progress(started, last_report, s, graph_.tangible_);
      if (const auto limit = over_limit()) {
        result.status = *limit;
        break;
      }
      bool restart = true;
      while (restart) {
        restart = false;
        const std::size_t words = graph_.codec_.words();
        key.resize(words);
        if (m.lists_marked_places() != graph_.codec_.lists_marked_places())
          m = MarkingBuffer(graph_.codec_);  // the fields took over from the slots
        m.decode(graph_.codec_, graph_.packed(s));
        fire.clear();
        const bool vanishing = graph_.policy_->enabled(m, fire);
        const std::uint64_t current_sum = m.token_sum();
        successors.clear();
        const SuccessorKeys keys = successor_keys(s, m.data(), fire, words);
        if (keys == SuccessorKeys::kTooManyTokens) {
          // More tokens than a marking holds, without a witness of unboundedness: stop, and say
          // the exploration did not finish (not that the net is unbounded).
          result.status = ExplorationStatus::kLimitReached;
          finish(result, started);
          return result;
        }
        restart = keys == SuccessorKeys::kWidened;
        if (restart) continue;
        prefetch_known_successors(fire.size());
        if (!insert_successors(s, fire, words, current_sum, successors, result)) {
          finish(result, started);
          return result;
        }
        record_expansion(s, vanishing, fire, m.tokens(), successors);
      }
    }
    finish(result, started);
    return result;
  }

 private:
  // ------------------------------------------------------------------------------------------
  // The steps of expanding one state in run(), in the order run() takes them.

  // How computing a state's successor markings ended.
  enum class SuccessorKeys {
    kReady,          // batch_keys_ and batch_hash_ hold one marking per transition of `fire`
    kWidened,        // a place overflowed its field and was widened: expand the state again
    kTooManyTokens,  // a place would hold more than 2³² − 1 tokens
  };

  // The successor markings of state `s` (decoded in `m`) by the transitions of `fire`, packed
  // into batch_keys_ with their hashes in batch_hash_. Successor markings first, then their table
  // slots are prefetched together so that the cache misses of the lookups overlap instead of
  // queueing.
  SuccessorKeys successor_keys(StateIndex s, const Tokens* m,
                               const std::vector<TransitionIndex>& fire, std::size_t words) {
    batch_keys_.resize(fire.size() * words);
    batch_hash_.resize(fire.size());
    for (std::size_t k = 0; k < fire.size(); ++k) {
      const TransitionIndex t = fire[k];
      std::uint64_t* next = batch_keys_.data() + k * words;
      std::memcpy(next, graph_.packed(s), words * 8);
      const FiringPolicy::Compiled& c = graph_.policy_->compiled(t);
      for (std::uint32_t i = c.first_delta; i < c.end_delta; ++i) {
        const PlaceIndex p = graph_.policy_->delta_places()[i];
        const std::int64_t v = static_cast<std::int64_t>(m[p]) + graph_.policy_->delta_tokens()[i];
        if (v > graph_.codec_.max_value(p)) {
          if (v > 0xFFFFFFFFLL) return SuccessorKeys::kTooManyTokens;
          widen(p, static_cast<std::uint64_t>(v));
          return SuccessorKeys::kWidened;
        }
        if (slots_grow_ && v > 0 && m[p] == 0 && next[words - 1] != MarkingCodec::kEmptySlot) {
          add_slots();  // one more marked place than the slots hold
          return SuccessorKeys::kWidened;
        }
        graph_.codec_.set(next, p, static_cast<Tokens>(v));
      }
      if (graph_.symmetry_) to_canonical(next, symmetry_marking_, scratch_);
      batch_hash_[k] = hash_words(next, words);
      __builtin_prefetch(graph_.table_.data() + home_slot(batch_hash_[k], graph_.table_.size()));
    }
    return SuccessorKeys::kReady;
  }

  // Prefetches the packed markings of the first `count` successors whose home slot holds a
  // state of the same hash: most likely that state, when it is known already.
  void prefetch_known_successors(std::size_t count) const {
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint64_t entry = graph_.table_[home_slot(batch_hash_[k], graph_.table_.size())];
      if ((entry >> 32) == (batch_hash_[k] >> 32) && static_cast<StateIndex>(entry) != kNoState)
        __builtin_prefetch(graph_.packed(static_cast<StateIndex>(entry)));
    }
  }

  // Inserts the successors from successor_keys, in the order of `fire`, and appends the states
  // they are to `successors`; a new one raises the bounds seen so far. False when a new one
  // proves the net unbounded, with `result` saying so.
  bool insert_successors(StateIndex s, const std::vector<TransitionIndex>& fire, std::size_t words,
                         std::uint64_t current_sum, std::vector<StateIndex>& successors,
                         ExplorationResult& result) {
    for (std::size_t k = 0; k < fire.size(); ++k) {
      const TransitionIndex t = fire[k];
      const std::uint64_t* next = batch_keys_.data() + k * words;
      const std::size_t before = graph_.kinds_.size();
      const StateIndex target = insert(next, batch_hash_[k], s);
      if (graph_.kinds_.size() != before) {
        const FiringPolicy::Compiled& c = graph_.policy_->compiled(t);
        std::int64_t sum_change = 0;
        bool grows_candidate = false;
        for (std::uint32_t i = c.first_delta; i < c.end_delta; ++i) {
          const PlaceIndex p = graph_.policy_->delta_places()[i];
          const std::int64_t d = graph_.policy_->delta_tokens()[i];
          sum_change += d;
          if (!graph_.symmetry_)
            graph_.max_per_place_[p] =
                std::max(graph_.max_per_place_[p], graph_.codec_.get(next, p));
          if (d > 0 && unbounded_candidate_[p]) grows_candidate = true;
        }
        if (graph_.symmetry_) raise_bounds(next, graph_.max_per_place_);
        const std::uint64_t sum = current_sum + static_cast<std::uint64_t>(sum_change);
        graph_.max_per_marking_ = std::max(graph_.max_per_marking_, sum);
        if (any_candidate_) least_sum_.push_back(std::min(sum, least_sum_[s]));
        if (grows_candidate && any_candidate_) {
          if (auto witness = covers_ancestor(target, sum)) {
            result.status = ExplorationStatus::kUnbounded;
            result.unbounded = std::move(witness);
            return false;
          }
        }
      }
      successors.push_back(target);
    }
    return true;
  }

  // State `s` is expanded: its kind, the counts, and its row of edges.
  void record_expansion(StateIndex s, bool vanishing, const std::vector<TransitionIndex>& fire,
                        const std::vector<Tokens>& m, const std::vector<StateIndex>& successors) {
    for (TransitionIndex t : fire) graph_.fired_[t] = true;
    StateKind kind = vanishing ? StateKind::kVanishing
                               : (fire.empty() ? StateKind::kDeadlock : StateKind::kTangible);
    graph_.kinds_[s] = static_cast<std::uint8_t>(kind);
    if (kind != StateKind::kVanishing) ++graph_.tangible_;
    if (kind == StateKind::kDeadlock) ++graph_.deadlocks_;
    if (graph_.symmetry_) count_orbit(m, kind);
    StateIndex* out = graph_.targets_->extend(successors.size());
    std::copy(successors.begin(), successors.end(), out);
    graph_.edge_count_ += successors.size();
    graph_.row_start_->push_back(graph_.edge_count_);
  }

  // ------------------------------------------------------------------------------------------
  // Breadth-first exploration on several threads, one level at a time. The numbering is the
  // sequential one: a level's new states are renumbered by their packed markings (order_level)
  // whatever order they were found in, and each keeps as parent the first state of the level,
  // in index order, that reaches it.

  // One chunk of a level, expanded by one thread: the states each state leads to, and the
  // successor markings not in the table yet ("fresh").
  struct Chunk {
    StateIndex begin = 0, end = 0;
    std::vector<std::uint8_t> kinds;
    std::vector<std::uint32_t> row_end;  // successors of the chunk's states so far
    std::vector<StateIndex> targets;     // known states; fresh ones are filled in later
    struct Fresh {
      std::uint32_t position;  // in targets
      StateIndex source;
      std::uint64_t hash;
    };
    std::vector<Fresh> fresh;
    std::vector<std::uint64_t> fresh_keys;          // words per fresh successor
    std::vector<StateIndex> fresh_index;            // the state each fresh successor is
    std::vector<std::vector<std::uint32_t>> owned;  // per thread: the fresh successors it stores
    std::uint64_t edge_offset = 0;
  };

  // What one thread keeps while it expands and inserts.
  struct Worker {
    std::optional<MarkingBuffer> m;
    std::vector<Tokens> canonical;
    std::vector<TransitionIndex> fire;
    std::vector<std::uint64_t> keys, hashes;
    Symmetry::Scratch scratch;
    std::vector<std::uint8_t> fired;
    std::vector<Tokens> max_tokens;
    std::uint64_t max_sum = 0;
    std::size_t tangible = 0, deadlocks = 0;
    double represented = 0, represented_tangible = 0;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> born;  // (chunk, fresh) first seen
    std::vector<std::uint64_t> local_table;
    std::size_t offset = 0;  // index of its first new state
  };

  template <typename Work>
  static void on_threads(unsigned threads, const Work& work) {
    std::vector<std::thread> others;
    for (unsigned t = 1; t < threads; ++t) others.emplace_back(work, t);
    work(0u);
    for (std::thread& t : others) t.join();
  }

  ExplorationResult run_levels(unsigned threads) {
    const auto started = std::chrono::steady_clock::now();
    order_threads_ = threads;
    ExplorationResult result;
    const std::size_t n = net_.place_count();
    add_initial_state();
    std::vector<Worker> workers(threads);
    for (Worker& w : workers) {
      w.fired.assign(net_.transition_count(), 0);
      w.max_tokens.assign(n, 0);
    }
    std::vector<Chunk> chunks;
    auto last_report = started;
    StateIndex level_begin = 0, level_end = 1;
    while (level_begin < level_end) {
      if (options_.cancel && options_.cancel->load(std::memory_order_relaxed)) {
        result.status = ExplorationStatus::kCancelled;
        break;
      }
      report_progress(started, last_report, level_begin, tangible_so_far(workers));
      if (const auto limit = over_limit()) {
        result.status = *limit;
        break;
      }
      // In slices, so that the buffers of a wide level stay small; a slice's new states are in
      // the table before the next slice looks its successors up, so the first state of the
      // level that reaches a marking is still its parent.
      // A slice that took long (costly successors: the canonical markings of a large team) is
      // followed by smaller ones, so that Ctrl-C and a time budget are heard within about half a
      // second; the states are numbered the same whatever the slices.
      bool cancelled = false, out_of_memory = false;
      for (StateIndex slice = level_begin, step; slice < level_end && !cancelled && !out_of_memory;
           slice += step) {
        step = std::min(slice_, level_end - slice);
        const auto slice_started = std::chrono::steady_clock::now();
        expand_level(slice, slice + step, threads, workers, chunks);
        const double took =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - slice_started).count();
        if (took > 0.5 && slice_ > kMinSlice) slice_ /= 2;
        if (took < 0.1 && slice_ < kMaxSlice) slice_ *= 2;
        report_progress(started, last_report, slice, tangible_so_far(workers));
        cancelled = options_.cancel && options_.cancel->load(std::memory_order_relaxed);
        out_of_memory = options_.max_bytes && graph_.memory_bytes() > options_.max_bytes;
      }
      if (cancelled) {  // a wide level takes long: Ctrl-C is heard after a slice
        result.status = ExplorationStatus::kCancelled;
        break;
      }
      if (out_of_memory) {  // and a wide level may fill the memory before it ends
        result.status = ExplorationStatus::kMemoryLimit;
        break;
      }
      const auto next_end = static_cast<StateIndex>(graph_.kinds_.size());
      order_level(level_begin, level_end);
      level_begin = level_end;
      level_end = next_end;
    }
    for (const Worker& w : workers) {
      for (TransitionIndex t = 0; t < net_.transition_count(); ++t)
        if (w.fired[t]) graph_.fired_[t] = true;
      for (PlaceIndex p = 0; p < n; ++p)
        graph_.max_per_place_[p] = std::max(graph_.max_per_place_[p], w.max_tokens[p]);
      graph_.max_per_marking_ = std::max(graph_.max_per_marking_, w.max_sum);
      graph_.tangible_ += w.tangible;
      graph_.deadlocks_ += w.deadlocks;
      graph_.represented_ += w.represented;
      graph_.represented_tangible_ += w.represented_tangible;
    }
    // The level buffers grew by doubling and were freed in pieces; hand their pages back before
    // the chain is built from the graph.
    chunks = {};
    workers = {};
    ::malloc_trim(0);
    finish(result, started);
    return result;
  }

  static std::size_t tangible_so_far(const std::vector<Worker>& workers) {
    std::size_t n = 0;
    for (const Worker& w : workers) n += w.tangible;
    return n;
  }

  // Expands the states [begin, end) and appends the level they lead to (not yet renumbered).
  void expand_level(StateIndex begin, StateIndex end, unsigned threads,
                    std::vector<Worker>& workers, std::vector<Chunk>& chunks) {
    constexpr StateIndex kChunk = 2048;
    const std::size_t count = (end - begin + kChunk - 1) / kChunk;
    chunks.resize(count);
    const unsigned used = static_cast<unsigned>(std::min<std::size_t>(threads, count));
    std::atomic<std::size_t> next{0};
    on_threads(used, [&](unsigned t) {
      for (std::size_t c; (c = next.fetch_add(1)) < count;) {
        chunks[c].begin = begin + static_cast<StateIndex>(c) * kChunk;
        chunks[c].end = std::min<StateIndex>(end, chunks[c].begin + kChunk);
        expand_chunk(chunks[c], workers[t], used);
      }
    });
    // Room for every fresh marking before any thread inserts: the regions depend on the size.
    std::size_t fresh = 0, edges = 0;
    for (const Chunk& c : chunks) {
      fresh += c.fresh.size();
      edges += c.targets.size();
    }
    std::size_t capacity = graph_.table_.size();
    while ((graph_.kinds_.size() + fresh) * 10 > capacity * 7) capacity *= 2;
    if (capacity != graph_.table_.size()) resize_table(capacity);
    on_threads(used, [&](unsigned t) { deduplicate(chunks, workers[t], t); });
    std::size_t born = 0;
    for (unsigned t = used; t < threads; ++t) workers[t].born.clear();
    for (Worker& w : workers) {
      w.offset = graph_.kinds_.size() + born;
      born += w.born.size();
    }
    if (graph_.kinds_.size() + born >= kNoState - 1)
      throw std::length_error("more than 2^32 - 2 states");
    graph_.packed_.extend(born * graph_.codec_.words());
    graph_.kinds_.extend(born);
    graph_.parent_.extend(born);
    StateIndex* targets = graph_.targets_->extend(edges);
    for (Chunk& c : chunks) {
      c.edge_offset = graph_.edge_count_;
      for (StateIndex s = c.begin; s < c.end; ++s) {
        graph_.kinds_[s] = c.kinds[s - c.begin];
        graph_.row_start_->push_back(graph_.edge_count_ + c.row_end[s - c.begin]);
      }
      graph_.edge_count_ += c.targets.size();
    }
    on_threads(used, [&](unsigned t) { settle(chunks, workers[t], t); });
    std::atomic<std::size_t> next_copy{0};
    on_threads(used, [&](unsigned) {
      for (std::size_t k; (k = next_copy.fetch_add(1)) < count;) {
        Chunk& c = chunks[k];
        for (std::size_t i = 0; i < c.fresh.size(); ++i)
          c.targets[c.fresh[i].position] = c.fresh_index[i];
        std::copy(c.targets.begin(), c.targets.end(),
                  targets + (c.edge_offset - (graph_.edge_count_ - edges)));
      }
    });
  }

  // Expands the states of one chunk: kinds, successors, and the successor markings the table
  // does not have (the table is only read here).
  void expand_chunk(Chunk& c, Worker& w, unsigned threads) {
    const std::size_t words = graph_.codec_.words();
    const FiringPolicy& policy = *graph_.policy_;
    const std::size_t region = region_mask(graph_.table_.size());
    c.owned.resize(threads);
    for (auto& list : c.owned) list.clear();
    c.kinds.clear();
    c.row_end.clear();
    c.targets.clear();
    c.fresh.clear();
    c.fresh_keys.clear();
    if (!w.m) w.m.emplace(graph_.codec_);
    MarkingBuffer& m = *w.m;
    for (StateIndex s = c.begin; s < c.end; ++s) {
      m.decode(graph_.codec_, graph_.packed(s));
      w.fire.clear();
      const bool vanishing = policy.enabled(m, w.fire);
      const std::uint64_t current_sum = m.token_sum();
      w.keys.resize(w.fire.size() * words);
      w.hashes.resize(w.fire.size());
      for (std::size_t k = 0; k < w.fire.size(); ++k) {
        std::uint64_t* next = w.keys.data() + k * words;
        std::memcpy(next, graph_.packed(s), words * 8);
        const FiringPolicy::Compiled& t = policy.compiled(w.fire[k]);
        for (std::uint32_t i = t.first_delta; i < t.end_delta; ++i) {
          const PlaceIndex p = policy.delta_places()[i];
          const std::int64_t v = static_cast<std::int64_t>(m.data()[p]) + policy.delta_tokens()[i];
          assert(v >= 0 && v <= graph_.codec_.max_value(p));  // every place structurally bounded
          graph_.codec_.set(next, p, static_cast<Tokens>(v));
        }
        if (graph_.symmetry_) to_canonical(next, w.canonical, w.scratch);
        w.hashes[k] = hash_words(next, words);
        __builtin_prefetch(graph_.table_.data() + home_slot(w.hashes[k], graph_.table_.size()));
      }
      for (std::size_t k = 0; k < w.fire.size(); ++k) {
        const std::uint64_t* next = w.keys.data() + k * words;
        const StateIndex known = lookup(next, w.hashes[k], region);
        if (known == kNoState) {
          c.owned[owner(w.hashes[k], threads)].push_back(
              static_cast<std::uint32_t>(c.fresh.size()));
          c.fresh.push_back({static_cast<std::uint32_t>(c.targets.size()), s, w.hashes[k]});
          c.fresh_keys.insert(c.fresh_keys.end(), next, next + words);
          note_fresh(w, next, w.fire[k], current_sum);
        }
        c.targets.push_back(known);
      }
      for (TransitionIndex t : w.fire) w.fired[t] = 1;
      const StateKind kind = vanishing
                                 ? StateKind::kVanishing
                                 : (w.fire.empty() ? StateKind::kDeadlock : StateKind::kTangible);
      c.kinds.push_back(static_cast<std::uint8_t>(kind));
      if (kind != StateKind::kVanishing) ++w.tangible;
      if (kind == StateKind::kDeadlock) ++w.deadlocks;
      if (graph_.symmetry_) {
        const double orbit = orbit_size(m.tokens(), w.canonical, w.scratch);
        w.represented += orbit;
        if (kind != StateKind::kVanishing) w.represented_tangible += orbit;
      }
      c.row_end.push_back(static_cast<std::uint32_t>(c.targets.size()));
    }
    c.fresh_index.assign(c.fresh.size(), kNoState);
  }

  // The bounds a fresh successor (found by firing t) reaches.
  void note_fresh(Worker& w, const std::uint64_t* next, TransitionIndex t,
                  std::uint64_t current_sum) const {
    const FiringPolicy& policy = *graph_.policy_;
    const FiringPolicy::Compiled& c = policy.compiled(t);
    std::int64_t change = 0;
    for (std::uint32_t i = c.first_delta; i < c.end_delta; ++i) {
      const PlaceIndex p = policy.delta_places()[i];
      change += policy.delta_tokens()[i];
      if (!graph_.symmetry_)
        w.max_tokens[p] = std::max(w.max_tokens[p], graph_.codec_.get(next, p));
    }
    if (graph_.symmetry_) raise_bounds(next, w.max_tokens);
    w.max_sum = std::max(w.max_sum, current_sum + static_cast<std::uint64_t>(change));
  }

  // The thread that stores a new marking: the table is grown before any thread inserts in a
  // level, so the region of a hash is known while the level is expanded.
  // A table still too small for regions is one region: thread 0 stores all (it may grow past the
  // size for regions before the level's states are stored, which keeps them one thread's).
  std::size_t owner(std::uint64_t hash, unsigned threads) const {
    return graph_.table_.size() < kRegionedFrom ? 0 : (hash >> 58) % threads;
  }

  StateIndex lookup(const std::uint64_t* key, std::uint64_t hash, std::size_t region) const {
    const std::size_t words = graph_.codec_.words();
    for (std::size_t slot = home_slot(hash, graph_.table_.size());;
         slot = next_slot(slot, region)) {
      const std::uint64_t entry = graph_.table_[slot];
      const auto s = static_cast<StateIndex>(entry);
      if (s == kNoState) return kNoState;
      if ((entry >> 32) == (hash >> 32) && std::memcmp(graph_.packed(s), key, words * 8) == 0)
        return s;
    }
  }

  // Thread t takes the fresh markings it owns (by table region), in the order the level found
  // them, and keeps the first of each: its source is the smallest.
  void deduplicate(std::vector<Chunk>& chunks, Worker& w, unsigned t) const {
    const std::size_t words = graph_.codec_.words();
    std::size_t mine = 0;
    for (const Chunk& c : chunks) mine += c.owned[t].size();
    w.born.clear();
    std::size_t capacity = 16;
    while (capacity < 2 * mine) capacity *= 2;
    w.local_table.assign(capacity, kEmptySlot);
    const std::size_t local_mask = capacity - 1;
    for (std::uint32_t ci = 0; ci < chunks.size(); ++ci) {
      Chunk& c = chunks[ci];
      for (const std::uint32_t fi : c.owned[t]) {
        const std::uint64_t hash = c.fresh[fi].hash;
        const std::uint64_t* key = c.fresh_keys.data() + std::size_t{fi} * words;
        for (std::size_t slot = (hash >> 16) & local_mask;; slot = (slot + 1) & local_mask) {
          const std::uint64_t entry = w.local_table[slot];
          if (entry == kEmptySlot) {
            w.local_table[slot] = ((hash >> 32) << 32) | w.born.size();
            c.fresh_index[fi] = static_cast<StateIndex>(w.born.size());
            w.born.emplace_back(ci, fi);
            break;
          }
          const auto local = static_cast<std::uint32_t>(entry);
          const auto [bc, bf] = w.born[local];
          if ((entry >> 32) == (hash >> 32) &&
              std::memcmp(chunks[bc].fresh_keys.data() + std::size_t{bf} * words, key, words * 8) ==
                  0) {
            c.fresh_index[fi] = local;
            break;
          }
        }
      }
    }
  }

  // Thread t stores the new states it kept, enters them in its table regions, and turns the
  // local numbers of its fresh markings into state indices.
  void settle(std::vector<Chunk>& chunks, Worker& w, unsigned t) {
    const std::size_t words = graph_.codec_.words();
    const std::size_t region = region_mask(graph_.table_.size());
    for (std::size_t j = 0; j < w.born.size(); ++j) {
      const auto [ci, fi] = w.born[j];
      const Chunk& c = chunks[ci];
      const auto index = static_cast<StateIndex>(w.offset + j);
      std::memcpy(graph_.packed_.data() + std::size_t{index} * words,
                  c.fresh_keys.data() + std::size_t{fi} * words, words * 8);
      graph_.parent_[index] = c.fresh[fi].source;
      graph_.kinds_[index] = static_cast<std::uint8_t>(StateKind::kTangible);
      const std::uint64_t hash = c.fresh[fi].hash;
      std::size_t slot = home_slot(hash, graph_.table_.size());
      while (static_cast<StateIndex>(graph_.table_[slot]) != kNoState)
        slot = next_slot(slot, region);
      graph_.table_[slot] = ((hash >> 32) << 32) | index;
    }
    for (Chunk& c : chunks)
      for (const std::uint32_t fi : c.owned[t])
        c.fresh_index[fi] = static_cast<StateIndex>(w.offset + c.fresh_index[fi]);
  }

  void finish(ExplorationResult& result, std::chrono::steady_clock::time_point started) {
    if (graph_.symmetry_) {
      close_over_orbits();
    } else {
      graph_.represented_ = static_cast<double>(graph_.kinds_.size());
      graph_.represented_tangible_ = static_cast<double>(graph_.tangible_);
    }
    result.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    result.graph = std::move(graph_);
  }

  // The level after [expanded_begin, expanded_end) has been discovered and none of it expanded:
  // renumber it in the order of its packed markings. Successive states then differ in few places,
  // so the neighbours of consecutive states lie close together in every per-state array — the
  // solvers' sweeps read them with far fewer cache misses — while the numbering stays
  // breadth-first (shortest paths, and the order in which Gauss–Seidel converges well here).
  void order_level(StateIndex expanded_begin, StateIndex expanded_end) {
    const StateIndex first = expanded_end;
    const std::size_t count = graph_.kinds_.size() - first;
    if (count < 2) return;
    const std::size_t words = graph_.codec_.words();
    // Highest word first, so that the order is the numeric order of the whole packed marking.
    auto less = [&](StateIndex a, StateIndex b) {
      const std::uint64_t* x = graph_.packed(a);
      const std::uint64_t* y = graph_.packed(b);
      for (std::size_t w = words; w-- > 0;)
        if (x[w] != y[w]) return x[w] < y[w];
      return false;
    };
    level_order_.resize(count);
    for (std::size_t k = 0; k < count; ++k) level_order_[k] = first + static_cast<StateIndex>(k);
    // The table slots of the old indices, found before any of them changes.
    auto find_slots = [&] {
      const std::size_t region = region_mask(graph_.table_.size());
      level_slot_.resize(count);
      for (std::size_t k = 0; k < count; ++k) {
        const StateIndex old = first + static_cast<StateIndex>(k);
        std::size_t slot = home_slot(hash_words(graph_.packed(old), words), graph_.table_.size());
        while (static_cast<StateIndex>(graph_.table_[slot]) != old) slot = next_slot(slot, region);
        level_slot_[k] = slot;
      }
    };
    if (order_threads_ > 1 && count >= (1u << 14)) {
      std::thread slots(find_slots);  // both only read the table and the markings
      std::sort(level_order_.begin(), level_order_.end(), less);
      slots.join();
    } else {
      std::sort(level_order_.begin(), level_order_.end(), less);
      find_slots();
    }
    level_position_.resize(count);
    for (std::size_t k = 0; k < count; ++k)
      level_position_[level_order_[k] - first] = first + static_cast<StateIndex>(k);
    for (std::size_t k = 0; k < count; ++k) {
      std::uint64_t& entry = graph_.table_[level_slot_[k]];
      entry = (entry & ~std::uint64_t{0xFFFFFFFFu}) | level_position_[k];
    }
    level_packed_.assign(graph_.packed(first), graph_.packed(first) + count * words);
    level_parent_.assign(graph_.parent_.data() + first, graph_.parent_.data() + first + count);
    if (!least_sum_.empty()) level_sum_.assign(least_sum_.begin() + first, least_sum_.end());
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t from = level_order_[k] - first;
      std::memcpy(graph_.packed_.data() + (first + k) * words, level_packed_.data() + from * words,
                  words * 8);
      graph_.parent_[first + k] = level_parent_[from];
      if (!least_sum_.empty()) least_sum_[first + k] = level_sum_[from];
    }
    // Only the level just expanded has edges into the new one.
    StateIndex* targets = graph_.targets_->data();
    for (std::uint64_t e = (*graph_.row_start_)[expanded_begin]; e < graph_.edge_count_; ++e)
      if (targets[e] >= first) targets[e] = level_position_[targets[e] - first];
  }

  // A successor marking, packed, replaced by the canonical member of its orbit (`buffer` and
  // `scratch` are the calling thread's).
  void to_canonical(std::uint64_t* packed, std::vector<Tokens>& buffer,
                    Symmetry::Scratch& scratch) const {
    buffer.resize(net_.place_count());
    graph_.codec_.decode(packed, buffer.data());
    graph_.symmetry_->canonicalize(buffer.data(), scratch);
    graph_.codec_.encode(buffer.data(), packed);
  }

  // How many markings the canonical marking `m` stands for: its orbit's size.
  double orbit_size(const std::vector<Tokens>& m, std::vector<Tokens>& buffer,
                    Symmetry::Scratch& scratch) const {
    buffer.assign(m.begin(), m.end());
    return graph_.symmetry_->group_order() /
           static_cast<double>(graph_.symmetry_->canonicalize(buffer.data(), scratch));
  }

  // The per-place bounds of a new canonical state; closed over place orbits at the end.
  void raise_bounds(const std::uint64_t* packed, std::vector<Tokens>& bounds) const {
    for (PlaceIndex p = 0; p < net_.place_count(); ++p)
      bounds[p] = std::max(bounds[p], graph_.codec_.get(packed, p));
  }

  void count_orbit(const std::vector<Tokens>& m, StateKind kind) {
    const double orbit = orbit_size(m, symmetry_marking_, scratch_);
    graph_.represented_ += orbit;
    if (kind != StateKind::kVanishing) graph_.represented_tangible_ += orbit;
  }

  // A place's bound is the largest over its orbit; a transition fires when one of its orbit does.
  void close_over_orbits() {
    const Symmetry& g = *graph_.symmetry_;
    std::vector<Tokens> bound(net_.place_count(), 0);
    for (PlaceIndex p = 0; p < net_.place_count(); ++p)
      bound[g.place_orbit(p)] = std::max(bound[g.place_orbit(p)], graph_.max_per_place_[p]);
    for (PlaceIndex p = 0; p < net_.place_count(); ++p)
      graph_.max_per_place_[p] = bound[g.place_orbit(p)];
    std::vector<bool> fires(net_.transition_count(), false);
    for (TransitionIndex t = 0; t < net_.transition_count(); ++t)
      if (graph_.fired_[t]) fires[g.transition_orbit(t)] = true;
    for (TransitionIndex t = 0; t < net_.transition_count(); ++t)
      graph_.fired_[t] = fires[g.transition_orbit(t)];
  }

  StateIndex insert(const std::uint64_t* key, std::uint64_t hash, StateIndex parent) {
    const std::size_t words = graph_.codec_.words();
    const std::size_t region = region_mask(graph_.table_.size());
    const std::uint64_t tag = hash >> 32;
    std::size_t slot = home_slot(hash, graph_.table_.size());
    for (;; slot = next_slot(slot, region)) {
      const std::uint64_t entry = graph_.table_[slot];
      const auto s = static_cast<StateIndex>(entry);
      if (s == kNoState) break;
      if ((entry >> 32) == tag && std::memcmp(graph_.packed(s), key, words * 8) == 0) return s;
    }
    if (graph_.kinds_.size() >= kNoState - 1) throw std::length_error("more than 2^32 - 2 states");
    const auto index = static_cast<StateIndex>(graph_.kinds_.size());
    std::uint64_t* dst = graph_.packed_.extend(words);
    std::memcpy(dst, key, words * 8);
    graph_.kinds_.push_back(static_cast<std::uint8_t>(StateKind::kTangible));
    graph_.parent_.push_back(parent);
    graph_.table_[slot] = (tag << 32) | index;
    if (graph_.kinds_.size() * 10 > graph_.table_.size() * 7)
      resize_table(graph_.table_.size() * 2);
    return index;
  }

  void resize_table(std::size_t capacity) {
    graph_.table_.release();
    graph_.table_.resize(capacity, kEmptySlot);
    const std::size_t words = graph_.codec_.words();
    const std::size_t region = region_mask(capacity);
    for (StateIndex s = 0; s < graph_.kinds_.size(); ++s) {
      const std::uint64_t h = hash_words(graph_.packed(s), words);
      std::size_t slot = home_slot(h, capacity);
      while (static_cast<StateIndex>(graph_.table_[slot]) != kNoState)
        slot = next_slot(slot, region);
      graph_.table_[slot] = ((h >> 32) << 32) | s;
    }
  }

  // A place overflowed its field: re-encode every stored marking with a wider field.
  void widen(PlaceIndex place, std::uint64_t value) {
    std::vector<std::uint8_t> widths = graph_.codec_.widths();
    widths[place] =
        std::min<std::uint8_t>(32, std::max<std::uint8_t>(bits_for(value), widths[place] + 4));
    repack(MarkingCodec(widths));
  }

  // Twice the slots for marked places, or past a quarter of the packed words the packed fields,
  // as wide as the counts seen so far.
  void add_slots() {
    const std::size_t slots = 2 * graph_.codec_.words();
    std::vector<std::uint8_t> widths = packed_widths_;
    for (PlaceIndex p = 0; p < widths.size(); ++p)
      widths[p] = std::max(widths[p], bits_for(graph_.max_per_place_[p]));
    MarkingCodec packed(std::move(widths));
    if (slots * 4 > packed.words() || slots >= packed.places()) {
      slots_grow_ = false;
      repack(std::move(packed));
    } else {
      repack(MarkingCodec::marked_places(packed.places(), slots));
    }
  }

  // Every state in another layout; the index rehashed.
  void repack(MarkingCodec codec) {
    detail::MappedArray<std::uint64_t> repacked;
    std::vector<Tokens> m(net_.place_count());
    for (StateIndex s = 0; s < graph_.kinds_.size(); ++s) {
      graph_.codec_.decode(graph_.packed(s), m.data());
      codec.encode(m.data(), repacked.extend(codec.words()));
    }
    graph_.packed_ = std::move(repacked);
    graph_.codec_ = std::move(codec);
    resize_table(graph_.table_.size());
  }

  // Karp–Miller: a new marking (of `tokens` tokens) that strictly covers one of its ancestors
  // proves unboundedness. It has more tokens than the ancestor it covers: the walk ends where
  // no ancestor above has fewer.
  std::optional<UnboundedWitness> covers_ancestor(StateIndex fresh, std::uint64_t tokens) {
    for (StateIndex a = graph_.parent_[fresh]; a != kNoState && least_sum_[a] < tokens;
         a = graph_.parent_[a]) {
      std::optional<PlaceIndex> strict;
      if (graph_.codec_.covers(graph_.packed(fresh), graph_.packed(a), strict) && strict) {
        const Marking mine = graph_.marking(fresh), theirs = graph_.marking(a);
        UnboundedWitness w;
        w.place = *strict;
        w.prefix = graph_.path_to(a);
        std::vector<TransitionIndex> full = graph_.path_to(fresh);
        w.pump.assign(full.begin() + static_cast<std::ptrdiff_t>(w.prefix.size()), full.end());
        if (pumps_for_ever(theirs, mine, w.pump)) return w;
      }
    }
    return std::nullopt;
  }

  // Whether the sequence that led from `from` to the larger `to` can be repeated for ever: with
  // Δ = to − from, it stays fireable from from + nΔ for every n. Plain arcs only gain from more
  // tokens; an inhibitor arc of a step must see no growth on its place, and (GSPN rule) no
  // transition that would pre-empt a step — an immediate of higher priority, or any immediate
  // before a timed step — may become enabled by the growth (Karp–Miller is not sound otherwise).
  bool pumps_for_ever(const std::vector<Tokens>& from, const std::vector<Tokens>& to,
                      const std::vector<TransitionIndex>& pump) const {
    const std::size_t n = net_.place_count();
    std::vector<std::int64_t> delta(n);
    for (PlaceIndex p = 0; p < n; ++p)
      delta[p] = static_cast<std::int64_t>(to[p]) - static_cast<std::int64_t>(from[p]);
    auto grows = [&](PlaceIndex p) { return delta[p] > 0; };
    Marking m(from.begin(), from.end());
    for (TransitionIndex t : pump) {
      const Transition& tr = net_.transition(t);
      for (const Arc& a : tr.inhibitors)
        if (grows(a.place)) return false;
      if (options_.rule == FiringRule::kGspn)
        for (TransitionIndex u = 0; u < net_.transition_count(); ++u) {
          const Transition& ur = net_.transition(u);
          if (!ur.immediate() || !(ur.weight > 0)) continue;
          if (tr.immediate() && ur.priority <= tr.priority) continue;
          if (!stays_disabled(ur, m, grows)) return false;
        }
      m = net_.fire(t, m);
    }
    return true;
  }

  // A disabled transition stays disabled however much the growing places grow: an inhibitor
  // already blocks it, or an input or test arc lacks tokens on a place that does not grow.
  template <typename Grows>
  static bool stays_disabled(const Transition& u, const Marking& m, const Grows& grows) {
    for (const Arc& a : u.inhibitors)
      if (m[a.place] >= a.multiplicity) return true;
    for (const auto* arcs : {&u.inputs, &u.tests})
      for (const Arc& a : *arcs)
        if (m[a.place] < a.multiplicity && !grows(a.place)) return true;
    return false;
  }

  const Net& net_;
  const ExplorationOptions& options_;
  // States expanded between two checks of the cancel flag (explore_levels).
  static constexpr StateIndex kMinSlice = 1 << 12, kMaxSlice = 1 << 16;
  StateIndex slice_ = kMaxSlice;
  StateSpace graph_;
  std::vector<bool> unbounded_candidate_;
  bool any_candidate_ = false;
  std::vector<std::uint64_t> batch_keys_;
  std::vector<std::uint64_t> batch_hash_;
  std::vector<StateIndex> level_order_, level_position_, level_parent_;
  std::vector<std::uint8_t> packed_widths_;  // the fields the packed layout would start with
  // Where a place may grow without bound: per state, the fewest tokens of a marking on its path
  // from the initial one (itself included).
  std::vector<std::uint64_t> least_sum_, level_sum_;
  bool slots_grow_ = false;
  std::vector<std::size_t> level_slot_;
  std::vector<std::uint64_t> level_packed_;
  Symmetry::Scratch scratch_;
  std::vector<Tokens> symmetry_marking_;
  unsigned order_threads_ = 1;
  static constexpr std::uint64_t kEmptySlot = 0xFFFFFFFFFFFFFFFFULL;
};

std::size_t automatic_memory_budget() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  std::size_t budget = pages > 0 && page > 0 ? static_cast<std::size_t>(pages) / 4 * 3 *
                                                   static_cast<std::size_t>(page)
                                             : std::size_t{4} << 30;
  for (int resource : {RLIMIT_AS, RLIMIT_DATA}) {
    rlimit limit{};
    if (::getrlimit(resource, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY)
      budget = std::min<std::size_t>(budget, limit.rlim_cur / 2);
  }
  return budget;
}

ExplorationResult explore(const Net& net, const ExplorationOptions& options) {
  Explorer explorer(net, options);
  try {
    return explorer.run();
  } catch (const std::bad_alloc&) {
    // The system refused memory below the limit (ulimit -v, other processes): the same answer,
    // with what had been explored.
    return explorer.out_of_memory();
  }
}

}  // namespace tasknet::analysis
