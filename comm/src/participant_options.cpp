#include "tasknet/comm/participant_options.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <sstream>
#include <vector>

#include "tasknet/core/diagnostic.hpp"
#include "tasknet/core/text.hpp"

namespace tasknet::comm {

void check_discovery_server(const std::string& servers, bool any_interface,
                            const std::string& remedy) {
  using tasknet::InputError;
  const tasknet::SourceLocation where{"--discovery-server", 0};
  std::stringstream list(servers);
  std::string server;
  int count = 0;
  while (std::getline(list, server, ';')) {
    ++count;
    const auto colon = server.rfind(':');
    const std::string address = colon == std::string::npos ? "" : server.substr(0, colon);
    const std::optional<long long> port = colon == std::string::npos
                                              ? std::nullopt
                                              : tasknet::parse_integer(server.substr(colon + 1));
    unsigned a = 0, b = 0, c = 0, d = 0;
    char extra = 0;
    const bool ipv4 = std::sscanf(address.c_str(), "%u.%u.%u.%u%c", &a, &b, &c, &d, &extra) == 4 &&
                      a < 256 && b < 256 && c < 256 && d < 256;
    if (!ipv4 || !port || *port < 1 || *port > 65535)
      throw InputError(where, "'" + server +
                                  "'; expected ADDRESS:PORT, an IPv4 address and a port in "
                                  "1..65535 (several separated by ';')");
    if (a != 127 && !any_interface)
      throw InputError(
          where, server + " is not on this machine and TaskNet talks on loopback only; " + remedy);
  }
  if (count == 0) throw InputError(where, "empty; expected ADDRESS:PORT");
}

std::string domain_id_check(const std::string& value) {
  int domain = -1;
  const char* end = value.data() + value.size();
  const auto [stop, error] = std::from_chars(value.data(), end, domain);
  if (error == std::errc() && stop == end && domain >= 0 && domain <= 232) return "";
  return value + "; expected 0..232";
}

ParticipantConfig make_participant_config(const ParticipantOptions& o, const std::string& name) {
  using tasknet::InputError;
  ParticipantConfig c;
  if (o.domain < 0 || o.domain > 232)
    throw InputError({"--domain", 0}, std::to_string(o.domain) + "; expected 0..232");
  c.domain = o.domain;
  c.team = o.team;
  c.name = name;
  if (o.transport == "default")
    c.transport.kind = TransportConfig::Kind::kDefault;
  else if (o.transport == "udp")
    c.transport.kind = TransportConfig::Kind::kUdp;
  else if (o.transport == "lossy-udp")
    c.transport.kind = TransportConfig::Kind::kLossyUdp;
  else
    throw InputError({"--transport", 0},
                     "'" + o.transport + "'; expected default, udp or lossy-udp");
  for (int v : {o.drop_data, o.drop_heartbeat, o.drop_acknack})
    if (v < 0 || v > 100) throw InputError({"--drop-*", 0}, "drop percentages must be in 0..100");
  c.transport.drop_data_percent = o.drop_data;
  c.transport.drop_heartbeat_percent = o.drop_heartbeat;
  c.transport.drop_acknack_percent = o.drop_acknack;
  c.transport.drop_seed = o.drop_seed ^ std::hash<std::string>{}(name);
  c.transport.loopback_only = !o.any_interface;
  if (!o.discovery_server.empty()) check_discovery_server(o.discovery_server, o.any_interface);
  c.transport.discovery_server = o.discovery_server;
  if (o.lease_ms < 1000 || o.lease_ms > 3600000)
    throw InputError({"--lease-duration", 0},
                     std::to_string(o.lease_ms) + "; expected 1000..3600000 milliseconds");
  c.lease_ms = o.lease_ms;
  if (!o.security_dir.empty()) {
    const std::string d = o.security_dir + "/";
    c.security.enabled = true;
    c.security.identity_ca = d + "identity_ca.pem";
    c.security.identity_certificate = d + name + "_cert.pem";
    c.security.private_key = d + name + "_key.pem";
    c.security.permissions_ca = d + "permissions_ca.pem";
    c.security.governance = d + "governance.p7s";
    c.security.permissions = d + name + "_permissions.p7s";
  }
  return c;
}

void write_participant_options(const ParticipantOptions& o, std::vector<std::string>& argv,
                               bool with_team) {
  auto add = [&](const char* option, const std::string& value) {
    argv.push_back(option);
    argv.push_back(value);
  };
  const ParticipantOptions defaults;
  add("--domain", std::to_string(o.domain));
  if (with_team) add("--team", o.team);
  if (o.transport != defaults.transport) add("--transport", o.transport);
  if (o.drop_data != 0) add("--drop-data", std::to_string(o.drop_data));
  if (o.drop_heartbeat != 0) add("--drop-heartbeat", std::to_string(o.drop_heartbeat));
  if (o.drop_acknack != 0) add("--drop-acknack", std::to_string(o.drop_acknack));
  if (o.drop_seed != defaults.drop_seed) add("--drop-seed", std::to_string(o.drop_seed));
  if (o.any_interface) argv.push_back("--any-interface");
  if (!o.discovery_server.empty()) add("--discovery-server", o.discovery_server);
  if (o.lease_ms != defaults.lease_ms) add("--lease-duration", std::to_string(o.lease_ms));
  if (!o.security_dir.empty()) add("--security", o.security_dir);
}

namespace {

double delay_number(const std::string& text, const std::string& part) {
  const std::optional<double> v = tasknet::parse_double(part);
  if (!v || !(*v >= 0) || !std::isfinite(*v))
    throw tasknet::InputError({"--delay", 0}, "'" + text + "': '" + part +
                                                  "' is not a duration >= 0 in simulated seconds");
  return *v;
}

}  // namespace

LinkFaults parse_delay_spec(const std::string& text) {
  LinkFaults f;
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string p; std::getline(in, p, ':');) parts.push_back(p);
  const std::string law = parts.empty() ? "" : parts[0];
  if (law == "none" && parts.size() == 1) {
    f.law = DelayLaw::kNone;
  } else if (law == "fixed" && parts.size() == 2) {
    f.law = DelayLaw::kFixed;
    f.delay = delay_number(text, parts[1]);
  } else if (law == "exponential" && parts.size() == 2) {
    const double mean = delay_number(text, parts[1]);
    if (!(mean > 0))
      throw tasknet::InputError({"--delay", 0}, "'" + text + "': the mean must be > 0");
    f.law = DelayLaw::kExponential;
    f.rate = 1 / mean;
  } else if (law == "uniform" && parts.size() == 3) {
    f.law = DelayLaw::kUniform;
    f.delay = delay_number(text, parts[1]);
    f.delay_max = delay_number(text, parts[2]);
    if (f.delay_max < f.delay)
      throw tasknet::InputError({"--delay", 0}, "'" + text + "': the maximum is below the minimum");
  } else {
    throw tasknet::InputError(
        {"--delay", 0},
        "'" + text + "'; expected none, fixed:D, exponential:MEAN or uniform:MIN:MAX");
  }
  return f;
}

