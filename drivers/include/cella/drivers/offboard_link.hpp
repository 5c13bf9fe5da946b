// The offboard link to a flight controller over MAVLink 2 (serial): cella's setpoints in,
// the vehicle's pose out, with the mode and arming handshake of PX4 OFFBOARD or ArduPilot
// GUIDED. ENU in and out; NED exists only inside this driver (ned_enu.hpp).
//
//   WaitingForAutopilot --autopilot HEARTBEAT--> Standby --engage()--> PreStreaming
//   PreStreaming --setpoints streamed for prestream_us--> RequestingMode
//   RequestingMode --HEARTBEAT shows the mode--> Arming --HEARTBEAT shows armed--> Active
//   (ArduCopter on the ground, takeoff_altitude > 0) Arming --armed--> TakingOff --the pose
//   within takeoff_tolerance of takeoff_altitude, the climb over--> Active
//   a denied / missing ack or an unconfirmed mode is retried up to max_attempts, then Failed
//   any state --no autopilot HEARTBEAT for link_timeout_us--> LinkLost --HEARTBEAT--> Standby
//   Active --HEARTBEAT shows another mode or disarmed (pilot took over)--> Standby
//
// A mode or arm request counts as done only when the autopilot's HEARTBEAT shows it; the
// COMMAND_ACK alone never advances the state. Nothing re-engages by itself after a link loss
// or a pilot take-over: the caller calls engage() again.
//
// Per autopilot, chosen from the HEARTBEAT's autopilot field once the autopilot is seen:
//   ArduPilot (3) streams LOCAL_POSITION_NED and ATTITUDE only when asked: the link sends
//   MAV_CMD_SET_MESSAGE_INTERVAL for both at once. PX4 (12) in Onboard mode streams them
//   itself: after stream_wait_us the link asks only for what has not arrived (ODOMETRY
//   counts for both). One request is in flight at a time (COMMAND_ACK does not say which
//   message it answers); a missing ack is retried up to max_attempts; FAILED / DENIED /
//   UNSUPPORTED (ArduPilot answers FAILED for a message it cannot stream) ends that request
//   with a StreamRefused event. A HEARTBEAT autopilot that does not fit the configured profile
//   (PX4 vs ArduPilot) gives an AutopilotMismatch event.
//
// Events (LinkEvent, drained with next_event()): STATUSTEXT with its severity and text,
// every COMMAND_ACK to our commands (mode, arm, stream requests) with its MAV_RESULT, refused
// or unanswered stream requests. The caller logs them: they are the autopilot's reasons.
//
// Time: a TIMESYNC request from the autopilot (tc1 == 0) is answered with tc1 = our time
// (ns) and its ts1 echoed. The link sends its own request every timesync_period_us; from an
// answer (tc1 = the autopilot's boot time, ts1 = ours echoed) with a round trip below
// timesync_max_rtt_us it estimates offset = our time - autopilot time at the mid-point.
// VehiclePose::stamp_us is the autopilot's sample time (LOCAL_POSITION_NED time_boot_ms,
// ODOMETRY time_usec) moved into our clock by that offset; before the first estimate it is the
// arrival time.
//
// Take-off from the ground (takeoff_altitude > 0): ArduCopter moves nothing in GUIDED while
// landed and takes off only on MAV_CMD_NAV_TAKEOFF, in GUIDED, armed and landed
// (Mode::do_user_takeoff); a position target during its climb ends the climb. So once armed the
// link sends NAV_TAKEOFF (param7 the altitude, m above home) in TakingOff, retried like the mode
// and arm requests, streams no setpoint while the vehicle climbs, and goes Active when the pose
// is within takeoff_tolerance of the altitude and climbs at 0.3 m/s at most (the climb is over);
// climb_pending() tells the caller that the climb is the autopilot's (VehicleRuntime starts planning at the
// top of it). PX4 needs no command: OFFBOARD takes off when a setpoint asks for a climb
// (FlightTask::_checkTakeoff), which the navigator's TakeOff state sends once the link is Active. A vehicle
// already above the altitude skips TakingOff.
//
// A car (ArduRover profile, VelocityYawRate setpoints: the velocity along the path, as
// rover_link_setpoint makes it) goes out as rover_target_message() says: Rover turns a plain
// velocity into "heading = direction of travel, speed = |v|" (Rover/GCS_Mavlink.cpp,
// handle_set_position_target_local_ned), so reverse would turn the car around and a zero
// velocity would steer north. The link sends instead, in MAV_FRAME_BODY_NED, the body
// velocity (vx forward, negative when reversing) with the nose heading relative to the
// current one (yaw used, yaw rate ignored): Rover drives backwards when vx < 0 and holds its
// nose. A stop (|v| < kRoverStopSpeed, no heading known yet, or no fresh setpoint) is a zero
// velocity with a zero yaw rate (yaw ignored): Rover sets turn rate 0 and speed 0 and does
// not steer. engage() takes the car to GUIDED and arms it like a copter.
//
// A PX4 rover (Px4 profile, HEARTBEAT type MAV_TYPE_GROUND_ROVER) in OFFBOARD turns a velocity
// into speed |v| forward and yaw atan2(v) (rover_ackermann AckermannOffboardMode::
// offboardControl): it cannot reverse from MAVLink and a zero velocity steers north. The link
// sends a forward velocity as it is; a stop, a reverse (counted in rover_reverse_held) or a
// setpoint before the heading is known goes out as a position target where the car was when
// it stopped (PX4's position controller holds it there).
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
  /// Interval asked for in SET_MESSAGE_INTERVAL for LOCAL_POSITION_NED and ATTITUDE.
  port::Micros stream_interval_us = 50000;  ///< 20 Hz
  /// PX4 (or an unknown autopilot): how long to wait for its own stream before asking.
  port::Micros stream_wait_us = 2000000;
  port::Micros timesync_period_us = 1000000;
  port::Micros timesync_max_rtt_us = 50000;  ///< slower answers say too little about the offset
  /// ArduCopter starting on the ground: the NAV_TAKEOFF altitude (m above home, the ENU z of
  /// the autopilot's local frame). 0: the vehicle is flying already, no take-off.
  float takeoff_altitude = 0.0f;
  float takeoff_tolerance = 0.2f;              ///< m below takeoff_altitude that counts as there
  port::Micros takeoff_timeout_us = 60000000;  ///< after NAV_TAKEOFF is accepted, to get there
};

