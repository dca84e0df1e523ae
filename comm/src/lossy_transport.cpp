#include "lossy_transport.hpp"

#include <fastdds/rtps/network/SenderResource.h>
#include <fastdds/rtps/transport/ChainingTransport.h>

#include <mutex>
#include <random>

namespace tasknet::comm::detail {

namespace fr = eprosima::fastdds::rtps;

namespace {

constexpr std::uint32_t kRtpsHeaderSize = 20;
constexpr std::uint8_t kAckNack = 0x06, kHeartbeat = 0x07, kData = 0x15, kDataFrag = 0x16;
// Entity kinds with the 0xC0 bits set are the built-in (discovery) endpoints.
constexpr std::uint8_t kBuiltinEntityBits = 0xC0;

bool user_entity(const std::uint8_t* entity_id) {
  return (entity_id[3] & kBuiltinEntityBits) == 0;
}

class LossyUdpTransport : public fr::ChainingTransport {
 public:
  explicit LossyUdpTransport(const LossyUdpTransportDescriptor& d)
      : ChainingTransport(d), descriptor_(d), random_(d.rates.seed) {}

  fr::TransportDescriptorInterface* get_configuration() override { return &descriptor_; }

  bool send(eprosima::fastrtps::rtps::SenderResource* low,
            const eprosima::fastrtps::rtps::octet* buffer, std::uint32_t size,
            eprosima::fastrtps::rtps::LocatorsIterator* begin,
            eprosima::fastrtps::rtps::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    if (should_drop(classify_datagram(buffer, size))) return true;  // lost on the wire
    return low->send(buffer, size, begin, end, timeout);
  }

  void receive(fr::TransportReceiverInterface* next, const eprosima::fastrtps::rtps::octet* buffer,
               std::uint32_t size, const eprosima::fastrtps::rtps::Locator_t& local,
               const eprosima::fastrtps::rtps::Locator_t& remote) override {
    next->OnDataReceived(buffer, size, local, remote);
  }

 private:
  bool should_drop(const DatagramKinds& k) {
    const LossRates& r = descriptor_.rates;
    std::lock_guard lock(mutex_);
    bool drop = false;
    // One draw per kind present: a datagram is lost if any of its parts would have been.
    if (k.user_data && r.data > 0) drop |= uniform_(random_) < r.data;
    if (k.user_heartbeat && r.heartbeat > 0) drop |= uniform_(random_) < r.heartbeat;
    if (k.user_acknack && r.acknack > 0) drop |= uniform_(random_) < r.acknack;
    return drop;
  }

  LossyUdpTransportDescriptor descriptor_;
  std::mutex mutex_;
  std::mt19937_64 random_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace

DatagramKinds classify_datagram(const std::uint8_t* buffer, std::uint32_t size) {
  DatagramKinds kinds;
  if (size < kRtpsHeaderSize || buffer[0] != 'R' || buffer[1] != 'T' || buffer[2] != 'P' ||
      buffer[3] != 'S')
    return kinds;
  std::uint32_t at = kRtpsHeaderSize;
  while (at + 4 <= size) {
    const std::uint8_t id = buffer[at];
    const bool little_endian = buffer[at + 1] & 0x01;
    const std::uint32_t length = little_endian ? buffer[at + 2] | (buffer[at + 3] << 8)
                                               : (buffer[at + 2] << 8) | buffer[at + 3];
    const std::uint8_t* body = buffer + at + 4;
    const std::uint32_t available = size - at - 4;
    // readerId and writerId: after 4 bytes of flags/offset in DATA and DATA_FRAG, first in the
    // others.
    if ((id == kData || id == kDataFrag) && available >= 12 && user_entity(body + 8))
      kinds.user_data = true;
    if (id == kHeartbeat && available >= 8 && user_entity(body + 4)) kinds.user_heartbeat = true;
    if (id == kAckNack && available >= 8 && user_entity(body)) kinds.user_acknack = true;
    if (length == 0) break;  // the last submessage extends to the end of the datagram
    at += 4 + length;
  }
  return kinds;
}

fr::TransportInterface* LossyUdpTransportDescriptor::create_transport() const {
  return new LossyUdpTransport(*this);
}

}  // namespace tasknet::comm::detail
