// The RC car's actuation over one CAN bus: drive through a VESC (native CAN) or a DroneCAN
// ESC (esc.RawCommand), steering through a DroneCAN servo (actuator.ArrayCommand), and this
// node's NodeStatus at 1 Hz. Commands are re-sent every command_period_us (50 Hz default,
// never slower than 20 Hz: the VESC releases the motor after 1 s without a command); a
// command older than command_timeout_us is replaced by neutral (VESC: zero current, i.e.
// coast; DroneCAN: 0). Telemetry (VESC STATUS 1-6, esc.Status) is read on the same bus.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/drivers/dronecan.hpp"
#include "cella/drivers/vesc.hpp"
#include "cella/port/can_bus.hpp"
#include "cella/port/clock.hpp"

namespace cella::drivers {

enum class DriveBackend : std::uint8_t { Vesc, DroneCanEsc };
enum class VescDriveMode : std::uint8_t { Duty, Current, Rpm };

struct CarActuationConfig {
  DriveBackend drive = DriveBackend::Vesc;
  // VESC drive: throttle [-1, 1] scales the chosen quantity's maximum.
  std::uint8_t vesc_controller_id = 1;
  VescDriveMode vesc_mode = VescDriveMode::Duty;
  float vesc_max_duty = 0.3f;
  float vesc_max_current_a = 20.0f;
  float vesc_max_erpm = 20000.0f;
  vesc::Rounding vesc_rounding = vesc::Rounding::Nearest;
  // DroneCAN (steering always, drive when drive == DroneCanEsc).
  std::uint8_t node_id = 10;
  std::uint8_t esc_index = 0;             ///< RawCommand array index of the drive ESC (0..19)
  std::uint8_t steering_actuator_id = 0;  ///< ArrayCommand actuator id, command type unitless
  std::uint8_t priority = dronecan::kPriorityHigh;
  // Timing.
  port::Micros command_period_us = 20000;
  port::Micros command_timeout_us = 300000;
  port::Micros node_status_period_us = 1000000;
};

enum class ActuationError : std::uint8_t {
  None,
  NotFinite,   ///< NaN / Inf: refused, the previous command stays
  OutOfRange,  ///< outside [-1, 1]: refused, the previous command stays
  BadConfig,   ///< the configuration failed validate(); nothing is ever sent
};

/// Checks a configuration: period <= 50 ms (>= 20 Hz), node id 1..127, esc index < 20,
/// positive finite maxima, timeout shorter than the VESC's 1 s. O(1).
ActuationError validate(const CarActuationConfig& config);

struct ActuationCounters {
  std::uint32_t drive_frames = 0;
  std::uint32_t steering_transfers = 0;
  std::uint32_t node_status_sent = 0;
  std::uint32_t neutral_periods = 0;  ///< periods sent as neutral because the command was stale
  std::uint32_t tx_failed = 0;        ///< frames the bus refused (the rest of that transfer is dropped)
  std::uint32_t commands_rejected = 0;
  std::uint32_t frames_received = 0;
  std::uint32_t esc_status_received = 0;
  std::uint32_t vesc_status_received = 0;
};

class CarActuation {
 public:
  static constexpr std::size_t kMaxRxPerPoll = 32;

  CarActuation(port::CanBus& bus, port::Clock& clock, const CarActuationConfig& config);

  /// throttle and steering in [-1, 1] (steering +1 = full left). O(1); sent by poll().
  ActuationError command(float throttle, float steering);

  /// Sends what is due and reads up to kMaxRxPerPoll frames. Never blocks; O(kMaxRxPerPoll).
  void poll();

  [[nodiscard]] const ActuationCounters& counters() const { return counters_; }
  [[nodiscard]] const vesc::Telemetry& vesc_telemetry() const { return vesc_telemetry_; }
  /// Latest esc.Status of the drive ESC (valid once esc_status_received > 0).
  [[nodiscard]] const dronecan::EscStatus& esc_status() const { return esc_status_; }
  [[nodiscard]] const dronecan::ReceiverCounters& dronecan_counters() const { return receiver_.counters(); }
  [[nodiscard]] ActuationError config_error() const { return config_error_; }

 private:
  void send_period(port::Micros now);
  bool send_frames(const port::CanFrame* frames, std::size_t n);
  void receive(port::Micros now);

  port::CanBus& bus_;
  port::Clock& clock_;
  CarActuationConfig config_;
  ActuationError config_error_;
  port::Micros start_us_;
  port::Micros next_command_ = 0;
  port::Micros next_status_ = 0;
  float throttle_ = 0, steering_ = 0;
  port::Micros commanded_at_ = 0;
  bool have_command_ = false;

  dronecan::Publication raw_command_{dronecan::TransferKind::Message, dronecan::RawCommand::kId,
                                     dronecan::RawCommand::kSignature};
  dronecan::Publication array_command_{dronecan::TransferKind::Message, dronecan::ArrayCommand::kId,
                                       dronecan::ArrayCommand::kSignature};
  dronecan::Publication node_status_{dronecan::TransferKind::Message, dronecan::NodeStatus::kId,
                                     dronecan::NodeStatus::kSignature, dronecan::kPriorityLow};
  static const dronecan::DataTypeEntry kRxTypes[1];
  dronecan::TransferReceiver<dronecan::EscStatus::kMaxPayload, 4> receiver_;
  dronecan::Transfer<dronecan::EscStatus::kMaxPayload> transfer_;
  dronecan::EscStatus esc_status_;
  vesc::Telemetry vesc_telemetry_;
  ActuationCounters counters_;
};

}  // namespace cella::drivers
