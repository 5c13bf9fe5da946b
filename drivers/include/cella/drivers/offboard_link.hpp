// The offboard link to a flight controller over MAVLink 2 (serial): cella's setpoints in,
// the vehicle's pose out, with the mode and arming handshake of PX4 OFFBOARD or ArduPilot
// GUIDED. ENU in and out; NED exists only inside this driver (ned_enu.hpp).
//
//   WaitingForAutopilot --autopilot HEARTBEAT--> Standby --engage()--> PreStreaming
//   PreStreaming --setpoints streamed for prestream_us--> RequestingMode
//   RequestingMode --HEARTBEAT shows the mode--> Arming --HEARTBEAT shows armed--> Active
//   a denied / missing ack or an unconfirmed mode is retried up to max_attempts, then Failed
//   any state --no autopilot HEARTBEAT for link_timeout_us--> LinkLost --HEARTBEAT--> Standby
//   Active --HEARTBEAT shows another mode or disarmed (pilot took over)--> Standby
//
// A mode or arm request counts as done only when the autopilot's HEARTBEAT shows it; the
// COMMAND_ACK alone never advances the state. Nothing re-engages by itself after a link loss
// or a pilot take-over: the caller calls engage() again.
//
// With a signing key configured (MAVLink 2 message signing, mavlink_signing.hpp) every frame
// sent is signed and every frame received must verify before it is looked at: unsigned, badly
// signed and replayed frames (HEARTBEAT mode changes, COMMAND_ACKs, poses) are dropped and
// counted in signing_counters(), so a spoofed frame cannot change the link's state.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/drivers/mavlink.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/mavlink_signing.hpp"
#include "cella/drivers/ned_enu.hpp"
#include "cella/drivers/tx_queue.hpp"
#include "cella/geometry.hpp"
#include "cella/port/clock.hpp"
#include "cella/port/serial_stream.hpp"

