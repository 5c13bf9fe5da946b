// The RC car's actuation over one CAN bus: drive through a VESC (native CAN) or a DroneCAN
// ESC (esc.RawCommand), steering through a DroneCAN servo (actuator.ArrayCommand), this
// node's NodeStatus at 1 Hz and answers to GetNodeInfo. Commands are re-sent every
// command_period_us (50 Hz default, never slower than 20 Hz: the VESC releases the motor after
// 1 s without a command); a command older than command_timeout_us is replaced by neutral
// (VESC: zero current, i.e. coast; DroneCAN: 0). Telemetry (VESC STATUS 1-6, esc.Status) is
// read on the same bus.
//
// Defaults, chosen so that a default configuration talks to default peers:
//   steering_actuator_id = 1: AP_Periph maps actuator id k to servo function RCIN<k>
//     (rc_out.cpp: SRV_Channel::k_rcin1 + actuator_id - 1) and gives output n the default
//     function RCIN<n>, so id 1 drives SERVO1 of an unconfigured AP_Periph node; id 0 drives
//     nothing there (ArduPilot's own servo output also sends actuator_id = SERVOn index + 1).
//     Ids 1..16 are accepted: RCIN1..RCIN16 are the RC pass-through functions that exist.
//   node_id = 100: ArduPilot's flight controller is DroneCAN node 10 by default (CAN_D1_UC_NODE)
//     and its allocator hands out 125 downwards; 126 and 127 are for maintenance tools such
//     as the DroneCAN GUI tool (dynamic_node_id/1.Allocation.uavcan), so 1..125 are accepted.
//   vesc_controller_id = 1: a VESC has no fixed default id (it derives one from its UUID and
//     never picks 1 that way), so set the VESC's id to 1 in VESC Tool or this field to the id
//     VESC Tool shows. 255 (broadcast) is refused.
//   vesc_status_timeout_us = 500 ms: status frames are off on a default VESC; once STATUS 1 is
//     selected it comes at 50 Hz (rate 1) or 5 Hz (rate 2), so 500 ms is 25 or 2.5 periods.
//     After that long without one the driver reports the stream missing and NodeStatus health
//     Warning. 0 expects no status at all.
//
// NodeStatus health is the worse of the stack's own (set_health) and the driver's (Warning
// while the VESC status is missing or the controller is error-passive, Error when bus-off or
// down); vendor_specific_status_code carries the driver's reasons as kStatus* bits. ArduPilot
// fails its pre-arm check ("DroneCAN: Node N unhealthy!") while any node reports health other
// than Ok or mode other than Operational, unless CAN_D1_UC_OPTION bit 3 is set: so the mode
// starts Operational, and a missing VESC status stream blocks arming until it is enabled.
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
  // VESC drive: throttle [-1, 1] scales the chosen quantity's maximum. The bitrate is the CAN
  // interface's setting, not the driver's: a default VESC runs at 500 kbit/s
  // (APPCONF_CAN_BAUD_RATE = CAN_BAUD_500K), a default AP_Periph at 1 Mbit/s (CAN_BAUDRATE), so
  // on one bus one of them must change (drivers/README.md).
  std::uint8_t vesc_controller_id = 1;  ///< 0..254, the VESC's own id (App Settings > General > VESC ID)
  VescDriveMode vesc_mode = VescDriveMode::Duty;
  float vesc_max_duty = 0.3f;
  float vesc_max_current_a = 20.0f;
  float vesc_max_erpm = 20000.0f;
  vesc::Rounding vesc_rounding = vesc::Rounding::Nearest;
  port::Micros vesc_status_timeout_us = 500000;  ///< 0: no status expected; else 1 ms..60 s
  // DroneCAN (steering always, drive when drive == DroneCanEsc).
  std::uint8_t node_id = 100;             ///< 1..125
  std::uint8_t esc_index = 0;             ///< RawCommand array index of the drive ESC (0..19)
  std::uint8_t steering_actuator_id = 1;  ///< ArrayCommand actuator id (1..16), command type unitless
  std::uint8_t priority = dronecan::kPriorityHigh;
  // What GetNodeInfo answers. The unique id must stay the same across restarts: ArduPilot
  // stores it per node id and reports a duplicate node when it changes.
  const char* node_name = "org.cella.planner";  ///< copied at construction; valid_node_name()
  std::uint8_t software_version_major = 0;      ///< cella's project version (CMakeLists.txt)
  std::uint8_t software_version_minor = 1;
  bool has_vcs_commit = false;
  std::uint32_t vcs_commit = 0;  ///< e.g. the short git hash, sent when has_vcs_commit
  std::uint8_t hardware_version_major = 0;
  std::uint8_t hardware_version_minor = 0;
  std::uint8_t unique_id[16] = {};  ///< all zero: "undefined" to the DSDL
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

