// The UDP point feed on real loopback sockets: accepted, malformed, oversized and
// disallowed-source datagrams, each counted, and nothing from a dropped one reaches the caller.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <vector>

#include "udp_point_source.hpp"

namespace {

using namespace cella::node;
using cella::Vec3;
using cella::drivers::PointBatchHeader;
using cella::drivers::PointFeed;

// Sends one datagram from `source` (any 127/8 address is loopback on Linux) to 127.0.0.1:port.
void send_from(const char* source, std::uint16_t port, const std::vector<std::uint8_t>& bytes) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in src{};
  src.sin_family = AF_INET;
  inet_pton(AF_INET, source, &src.sin_addr);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&src), sizeof src), 0);
  sockaddr_in dst{};
  dst.sin_family = AF_INET;
  dst.sin_port = htons(port);
  inet_pton(AF_INET, "127.0.0.1", &dst.sin_addr);
  ASSERT_EQ(::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&dst), sizeof dst),
            static_cast<ssize_t>(bytes.size()));
  ::close(fd);
}

std::vector<std::uint8_t> datagram(std::size_t n, std::uint32_t seq) {
  std::vector<Vec3> pts(n);
  for (std::size_t i = 0; i < n; ++i) pts[i] = Vec3(static_cast<float>(i), 1.0f, 2.0f);
  PointBatchHeader h;
  h.sequence = seq;
  h.origin = Vec3(0.0f, 0.0f, 1.0f);
  std::vector<std::uint8_t> out(PointFeed::kMaxDatagramBytes);
  out.resize(cella::drivers::encode_point_feed(h, pts.data(), n, out.data(), out.size()));
  return out;
}

// Loopback delivery is synchronous, but allow a few polls anyway.
UdpPointSource::Poll poll_once(UdpPointSource& s, PointBatchHeader& h, std::vector<Vec3>& pts) {
  for (int i = 0; i < 1000; ++i) {
    const auto r = s.poll(h, pts.data(), pts.size());
    if (r != UdpPointSource::Poll::Nothing) return r;
    ::usleep(1000);
  }
  return UdpPointSource::Poll::Nothing;
}

TEST(UdpPointSource, AcceptsAValidBatchFromLoopback) {
  std::string err;
  auto s = UdpPointSource::open({"127.0.0.1", 0, {"127.0.0.1"}}, err);
  ASSERT_TRUE(s) << err;
  PointBatchHeader h;
  std::vector<Vec3> pts(PointFeed::kMaxPoints);
  EXPECT_EQ(s->poll(h, pts.data(), pts.size()), UdpPointSource::Poll::Nothing);
  send_from("127.0.0.1", s->port(), datagram(300, 11));
  ASSERT_EQ(poll_once(*s, h, pts), UdpPointSource::Poll::Batch);
  EXPECT_EQ(h.sequence, 11u);
  ASSERT_EQ(h.count, 300u);
  EXPECT_EQ(pts[299], Vec3(299.0f, 1.0f, 2.0f));
  EXPECT_EQ(s->counters().accepted, 1u);
}

TEST(UdpPointSource, DropsMalformedOversizedAndForeignDatagrams) {
  std::string err;
  // Listen on every loopback address, but accept only 127.0.0.1 as a source.
  auto s = UdpPointSource::open({"0.0.0.0", 0, {"127.0.0.1"}}, err);
  ASSERT_TRUE(s) << err;
  PointBatchHeader h;
  h.sequence = 999;
  std::vector<Vec3> pts(PointFeed::kMaxPoints, Vec3::Constant(-7.0f));

  auto bad = datagram(4, 1);
  bad[0] = 'X';
  send_from("127.0.0.1", s->port(), bad);
  EXPECT_EQ(poll_once(*s, h, pts), UdpPointSource::Poll::Dropped);
  EXPECT_EQ(s->counters().malformed, 1u);

  std::vector<std::uint8_t> huge(PointFeed::kMaxDatagramBytes + 100, 0);
  send_from("127.0.0.1", s->port(), huge);
  EXPECT_EQ(poll_once(*s, h, pts), UdpPointSource::Poll::Dropped);
  EXPECT_EQ(s->counters().oversized, 1u);

  send_from("127.0.0.2", s->port(), datagram(4, 2));  // well-formed, wrong source
  EXPECT_EQ(poll_once(*s, h, pts), UdpPointSource::Poll::Dropped);
  EXPECT_EQ(s->counters().disallowed_source, 1u);

  EXPECT_EQ(s->counters().accepted, 0u);
  EXPECT_EQ(h.sequence, 999u);  // nothing of a dropped datagram reached the caller
  EXPECT_EQ(pts[0], Vec3::Constant(-7.0f));

  send_from("127.0.0.1", s->port(), datagram(4, 3));
  EXPECT_EQ(poll_once(*s, h, pts), UdpPointSource::Poll::Batch);
  EXPECT_EQ(h.sequence, 3u);
}

TEST(UdpPointSource, AllowAnyAcceptsOtherSources) {
  std::string err;
  auto s = UdpPointSource::open({"0.0.0.0", 0, {"any"}}, err);
  ASSERT_TRUE(s) << err;
  PointBatchHeader h;
  std::vector<Vec3> pts(16);
  send_from("127.0.0.3", s->port(), datagram(4, 5));
  EXPECT_EQ(poll_once(*s, h, pts), UdpPointSource::Poll::Batch);
}

TEST(UdpPointSource, BadAddressesAreClearErrors) {
  std::string err;
  EXPECT_FALSE(UdpPointSource::open({"localhost", 0, {}}, err));
  EXPECT_EQ(err, "points: bind address 'localhost' is not an IPv4 address");
  EXPECT_FALSE(UdpPointSource::open({"127.0.0.1", 0, {"10.0.0"}}, err));
  EXPECT_EQ(err, "points: allow_from '10.0.0' is not an IPv4 address (or 'any')");
}

}  // namespace