/// What the vehicle does when the mission ends (at the goal, or on shutdown).
enum class MissionEnd : std::uint8_t {
  Hold,            ///< keep streaming the hold setpoint (the autopilot stays in OFFBOARD / GUIDED)
  Land,            ///< MAV_CMD_NAV_LAND (PX4 AUTO.LAND, ArduCopter LAND); the stream stops
  ReturnToLaunch,  ///< MAV_CMD_NAV_RETURN_TO_LAUNCH (PX4 AUTO.RTL, ArduPilot RTL); the stream stops
  /// A car: stop (the stream goes on with stops until it is below 0.05 m/s, 5 s at most),
  /// then MAV_CMD_COMPONENT_ARM_DISARM 0; the stream stops.
  Disarm,
};

/// "hold", "land", "rtl", "disarm" (the configuration files' names), and back: false for any
/// other name, `out` unchanged. O(1).
const char* to_string(MissionEnd e);
bool mission_end_from_name(const char* name, MissionEnd& out);

enum class LinkState : std::uint8_t {
  WaitingForAutopilot,
  Standby,
  PreStreaming,
  RequestingMode,
  Arming,
  TakingOff,  ///< ArduCopter: NAV_TAKEOFF sent, the autopilot climbs; no setpoints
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

/// What a car at rest is below (m/s): the link sends ArduRover a stop instead of a heading.
constexpr float kRoverStopSpeed = 0.01f;

/// The SET_POSITION_TARGET_LOCAL_NED that carries a car's `sp` (VelocityYawRate, ENU velocity
/// along the path) to ArduRover in GUIDED when the vehicle's heading is `yaw` (rad, ENU;
/// `yaw_known` false before the first ATTITUDE / ODOMETRY). Moving: MAV_FRAME_BODY_NED,
/// vx/vy the body velocity (FRD, vx < 0 reversing), yaw the nose heading relative to the
/// current one (NED sense), type_mask 0x09E7 (position, vz, acceleration, yaw rate ignored).
/// Stop (|v| < kRoverStopSpeed, or !yaw_known): MAV_FRAME_LOCAL_NED, zero velocity and zero
/// yaw rate, type_mask 0x05E7 (position, vz, acceleration, yaw ignored). O(1).
mavlink::SetPositionTargetLocalNed rover_target_message(const SetpointEnu& sp, bool yaw_known, float yaw,
                                                        std::uint32_t time_boot_ms,
                                                        std::uint8_t target_system,
                                                        std::uint8_t target_component);

/// The vehicle's state as the autopilot reports it, converted to ENU / FLU.
struct VehiclePose {
  bool valid = false;            ///< position and velocity known
  port::Micros received_us = 0;  ///< our clock when the last position arrived
  /// The last position's sample time in our clock: the autopilot's time moved by the TIMESYNC
  /// offset when `stamp_synced`, else received_us. Never later than received_us.
  port::Micros stamp_us = 0;
  bool stamp_synced = false;
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();  ///< world frame
  bool has_attitude = false;     ///< from ODOMETRY or ATTITUDE
  Quat attitude;                 ///< body FLU to ENU
  bool has_yaw = false;          ///< with has_attitude
  float yaw = 0;                 ///< rad, ENU (counter-clockwise from east), of `attitude`
  port::Micros attitude_received_us = 0;
};

/// Something the autopilot said or refused, for the caller's log (next_event()).
struct LinkEvent {
  enum class Kind : std::uint8_t {
    StatusText,         ///< severity, text: a STATUSTEXT (one event per chunk)
    CommandAck,         ///< command, result: the COMMAND_ACK to one of our commands
    StreamRefused,      ///< message_id, result: SET_MESSAGE_INTERVAL failed, denied or unsupported
    StreamUnanswered,   ///< message_id: no COMMAND_ACK to SET_MESSAGE_INTERVAL after max_attempts
    AutopilotMismatch,  ///< autopilot: the HEARTBEAT's MAV_AUTOPILOT does not fit the profile
  };
  static constexpr std::size_t kTextCapacity = mavlink::Statustext::kTextLen + 1;
  Kind kind = Kind::StatusText;
  port::Micros time_us = 0;       ///< our clock when it arrived
  std::uint8_t severity = 0;      ///< MAV_SEVERITY: 0 emergency .. 7 debug
  char text[kTextCapacity] = {};  ///< NUL-terminated
  std::uint16_t command = 0;      ///< MAV_CMD
  std::uint8_t result = 0;        ///< MAV_RESULT
  std::uint16_t message_id = 0;
  std::uint8_t autopilot = 0;  ///< MAV_AUTOPILOT
};

const char* to_string(LinkEvent::Kind k);
/// MAV_RESULT's name ("ACCEPTED", "DENIED", ...; "UNKNOWN" past the enum). O(1).
const char* mav_result_name(std::uint8_t result);

struct OffboardCounters {
  std::uint32_t heartbeats_sent = 0;
  std::uint32_t setpoints_sent = 0;
  std::uint32_t commands_sent = 0;
  std::uint32_t mode_attempts = 0;
  std::uint32_t arm_attempts = 0;
  std::uint32_t takeoff_attempts = 0;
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
  std::uint32_t attitudes = 0;
  std::uint32_t stream_requests_sent = 0;
  std::uint32_t stream_requests_accepted = 0;
  std::uint32_t stream_requests_refused = 0;
  std::uint32_t stream_request_timeouts = 0;
  std::uint32_t statustexts = 0;
  std::uint32_t timesync_answered = 0;   ///< the autopilot's requests we answered
  std::uint32_t timesync_samples = 0;    ///< answers to ours that moved the offset estimate
  std::uint32_t timesync_resets = 0;     ///< a sample far from the estimate (autopilot reboot)
  std::uint32_t events_dropped = 0;      ///< the event queue was full
  std::uint32_t rover_reverse_held = 0;  ///< PX4 rover: reverse setpoints sent as a hold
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
  static constexpr std::size_t kEventCapacity = 16;
  static constexpr std::size_t kMaxFrameSinks = 3;

