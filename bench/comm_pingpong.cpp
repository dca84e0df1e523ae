// Round-trip latency through the comm library against a raw Fast DDS ping-pong with the same QoS,
// in the same run: 16 B and 1 KB payloads, shared memory and UDP only. The pong side runs in a
// child process (this executable re-run with --pong). Runs of the two implementations alternate
// so that drift of the machine falls on both.
//
//   bench_comm_pingpong [--count 5000] [--warmup 500] [--rounds 3] [--domain 150]
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tasknet/comm/dds.hpp"
#include "tasknet/comm/detail/dds_impl.hpp"
#include "tasknet/msg/tasknet.h"
#include "tasknet/msg/tasknetPubSubTypes.h"

extern char** environ;

namespace {

namespace dds = eprosima::fastdds::dds;
using tasknet::comm::TopicKind;
using tasknet::comm::TransportConfig;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

struct Options {
  int count = 5000, warmup = 500, rounds = 3, domain = 150;
};

tasknet::comm::ParticipantConfig config_for(int domain, TransportConfig::Kind transport,
                                            const std::string& name) {
  tasknet::comm::ParticipantConfig c;
  c.domain = domain;
  c.team = "bench";
  c.name = name;
  c.transport.kind = transport;
  return c;
}

bool wait_for(const std::function<bool()>& f, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (!f()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error(what);
}

// ---------------------------------------------------------------------------------- raw Fast DDS

// The obvious raw design: a listener takes every sample; the ping side hands the numbers to the
// waiting thread, the pong side answers from the listener.
class RawEndpoint : public dds::DataReaderListener {
 public:
  RawEndpoint(int domain, TransportConfig::Kind transport, const std::string& name,
              const std::string& out_topic, const std::string& in_topic, bool echo)
      : echo_(echo) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    participant_ = factory->create_participant(
        domain, tasknet::comm::participant_qos(config_for(domain, transport, name)));
    require(participant_ != nullptr, "raw: create_participant");
    dds::TypeSupport type(new tasknet::msg::PingPubSubType());
    require(type.register_type(participant_) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK,
            "raw: register_type");
    out_ = participant_->create_topic("raw/" + out_topic, type.get_type_name(),
                                      dds::TOPIC_QOS_DEFAULT);
    in_ =
        participant_->create_topic("raw/" + in_topic, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    require(out_ && in_, "raw: create_topic");
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    require(publisher_ && subscriber_, "raw: publisher/subscriber");
    writer_ = publisher_->create_datawriter(out_, tasknet::comm::writer_qos(TopicKind::kPing));
    reader_ =
        subscriber_->create_datareader(in_, tasknet::comm::reader_qos(TopicKind::kPing), this);
    require(writer_ && reader_, "raw: writer/reader");
  }
  ~RawEndpoint() override {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  bool matched() const {
    dds::PublicationMatchedStatus pub;
    dds::SubscriptionMatchedStatus sub;
    writer_->get_publication_matched_status(pub);
    reader_->get_subscription_matched_status(sub);
    return pub.current_count > 0 && sub.current_count > 0;
  }
  bool write(tasknet::msg::Ping& p) { return writer_->write(&p); }
  // Waits for the answer numbered n.
  bool wait_answer(std::uint64_t n, std::chrono::milliseconds timeout) {
    std::unique_lock lock(mutex_);
    return arrived_.wait_for(lock, timeout, [&] { return last_ >= static_cast<std::int64_t>(n); });
  }
  int answered() const { return answered_.load(); }
  bool acknowledged(std::chrono::seconds s) {
    return writer_->wait_for_acknowledgments(
               eprosima::fastrtps::Duration_t(static_cast<int>(s.count()), 0)) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }

  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (echo_) {
        writer_->write(&sample_);
        answered_.fetch_add(1);
      } else {
        {
          std::lock_guard lock(mutex_);
          last_ = static_cast<std::int64_t>(sample_.number());
        }
        arrived_.notify_all();
      }
    }
  }

 private:
  bool echo_;
  dds::DomainParticipant* participant_ = nullptr;
  dds::Topic *out_ = nullptr, *in_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
  dds::DataReader* reader_ = nullptr;
  tasknet::msg::Ping sample_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::int64_t last_ = -1;
  std::atomic<int> answered_{0};
};

// ---------------------------------------------------------------------------------- the library

using PingWriter = tasknet::comm::Writer<tasknet::msg::Ping, tasknet::msg::PingPubSubType>;
using PingReader = tasknet::comm::Reader<tasknet::msg::Ping, tasknet::msg::PingPubSubType>;

// ---------------------------------------------------------------------------------- pong

int run_pong(tasknet::comm::DdsRuntime& runtime, const std::string& impl,
             TransportConfig::Kind transport, int domain, int total) {
  if (impl == "raw") {
    RawEndpoint pong(domain, transport, "pong", "pong", "ping", true);
    wait_for([&] { return pong.answered() >= total; }, 300s);
    pong.acknowledged(5s);
    wait_for([&] { return !pong.matched(); }, 10s);
    return 0;
  }
  auto participant = runtime.create_participant(config_for(domain, transport, "pong"));
  PingWriter writer(*participant, "pong", TopicKind::kPing);
  std::atomic<int> answered{0};
  PingReader* self = nullptr;
  PingReader reader(*participant, "ping", TopicKind::kPing, [&] {
    for (tasknet::msg::Ping& p : self->take()) {
      writer.write(p);
      answered.fetch_add(1);
    }
  });
  self = &reader;
  wait_for([&] { return answered.load() >= total; }, 300s);
  writer.wait_for_acknowledgments(5s);
  wait_for([&] { return writer.matched() == 0; }, 10s);
  return 0;
}

// ---------------------------------------------------------------------------------- ping

pid_t spawn_pong(const std::string& impl, TransportConfig::Kind transport, int domain, int total) {
  const std::string self = "/proc/self/exe";
  std::vector<std::string> args = {"bench_comm_pingpong",
                                   "--pong",
                                   impl,
                                   transport == TransportConfig::Kind::kUdp ? "udp" : "shm",
                                   std::to_string(domain),
                                   std::to_string(total)};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, self.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
    throw std::runtime_error("cannot start the pong process");
  return pid;
}

std::vector<double> ping(tasknet::comm::DdsRuntime& runtime, const std::string& impl,
                         TransportConfig::Kind transport, int domain, std::size_t size,
                         const Options& o) {
  const int total = o.warmup + o.count;
  const pid_t child = spawn_pong(impl, transport, domain, total);
  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<std::size_t>(o.count));
  tasknet::msg::Ping p;
  p.payload(std::vector<std::uint8_t>(size, 0x5a));
  auto fail = [&](const std::string& what) {
    ::kill(child, SIGKILL);
    ::waitpid(child, nullptr, 0);
    throw std::runtime_error(impl + ": " + what);
  };
  auto timed = [&](int i, const std::function<bool()>& round_trip) {
    p.number(static_cast<std::uint64_t>(i));
    const auto start = Clock::now();
    if (!round_trip()) fail("ping " + std::to_string(i) + " unanswered");
    if (i >= o.warmup)
      rtt_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
  };
  if (impl == "raw") {
    RawEndpoint end(domain, transport, "ping", "ping", "pong", false);
    if (!wait_for([&] { return end.matched(); }, 20s)) fail("no pong matched");
    std::this_thread::sleep_for(200ms);
    for (int i = 0; i < total; ++i)
      timed(i, [&] { return end.write(p) && end.wait_answer(static_cast<std::uint64_t>(i), 2s); });
    end.acknowledged(5s);
  } else {
    auto participant = runtime.create_participant(config_for(domain, transport, "ping"));
    PingWriter writer(*participant, "ping", TopicKind::kPing);
    PingReader reader(*participant, "pong", TopicKind::kPing);
    if (!wait_for([&] { return writer.matched() > 0 && reader.matched() > 0; }, 20s))
      fail("no pong matched");
    std::this_thread::sleep_for(200ms);
    for (int i = 0; i < total; ++i)
      timed(i, [&] {
        if (writer.write(p) != tasknet::comm::WriteStatus::kOk) return false;
        const auto end = Clock::now() + 2s;
        while (Clock::now() < end) {
          reader.wait(100ms);
          for (const auto& r : reader.take())
            if (r.number() == static_cast<std::uint64_t>(i)) return true;
        }
        return false;
      });
    writer.wait_for_acknowledgments(5s);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(impl + ": the pong process failed");
  return rtt_us;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t k =
      std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  return v[k];
}

int usage() {
  std::fprintf(stderr,
               "usage: bench_comm_pingpong [--count N] [--warmup N] [--rounds N] [--domain D]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  tasknet::comm::DdsRuntime runtime;
  try {
    if (argc == 6 && std::strcmp(argv[1], "--pong") == 0) {
      const auto transport = std::strcmp(argv[3], "udp") == 0 ? TransportConfig::Kind::kUdp
                                                              : TransportConfig::Kind::kDefault;
      return run_pong(runtime, argv[2], transport, std::atoi(argv[4]), std::atoi(argv[5]));
    }
    Options o;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--help" || a == "-h") {
        usage();
        return 0;
      }
      if (i + 1 >= argc) return usage();
      const int v = std::atoi(argv[++i]);
      if (v <= 0) return usage();
      if (a == "--count")
        o.count = v;
      else if (a == "--warmup")
        o.warmup = v;
      else if (a == "--rounds")
        o.rounds = v;
      else if (a == "--domain")
        o.domain = v;
      else
        return usage();
    }
    std::printf(
        "round trips: %d per run after %d warm-up, %d alternating runs per implementation\n",
        o.count, o.warmup, o.rounds);
    std::printf("%-5s %6s | %10s %10s | %10s %10s | %7s %7s\n", "path", "size", "lib p50",
                "raw p50", "lib p99", "raw p99", "p50 ×", "p99 ×");
    bool within = true;
    int domain = o.domain;
    for (auto transport : {TransportConfig::Kind::kDefault, TransportConfig::Kind::kUdp}) {
      for (std::size_t size : {std::size_t{16}, std::size_t{1024}}) {
        std::vector<double> lib, raw;
        for (int r = 0; r < o.rounds; ++r) {
          auto a = ping(runtime, "library", transport, domain++, size, o);
          auto b = ping(runtime, "raw", transport, domain++, size, o);
          lib.insert(lib.end(), a.begin(), a.end());
          raw.insert(raw.end(), b.begin(), b.end());
        }
        const double l50 = percentile(lib, 0.5), r50 = percentile(raw, 0.5);
        const double l99 = percentile(lib, 0.99), r99 = percentile(raw, 0.99);
        std::printf("%-5s %6zu | %8.1fµs %8.1fµs | %8.1fµs %8.1fµs | %7.3f %7.3f\n",
                    transport == TransportConfig::Kind::kUdp ? "udp" : "shm", size, l50, r50, l99,
                    r99, l50 / r50, l99 / r99);
        std::fflush(stdout);
        within = within && l50 / r50 <= 1.2 && l99 / r99 <= 1.5;
      }
    }
    std::printf("targets (p50 × ≤ 1.2, p99 × ≤ 1.5): %s\n", within ? "met" : "NOT met");
    return within ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_comm_pingpong: %s\n", e.what());
    return 1;
  }
}
