// A UDPv4 transport that loses whole datagrams carrying chosen RTPS submessages, so that the
// reliability protocol of Fast DDS can be exercised against real loss on loopback.
#pragma once

#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>

#include <cstdint>
#include <memory>

namespace tasknet::comm::detail {

struct LossRates {
  double data = 0;       // DATA and DATA_FRAG of user topics
  double heartbeat = 0;  // HEARTBEAT of user writers
  double acknack = 0;    // ACKNACK of user readers
  std::uint64_t seed = 1;
};

// Which submessages a datagram carries, for the kinds the rates name; discovery traffic is
// never dropped, so a test measures the user topics' recovery and not discovery's.
struct DatagramKinds {
  bool user_data = false, user_heartbeat = false, user_acknack = false;
};
DatagramKinds classify_datagram(const std::uint8_t* buffer, std::uint32_t size);

struct LossyUdpTransportDescriptor : eprosima::fastdds::rtps::ChainingTransportDescriptor {
  LossyUdpTransportDescriptor(
      std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface> udp, LossRates rates)
      : ChainingTransportDescriptor(std::move(udp)), rates(rates) {}
  eprosima::fastdds::rtps::TransportInterface* create_transport() const override;
  LossRates rates;
};

}  // namespace tasknet::comm::detail
