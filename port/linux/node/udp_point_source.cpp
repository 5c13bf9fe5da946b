#include "udp_point_source.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace cella::node {

std::unique_ptr<UdpPointSource> UdpPointSource::open(const UdpPointSourceConfig& config, std::string& error) {
  std::unique_ptr<UdpPointSource> src(new UdpPointSource());
  for (const auto& a : config.allow_from) {
    if (a == "any") {
      src->allow_any_ = true;
      continue;
    }
    in_addr addr{};
    if (inet_pton(AF_INET, a.c_str(), &addr) != 1) {
      error = "points: allow_from '" + a + "' is not an IPv4 address (or 'any')";
      return nullptr;
    }
    src->allowed_.push_back(addr.s_addr);
  }
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(config.port);
  if (inet_pton(AF_INET, config.bind_address.c_str(), &sa.sin_addr) != 1) {
    error = "points: bind address '" + config.bind_address + "' is not an IPv4 address";
    return nullptr;
  }
  src->fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (src->fd_ < 0) {
    error = std::string("points: socket: ") + std::strerror(errno);
    return nullptr;
  }
  if (::bind(src->fd_, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0) {
    error = "points: bind " + config.bind_address + ":" + std::to_string(config.port) + ": " +
            std::strerror(errno);
    return nullptr;
  }
  socklen_t len = sizeof sa;
  ::getsockname(src->fd_, reinterpret_cast<sockaddr*>(&sa), &len);
  src->port_ = ntohs(sa.sin_port);
  // One byte more than the largest valid datagram, so MSG_TRUNC can tell oversized ones.
  src->buffer_.resize(drivers::PointFeed::kMaxDatagramBytes + 1);
  return src;
}

UdpPointSource::~UdpPointSource() {
  if (fd_ >= 0) ::close(fd_);
}

UdpPointSource::Poll UdpPointSource::poll(drivers::PointBatchHeader& header, Vec3* points,
                                          std::size_t capacity) {
  sockaddr_in from{};
  socklen_t from_len = sizeof from;
  const ssize_t n = ::recvfrom(fd_, buffer_.data(), buffer_.size(), MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&from), &from_len);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return Poll::Nothing;
    ++counters_.receive_errors;
    return Poll::Dropped;
  }
  if (!allow_any_ && std::find(allowed_.begin(), allowed_.end(), from.sin_addr.s_addr) == allowed_.end()) {
    ++counters_.disallowed_source;
    return Poll::Dropped;
  }
  const auto size = static_cast<std::size_t>(n);
  if (size > drivers::PointFeed::kMaxDatagramBytes) {
    ++counters_.oversized;
    return Poll::Dropped;
  }
  if (drivers::decode_point_feed(buffer_.data(), size, header, points, capacity) !=
      drivers::PointFeedError::None) {
    ++counters_.malformed;
    return Poll::Dropped;
  }
  ++counters_.accepted;
  return Poll::Batch;
}

}  // namespace cella::node
