// Real processes over real Fast DDS on loopback: `tasknet comm …` peers started by the tests.
// Every test has a domain id of its own (tests/support) and stops what it starts.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <sstream>
#include <thread>

#include "support/dds_domain.hpp"
#include "support/process.hpp"

namespace tasknet {
namespace {

using testing::Child;
using namespace std::chrono_literals;

std::vector<std::string> cmd(std::vector<std::string> args) {
  args.insert(args.begin(), {TASKNET_BINARY, "comm"});
  return args;
}

nlohmann::json last_json(const std::string& out) {
  std::istringstream in(out);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line[0] == '{') last = line;
  if (last.empty()) return nlohmann::json::object();
  return nlohmann::json::parse(last);
}

std::vector<nlohmann::json> json_lines(const std::string& out) {
  std::vector<nlohmann::json> v;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] == '{') v.push_back(nlohmann::json::parse(line));
  return v;
}

struct Stream {
  nlohmann::json sent, received;
};

Stream fault_stream(int domain, std::uint64_t seed, int count) {
  const std::string d = std::to_string(domain), s = std::to_string(seed), n = std::to_string(count);
  Child receiver(cmd({"receive", "--domain", d, "--robot", "R2", "--peer", "R1", "--count", n,
                      "--timeout", "60"}));
  Child sender(
      cmd({"send", "--domain", d, "--robot", "R1", "--peer", "R2", "--count", n, "--loss", "0.3",
           "--delay-law", "exponential", "--delay-rate", "2", "--seed", s, "--timeout", "30"}));
  EXPECT_EQ(sender.wait(60s), 0) << sender.err();
  EXPECT_EQ(receiver.wait(90s), 0) << receiver.err();
  return {last_json(sender.out()), last_json(receiver.out())};
}

TEST(FaultInjection, LossAndDelayHaveTheirLawsAndRepeatWithTheSeed) {
  const int n = 2000;
  const Stream a = fault_stream(110, 11, n);
  ASSERT_TRUE(a.received.contains("delivered")) << a.received;
  const std::size_t delivered = a.received["delivered"];
  // Binomial(2000, 0.7): 99.9 % two-sided interval, z = 3.2905.
  const double mean = n * 0.7, sd = std::sqrt(n * 0.7 * 0.3);
  EXPECT_LE(std::fabs(static_cast<double>(delivered) - mean), 3.2905 * sd) << delivered;
  // What the sender dropped is exactly what the receiver never saw.
  std::set<int> expected;
  for (int i = 0; i < n; ++i) expected.insert(i);
  for (int i : a.sent["dropped_numbers"]) expected.erase(i);
  std::set<int> got;
  for (int i : a.received["numbers"]) got.insert(i);
  EXPECT_EQ(got, expected);
  // Exp(μ = 2): the sample mean within its 99 % interval, and Kolmogorov–Smirnov at 99 %.
  std::vector<double> latency;
  for (double x : a.received["latency"]) latency.push_back(x);
  const double m = std::accumulate(latency.begin(), latency.end(), 0.0) / latency.size();
  EXPECT_LE(std::fabs(m - 0.5), 2.5758 * 0.5 / std::sqrt(static_cast<double>(latency.size()))) << m;
  std::sort(latency.begin(), latency.end());
  double ks = 0;
  for (std::size_t i = 0; i < latency.size(); ++i) {
    const double f = 1 - std::exp(-2 * latency[i]);
    ks = std::max({ks, std::fabs(f - static_cast<double>(i) / latency.size()),
                   std::fabs(f - static_cast<double>(i + 1) / latency.size())});
  }
  EXPECT_LE(ks, 1.628 / std::sqrt(static_cast<double>(latency.size()))) << ks;
  // The same seed drops the same messages.
  const Stream b = fault_stream(111, 11, n);
  EXPECT_EQ(b.sent["dropped_numbers"], a.sent["dropped_numbers"]);
  // Delays reorder arrivals, so compare what arrived, not in which order.
  auto arrived = [](const nlohmann::json& j) {
    std::set<int> s;
    for (int i : j["numbers"]) s.insert(i);
    return s;
  };
  EXPECT_EQ(arrived(b.received), arrived(a.received));
}

