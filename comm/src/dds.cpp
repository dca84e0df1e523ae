#include "tasknet/comm/dds.hpp"

#include <dlfcn.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/config.h>
#include <fastrtps/utils/IPLocator.h>

#include <atomic>
#include <cassert>
#include <cstdio>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <filesystem>
#include <set>

#include "lossy_transport.hpp"

namespace tasknet::comm {

std::string fastdds_version() {
  Dl_info info{};
  using Factory = eprosima::fastdds::dds::DomainParticipantFactory;
  if (::dladdr(reinterpret_cast<void*>(&Factory::get_instance), &info) && info.dli_fname) {
    std::error_code ec;
    const std::string file =
        std::filesystem::canonical(info.dli_fname, ec).filename().string();  // libfastrtps.so.2.9.1
    const std::size_t so = file.find(".so.");
    if (!ec && so != std::string::npos && file.find('.', so + 4) != std::string::npos)
      return file.substr(so + 4);
  }
  return FASTRTPS_VERSION_STR;
}

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using eprosima::fastrtps::types::ReturnCode_t;

namespace {

std::atomic<int> g_runtimes{0};

void check(ReturnCode_t code, const std::string& what) {
  if (code != ReturnCode_t::RETCODE_OK)
    throw DdsError("Fast DDS: " + what + " failed (return code " + std::to_string(code()) + ")");
}

void apply_security(dds::DomainParticipantQos& qos, const SecurityConfig& s) {
  if (!s.enabled) return;
  auto& p = qos.properties().properties();
  // Fast DDS wants file URIs: "file://" and an absolute path.
  auto file = [](const std::string& path) {
    return "file://" + std::filesystem::absolute(path).string();
  };
  p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file(s.identity_ca));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(s.identity_certificate));
  p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(s.private_key));
  p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                 file(s.permissions_ca));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file(s.governance));
  p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(s.permissions));
  p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

void apply_transport(dds::DomainParticipantQos& qos, const ParticipantConfig& c) {
  const TransportConfig& t = c.transport;
  auto& wire = qos.wire_protocol();
  auto& transport = qos.transport();
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  if (t.loopback_only) udp->interfaceWhiteList.push_back("127.0.0.1");
  transport.use_builtin_transports = false;
  if (t.kind == TransportConfig::Kind::kDefault)
    transport.user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
  if (t.kind == TransportConfig::Kind::kLossyUdp) {
    detail::LossRates rates{t.drop_data_percent / 100.0, t.drop_heartbeat_percent / 100.0,
                            t.drop_acknack_percent / 100.0, t.drop_seed};
    transport.user_transports.push_back(
        std::make_shared<detail::LossyUdpTransportDescriptor>(udp, rates));
  } else {
    transport.user_transports.push_back(udp);
  }
  if (!t.discovery_server.empty()) {
    // A client of the servers: they tell it where the other participants are.
    auto& discovery = wire.builtin.discovery_config;
    discovery.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
    if (!eprosima::fastdds::rtps::load_environment_server_info(t.discovery_server,
                                                               discovery.m_DiscoveryServers))
      throw std::invalid_argument("discovery servers '" + t.discovery_server + "'");
  } else if (t.loopback_only) {
    // Unicast discovery on loopback: the metatraffic ports of the first participant ids.
    for (int id = 0; id < t.max_local_peers; ++id) {
      rtps::Locator_t peer;
      peer.kind = LOCATOR_KIND_UDPv4;
      rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
      peer.port = static_cast<std::uint32_t>(7400 + 250 * c.domain + 10 + 2 * id);
      wire.builtin.initialPeersList.push_back(peer);
    }
  }
}

