#include "netns.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>

#include "tasknet/process/child.hpp"
#include "team_process.hpp"

namespace tasknet::runtime {
namespace {

std::string ip_binary() {
  for (const char* candidate : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"})
    if (std::filesystem::exists(candidate)) return candidate;
  return find_executable("ip", "TASKNET_IP");
}

// Runs `ip ARGS…`; throws naming the command and its message when it fails.
void ip(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {ip_binary()};
  argv.insert(argv.end(), args.begin(), args.end());
  process::Child c(argv);
  const int status = c.wait(std::chrono::seconds(20));
  if (status == 0) return;
  std::string command;
  for (const std::string& a : argv) command += (command.empty() ? "" : " ") + a;
  std::string said = c.err();
  while (!said.empty() && (said.back() == '\n' || said.back() == ' ')) said.pop_back();
  throw std::runtime_error("'" + command + "' failed (status " + std::to_string(status) +
                           (said.empty() ? ")" : "): " + said));
}

bool namespace_exists(const std::string& ns) {
  return std::filesystem::exists("/run/netns/" + ns);
}

}  // namespace

std::string SimulatedNetwork::unavailable_reason() {
  if (::geteuid() != 0)
    return "network namespaces need root (CAP_NET_ADMIN); run as root, or leave --netns out";
  try {
    ip_binary();
  } catch (const std::runtime_error&) {
    return "the ip program (Debian package iproute2) is not installed";
  }
  return {};
}

SimulatedNetwork::SimulatedNetwork(int tag, const std::vector<std::string>& hosts) {
  const std::string prefix = "tn" + std::to_string(tag) + "-";
  hub_ = prefix + "hub";
  for (std::size_t i = 0; i < hosts.size(); ++i)
    hosts_.push_back({hosts[i], prefix + hosts[i],
                      "10.213." + std::to_string(tag) + "." + std::to_string(i + 1)});
  try {
    // Left by a launcher that was killed: this tag (domain) is ours now.
    for (const std::string& ns : [&] {
           std::vector<std::string> all = {hub_};
           for (const Host& h : hosts_) all.push_back(h.ns);
           return all;
         }())
      if (namespace_exists(ns)) ip({"netns", "delete", ns});
    ip({"netns", "add", hub_});
    made_.push_back(hub_);
    ip({"-n", hub_, "link", "add", "br0", "type", "bridge"});
    ip({"-n", hub_, "link", "set", "br0", "up"});
    for (std::size_t i = 0; i < hosts_.size(); ++i) add_host(hosts_[i], static_cast<int>(i));
  } catch (...) {
    remove_all();
    throw;
  }
}

void SimulatedNetwork::add_host(const Host& h, int index) {
  ip({"netns", "add", h.ns});
  made_.push_back(h.ns);
  // Interface names are at most 15 characters: the hub side is named by the host's index.
  const std::string port = "v" + std::to_string(index);
  ip({"-n", hub_, "link", "add", port, "type", "veth", "peer", "name", "eth0", "netns", h.ns});
  ip({"-n", hub_, "link", "set", port, "master", "br0"});
  ip({"-n", hub_, "link", "set", port, "up"});
  ip({"-n", h.ns, "link", "set", "lo", "up"});
  ip({"-n", h.ns, "addr", "add", h.address + "/24", "dev", "eth0"});
  // As on many WiFi networks: no multicast, so discovery needs the server.
  ip({"-n", h.ns, "link", "set", "eth0", "multicast", "off"});
  ip({"-n", h.ns, "link", "set", "eth0", "up"});
}

void SimulatedNetwork::remove_all() noexcept {
  // Deleting a namespace deletes its end of every veth pair, and so the pair.
  for (auto it = made_.rbegin(); it != made_.rend(); ++it) {
    try {
      ip({"netns", "delete", *it});
    } catch (const std::exception&) {
      // still gone at the next launch on this domain, which removes what is left
    }
  }
  made_.clear();
}

SimulatedNetwork::~SimulatedNetwork() {
  remove_all();
}

std::vector<std::string> SimulatedNetwork::wrap(const std::string& host,
                                                const std::vector<std::string>& argv) const {
  for (const Host& h : hosts_)
    if (h.name == host) {
      std::vector<std::string> out = {ip_binary(), "netns", "exec", h.ns};
      out.insert(out.end(), argv.begin(), argv.end());
      return out;
    }
  throw std::logic_error("no simulated host " + host);
}

const std::string& SimulatedNetwork::address(const std::string& host) const {
  for (const Host& h : hosts_)
    if (h.name == host) return h.address;
  throw std::logic_error("no simulated host " + host);
}

nlohmann::json SimulatedNetwork::describe() const {
  nlohmann::json hosts = nlohmann::json::array();
  for (const Host& h : hosts_)
    hosts.push_back({{"host", h.name}, {"namespace", h.ns}, {"address", h.address}});
  return {{"hub", hub_}, {"bridge", "br0"}, {"multicast", false}, {"hosts", hosts}};
}

}  // namespace tasknet::runtime
