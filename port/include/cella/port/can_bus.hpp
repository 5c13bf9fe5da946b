// Classic CAN 2.0B bus, non-blocking. Implementations: SocketCAN (port/linux), an in-memory
// bus with fault injection (port/sim). No heap; every call is O(1) (O(8) bytes copied).
#pragma once

#include <cstdint>

namespace cella::port {

struct CanFrame {
  static constexpr std::uint32_t kMaxStandardId = 0x7FFu;
  static constexpr std::uint32_t kMaxExtendedId = 0x1FFFFFFFu;
  std::uint32_t id = 0;       ///< 11-bit (standard) or 29-bit (extended) identifier, no flag bits
  bool extended = false;      ///< 29-bit identifier
  std::uint8_t dlc = 0;       ///< data length in bytes, 0..8
  std::uint8_t data[8] = {};  ///< the first dlc bytes are meaningful

  /// id within range for its format and dlc <= 8.
  [[nodiscard]] bool valid() const { return dlc <= 8u && id <= (extended ? kMaxExtendedId : kMaxStandardId); }
};

/// A receive acceptance filter: passes a frame when (frame.id & mask) == (id & mask) and,
/// unless any_format, the frame's format (standard/extended) equals `extended`. The default
/// (mask 0, any format) passes everything. Implementations that take filters use this type.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
  bool any_format = true;

  /// O(1).
  [[nodiscard]] bool accepts(const CanFrame& f) const {
    return (f.id & mask) == (id & mask) && (any_format || f.extended == extended);
  }
};

/// The controller's fault-confinement state, plus Down for an interface that is not up.
enum class CanState : std::uint8_t { ErrorActive, ErrorPassive, BusOff, Down };

enum class CanResult : std::uint8_t {
  Ok,
  WouldBlock,    ///< send: transmit queue full; receive: no frame waiting
  InvalidFrame,  ///< send: id or dlc out of range; nothing was sent
  BusOff,        ///< the controller is bus-off; nothing was sent
  Down,          ///< the interface is down or not open
  IoError,       ///< any other failure of the underlying device
};

struct CanCounters {
  std::uint32_t sent = 0;      ///< frames handed to the bus
  std::uint32_t received = 0;  ///< frames returned by receive()
  std::uint32_t dropped = 0;   ///< frames not sent (queue full, bus-off, down) or lost on receive
  std::uint32_t errors = 0;    ///< error frames / error-state changes seen
};

class CanBus {
 public:
  /// Queues one frame for transmission. Never blocks.
  virtual CanResult send(const CanFrame& frame) = 0;
  /// Takes one received frame into `out` if one is waiting (Ok), else WouldBlock. Never blocks.
  virtual CanResult receive(CanFrame& out) = 0;
  /// Current error state. O(1).
  virtual CanState state() const = 0;
  /// Counters since open. O(1).
  virtual CanCounters counters() const = 0;

 protected:
  ~CanBus() = default;
};

}  // namespace cella::port
