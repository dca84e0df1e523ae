#pragma once
// Fast DDS with one owner: DdsRuntime (created once, in main) creates Participants; a Participant
// holds the publisher, subscriber and topics of one process and creates typed Writers and Readers.
// Every Fast DDS return code is checked: failures to set things up throw DdsError; failures at
// run time (a write that timed out) are returned as WriteStatus values.
//
//   DdsRuntime dds;  // one per process, owned by main()
//   ParticipantConfig config;
//   config.domain = 7;
//   config.name = "R1";
//   std::unique_ptr<Participant> p = dds.create_participant(config);
//   Writer<msg::Ping, msg::PingPubSubType> ping(*p, "ping", TopicKind::kPing);
//   Reader<msg::Ping, msg::PingPubSubType> pong(*p, "pong", TopicKind::kPing);
//   if (ping.write(msg::Ping{}) != WriteStatus::kOk) ...;  // tasknet/team/ping
//   if (pong.wait(std::chrono::seconds(1))) for (const msg::Ping& m : pong.take()) ...;

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tasknet/comm/qos.hpp"
#include "tasknet/comm/security.hpp"

namespace eprosima::fastdds::dds {
class DomainParticipant;
class Publisher;
class Subscriber;
class Topic;
class DataWriter;
class DataReader;
class TopicDataType;
class DomainParticipantQos;
class DataWriterQos;
class DataReaderQos;
}  // namespace eprosima::fastdds::dds

namespace tasknet::comm {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TransportConfig {
  enum class Kind {
    kDefault,   // shared memory between processes of one host, UDP otherwise
    kUdp,       // UDP only (loss meant for the transport must not bypass it through shared memory)
    kLossyUdp,  // UDP losing the datagrams that carry chosen RTPS submessages of user topics
  };
  Kind kind = Kind::kDefault;
  bool loopback_only = true;       // discovery and traffic stay on 127.0.0.1
  int drop_data_percent = 0;       // kLossyUdp: datagrams with DATA submessages lost
  int drop_heartbeat_percent = 0;  // kLossyUdp: datagrams with HEARTBEAT submessages lost
  int drop_acknack_percent = 0;    // kLossyUdp: datagrams with ACKNACK submessages lost
  std::uint64_t drop_seed = 1;     // kLossyUdp: seeds the loss draws
  int max_local_peers = 24;        // loopback discovery reaches participants 0..max_local_peers-1
  // Discovery through Fast DDS discovery servers instead of peers: "ADDRESS:PORT", several
  // separated by ';' (the list's position is the server id, as in ROS_DISCOVERY_SERVER). Empty:
  // none (a set ROS_DISCOVERY_SERVER is still honoured by Fast DDS itself).
  std::string discovery_server;
};

struct ParticipantConfig {
  int domain = 0;
  std::string team = "team";  // topics are "tasknet/<team>/<name>"
  std::string name;           // the participant's name (robot tag, "world", "launcher")
  TransportConfig transport;
  SecurityConfig security;
  // A remote participant not heard for this long is dropped with its readers and writers (Fast
  // DDS's default is 20 s: a killed robot's readers would hold up every reliable writer that
  // waits for acknowledgements that long). Announcements go out every quarter of it.
  int lease_ms = 3000;
};

class Participant;

// The QoS the library gives a participant and the writers and readers of each topic kind
// (docs/comm.md); public so that raw Fast DDS code can talk to TaskNet on equal terms.
eprosima::fastdds::dds::DomainParticipantQos participant_qos(const ParticipantConfig& config);
eprosima::fastdds::dds::DataWriterQos writer_qos(TopicKind kind);
eprosima::fastdds::dds::DataReaderQos reader_qos(TopicKind kind);

// The process's one handle on Fast DDS.
class DdsRuntime {
 public:
  DdsRuntime();
  ~DdsRuntime();
  DdsRuntime(const DdsRuntime&) = delete;
  DdsRuntime& operator=(const DdsRuntime&) = delete;

  std::unique_ptr<Participant> create_participant(const ParticipantConfig& config);
};

// The version of the Fast DDS library this process has loaded ("2.9.1"), read from the shared
// object's file name; the version of the headers it was built with if that cannot be found.
std::string fastdds_version();

enum class WriteStatus { kOk, kTimeout, kError };

class Participant {
 public:
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const ParticipantConfig& config() const { return config_; }
  std::string topic_name(const std::string& name) const {
    return "tasknet/" + config_.team + "/" + name;
  }

  eprosima::fastdds::dds::DataWriter* create_writer(eprosima::fastdds::dds::TopicDataType* type,
                                                    const std::string& topic, TopicKind kind);
  eprosima::fastdds::dds::DataReader* create_reader(
      eprosima::fastdds::dds::TopicDataType* type, const std::string& topic, TopicKind kind,
      std::function<void(eprosima::fastdds::dds::DataReader*)> on_data);
  void delete_writer(eprosima::fastdds::dds::DataWriter* writer);
  void delete_reader(eprosima::fastdds::dds::DataReader* reader);
  // Number of remote matched participants seen by discovery.
  std::size_t discovered_participants() const;
  // The topic names of the writers discovery has seen ("tasknet/<team>/<name>"), sorted.
  std::vector<std::string> discovered_topics() const;

