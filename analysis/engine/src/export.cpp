#include "tasknet/analysis/export.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "tasknet/core/text.hpp"

namespace tasknet::analysis {

std::vector<std::string> prism_variable_names(const Net& net) {
  std::vector<std::string> names;
  std::set<std::string> used;
  for (const Place& p : net.places()) {
    std::string name;
    for (char c : p.id) name += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
    if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) name = "p_" + name;
    std::string unique = name;
    for (int k = 2; used.count(unique); ++k) unique = name + "_" + std::to_string(k);
    used.insert(unique);
    names.push_back(unique);
  }
  return names;
}

namespace {

// PRISM's .sta: the variables, then "i:(x1,...,xn)" for each of `count` states, state i being the
// graph's state_of(i).
// PRISM's explicit state file lists every place of every state: about 0.5 GB of text at most.
constexpr double kMaxStateFileValues = 2.5e8;

template <class StateOf>
std::string prism_states(const StateSpace& g, std::size_t count, StateOf state_of) {
  const double values = static_cast<double>(count) * static_cast<double>(g.net().place_count());
  if (values > kMaxStateFileValues) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "PRISM's state file (.sta) lists every place of every state: %zu states × %zu "
                  "places is %.3g values, more than the %.3g written at most",
                  count, g.net().place_count(), values, kMaxStateFileValues);
    throw std::length_error(text);
  }
  const auto names = prism_variable_names(g.net());
  std::ostringstream sta;
  sta << "(";
  for (std::size_t p = 0; p < names.size(); ++p) sta << (p ? "," : "") << names[p];
  sta << ")\n";
  MarkingBuffer buffer(g.codec());
  const std::vector<Tokens>& m = buffer.tokens();
  for (std::uint32_t i = 0; i < count; ++i) {
    g.marking(state_of(i), buffer);
    sta << i << ":(";
    for (std::size_t p = 0; p < m.size(); ++p) sta << (p ? "," : "") << m[p];
    sta << ")\n";
  }
  return sta.str();
}

}  // namespace

PrismFiles write_prism(const StateSpace& g, const Ctmc& chain, const std::vector<Measure>& labels) {
  PrismFiles out;
  out.sta = prism_states(g, chain.size(), [&](std::uint32_t i) { return chain.graph_state(i); });

  std::vector<std::tuple<std::uint32_t, std::uint32_t, double>> entries;
  chain.rates.with_values([&](auto values) {
    for (std::uint32_t i = 0; i < chain.size(); ++i)
      for (std::uint64_t e = chain.rates.row_begin(i); e < chain.rates.row_end(i); ++e)
        if (chain.rates.col(e) != i) entries.emplace_back(i, chain.rates.col(e), values(e));
  });
  std::sort(entries.begin(), entries.end());
  std::vector<std::tuple<std::uint32_t, std::uint32_t, double>> merged;
  for (const auto& e : entries) {
    if (!merged.empty() && std::get<0>(merged.back()) == std::get<0>(e) &&
        std::get<1>(merged.back()) == std::get<1>(e)) {
      std::get<2>(merged.back()) += std::get<2>(e);
    } else {
      merged.push_back(e);
    }
  }
  std::ostringstream tra;
  tra << chain.size() << " " << merged.size() << "\n";
  for (const auto& [i, j, q] : merged) tra << i << " " << j << " " << format_double(q) << "\n";
  out.tra = tra.str();

  std::ostringstream lab;
  lab << "0=\"init\" 1=\"deadlock\"";
  std::vector<std::vector<double>> label_values;
  for (std::size_t k = 0; k < labels.size(); ++k) {
    lab << " " << k + 2 << "=\"" << labels[k].name << "\"";
    label_values.push_back(measure_rewards(labels[k], g, chain).rewards.at(0));
  }
  lab << "\n";
  const std::vector<double> initial = chain.initial_distribution();
  for (std::uint32_t i = 0; i < chain.size(); ++i) {
    std::vector<std::size_t> ids;
    if (initial[i] > 0) ids.push_back(0);
    if (chain.exit_rate[i] == 0) ids.push_back(1);
    for (std::size_t k = 0; k < labels.size(); ++k)
      if (label_values[k][i] != 0) ids.push_back(k + 2);
    if (ids.empty()) continue;
    lab << i << ":";
    for (std::size_t id : ids) lab << " " << id;
    lab << "\n";
  }
  out.lab = lab.str();
  return out;
}