/// The first thing check() found wrong with a configuration.
enum class ConfigError : std::uint8_t {
  None,
  CommandPeriod,       ///< command_period_us not in 1..50000 (the VESC needs >= 20 Hz)
  CommandTimeout,      ///< command_timeout_us not below the VESC's 1 s timeout
  NodeStatusPeriod,    ///< node_status_period_us not in 1..1000000 (DSDL: at least every 1000 ms)
  NodeId,              ///< node_id not in 1..125
  EscIndex,            ///< esc_index not in 0..19
  Priority,            ///< priority above 31
  VescLimits,          ///< a VESC maximum not positive and finite, or duty above 1
  VescControllerId,    ///< 255: the broadcast id, no VESC's own
  SteeringActuatorId,  ///< not in 1..16 (AP_Periph's RCIN1..RCIN16)
  VescStatusTimeout,   ///< neither 0 nor 1 ms..60 s
  NodeName,            ///< not 1..80 characters of a-z 0-9 . - _
};

constexpr std::uint8_t kMinSteeringActuatorId = 1;
constexpr std::uint8_t kMaxSteeringActuatorId = 16;
constexpr std::uint8_t kMaxNodeId = 125;

/// Checks a configuration field by field. O(80) (the node name).
ConfigError check(const CarActuationConfig& config);
/// One line naming the field, its accepted range and why, for a log. O(1).
const char* describe(ConfigError error);
/// None when check() passes, else BadConfig. O(80).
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
  std::uint32_t vesc_status_other_id = 0;  ///< VESC STATUS frames of another controller id
};

class CarActuation {
 public:
  static constexpr std::size_t kMaxRxPerPoll = 32;
  /// NodeStatus vendor_specific_status_code bits: the driver's own reasons for its health.
  static constexpr std::uint16_t kStatusVescStatusMissing = 1u << 0;  ///< Warning
  static constexpr std::uint16_t kStatusCanErrorPassive = 1u << 1;    ///< Warning
  static constexpr std::uint16_t kStatusCanBusOff = 1u << 2;          ///< Error (bus-off or down)

  CarActuation(port::CanBus& bus, port::Clock& clock, const CarActuationConfig& config);

  /// throttle and steering in [-1, 1] (steering +1 = full left). O(1); sent by poll().
  ActuationError command(float throttle, float steering);

  /// Sends what is due, reads up to kMaxRxPerPoll frames, answers GetNodeInfo and re-checks
  /// the VESC status stream. Never blocks; O(kMaxRxPerPoll + 18 response frames).
  void poll();

  /// The stack's health and mode, published in NodeStatus and GetNodeInfo (mode starts
  /// Operational, health Ok). Values outside the DSDL enums are refused (false). O(1).
  bool set_health(dronecan::Health health, dronecan::Mode mode);
  /// The NodeStatus this node publishes now: uptime, the worse of the stack's health and the
  /// driver's, the stack's mode, the kStatus* bits. O(1).
  [[nodiscard]] dronecan::NodeStatus node_status() const;
  /// True once no STATUS frame of vesc_controller_id came for vesc_status_timeout_us (VESC
  /// drive only), until the next one. Updated by poll(). O(1).
  [[nodiscard]] bool vesc_status_missing() const { return vesc_watch_.missing(); }
  /// Frames, lapses and silence of the VESC status stream, for a log. O(1).
  [[nodiscard]] const vesc::StatusWatch& vesc_status_watch() const { return vesc_watch_; }
  /// The controller id of the last VESC status frame from another id (valid once
  /// counters().vesc_status_other_id > 0): the id a misconfigured VESC really has.
  [[nodiscard]] std::uint8_t other_vesc_id() const { return other_vesc_id_; }
  [[nodiscard]] const dronecan::NodeInfoServer::Counters& node_info_counters() const {
    return node_info_.counters();
  }

  [[nodiscard]] const ActuationCounters& counters() const { return counters_; }
  [[nodiscard]] const vesc::Telemetry& vesc_telemetry() const { return vesc_telemetry_; }
  /// Latest esc.Status of the drive ESC (valid once esc_status_received > 0).
  [[nodiscard]] const dronecan::EscStatus& esc_status() const { return esc_status_; }
  [[nodiscard]] const dronecan::ReceiverCounters& dronecan_counters() const { return receiver_.counters(); }
  [[nodiscard]] ActuationError config_error() const { return config_error_; }
  [[nodiscard]] ConfigError config_check() const { return config_check_; }

 private:
  void send_period(port::Micros now);
  bool send_frames(const port::CanFrame* frames, std::size_t n);
  void receive(port::Micros now);

  port::CanBus& bus_;
  port::Clock& clock_;
  CarActuationConfig config_;
  ConfigError config_check_;
  ActuationError config_error_;
  port::Micros start_us_;
  dronecan::Health stack_health_ = dronecan::Health::Ok;
  dronecan::Mode stack_mode_ = dronecan::Mode::Operational;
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
  static const dronecan::DataTypeEntry kRxTypes[2];
  dronecan::TransferReceiver<dronecan::EscStatus::kMaxPayload, 4> receiver_;
  dronecan::Transfer<dronecan::EscStatus::kMaxPayload> transfer_;
  dronecan::EscStatus esc_status_;
  dronecan::NodeInfoServer node_info_;
  vesc::Telemetry vesc_telemetry_;
  vesc::StatusWatch vesc_watch_;
  std::uint8_t other_vesc_id_ = 0;
  ActuationCounters counters_;
};

}  // namespace cella::drivers