 private:
  friend class DdsRuntime;
  Participant(ParticipantConfig config, eprosima::fastdds::dds::DomainParticipant* participant);
  eprosima::fastdds::dds::Topic* topic(eprosima::fastdds::dds::TopicDataType* type,
                                       const std::string& name, TopicKind kind);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  ParticipantConfig config_;
};

// A typed writer on one topic. Writers and readers must be destroyed before their Participant.
template <class Type, class PubSubType>
class Writer {
 public:
  Writer(Participant& participant, const std::string& topic, TopicKind kind)
      : participant_(&participant), type_(new PubSubType()) {
    writer_ = participant.create_writer(type_, topic, kind);
  }
  ~Writer() {
    if (writer_) participant_->delete_writer(writer_);
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  WriteStatus write(const Type& sample);
  // Remote readers matched to this writer.
  int matched() const;
  // Blocks until every matched reliable reader acknowledged what was written, or the timeout.
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout);
  eprosima::fastdds::dds::DataWriter* raw() const { return writer_; }

 private:
  Participant* participant_;
  eprosima::fastdds::dds::TopicDataType* type_;  // owned by the participant's type registry
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

// A typed reader: samples taken by the DDS listener wait in a queue until the owner takes them.
template <class Type, class PubSubType>
class Reader {
 public:
  Reader(Participant& participant, const std::string& topic, TopicKind kind,
         std::function<void()> on_arrival = {})
      : participant_(&participant), type_(new PubSubType()), on_arrival_(std::move(on_arrival)) {
    reader_ = participant.create_reader(
        type_, topic, kind, [this](eprosima::fastdds::dds::DataReader* r) { drain(r); });
  }
  ~Reader() {
    if (reader_) participant_->delete_reader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  std::vector<Type> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Type> out(std::make_move_iterator(queue_.begin()),
                          std::make_move_iterator(queue_.end()));
    queue_.clear();
    return out;
  }
  // Waits until at least one sample is queued or the timeout passes.
  bool wait(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return arrived_.wait_for(lock, timeout, [this] { return !queue_.empty(); });
  }
  int matched() const;
  // Takes what the reader holds now (not only what the listener already moved to the queue).
  std::vector<Type> poll() {
    drain(reader_);
    return take();
  }
  std::size_t queued() {
    std::lock_guard<std::mutex> lock(mutex_);
    return queue_.size();
  }
  eprosima::fastdds::dds::DataReader* raw() const { return reader_; }

 private:
  void drain(eprosima::fastdds::dds::DataReader* reader);

  Participant* participant_;
  eprosima::fastdds::dds::TopicDataType* type_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::function<void()> on_arrival_;
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::deque<Type> queue_;
};

// What a robot says is written on its own topic, "<topic>/<robot>": DDS Security permissions
// (scripts/make-certs) let only the participant authenticated as that robot write there, so a
// sample read on it comes from that robot whatever the sample claims.
inline std::string sender_topic(const std::string& topic, const std::string& sender) {
  return topic + "/" + sender;
}

// Readers of the per-sender topics of one kind, one per sender: take() tells on whose topic each
// sample came, so that the caller can refuse a sample that names another sender.
template <class Type, class PubSubType>
class SenderReaders {
 public:
  SenderReaders(Participant& participant, const std::string& topic, TopicKind kind,
                const std::vector<std::string>& senders) {
    for (const std::string& s : senders)
      readers_.emplace(s, std::make_unique<Reader<Type, PubSubType>>(
                              participant, sender_topic(topic, s), kind, [this] { notify(); }));
  }
  SenderReaders(const SenderReaders&) = delete;
  SenderReaders& operator=(const SenderReaders&) = delete;

  // (the sender whose topic it came on, the sample), senders in name order.
  std::vector<std::pair<std::string, Type>> take() { return collect(false); }
  // As take(), with what the readers hold now (not only what their listeners queued).
  std::vector<std::pair<std::string, Type>> poll() { return collect(true); }
  // Waits until a sample is queued on any of the topics or the timeout passes.
  bool wait(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return arrived_.wait_for(lock, timeout, [this] {
      for (auto& [sender, reader] : readers_)
        if (reader->queued() > 0) return true;
      return false;
    });
  }
  // Senders none of whose writers has matched yet.
  std::vector<std::string> unmatched() const {
    std::vector<std::string> out;
    for (const auto& [sender, reader] : readers_)
      if (reader->matched() == 0) out.push_back(sender);
    return out;
  }

 private:
  std::vector<std::pair<std::string, Type>> collect(bool poll) {
    std::vector<std::pair<std::string, Type>> out;
    for (auto& [sender, reader] : readers_)
      for (Type& sample : poll ? reader->poll() : reader->take())
        out.emplace_back(sender, std::move(sample));
    return out;
  }
  void notify() {
    { std::lock_guard<std::mutex> lock(mutex_); }
    arrived_.notify_all();
  }

  // Declared before the readers: their listeners notify until the readers are gone.
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::map<std::string, std::unique_ptr<Reader<Type, PubSubType>>> readers_;
};

}  // namespace tasknet::comm

#include "tasknet/comm/detail/dds_impl.hpp"
