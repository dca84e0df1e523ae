#pragma once
// The places/transitions part of the YAML net format, shared by net files and model files.

#include <map>
#include <string>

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
};

// Reads 'places' and 'transitions' of `top` (marking them known); the caller finishes `top`.
Net read_net_body(const std::string& file, MapReader& top, const std::string& name,
                  const NetBodyDefaults& defaults);

}  // namespace tasknet::analysis