TEST(TransportLoss, ReliableKeepAllDeliversEverythingOnceInOrder) {
  const testing::DdsDomains dds;
  const std::vector<std::string> drops = {"--transport",      "lossy-udp", "--drop-data",    "30",
                                          "--drop-heartbeat", "10",        "--drop-acknack", "10"};
  auto with = [&](std::vector<std::string> a) {
    a.insert(a.end(), drops.begin(), drops.end());
    return cmd(a);
  };
  Child collector(with({"collect", "--domain", dds.text(), "--count", "1000", "--timeout", "120"}));
  ASSERT_TRUE(collector.wait_for_output("ready", 20s));
  Child stream(with({"stream", "--domain", dds.text(), "--count", "1000"}));
  ASSERT_EQ(collector.wait(150s), 0) << collector.err();
  const auto got = last_json(collector.out());
  std::vector<int> numbers;
  for (int i : got["numbers"]) numbers.push_back(i);
  std::vector<int> all(1000);
  std::iota(all.begin(), all.end(), 0);
  EXPECT_EQ(numbers, all);
  stream.wait(40s);
}

TEST(TransportLoss, KeepLastOneLosesSamplesUnderABurst) {
  const testing::DdsDomains dds;
  // The control: the same loss and a writer faster than the reader, but history depth 1.
  const std::vector<std::string> drops = {"--transport", "lossy-udp", "--drop-data", "30"};
  auto with = [&](std::vector<std::string> a) {
    a.insert(a.end(), drops.begin(), drops.end());
    return cmd(a);
  };
  Child collector(with({"collect", "--domain", dds.text(), "--count", "1000", "--qos", "keep-last",
                        "--timeout", "30", "--idle", "3"}));
  ASSERT_TRUE(collector.wait_for_output("ready", 20s));
  Child stream(with({"stream", "--domain", dds.text(), "--count", "1000", "--qos", "keep-last",
                     "--burst", "1000"}));
  ASSERT_EQ(collector.wait(60s), 0) << collector.err();
  const auto got = last_json(collector.out());
  const int received = got["received"];
  EXPECT_GT(received, 0);
  EXPECT_LT(received, 1000);
  stream.wait(40s);
}

TEST(Liveness, AKilledRobotIsReportedWithinTheBoundEveryTime) {
  const testing::DdsDomains dds;
  const std::string domain = dds.text();
  // UDP: a process killed while it writes into a shared-memory port can leave that port unusable
  // for a while in Fast DDS 2.9, which would stop the restarted R2 from being heard again.
  Child monitor(cmd({"monitor", "--domain", domain, "--transport", "udp", "--expect", "R1,R2,R3",
                     "--bound", "1000"}));
  Child r1(cmd({"heartbeat", "--domain", domain, "--transport", "udp", "--robot", "R1"}));
  Child r3(cmd({"heartbeat", "--domain", domain, "--transport", "udp", "--robot", "R3"}));
  auto r2 = std::make_unique<Child>(
      cmd({"heartbeat", "--domain", domain, "--transport", "udp", "--robot", "R2"}));
  ASSERT_TRUE(monitor.wait_for_output("{\"heard\":\"R1\"}", 20s)) << monitor.err();
  ASSERT_TRUE(monitor.wait_for_output("{\"heard\":\"R2\"}", 20s));
  ASSERT_TRUE(monitor.wait_for_output("{\"heard\":\"R3\"}", 20s));
  std::vector<double> detection;
  for (int rep = 0; rep < 20; ++rep) {
    std::this_thread::sleep_for(300ms);
    const std::size_t seen = json_lines(monitor.out()).size();
    const auto killed = std::chrono::steady_clock::now();
    r2->signal(SIGKILL);
    r2->wait(5s);
    bool reported = false;
    while (!reported && std::chrono::steady_clock::now() - killed < 3s) {
      const auto lines = json_lines(monitor.out());
      for (std::size_t k = seen; k < lines.size(); ++k)
        if (lines[k].value("robot", "") == "R2" && lines[k].value("alive", true) == false)
          reported = true;
      if (!reported) std::this_thread::sleep_for(5ms);
    }
    ASSERT_TRUE(reported) << "repetition " << rep;
    detection.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count());
    EXPECT_LE(detection.back(), 1.0) << "repetition " << rep;
    // The others stay alive.
    for (const auto& line : json_lines(monitor.out()))
      EXPECT_FALSE(line.value("alive", true) == false && line.value("robot", "") != "R2") << line;
    const std::size_t reported_at = json_lines(monitor.out()).size();
    r2 = std::make_unique<Child>(
        cmd({"heartbeat", "--domain", domain, "--transport", "udp", "--robot", "R2"}));
    const auto back = std::chrono::steady_clock::now();
    bool alive = false;
    // A restarted process is discovered anew; on a loaded machine that can take some seconds.
    while (!alive && std::chrono::steady_clock::now() - back < 30s) {
      const auto lines = json_lines(monitor.out());
      for (std::size_t k = reported_at; k < lines.size(); ++k)
        alive = alive || (lines[k].value("robot", "") == "R2" && lines[k].value("alive", false));
      if (!alive) std::this_thread::sleep_for(10ms);
    }
    ASSERT_TRUE(alive) << "R2 not seen again after repetition " << rep;
  }
  std::printf("detection after SIGKILL: max %.3f s over %zu repetitions\n",
              *std::max_element(detection.begin(), detection.end()), detection.size());
}

