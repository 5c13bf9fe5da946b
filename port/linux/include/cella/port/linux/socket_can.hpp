// SocketCAN: a CAN_RAW socket bound to one named interface (can0, vcan0), non-blocking, with
// kernel-side receive filters and CAN error frames enabled, so the controller's error state
// (error-passive, bus-off, restarted) is tracked from what the kernel reports. When the
// interface goes down the bus reports CanState::Down; once it is up again the next call
// re-opens the socket (which also survives the interface being deleted and re-created).
// No heap; up to kMaxFilters filters, kept in the object for re-opening.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/port/can_bus.hpp"

namespace cella::port::linux_port {

enum class CanOpenError : std::uint8_t {
  None,
  BadName,         ///< empty or longer than IFNAMSIZ - 1
  TooManyFilters,  ///< more than SocketCan::kMaxFilters
  SocketFailed,    ///< no PF_CAN in this kernel (can.ko / can-raw.ko not loaded)
  NoSuchDevice,    ///< no interface of that name
  SetupFailed,     ///< a socket option or bind failed
};

/// Link events SocketCAN saw since open().
struct CanLinkStats {
  std::uint32_t downs = 0;         ///< times the interface was seen going down
  std::uint32_t reopens = 0;       ///< successful re-opens after it came back
  std::uint32_t error_frames = 0;  ///< CAN error frames received
  std::uint32_t bus_offs = 0;      ///< error frames reporting bus-off
  std::uint32_t restarts = 0;      ///< error frames reporting a controller restart
  std::uint32_t ignored = 0;       ///< remote (RTR) frames skipped by receive()
};

class SocketCan final : public CanBus {
 public:
  static constexpr std::size_t kMaxFilters = 8;
  static constexpr std::size_t kMaxNameLength = 15;  ///< IFNAMSIZ - 1

  SocketCan() = default;
  ~SocketCan() { close(); }
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;

  /// Opens a CAN_RAW socket on `interface` passing only frames some filter accepts (no
  /// filters: every data frame). Closes any socket opened before; on error nothing is open.
  /// A handful of system calls.
  CanOpenError open(const char* interface, const CanFilter* filters = nullptr, std::size_t filter_count = 0);
  /// Closes the socket. O(1).
  void close();
  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  /// The socket, for poll() by the caller; -1 when closed or down.
  [[nodiscard]] int fd() const { return fd_; }

  /// One write(2); never blocks. WouldBlock when the kernel's queue is full (ENOBUFS), Down
  /// while the interface is down (re-opening first if it came back up), BusOff after the
  /// kernel reported bus-off and no restart yet.
  CanResult send(const CanFrame& frame) override;
  /// read(2) until a data frame, at most kMaxReadsPerCall reads: error frames update state()
  /// and counters on the way. Never blocks. Down while the interface is down (re-opening
  /// first if it came back up).
  CanResult receive(CanFrame& out) override;
  /// O(1).
  CanState state() const override { return state_; }
  /// O(1).
  CanCounters counters() const override { return counters_; }
  /// O(1).
  [[nodiscard]] CanLinkStats link_stats() const { return link_; }

  static constexpr int kMaxReadsPerCall = 16;

 private:
  bool bind_socket();
  /// While Down: if the interface is up again, opens a fresh socket. One ioctl when still down.
  bool recover();
  void went_down();
  void on_error_frame(std::uint32_t can_id, const std::uint8_t* data);

  int fd_ = -1;
  char name_[kMaxNameLength + 1] = {};
  CanFilter filters_[kMaxFilters] = {};
  std::size_t filter_count_ = 0;
  CanState state_ = CanState::Down;
  CanCounters counters_{};
  CanLinkStats link_{};
};

}  // namespace cella::port::linux_port
