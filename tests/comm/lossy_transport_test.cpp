// The datagram classifier of the lossy UDP transport on hand-built RTPS messages.
#include "lossy_transport.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace tasknet::comm::detail {
namespace {

std::vector<std::uint8_t> rtps_header() {
  std::vector<std::uint8_t> m = {'R', 'T', 'P', 'S', 2, 3, 1, 15};
  m.resize(20, 0);  // + guid prefix
  return m;
}

// A little-endian submessage whose body holds readerId and writerId at the given offset.
void submessage(std::vector<std::uint8_t>& m, std::uint8_t id, std::size_t ids_at,
                std::uint8_t reader_kind, std::uint8_t writer_kind, std::uint16_t length) {
  m.insert(m.end(), {id, 0x01, static_cast<std::uint8_t>(length & 0xff),
                     static_cast<std::uint8_t>(length >> 8)});
  std::vector<std::uint8_t> body(length, 0);
  body[ids_at + 3] = reader_kind;
  body[ids_at + 7] = writer_kind;
  m.insert(m.end(), body.begin(), body.end());
}

TEST(LossyTransport, ClassifiesUserSubmessagesAndLeavesDiscoveryAlone) {
  auto data = rtps_header();
  submessage(data, 0x15, 4, 0x04, 0x03, 24);  // DATA user writer
  EXPECT_TRUE(classify_datagram(data.data(), data.size()).user_data);

  auto discovery = rtps_header();
  submessage(discovery, 0x15, 4, 0xc7, 0xc2, 24);  // DATA of the SEDP built-in writer
  const auto k = classify_datagram(discovery.data(), discovery.size());
  EXPECT_FALSE(k.user_data || k.user_heartbeat || k.user_acknack);

  auto mixed = rtps_header();
  submessage(mixed, 0x07, 0, 0x00, 0x03, 28);  // HEARTBEAT of a user writer
  submessage(mixed, 0x06, 0, 0x04, 0x03, 24);  // ACKNACK of a user reader
  submessage(mixed, 0x16, 4, 0x04, 0x02, 32);  // DATA_FRAG
  const auto m = classify_datagram(mixed.data(), mixed.size());
  EXPECT_TRUE(m.user_heartbeat);
  EXPECT_TRUE(m.user_acknack);
  EXPECT_TRUE(m.user_data);
}

TEST(LossyTransport, TruncatedOrForeignDatagramsAreNotClassified) {
  auto data = rtps_header();
  submessage(data, 0x15, 4, 0x04, 0x03, 24);
  // The writer id's kind is byte 35 (20 header + 4 submessage header + 12 of the body): a datagram
  // cut before it is not read past its end, one cut after it is still classified by that id.
  for (std::size_t cut = 0; cut <= data.size(); ++cut)
    EXPECT_EQ(classify_datagram(data.data(), static_cast<std::uint32_t>(cut)).user_data, cut >= 36)
        << cut;
  std::vector<std::uint8_t> other = {'X', 'T', 'P', 'S', 0, 0, 0, 0, 0,    0, 0, 0,
                                     0,   0,   0,   0,   0, 0, 0, 0, 0x15, 1, 0, 0};
  EXPECT_FALSE(classify_datagram(other.data(), other.size()).user_data);
}

}  // namespace
}  // namespace tasknet::comm::detail