std::string certificates(const std::string& name, const std::string& participants,
                         const std::string& restricted) {
  const auto dir = testing::fresh_directory("certs_" + name);
  std::vector<std::string> args = {std::string(TASKNET_SOURCE_DIR) + "/scripts/make-certs",
                                   dir.string(),
                                   "--team",
                                   "team",
                                   "--participants",
                                   participants};
  if (!restricted.empty()) {
    args.push_back("--restricted");
    args.push_back(restricted);
  }
  const auto r = testing::run_process(args, 60s);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return dir.string();
}

TEST(Security, OnlyTheTeamTalks) {
  const testing::DdsDomains dds(4);  // the team's, then one per intruder
  const std::string team = certificates("team", "R1,R2,listener", "R3");
  const std::string other = certificates("other", "R1", "");
  {
    // Two robots with team certificates talk, encrypted.
    Child receiver(cmd({"receive", "--domain", dds.text(0), "--robot", "R2", "--peer", "R1",
                        "--count", "20", "--timeout", "40", "--security", team}));
    Child sender(cmd({"send", "--domain", dds.text(0), "--robot", "R1", "--peer", "R2", "--count",
                      "20", "--timeout", "30", "--security", team}));
    ASSERT_EQ(sender.wait(60s), 0) << sender.err();
    ASSERT_EQ(receiver.wait(60s), 0) << receiver.err();
    EXPECT_EQ(last_json(receiver.out())["delivered"], 20);
  }
  struct Intruder {
    std::string what;
    std::vector<std::string> security;  // extra options of the forger
    std::string name;
  };
  const std::vector<Intruder> intruders = {
      {"no certificates", {}, "R1"},
      {"a certificate of another CA", {"--security", other}, "R1"},
      {"a team certificate without permission on the topics", {"--security", team}, "R3"},
  };
  int next = 1;
  for (const Intruder& in : intruders) {
    const std::string d = dds.text(next++);
    Child listener(cmd({"listen", "--domain", d, "--name", "listener", "--robots", "R1,R2,R3",
                        "--duration", "8", "--security", team}));
    std::vector<std::string> forge_comm = {
        "forge", "--domain",   d,    "--name",  in.name, "--topic", "comm", "--sender",
        "R1",    "--receiver", "R2", "--count", "20",    "--wait",  "2"};
    forge_comm.insert(forge_comm.end(), in.security.begin(), in.security.end());
    std::vector<std::string> forge_world = {
        "forge",       "--domain",    d,         "--name", in.name,  "--topic", "world",
        "--predicate", "BallOppGoal", "--count", "5",      "--wait", "2"};
    forge_world.insert(forge_world.end(), in.security.begin(), in.security.end());
    Child comm_forger(cmd(forge_comm));
    Child world_forger(cmd(forge_world));
    comm_forger.wait(30s);
    world_forger.wait(30s);
    listener.wait(30s);
    for (const auto& line : json_lines(listener.out())) {
      const std::string topic = line.value("topic", "");
      EXPECT_TRUE(topic != "comm" && topic != "world") << in.what << " got through: " << line;
    }
  }
}