  OffboardLink(port::SerialStream& serial, port::Clock& clock, const OffboardConfig& config);

  /// Asks for offboard/guided control; the handshake starts as soon as the link is up. O(1).
  void engage();
  /// Stops asking; the stream stops, so the autopilot's own failsafe takes over. O(1).
  void disengage();
  /// Ends the mission: Hold changes nothing; Land, ReturnToLaunch and Disarm stop the setpoint
  /// stream (as disengage()) and send their command until the autopilot accepts it (up to
  /// max_attempts; end_command_accepted() says). Disarm of a car that follows streams stops
  /// until the car is still first (MissionEnd::Disarm). O(1); the command goes out in poll().
  void end_mission(MissionEnd end);
  [[nodiscard]] bool end_command_accepted() const { return end_accepted_; }
  /// The next setpoint to stream. NaN / Inf are refused and the previous setpoint is kept. O(1).
  SetpointError set_setpoint(const SetpointEnu& sp);

  /// Reads at most kMaxReadPerPoll bytes, handles their frames (and hands each accepted one
  /// to the frame sinks), runs the state machine and sends what is due (heartbeat, setpoint,
  /// command). Never blocks; O(kMaxReadPerPoll) plus the sinks' work.
  void poll();

  /// Adds a reader poll() hands every accepted frame, in the order added; false (nothing
  /// changes) when kMaxFrameSinks are taken or `sink` is null. O(1).
  bool add_frame_sink(AcceptedFrameSink* sink) {
    if (sink == nullptr || sink_count_ == kMaxFrameSinks) return false;
    frame_sinks_[sink_count_++] = sink;
    return true;
  }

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
  /// True while the autopilot will climb (or climbs) to takeoff_altitude by itself before the
  /// link streams setpoints: ArduCopter with a take-off configured, not yet Active after it. O(1).
  [[nodiscard]] bool climb_pending() const {
    return config_.profile == AutopilotProfile::ArduCopter && config_.takeoff_altitude > 0.0f && !climbed_;
  }
  [[nodiscard]] const OffboardCounters& counters() const { return counters_; }
  [[nodiscard]] const mavlink::ParserCounters& parser_counters() const { return parser_.counters(); }
  [[nodiscard]] const VehiclePose& pose() const { return pose_; }
  [[nodiscard]] std::uint8_t autopilot_sysid() const { return target_sysid_; }
  /// MAV_AUTOPILOT and MAV_TYPE from the autopilot's last HEARTBEAT (0 before the first).
  [[nodiscard]] std::uint8_t autopilot_kind() const { return autopilot_kind_; }
  [[nodiscard]] std::uint8_t vehicle_type() const { return vehicle_type_; }
  /// The oldest event not yet taken: true and `out` filled, false when none is left. The
  /// queue holds kEventCapacity; past that new events are dropped (events_dropped). O(1).
  bool next_event(LinkEvent& out);
  /// True once a TIMESYNC answer gave our clock minus the autopilot's (us).
  [[nodiscard]] bool time_synced() const { return time_synced_; }
  [[nodiscard]] std::int64_t time_offset_us() const { return time_offset_us_; }
  /// The autopilot's time `ap_us` (its boot clock) in ours: moved by the offset when synced,
  /// else `fallback`; clamped to [0, fallback] since a sample cannot postdate its arrival. O(1).
  [[nodiscard]] port::Micros to_local_time(std::uint64_t ap_us, port::Micros fallback) const;
  /// Age of the last position by its sample time (stamp_us); UINT64_MAX with no pose. O(1).
  [[nodiscard]] port::Micros pose_age_us(port::Micros now) const;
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
  void retry_request(port::Micros now);
  [[nodiscard]] bool mode_shown() const;
  [[nodiscard]] bool armed_shown() const;
  /// ArduCopter with a take-off configured and the pose below takeoff_altitude - tolerance.
  [[nodiscard]] bool needs_takeoff() const;
  /// Armed in the mode: Active, or TakingOff when the autopilot must climb first.
  void enter_following(port::Micros now);
  bool stream_setpoint(port::Micros now);
  /// PX4 rover: true when `sp` moves forward (PX4 can follow it), false for a stop, a
  /// reverse (counted in rover_reverse_held) or an unknown heading. O(1).
  bool px4_rover_drives(const SetpointEnu& sp);
  void enter(LinkState s, port::Micros now);
  void on_autopilot_up(port::Micros now);
  void handle_ack(const mavlink::CommandAck& ack, port::Micros now);
  void handle_timesync(const mavlink::Timesync& ts, const mavlink::Frame& f, port::Micros now);
  void run_streams(port::Micros now);
  void send_stream_request(port::Micros now);
  void push_event(const LinkEvent& e);
  [[nodiscard]] bool profile_is_ardupilot() const { return config_.profile != AutopilotProfile::Px4; }

