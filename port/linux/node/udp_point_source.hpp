// The UDP depth-point feed of cella_node (datagram format: drivers/include/cella/drivers/
// point_feed.hpp). Binds to loopback by default and drops datagrams whose source address is
// not on the allow list; malformed or oversized datagrams are dropped before they reach the
// map. Every drop is counted by reason.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cella/drivers/point_feed.hpp"
#include "cella/drivers/point_source.hpp"

namespace cella::node {

struct UdpPointSourceConfig {
  std::string bind_address = "127.0.0.1";
  std::uint16_t port = 14660;                           ///< 0 picks a free port (tests)
  std::vector<std::string> allow_from = {"127.0.0.1"};  ///< IPv4 sources accepted; "any" accepts all
};

struct UdpPointCounters {
  std::uint64_t accepted = 0;
  std::uint64_t disallowed_source = 0;
  std::uint64_t oversized = 0;
  std::uint64_t malformed = 0;  ///< any decode_point_feed error
  std::uint64_t receive_errors = 0;
};

class UdpPointSource final : public drivers::PointSource {
 public:
  /// Opens a non-blocking socket bound to the configured address and port. nullptr with
  /// `error` set on a bad address or a failed bind.
  static std::unique_ptr<UdpPointSource> open(const UdpPointSourceConfig& config, std::string& error);
  ~UdpPointSource();
  UdpPointSource(const UdpPointSource&) = delete;
  UdpPointSource& operator=(const UdpPointSource&) = delete;

  /// Takes at most one waiting datagram. Batch: `header` and `points[0..header.count)` hold
  /// it. Nothing: no datagram waiting. Dropped: one was discarded (see counters), and
  /// `header` and `points` are untouched. Never blocks; O(datagram size).
  Poll poll(drivers::PointBatchHeader& header, Vec3* points, std::size_t capacity) override;

  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] int fd() const { return fd_; }
  [[nodiscard]] const UdpPointCounters& counters() const { return counters_; }

 private:
  UdpPointSource() = default;
  int fd_ = -1;
  std::uint16_t port_ = 0;
  bool allow_any_ = false;
  std::vector<std::uint32_t> allowed_;  // network byte order
  std::vector<std::uint8_t> buffer_;
  UdpPointCounters counters_;
};

}  // namespace cella::node
