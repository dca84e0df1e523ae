#include "tasknet/comm/participant_options.hpp"

#include <functional>

#include "tasknet/analysis/diagnostic.hpp"

namespace tasknet::comm {

ParticipantConfig make_participant_config(const ParticipantOptions& o, const std::string& name) {
  using analysis::InputError;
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

LinkFaults make_link_faults(double loss, const std::string& law, double delay, double rate,
                            double delay_max) {
  using analysis::InputError;
  LinkFaults f;
  if (!(loss >= 0 && loss <= 1)) throw InputError({"--loss", 0}, "must be in [0, 1]");
  f.loss = loss;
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
  if (!(delay >= 0)) throw InputError({"--delay", 0}, "must be >= 0");
  f.delay = delay;
  f.rate = rate;
  f.delay_max = delay_max;
  if (f.law == DelayLaw::kExponential && !(f.rate > 0))
    throw InputError({"--delay-rate", 0}, "must be > 0");
  if (f.law == DelayLaw::kUniform && !(f.delay_max >= f.delay))
    throw InputError({"--delay-max", 0}, "must be >= --delay");
  return f;
}

}  // namespace tasknet::comm