  port::SerialStream& serial_;
  port::Clock& clock_;
  OffboardConfig config_;
  mavlink::Parser parser_;
  AcceptedFrameSink* frame_sinks_[kMaxFrameSinks] = {};
  std::size_t sink_count_ = 0;
  TxQueue<kTxCapacity> tx_;
  std::uint8_t seq_ = 0;

  LinkState state_ = LinkState::WaitingForAutopilot;
  bool engage_requested_ = false;
  bool climbed_ = false;  ///< the take-off is done (or none was needed)
  // The end-of-mission command (end_mission): its own retries, beside the mode/arm requests.
  std::uint16_t end_command_ = 0;  ///< 0: none
  std::uint8_t end_attempts_ = 0;
  bool end_accepted_ = false;
  port::Micros end_deadline_ = 0;
  bool stopping_ = false;  ///< Disarm: streaming stops until the car is still
  port::Micros stop_deadline_ = 0;
  void run_end_command(port::Micros now);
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
  bool car_stopped_ = false;  ///< PX4 rover: held at car_stop_position_
  Vec3 car_stop_position_ = Vec3::Zero();

  VehiclePose pose_;
  OffboardCounters counters_;
  std::uint8_t autopilot_kind_ = 0;
  std::uint8_t vehicle_type_ = 0;

