#pragma once
// What identification reads from runs of a team (tasknet launch / tasknet experiment): the
// robots' traces as a team record (analysis/identification.hpp), and what the robots saw of the
// channel, checked against the communication model the run was predicted with.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tasknet/framework/identification.hpp"

namespace tasknet::runtime {

// A finished launch directory: config.json, traces/, logs/world.out.
struct RunDirectory {
  std::filesystem::path dir;
  nlohmann::json config;
};

// The launches in the given directories: a launch directory itself, or every point of an
// experiment directory. Throws InputError (at `option`) naming a directory that holds neither.
std::vector<RunDirectory> run_directories(const std::vector<std::string>& given,
                                          const std::string& option = "--from");

// The traces a run must hold: one per robot its config.json names, and the world's.
std::vector<std::filesystem::path> expected_traces(const RunDirectory& run);

// The robots' traces of one run as a team record over the scope's predicates; `initial`: each
// predicate's value in the net's initial marking (the robots report changes from it).
analysis::TeamRecord read_team_record(const RunDirectory& run, const analysis::TeamScope& scope,
                                      const std::vector<bool>& initial);

// Each predicate of the scope in the initial marking of the scenario's net.
std::vector<bool> initial_values(const analysis::TeamScope& scope, const analysis::Net& net);

// The channel of one run as the robots' traces saw it against the run's communication model:
// per message kind, messages sent, dropped, their delays, the model's loss p and mean delay 1/μ,
// each with its 99 % interval and whether the model lies inside (`agrees`).
nlohmann::json check_channel(const RunDirectory& run, const analysis::Scenario& scenario);

}  // namespace tasknet::runtime