// Signs `xml` with the permissions CA of `dir` as the permissions of `name` (a rogue grant).
void sign_permissions(const std::string& dir, const std::string& name, const std::string& xml) {
  const std::string file = dir + "/" + name + "_permissions.xml";
  std::ofstream(file) << xml;
  const auto r =
      testing::run_process({"openssl", "smime", "-sign", "-in", file, "-text", "-out",
                            dir + "/" + name + "_permissions.p7s", "-signer",
                            dir + "/permissions_ca.pem", "-inkey", dir + "/permissions_ca_key.pem"},
                           30s);
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

// R3 holds a valid certificate of the team and tries to speak for R1 three ways: on its own topic
// naming R1 as the sender (R2 rejects each message), on R1's topic (its own access control
// refuses the writer), and on R1's topic with permissions it signed itself (R2 refuses R3).
TEST(Security, NoRobotSpeaksForAnother) {
  const std::string team = certificates("members", "R1,R2,R3", "");
  const std::string rogue = certificates("rogue", "R3", "");
  for (const char* f : {"identity_ca.pem", "R3_cert.pem", "R3_key.pem"})
    std::filesystem::copy_file(team + "/" + f, rogue + "/" + f,
                               std::filesystem::copy_options::overwrite_existing);
  sign_permissions(rogue, "R3", R"(<?xml version="1.0" encoding="UTF-8"?>
<dds><permissions><grant name="R3"><subject_name>CN=R3, O=tasknet-team</subject_name>
<validity><not_before>2020-01-01T00:00:00</not_before><not_after>2040-01-01T00:00:00</not_after>
</validity><allow_rule><domains><id_range><min>0</min><max>232</max></id_range></domains>
<publish><topics><topic>tasknet/team/*</topic></topics></publish>
<subscribe><topics><topic>tasknet/team/*</topic></topics></subscribe></allow_rule>
<default>DENY</default></grant></permissions></dds>
)");
  const testing::DdsDomains dds;
  const std::string d = dds.text();
  // The receiver takes more than the 10 genuine messages (it stops when the team falls silent): a
  // forged one accepted would show as an 11th.
  Child receiver(cmd({"receive", "--domain", d, "--robot", "R2", "--peer", "R1", "--robots", "R3",
                      "--count", "100", "--timeout", "90", "--idle", "15", "--security", team}));
  auto forge = [&](const std::string& security, const std::string& as) {
    std::vector<std::string> args = {"forge",   "--domain", d,          "--name",     "R3",
                                     "--topic", "comm",     "--sender", "R1",         "--count",
                                     "5",       "--wait",   "8",        "--security", security};
    if (!as.empty()) args.insert(args.end(), {"--as", as});
    return testing::run_process(cmd(args), 60s);
  };
  const auto own_topic = forge(team, "");
  EXPECT_EQ(own_topic.exit_code, 0) << own_topic.err;
  const auto r1_topic = forge(team, "R1");
  EXPECT_EQ(r1_topic.exit_code, 3);
  EXPECT_NE(r1_topic.err.find("cannot create a DDS writer on tasknet/team/comm/R1"),
            std::string::npos)
      << r1_topic.err;
  const auto self_signed = forge(rogue, "R1");
  EXPECT_EQ(self_signed.exit_code, 0) << self_signed.err;
  Child sender(cmd({"send", "--domain", d, "--robot", "R1", "--peer", "R2", "--count", "10",
                    "--timeout", "30", "--security", team}));
  ASSERT_EQ(sender.wait(60s), 0) << sender.err();
  ASSERT_EQ(receiver.wait(60s), 0) << receiver.err();
  const auto got = last_json(receiver.out());
  EXPECT_EQ(got["delivered"], 10);  // R1's own messages, and only those
  EXPECT_EQ(got["rejected"], 5);    // R3's, on R3's topic
  EXPECT_NE(receiver.err().find("rejected a message from R3: it names 'R1' as its sender"),
            std::string::npos)
      << receiver.err();
}

TEST(Malformed, RejectedCountedAndSurvived) {
  const testing::DdsDomains dds;
  Child receiver(cmd({"receive", "--domain", dds.text(), "--robot", "R2", "--peer", "R1", "--count",
                      "5", "--timeout", "30"}));
  std::this_thread::sleep_for(500ms);
  Child forger(cmd({"forge", "--domain", dds.text(), "--name", "R1", "--topic", "comm", "--sender",
                    "R1", "--receiver", "R2", "--kind", "Bogus", "--count", "5", "--wait", "20"}));
  ASSERT_EQ(forger.wait(30s), 0) << forger.err();
  ASSERT_EQ(receiver.wait(30s), 0) << receiver.err();
  const auto got = last_json(receiver.out());
  EXPECT_EQ(got["rejected"], 5);
  EXPECT_EQ(got["delivered"], 0);
  EXPECT_NE(receiver.err().find("rejected a message from R1: unknown message kind 'Bogus'"),
            std::string::npos);
}

}  // namespace
}  // namespace tasknet
