#pragma once
// Simulated hosts for a team on one machine (tasknet launch --netns): one Linux network namespace
// per process, joined by a bridge in a hub namespace of their own, multicast off, so that the
// team talks over a real (virtual) network as it would between computers, and discovers through a
// discovery server on a host of its own.
//
//   SimulatedNetwork net(42, {"server", "world", "R1", "R2"});  // needs CAP_NET_ADMIN
//   Child r1(net.wrap("R1", {"/usr/bin/tasknet-robot", "--robot", "R1", ...}));
//   net.address("server");  // "10.213.42.1"
//   // the destructor deletes every namespace (and with them the links) it made

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace tasknet::runtime {

class SimulatedNetwork {
 public:
  // Namespaces tn<tag>-hub and tn<tag>-<host>, host i at 10.213.<tag>.<i+1>/24 on its eth0.
  // Namespaces of these names left by a launcher that was killed are removed first (the caller
  // holds the tag, a DDS domain, exclusively). Throws std::runtime_error naming the ip command
  // that failed and what it said; whatever was made by then is removed.
  SimulatedNetwork(int tag, const std::vector<std::string>& hosts);
  ~SimulatedNetwork();
  SimulatedNetwork(const SimulatedNetwork&) = delete;
  SimulatedNetwork& operator=(const SimulatedNetwork&) = delete;

  // argv run inside the host's namespace (ip netns exec NS argv…; the program keeps its pid).
  std::vector<std::string> wrap(const std::string& host,
                                const std::vector<std::string>& argv) const;
  const std::string& address(const std::string& host) const;
  // {"hub": NS, "hosts": [{"host", "namespace", "address"}, …]} for config.json.
  nlohmann::json describe() const;

  // Whether this process may make namespaces (effective uid 0); why not, if it may not.
  static std::string unavailable_reason();

 private:
  struct Host {
    std::string name, ns, address;
  };
  void add_host(const Host& h, int index);
  void remove_all() noexcept;
  std::string hub_;
  std::vector<Host> hosts_;
  std::vector<std::string> made_;  // namespaces made, to delete
};

}  // namespace tasknet::runtime