namespace cella::drivers {

enum class AutopilotProfile : std::uint8_t {
  Px4,         ///< OFFBOARD: custom main mode 6
  ArduCopter,  ///< GUIDED: custom mode 4
  ArduRover,   ///< GUIDED: custom mode 15; z, yaw and acceleration ignored
};

struct OffboardConfig {
  AutopilotProfile profile = AutopilotProfile::Px4;
  std::uint8_t sysid = 1;
  std::uint8_t compid = 191;  ///< MAV_COMP_ID_ONBOARD_COMPUTER
  port::Micros heartbeat_period_us = 1000000;
  port::Micros setpoint_period_us = 50000;  ///< 20 Hz
  port::Micros prestream_us = 1200000;      ///< PX4 wants > 1 s of stream before the switch
  port::Micros ack_timeout_us = 1000000;
  port::Micros confirm_timeout_us = 2500000;  ///< after an accepted ack, for the HEARTBEAT to show it
  port::Micros retry_delay_us = 500000;       ///< after a denial
  std::uint8_t max_attempts = 5;              ///< per request (mode, arm)
  port::Micros link_timeout_us = 3000000;
  port::Micros setpoint_timeout_us = 500000;  ///< an older caller setpoint is not streamed
  bool arm = true;
  /// MAVLink 2 signing: null = unsigned link. The key is copied at construction.
  const MavlinkSigningKey* signing_key = nullptr;
  std::uint8_t signing_link_id = 0;
  /// Signature time (10 us units since 2015-01-01 UTC) at clock time 0, e.g. from an RTC or
  /// GPS; outgoing stamps are max(this + now/10, last + 1, newest accepted + 1).
  std::uint64_t signing_epoch_units = 0;
};

enum class LinkState : std::uint8_t {
  WaitingForAutopilot,
  Standby,
  PreStreaming,
  RequestingMode,
  Arming,
  Active,
  Failed,
  LinkLost,
};

const char* to_string(LinkState s);

/// A setpoint in cella's world frame (ENU, SI, radians counter-clockwise from east).
struct SetpointEnu {
  enum class Kind : std::uint8_t { PositionYaw, VelocityYawRate } kind = Kind::PositionYaw;
  Vec3 value = Vec3::Zero();  ///< position (m) or velocity (m/s)
  float yaw = 0;              ///< PositionYaw only
  float yaw_rate = 0;         ///< VelocityYawRate only
  bool use_yaw = true;        ///< false: the autopilot keeps its heading
  /// PositionYaw only: velocity feed-forward (m/s, ENU) sent with the position (the velocity
  /// bits of type_mask cleared), so the autopilot's position loop does not trail the path.
  bool has_velocity_ff = false;
  Vec3 velocity_ff = Vec3::Zero();
  /// PositionYaw with has_velocity_ff only: acceleration feed-forward (m/s^2, ENU; the
  /// acceleration bits of type_mask cleared, type_mask 0x0800). PX4 adds it to its velocity
  /// controller's output, so the vehicle follows a braking or turning setpoint without lag.
  bool has_accel_ff = false;
  Vec3 accel_ff = Vec3::Zero();
};

enum class SetpointError : std::uint8_t { None, NotFinite };

/// The SET_POSITION_TARGET_LOCAL_NED that carries `sp` to an autopilot of `profile` (ENU
/// becomes NED here; type_mask says which fields count). The one encoding of a setpoint: the
/// offboard link and the firmware's stream both send it. O(1).
mavlink::SetPositionTargetLocalNed position_target_message(const SetpointEnu& sp, AutopilotProfile profile,
                                                           std::uint32_t time_boot_ms,
                                                           std::uint8_t target_system,
                                                           std::uint8_t target_component);

/// The vehicle's state as the autopilot reports it, converted to ENU / FLU.
struct VehiclePose {
  bool valid = false;
  port::Micros received_us = 0;
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();  ///< world frame
  bool has_attitude = false;     ///< from ODOMETRY only
  Quat attitude;                 ///< body FLU to ENU
};

struct OffboardCounters {
  std::uint32_t heartbeats_sent = 0;
  std::uint32_t setpoints_sent = 0;
  std::uint32_t commands_sent = 0;
  std::uint32_t mode_attempts = 0;
  std::uint32_t arm_attempts = 0;
  std::uint32_t acks_accepted = 0;
  std::uint32_t acks_rejected = 0;  ///< denied, failed, temporarily rejected, unsupported
  std::uint32_t ack_timeouts = 0;
  std::uint32_t confirm_timeouts = 0;  ///< accepted, but the HEARTBEAT never showed it
  std::uint32_t autopilot_heartbeats = 0;
  std::uint32_t link_losses = 0;
  std::uint32_t mode_exits = 0;  ///< left Active because the autopilot changed mode / disarmed
  std::uint32_t setpoints_rejected = 0;
  std::uint32_t stream_gaps = 0;  ///< setpoint periods with nothing fresh to send
  std::uint32_t tx_overflow = 0;
  std::uint32_t serial_errors = 0;
  std::uint32_t poses = 0;
};

/// Receives every frame the link accepted (known id, good CRC, and on a signed link a verified
/// signature), right after the link handled it: the way other code reads the autopilot's
/// messages (OBSTACLE_DISTANCE, ...) without a second parser or verifier.
class AcceptedFrameSink {
 public:
  virtual void on_frame(const mavlink::Frame& frame) = 0;

 protected:
  ~AcceptedFrameSink() = default;
};

class OffboardLink {
 public:
  static constexpr std::size_t kMaxReadPerPoll = 1024;
  static constexpr std::size_t kTxCapacity = 1024;

  OffboardLink(port::SerialStream& serial, port::Clock& clock, const OffboardConfig& config);

  /// Asks for offboard/guided control; the handshake starts as soon as the link is up. O(1).
  void engage();
  /// Stops asking; the stream stops, so the autopilot's own failsafe takes over. O(1).
  void disengage();
  /// The next setpoint to stream. NaN / Inf are refused and the previous setpoint is kept. O(1).
  SetpointError set_setpoint(const SetpointEnu& sp);

  /// Reads at most kMaxReadPerPoll bytes, handles their frames (and hands each accepted one
  /// to the frame sink), runs the state machine and sends what is due (heartbeat, setpoint,
  /// command). Never blocks; O(kMaxReadPerPoll) plus the sink's work.
  void poll();

