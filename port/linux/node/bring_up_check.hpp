// `cella_node --check CONFIG`: bring-up of a vehicle's devices without engaging it. It opens
// what the configuration names, listens for kListenUs and says, one line per finding, what is
// there and what to set:
//   - the autopilot's HEARTBEAT (none: device, baud, the port's MAVLink or the signing key),
//     its MAV_AUTOPILOT against [mavlink] autopilot, its MAV_TYPE against [vehicle] type and
//     its system id against [mavlink] system_id (cella uses the autopilot's system id as its
//     own);
//   - the pose (LOCAL_POSITION_NED or ODOMETRY) and attitude (ATTITUDE or ODOMETRY) streams,
//     with the autopilot's answer to the link's SET_MESSAGE_INTERVAL when one came;
//   - a car on CAN: the bus state and the VESC's status frames (off on a default VESC);
//   - with [mission] source = autopilot: the autopilot's mission, downloaded as cella_node
//     would (how many waypoints, how it ends, or why it cannot be flown).
// The OffboardLink is never engaged, so it sends only its HEARTBEAT, TIMESYNC, the stream
// requests and the mission download's: no mode change, no arming, no setpoint. CarActuation is never
// commanded: it sends neutral drive (VESC zero current: the motor released) and NodeStatus. Host code (TX2
// Linux); the check allocates nothing after construction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

#include "cella/drivers/car_actuation.hpp"
#include "cella/drivers/mission_client.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/port/can_bus.hpp"
#include "cella/port/clock.hpp"
#include "cella/port/serial_stream.hpp"
#include "node_config.hpp"

namespace cella::node {

/// One finding: Ok and Fail decide the exit status, a Note (what the autopilot said) does not.
struct CheckLine {
  enum class Kind : std::uint8_t { Ok, Fail, Note } kind = Kind::Ok;
  /// NUL-terminated, "ok: ...", "FAIL: ..." or "note: ..."; sized for one log_line().
  char text[281] = {};
};

class BringUpCheck {
 public:
  /// How long the check listens: five of the autopilot's 1 Hz HEARTBEATs.
  static constexpr port::Micros kListenUs = 5000000;
  /// Between polls in run_bring_up_check(): 1024 bytes per poll outpace 921600 baud.
  static constexpr port::Micros kPollPeriodUs = 5000;
  static constexpr std::size_t kMaxLines = 16;
  static constexpr std::size_t kMaxNotes = 4;  ///< STATUSTEXTs kept as notes

  /// Builds the link (and, when `can` is given, the car's actuation) as cella_node does; the
  /// window starts now. The devices must outlive the check. O(1).
  BringUpCheck(const NodeConfig& config, port::SerialStream& serial, port::Clock& clock, port::CanBus* can);
  BringUpCheck(const BringUpCheck&) = delete;
  BringUpCheck& operator=(const BringUpCheck&) = delete;

  /// One step: polls the link and the actuation, takes the link's events. Never blocks;
  /// O(OffboardLink::poll + CarActuation::poll).
  void poll();
  /// True until kListenUs have passed since construction. O(1).
  [[nodiscard]] bool listening();
  /// Writes the findings from what the window saw (once; later calls change nothing). O(1).
  void finish();

  [[nodiscard]] std::size_t line_count() const { return line_count_; }
  [[nodiscard]] const CheckLine& line(std::size_t i) const { return lines_[i]; }
  /// True when finish() found nothing missing or wrong. O(lines).
  [[nodiscard]] bool passed() const;
  [[nodiscard]] const drivers::OffboardLink& link() const { return link_; }

 private:
  // Counts the autopilot's pose and attitude messages (the link's accepted frames).
  class StreamCounter final : public drivers::AcceptedFrameSink {
   public:
    explicit StreamCounter(BringUpCheck& check) : check_(check) {}
    void on_frame(const drivers::mavlink::Frame& frame) override;

   private:
    BringUpCheck& check_;
  };
  struct Stream {
    std::uint32_t frames = 0;
    port::Micros first_us = 0, last_us = 0;
    double rate_hz() const;
  };
  enum class Request : std::uint8_t { None, Refused, Unanswered };

  void add(CheckLine::Kind kind, const char* format, ...) __attribute__((format(printf, 3, 4)));
  void take_events();
  void check_autopilot();
  void check_stream(const char* what, const Stream& own, std::uint16_t own_id, Request request,
                    std::uint8_t result, const char* ardupilot_param);
  void check_can();
  void check_mission();

  NodeConfig config_;
  port::Clock& clock_;
  port::CanBus* can_;
  port::Micros start_us_;
  StreamCounter counter_{*this};
  drivers::OffboardLink link_;
  drivers::MissionClient mission_{link_, clock_};
  bool download_asked_ = false;
  std::optional<drivers::CarActuation> actuation_;
  drivers::ConfigError actuation_error_ = drivers::ConfigError::None;

  Stream local_position_, attitude_, odometry_;
  Request position_request_ = Request::None, attitude_request_ = Request::None;
  std::uint8_t position_result_ = 0, attitude_result_ = 0;
  std::uint32_t interval_acks_ = 0;     ///< COMMAND_ACKs to SET_MESSAGE_INTERVAL, any result
  std::uint32_t other_heartbeats_ = 0;  ///< autopilot HEARTBEATs from another system id
  std::uint8_t other_sysid_ = 0;

  CheckLine lines_[kMaxLines];
  std::size_t line_count_ = 0, notes_ = 0;
  bool finished_ = false;
};

/// Runs a check on the given devices in real time on `clock` (kListenUs), prints every line
/// with log_line() and returns cella_node's exit status: 0 everything needed is there, 2
/// something is missing or wrong. O(kListenUs / kPollPeriodUs polls).
int run_bring_up_check(const NodeConfig& config, port::SerialStream& serial, port::Clock& clock,
                       port::CanBus* can);

/// Opens the devices the configuration (read from `config_path`) names ([mavlink] device at
/// baud, [can] interface for a car) and runs the check on them. 3 with a line naming the file
/// and key when a device cannot be opened. Blocks kListenUs.
int run_bring_up_check(const NodeConfig& config, const char* config_path);

}  // namespace cella::node