  // Stream requests (SET_MESSAGE_INTERVAL), one in flight at a time.
  struct StreamRequest {
    std::uint16_t message_id = 0;
    bool seen = false;    ///< arrived (or ODOMETRY did) since the autopilot came up
    bool wanted = false;  ///< to be asked for
    bool done = false;    ///< accepted, refused or given up
    std::uint8_t attempts = 0;
  };
  static constexpr std::size_t kStreamCount = 2;  ///< LOCAL_POSITION_NED, ATTITUDE
  StreamRequest streams_[kStreamCount];
  bool streams_planned_ = false;
  port::Micros streams_plan_at_ = 0;
  int stream_in_flight_ = -1;  ///< index into streams_, -1 none
  port::Micros stream_deadline_ = 0;
  bool stream_retry_ = false;  ///< deadline is a retry after a temporary rejection

  // TIMESYNC
  port::Micros next_timesync_ = 0;
  std::int64_t timesync_sent_ns_ = -1;
  bool time_synced_ = false;
  std::int64_t time_offset_us_ = 0;

  LinkEvent events_[kEventCapacity];
  std::size_t event_head_ = 0, event_count_ = 0;

  bool signed_link_ = false;
  MavlinkSigningKey signing_key_;  ///< our copy: the caller's key may go away
  MavlinkSignatureVerifier<kSigningStreams> verifier_;
  std::uint64_t sign_ts_ = 0;  ///< the last timestamp we signed with
};

}  // namespace cella::drivers