  /// Where poll() hands every accepted frame; null (the default) for nowhere. O(1).
  void set_frame_sink(AcceptedFrameSink* sink) { frame_sink_ = sink; }

  /// Queues any other message (OBSTACLE_DISTANCE for PX4's collision prevention, ODOMETRY
  /// from a VIO, ...) with this link's ids and sequence; sent by the next poll(). The caller
  /// fills it in MAVLink's own frames. False (and counted as tx_overflow) when the queue is full.
  /// O(M::kMaxLen).
  template <class M>
  bool send_message(const M& m) {
    mavlink::FrameHeader h;
    h.sysid = config_.sysid;
    h.compid = config_.compid;
    h.seq = seq_;
    std::uint8_t buf[mavlink::kMaxFrameLen];
    const mavlink::SigningContext signing = next_signing();
    const std::size_t n = mavlink::encode_message(h, m, buf, sizeof buf, signing.key ? &signing : nullptr);
    if (n == 0 || !tx_.push(buf, n)) {
      ++counters_.tx_overflow;
      return false;
    }
    seq_ = static_cast<std::uint8_t>(seq_ + 1u);
    return true;
  }

  [[nodiscard]] LinkState state() const { return state_; }
  [[nodiscard]] const OffboardCounters& counters() const { return counters_; }
  [[nodiscard]] const mavlink::ParserCounters& parser_counters() const { return parser_.counters(); }
  [[nodiscard]] const VehiclePose& pose() const { return pose_; }
  [[nodiscard]] std::uint8_t autopilot_sysid() const { return target_sysid_; }
  /// Inbound signature checks (all zero on an unsigned link).
  [[nodiscard]] const SigningCounters& signing_counters() const { return verifier_.counters(); }

 private:
  static constexpr std::size_t kSigningStreams = 4;
  /// True when `f` may be handled: always on an unsigned link, else only if it verifies. O(frame).
  bool accept(const mavlink::Frame& f);
  /// The signing context for the next outgoing frame (key null on an unsigned link). O(1).
  mavlink::SigningContext next_signing();
  void handle(const mavlink::Frame& f, port::Micros now);
  void run_state(port::Micros now);
  void emit(port::Micros now);
  void start_request(port::Micros now);
  void send_request(port::Micros now);
  [[nodiscard]] bool mode_shown() const;
  [[nodiscard]] bool armed_shown() const;
  bool stream_setpoint(port::Micros now);
  void enter(LinkState s, port::Micros now);

  port::SerialStream& serial_;
  port::Clock& clock_;
  OffboardConfig config_;
  mavlink::Parser parser_;
  AcceptedFrameSink* frame_sink_ = nullptr;
  TxQueue<kTxCapacity> tx_;
  std::uint8_t seq_ = 0;

  LinkState state_ = LinkState::WaitingForAutopilot;
  bool engage_requested_ = false;
  std::uint8_t target_sysid_ = 0;
  std::uint8_t target_compid_ = 0;
  port::Micros last_autopilot_hb_ = 0;
  std::uint32_t autopilot_custom_mode_ = 0;
  std::uint8_t autopilot_base_mode_ = 0;

  port::Micros next_heartbeat_ = 0;
  port::Micros next_setpoint_ = 0;
  port::Micros stream_started_ = 0;
  bool streaming_ = false;

  // The request in flight (mode or arm).
  std::uint8_t attempts_ = 0;
  bool awaiting_ack_ = false;
  bool ack_accepted_ = false;
  port::Micros request_deadline_ = 0;  ///< ack timeout, then confirmation timeout
  port::Micros retry_at_ = 0;          ///< 0: no retry scheduled

  SetpointEnu setpoint_;
  bool have_setpoint_ = false;
  port::Micros setpoint_time_ = 0;
  bool holding_ = false;
  Vec3 hold_position_ = Vec3::Zero();

  VehiclePose pose_;
  OffboardCounters counters_;

  bool signed_link_ = false;
  MavlinkSigningKey signing_key_;  ///< our copy: the caller's key may go away
  MavlinkSignatureVerifier<kSigningStreams> verifier_;
  std::uint64_t sign_ts_ = 0;  ///< the last timestamp we signed with
};

}  // namespace cella::drivers