void apply_qos(TopicKind kind, dds::ReliabilityQosPolicy& reliability,
               dds::HistoryQosPolicy& history, dds::DurabilityQosPolicy& durability,
               dds::ResourceLimitsQosPolicy& limits) {
  switch (kind) {
    case TopicKind::kCommand:
    case TopicKind::kPing:
      reliability.kind = dds::RELIABLE_RELIABILITY_QOS;
      history.kind = dds::KEEP_ALL_HISTORY_QOS;
      durability.kind = dds::VOLATILE_DURABILITY_QOS;
      limits.max_samples = 200000;
      limits.max_instances = 1;
      limits.max_samples_per_instance = 200000;
      limits.allocated_samples = 1000;
      break;
    case TopicKind::kState:
      reliability.kind = dds::RELIABLE_RELIABILITY_QOS;
      history.kind = dds::KEEP_LAST_HISTORY_QOS;
      history.depth = 1;
      durability.kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
      break;
    case TopicKind::kClock:
      reliability.kind = dds::RELIABLE_RELIABILITY_QOS;
      history.kind = dds::KEEP_LAST_HISTORY_QOS;
      history.depth = 4;
      durability.kind = dds::VOLATILE_DURABILITY_QOS;
      break;
    case TopicKind::kHeartbeat:
      reliability.kind = dds::BEST_EFFORT_RELIABILITY_QOS;
      history.kind = dds::KEEP_LAST_HISTORY_QOS;
      history.depth = 1;
      durability.kind = dds::VOLATILE_DURABILITY_QOS;
      break;
    case TopicKind::kLatest:
      reliability.kind = dds::RELIABLE_RELIABILITY_QOS;
      history.kind = dds::KEEP_LAST_HISTORY_QOS;
      history.depth = 1;
      durability.kind = dds::VOLATILE_DURABILITY_QOS;
      break;
    case TopicKind::kFeed:
      // For watchers: a writer never waits for them, and a slow one loses the oldest lines.
      reliability.kind = dds::BEST_EFFORT_RELIABILITY_QOS;
      history.kind = dds::KEEP_LAST_HISTORY_QOS;
      history.depth = 256;
      durability.kind = dds::VOLATILE_DURABILITY_QOS;
      break;
  }
}

class CountingListener : public dds::DomainParticipantListener {
 public:
  void on_participant_discovery(dds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    using S = rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    if (info.status == S::DISCOVERED_PARTICIPANT)
      ++count;
    else if (info.status == S::REMOVED_PARTICIPANT || info.status == S::DROPPED_PARTICIPANT)
      --count;
  }
  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    std::lock_guard<std::mutex> lock(mutex);
    topics.insert(info.info.topicName().to_string());
  }
  std::atomic<int> count{0};
  std::mutex mutex;
  std::set<std::string> topics;  // of every writer discovered, remote or local
};

class CallbackReaderListener : public dds::DataReaderListener {
 public:
  explicit CallbackReaderListener(std::function<void(dds::DataReader*)> f) : f_(std::move(f)) {}
  void on_data_available(dds::DataReader* reader) override { f_(reader); }

 private:
  std::function<void(dds::DataReader*)> f_;
};

}  // namespace

dds::DomainParticipantQos participant_qos(const ParticipantConfig& config) {
  dds::DomainParticipantQos qos = dds::PARTICIPANT_QOS_DEFAULT;
  qos.name(config.name.empty() ? "tasknet" : config.name);
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.leaseDuration = eprosima::fastrtps::Duration_t(config.lease_ms / 1000.0);
  discovery.leaseDuration_announcementperiod =
      eprosima::fastrtps::Duration_t(config.lease_ms / 4000.0);
  apply_transport(qos, config);
  apply_security(qos, config.security);
  return qos;
}

dds::DataWriterQos writer_qos(TopicKind kind) {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  apply_qos(kind, qos.reliability(), qos.history(), qos.durability(), qos.resource_limits());
  if (kind == TopicKind::kCommand || kind == TopicKind::kPing || kind == TopicKind::kClock) {
    // Under loss, a reliable writer learns of gaps through its heartbeats: make them frequent.
    qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 50'000'000);
  }
  qos.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(5, 0);
  return qos;
}

dds::DataReaderQos reader_qos(TopicKind kind) {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  apply_qos(kind, qos.reliability(), qos.history(), qos.durability(), qos.resource_limits());
  return qos;
}

struct Participant::Impl {
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::map<std::string, dds::Topic*> topics;
  std::map<dds::DataReader*, std::unique_ptr<CallbackReaderListener>> listeners;
  std::unique_ptr<CountingListener> discovery;
  std::mutex mutex;
};

DdsRuntime::DdsRuntime() {
  const int previous = g_runtimes.fetch_add(1);
  assert(previous == 0 && "one DdsRuntime per process, owned by main()");
  (void)previous;
}

DdsRuntime::~DdsRuntime() {
  g_runtimes.fetch_sub(1);
}

