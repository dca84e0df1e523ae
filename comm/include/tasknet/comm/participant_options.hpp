#pragma once
// The command-line view of a participant's configuration, shared by every process (tasknet
// verbs, tasknet-robot, tasknet-sim) so that they all spell the DDS options the same way.

#include <cstdint>
#include <string>
#include <vector>

#include "tasknet/comm/dds.hpp"
#include "tasknet/comm/faults.hpp"

namespace tasknet::comm {

struct ParticipantOptions {
  int domain = 0;
  std::string team = "team";
  std::string transport = "default";
  int drop_data = 0, drop_heartbeat = 0, drop_acknack = 0;
  std::uint64_t drop_seed = 1;
  bool any_interface = false;
  std::string security_dir;
  std::string discovery_server;  // ADDRESS:PORT[;ADDRESS:PORT…] of Fast DDS discovery servers
  int lease_ms = 3000;           // ParticipantConfig::lease_ms
};

// Checks a --discovery-server value (ADDRESS:PORT, several separated by ';'); a server off this
// machine needs `any_interface` (`remedy` says what to do then). Throws tasknet::InputError
// naming --discovery-server.
void check_discovery_server(const std::string& servers, bool any_interface,
                            const std::string& remedy = "add --any-interface to reach it");

// Throws tasknet::InputError naming the option on a bad value.
ParticipantConfig make_participant_config(const ParticipantOptions& options,
                                          const std::string& name);

// A --domain value as a command-line validator sees it: "" when it is a domain id in 0..232, else
// what is wrong (a usage error: exit 2, like every option out of its range).
std::string domain_id_check(const std::string& value);

// The options back as a command line, as add_participant_options reads them: the domain (and,
// `with_team`, the team) always, the others where they differ from their defaults.
void write_participant_options(const ParticipantOptions& options, std::vector<std::string>& argv,
                               bool with_team = true);

// Which of the options a program offers: a process all of them (with or without --team, which
// it may describe itself), a team's launcher those it gives every process of the team — the
// domain (else chosen by the launcher), the team id, the transport, DDS Security and the
// discovery servers.
enum class ParticipantScope { kProcess, kProcessWithoutTeam, kTeam };

// Registers the options on a CLI11 (sub)command; a template so that comm does not depend on CLI11.
template <class App>
void add_participant_options(App* app, ParticipantOptions& o,
                             ParticipantScope scope = ParticipantScope::kProcess) {
  const bool team = scope == ParticipantScope::kTeam;
  auto* domain = app->add_option("--domain", o.domain,
                                 team ? "DDS domain id (0..232) of every process (default: chosen "
                                        "from the process id)"
                                      : "DDS domain id (0..232)");
  domain->check(domain_id_check);
  if (!team) domain->capture_default_str();
  if (scope == ParticipantScope::kProcess)
    app->add_option("--team", o.team, "Team name; topics are tasknet/<team>/...")
        ->capture_default_str();
  if (team)
    app->add_option("--team", o.team,
                    "Team id of the topics (default: the scenario's name and a random suffix)");
  app->add_option("--transport", o.transport,
                  "default (shared memory + UDP), udp (UDP only) or lossy-udp (UDP losing "
                  "datagrams of user topics)")
      ->capture_default_str();
  app->add_option(
      "--security", o.security_dir,
      "Directory made by scripts/make-certs: enables DDS Security with this process's identity "
      "(in a launch: every process's, which needs --team)");
  app->add_option("--discovery-server", o.discovery_server,
                  "Discover through Fast DDS discovery servers, ADDRESS:PORT (several: A:P;B:Q, "
                  "the position is the server id), e.g. one started with 'fastdds discovery -i 0 "
                  "-l 127.0.0.1 -p 11811'; no multicast needed");
  if (team) return;
  app->add_option("--drop-data", o.drop_data,
                  "lossy-udp: percent of datagrams with DATA submessages lost");
  app->add_option("--drop-heartbeat", o.drop_heartbeat,
                  "lossy-udp: percent of datagrams with HEARTBEATs lost");
  app->add_option("--drop-acknack", o.drop_acknack,
                  "lossy-udp: percent of datagrams with ACKNACKs lost");
  app->add_option("--drop-seed", o.drop_seed,
                  "lossy-udp: seed of the loss draws (mixed with the participant name)")
      ->capture_default_str();
  app->add_flag("--any-interface", o.any_interface,
                "Discover over every interface (default: loopback only)");
  app->add_option("--lease-duration", o.lease_ms,
                  "Milliseconds after which a silent participant (a killed process) is dropped "
                  "by the others, 1000..3600000; announcements every quarter of it")
      ->capture_default_str();
}

// A delay law as every program spells it: none | fixed:D | exponential:MEAN | uniform:MIN:MAX
// (simulated seconds); throws tasknet::InputError naming --delay.
LinkFaults parse_delay_spec(const std::string& text);

// A fault law from its command-line spelling, the same in every program: --loss P and --delay
// none | fixed:D | exponential:MEAN | uniform:MIN:MAX (simulated seconds). The older spelling, a
// plain number in --delay with --delay-law LAW, --delay-rate and --delay-max, is still read.
// Throws tasknet::InputError naming the option.
LinkFaults make_link_faults(double loss, const std::string& delay, const std::string& law,
                            double rate, double delay_max);

}  // namespace tasknet::comm