LinkFaults make_link_faults(double loss, const std::string& delay, const std::string& law,
                            double rate, double delay_max) {
  using tasknet::InputError;
  LinkFaults f;
  if (!(loss >= 0 && loss <= 1)) throw InputError({"--loss", 0}, "must be in [0, 1]");
  f.loss = loss;
  const std::optional<double> plain =
      delay.empty() ? std::optional<double>(0.0) : tasknet::parse_double(delay);
  if (!plain) {
    if (law != "none")
      throw InputError({"--delay", 0}, "'" + delay + "' names its law; drop --delay-law " + law);
    LinkFaults spec = parse_delay_spec(delay);
    spec.loss = loss;
    return spec;
  }
  if (law == "none")
    f.law = DelayLaw::kNone;
  else if (law == "fixed")
    f.law = DelayLaw::kFixed;
  else if (law == "exponential")
    f.law = DelayLaw::kExponential;
  else if (law == "uniform")
    f.law = DelayLaw::kUniform;
  else
    throw InputError({"--delay-law", 0},
                     "'" + law + "'; expected none, fixed, exponential or uniform");
  if (!(*plain >= 0)) throw InputError({"--delay", 0}, "must be >= 0");
  f.delay = *plain;
  f.rate = rate;
  f.delay_max = delay_max;
  if (f.law == DelayLaw::kExponential && !(f.rate > 0))
    throw InputError({"--delay-rate", 0}, "must be > 0");
  if (f.law == DelayLaw::kUniform && !(f.delay_max >= f.delay))
    throw InputError({"--delay-max", 0}, "must be >= --delay");
  return f;
}

}  // namespace tasknet::comm
