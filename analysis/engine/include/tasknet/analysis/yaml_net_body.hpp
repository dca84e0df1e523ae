#pragma once
// The places/transitions part of the YAML net format, shared by net files and model files.

#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <string_view>

#include "tasknet/analysis/net.hpp"
#include "tasknet/analysis/yaml_input.hpp"

namespace tasknet::analysis {

struct NetBodyDefaults {
  // Task plans are ordinary Petri nets: a transition without 'rate' is immediate (weight 1).
  bool immediate_unless_rated = false;
  bool allow_empty = false;
  // Action models: a transition may name the phase chain it follows (`after: CHAIN`); the
  // values are collected here by transition id.
  std::map<std::string, YAML::Node>* after = nullptr;
  // Action models: `alone: [ACTION…]` / `contested: [ACTION…]` (Contest in model.hpp), by
  // transition id and key.
  std::map<std::string, std::pair<std::string, YAML::Node>>* contest = nullptr;
};

// Reads 'places' and 'transitions' of `top` (marking them known); the caller finishes `top`.
Net read_net_body(const std::string& file, MapReader& top, const std::string& name,
                  const NetBodyDefaults& defaults);

// Writes 'places' and 'transitions' as read above, each line starting with `indent`; `extra`
// gives the keys a transition has besides the net format's (", after: w1"; empty: none).
void write_net_body(std::ostringstream& out, const Net& net, const std::string& indent,
                    bool priorities, const std::function<std::string(TransitionIndex)>& extra = {});

// `s` as a YAML scalar: plain where YAML reads it back as the same string, else quoted.
std::string yaml_text(std::string_view s);

}  // namespace tasknet::analysis