std::unique_ptr<Participant> DdsRuntime::create_participant(const ParticipantConfig& config) {
  if (config.domain < 0 || config.domain > 232)
    throw DdsError("DDS domain " + std::to_string(config.domain) + " is out of range 0..232");
  const dds::DomainParticipantQos qos = participant_qos(config);
  auto discovery = std::make_unique<CountingListener>();
  dds::StatusMask mask = dds::StatusMask::none();
  dds::DomainParticipant* p = dds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<dds::DomainId_t>(config.domain), qos, discovery.get(), mask);
  if (!p)
    throw DdsError(
        "cannot create a DDS participant in domain " + std::to_string(config.domain) +
        (config.security.enabled ? " (check the security files and their signatures)" : ""));
  std::unique_ptr<Participant> out(new Participant(config, p));
  out->impl_->discovery = std::move(discovery);
  out->impl_->publisher = p->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  out->impl_->subscriber = p->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!out->impl_->publisher || !out->impl_->subscriber)
    throw DdsError("cannot create a DDS publisher or subscriber");
  return out;
}

Participant::Participant(ParticipantConfig config, dds::DomainParticipant* participant)
    : impl_(std::make_unique<Impl>()), config_(std::move(config)) {
  impl_->participant = participant;
}

Participant::~Participant() {
  if (!impl_->participant) return;
  // Entities first; a failure here cannot be recovered from, the process is ending the participant.
  impl_->participant->delete_contained_entities();
  impl_->listeners.clear();
  dds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
}

std::vector<std::string> Participant::discovered_topics() const {
  std::lock_guard<std::mutex> lock(impl_->discovery->mutex);
  return {impl_->discovery->topics.begin(), impl_->discovery->topics.end()};
}

std::size_t Participant::discovered_participants() const {
  const int n = impl_->discovery->count.load();
  return n < 0 ? 0 : static_cast<std::size_t>(n);
}

dds::Topic* Participant::topic(dds::TopicDataType* type, const std::string& name, TopicKind) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const std::string full = topic_name(name);
  if (auto it = impl_->topics.find(full); it != impl_->topics.end()) {
    delete type;  // the type is registered already
    return it->second;
  }
  dds::TypeSupport support(type);
  const std::string type_name = support.get_type_name();
  if (!impl_->participant->find_type(type_name).empty()) {
    // registered for another topic of the same type
  } else {
    check(support.register_type(impl_->participant), "registering type " + type_name);
  }
  dds::Topic* t = impl_->participant->create_topic(full, type_name, dds::TOPIC_QOS_DEFAULT);
  if (!t) throw DdsError("cannot create DDS topic " + full);
  impl_->topics.emplace(full, t);
  return t;
}

dds::DataWriter* Participant::create_writer(dds::TopicDataType* type, const std::string& name,
                                            TopicKind kind) {
  dds::Topic* t = topic(type, name, kind);
  dds::DataWriter* w = impl_->publisher->create_datawriter(t, writer_qos(kind));
  if (!w) throw DdsError("cannot create a DDS writer on " + topic_name(name));
  return w;
}

dds::DataReader* Participant::create_reader(dds::TopicDataType* type, const std::string& name,
                                            TopicKind kind,
                                            std::function<void(dds::DataReader*)> on_data) {
  dds::Topic* t = topic(type, name, kind);
  auto listener = std::make_unique<CallbackReaderListener>(std::move(on_data));
  dds::DataReader* r = impl_->subscriber->create_datareader(t, reader_qos(kind), listener.get());
  if (!r) throw DdsError("cannot create a DDS reader on " + topic_name(name));
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->listeners.emplace(r, std::move(listener));
  return r;
}

// Deletions run in destructors: a failure is reported, not thrown.
void Participant::delete_writer(dds::DataWriter* writer) {
  // Fast DDS 2.9 can spin forever when a periodic heartbeat of a reliable writer (sent while a
  // reader has unacknowledged samples) races with the writer's deletion: give the readers a
  // moment to acknowledge first, so that no heartbeat is due.
  writer->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(0, 200'000'000));
  const ReturnCode_t code = impl_->publisher->delete_datawriter(writer);
  if (code != ReturnCode_t::RETCODE_OK)
    std::fprintf(stderr, "tasknet: Fast DDS could not delete a writer (%u)\n", code());
}

void Participant::delete_reader(dds::DataReader* reader) {
  const ReturnCode_t code = impl_->subscriber->delete_datareader(reader);
  if (code != ReturnCode_t::RETCODE_OK)
    std::fprintf(stderr, "tasknet: Fast DDS could not delete a reader (%u)\n", code());
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->listeners.erase(reader);
}

}  // namespace tasknet::comm