PrismMdpFiles write_prism_mdp(const StateSpace& g, const Mdp& mdp, const MdpObjective& o) {
  if (!o.impulse.empty())
    throw std::invalid_argument("rewards on transitions are not written as PRISM state rewards");
  PrismMdpFiles out;
  out.model.sta = prism_states(g, g.size(), [](std::uint32_t s) { return StateIndex{s}; });
  std::ostringstream rows;
  std::uint64_t choices = 0, entries = 0;
  for (StateIndex s = 0; s < mdp.states(); ++s) {
    std::uint64_t local = 0;
    for (std::uint64_t c = mdp.choice_start[s]; c < mdp.choice_start[s + 1]; ++c, ++local) {
      std::map<StateIndex, double> merged;  // one entry per target, as PRISM reads them
      for (std::uint64_t e = mdp.entry_start[c]; e < mdp.entry_start[c + 1]; ++e)
        merged[mdp.entry_target[e]] += mdp.entry_probability[e];
      for (const auto& [t, p] : merged)
        rows << s << " " << local << " " << t << " " << format_double(p) << "\n";
      entries += merged.size();
      ++choices;
    }
    if (mdp.choices(s) == 0) {  // absorbing: PRISM's MDPs need a choice in every state
      rows << s << " 0 " << s << " 1\n";
      ++entries, ++choices;
    }
  }
  out.model.tra = std::to_string(mdp.states()) + " " + std::to_string(choices) + " " +
                  std::to_string(entries) + "\n" + rows.str();
  std::ostringstream lab;
  lab << "0=\"init\" 1=\"deadlock\" 2=\"target\" 3=\"avoid\"\n";
  for (StateIndex s = 0; s < mdp.states(); ++s) {
    std::string ids;
    if (s == g.initial()) ids += " 0";
    if (mdp.choices(s) == 0) ids += " 1";
    if (o.target[s]) ids += " 2";
    if (!o.avoid.empty() && o.avoid[s]) ids += " 3";
    if (!ids.empty()) lab << s << ":" << ids << "\n";
  }
  out.model.lab = lab.str();
  if (o.kind == MdpObjective::Kind::kReward) {
    std::ostringstream rew;
    std::uint64_t nonzero = 0;
    for (StateIndex s = 0; s < mdp.states(); ++s)
      if (o.state_reward[s] != 0) {
        rew << s << " " << format_double(o.state_reward[s]) << "\n";
        ++nonzero;
      }
    out.rewards = std::to_string(mdp.states()) + " " + std::to_string(nonzero) + "\n" + rew.str();
  }
  return out;
}

std::string write_prism_state_rewards(const StateSpace& g, const Ctmc& chain,
                                      const Measure& reward) {
  return write_prism_state_rewards(g, chain, RewardStructure{reward.name, {{reward, 1.0}}});
}

std::string write_prism_state_rewards(const StateSpace& g, const Ctmc& chain,
                                      const RewardStructure& reward) {
  const std::vector<double> values = reward_rates(reward, g, chain);
  std::size_t nonzero = 0;
  for (double v : values) nonzero += v != 0;
  std::ostringstream out;
  // PRISM reads the structure's name from this comment: R{"NAME"} then works as in TaskNet.
  out << "# Reward structure \"" << reward.name << "\"\n";
  out << chain.size() << " " << nonzero << "\n";
  for (std::size_t i = 0; i < values.size(); ++i)
    if (values[i] != 0) out << i << " " << format_double(values[i]) << "\n";
  return out.str();
}

std::string write_reachability_dot(const StateSpace& g, std::size_t max_states) {
  if (g.size() > max_states)
    throw std::length_error("the reachability graph has " + std::to_string(g.size()) +
                            " states; dot output is limited to " + std::to_string(max_states));
  const Net& net = g.net();
  std::ostringstream out;
  out << "digraph reachability {\n  node [shape=box, fontsize=10];\n";
  for (StateIndex s = 0; s < g.size(); ++s) {
    const Marking m = g.marking(s);
    std::string label = "M" + std::to_string(s) + "\\n";
    bool first = true;
    for (PlaceIndex p = 0; p < m.size(); ++p) {
      if (!m[p]) continue;
      label += (first ? "" : " ") + net.place(p).id + (m[p] == 1 ? "" : "=" + std::to_string(m[p]));
      first = false;
    }
    out << "  s" << s << " [label=\"" << label << "\"";
    if (g.kind(s) == StateKind::kVanishing) out << ", style=dashed";
    if (g.kind(s) == StateKind::kDeadlock) out << ", peripheries=2";
    if (s == g.initial()) out << ", penwidth=2";
    out << "];\n";
  }
  for (StateIndex s = 0; s < g.size(); ++s) {
    const auto targets = g.successors(s);
    const auto fired = g.firing_transitions(s);
    for (std::size_t k = 0; k < targets.size(); ++k)
      out << "  s" << s << " -> s" << targets[k] << " [label=\"" << net.transition(fired[k]).id
          << "\"];\n";
  }
  out << "}\n";
  return out.str();
}

}  // namespace tasknet::analysis
