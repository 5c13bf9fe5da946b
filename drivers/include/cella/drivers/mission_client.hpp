// The companion's side of the MAVLink mission protocol and of a ground station's "go to", on
// an OffboardLink (the link hands it every accepted frame, it sends through the link):
//
//   - download(): the autopilot's mission (mavlink.io "Mission Protocol"): MISSION_REQUEST_LIST
//     -> MISSION_COUNT, MISSION_REQUEST_INT -> MISSION_ITEM_INT for each item in order, then
//     MISSION_ACK. A request unanswered for `timeout_us` is sent again, up to `max_attempts`
//     times (MAVSDK's mission transfer retries 5 times). A count above kMaxItems is answered
//     with MAV_MISSION_NO_SPACE; an item whose frame cannot be placed in the local frame with
//     MAV_MISSION_UNSUPPORTED_FRAME; a non-finite position with MAV_MISSION_INVALID. The
//     previous mission stays until a download completes.
//   - The items become local ENU waypoints: NAV_WAYPOINT (16) in order; a last NAV_LAND (21)
//     or NAV_RETURN_TO_LAUNCH (20) sets how the mission ends; every other command (take-off,
//     DO_*, ...) is skipped and counted. ArduPilot's item 0 is home, not a waypoint
//     (AP_Mission keeps home at index 0), so it is skipped when the autopilot is ArduPilot.
//     Local frames: LOCAL_NED (x, y in 1e-4 m, z down) and LOCAL_ENU. Global frames (GLOBAL,
//     GLOBAL_INT, lat/lon in degE7, altitude AMSL) are projected around the local frame's
//     origin (GPS_GLOBAL_ORIGIN) as PX4's MapProjection does (azimuthal equidistant, earth
//     radius 6,371,000 m); relative altitudes (GLOBAL_RELATIVE_ALT[_INT]) are above home
//     (HOME_POSITION's local z). Origin and home are asked for with MAV_CMD_REQUEST_MESSAGE
//     when a global item needs them and they have not come.
//   - progress: MISSION_CURRENT (the item flown, once a second while a downloaded mission is
//     flown) and MISSION_ITEM_REACHED (each waypoint reached), from the companion's ids.
//   - go to: COMMAND_INT MAV_CMD_DO_REPOSITION addressed to this component (a global or local
//     frame; param1 ground speed and param4 yaw are not used) or a SET_POSITION_TARGET_LOCAL_NED
//     addressed to it with the position bits set. Answered with COMMAND_ACK (ACCEPTED, or
//     DENIED for a non-finite or unplaceable position or when go-to is not allowed,
//     TEMPORARILY_REJECTED while the origin is unknown); take_goto() hands the destination to
//     the caller once.
//
// No heap: the items are in the object (kMaxItems). Errors are values; a refused item or
// command leaves the current mission and destination as they were.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/drivers/mavlink.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/geometry.hpp"
#include "cella/port/clock.hpp"

namespace cella::drivers {

struct MissionClientConfig {
  std::uint8_t sysid = 1;                    ///< ours (the link's): commands addressed here are ours
  std::uint8_t compid = 191;                 ///< ours: MAV_COMP_ID_ONBOARD_COMPUTER
  std::uint8_t autopilot_compid = 1;         ///< MAV_COMP_ID_AUTOPILOT1
  port::Micros timeout_us = 1000000;         ///< per request, 10 ms .. 10 s
  std::uint8_t max_attempts = 5;             ///< per request, 1 .. 20
  port::Micros current_period_us = 1000000;  ///< MISSION_CURRENT while flying a mission
};

enum class MissionClientError : std::uint8_t {
  None,
  BadConfig,         ///< timeout or attempts out of range
  NoAutopilot,       ///< download(): no autopilot heartbeat yet
  Busy,              ///< download(): one is running
  Timeout,           ///< a request went unanswered max_attempts times
  TooManyItems,      ///< the mission has more than kMaxItems items
  UnsupportedFrame,  ///< an item in a frame the client cannot place
  InvalidItem,       ///< a non-finite position
  NoWaypoints,       ///< the mission holds no NAV_WAYPOINT
  TooManyWaypoints,  ///< more than kMaxWaypoints waypoints
  Refused,           ///< the autopilot answered with an error MISSION_ACK
};
const char* to_string(MissionClientError e);

enum class MissionDownloadState : std::uint8_t { Idle, Counting, Items, Placing, Done, Failed };

struct MissionClientCounters {
  std::uint32_t downloads = 0;  ///< completed
  std::uint32_t requests_sent = 0;
  std::uint32_t retries = 0;
  std::uint32_t items_received = 0;
  std::uint32_t items_out_of_order = 0;  ///< an item other than the one asked for (ignored)
  std::uint32_t items_skipped = 0;       ///< commands that are not waypoints
  std::uint32_t current_sent = 0;
  std::uint32_t reached_sent = 0;
  std::uint32_t goto_accepted = 0;
  std::uint32_t goto_refused = 0;
};

class MissionClient final : public AcceptedFrameSink {
 public:
  static constexpr std::size_t kMaxItems = 32;       ///< items of a downloaded mission
  static constexpr std::size_t kMaxWaypoints = 16;   ///< waypoints among them
  static constexpr double kEarthRadius = 6371000.0;  ///< m, PX4's CONSTANTS_RADIUS_OF_EARTH

  /// What the mission's last item asks for at its end (None: the configured end).
  enum class End : std::uint8_t { None, Land, ReturnToLaunch };

  /// The link and clock stay the caller's. O(1).
  MissionClient(OffboardLink& link, port::Clock& clock) : link_(link), clock_(clock) {}
  /// Checks and takes the configuration; nothing changes on error. O(1).
  MissionClientError configure(const MissionClientConfig& config);

  /// Starts downloading the autopilot's mission (sent by the next poll()). O(1).
  MissionClientError download();
  /// Retries and gives up, asks for origin and home when needed, sends MISSION_CURRENT. Call
  /// after the link's poll(). O(kMaxItems) when a download completes, else O(1).
  void poll();
  /// AcceptedFrameSink: the link's accepted frames. O(frame).
  void on_frame(const mavlink::Frame& frame) override;

  [[nodiscard]] MissionDownloadState state() const { return state_; }
  [[nodiscard]] MissionClientError error() const { return error_; }
  /// The last completed download, handed out once: true and `count` waypoints (ENU) written
  /// to `out` (room for kMaxWaypoints), `end` its end. O(kMaxWaypoints).
  bool take_mission(Vec3* out, std::size_t& count, End& end);
  /// A go-to destination (ENU) received since the last call. O(1).
  bool take_goto(Vec3& out);

  /// The vehicle flies to waypoint `index` of the taken mission: MISSION_CURRENT names its
  /// item from now on. O(1).
  void set_current(std::size_t index);
  /// The vehicle reached waypoint `index`: one MISSION_ITEM_REACHED with its item's seq. O(1).
  void reached(std::size_t index);
  /// The mission is over (the goal reached, a go-to replaced it, or it was cancelled):
  /// MISSION_CURRENT stops. O(1).
  void finish() { flying_ = false; }
  /// Whether a go-to can be flown (not after a landing or a disarm): refused ones are answered
  /// DENIED. O(1).
  void set_goto_allowed(bool allowed) { goto_allowed_ = allowed; }

  [[nodiscard]] const MissionClientCounters& counters() const { return counters_; }
  [[nodiscard]] bool origin_known() const { return origin_known_; }
  [[nodiscard]] std::uint16_t item_count() const { return count_; }

  /// Projects (lat, lon) in degrees onto the plane tangent at (lat0, lon0): north and east
  /// in metres (PX4's MapProjection::project). O(1), a few double trig calls.
  static void project(double lat0, double lon0, double lat, double lon, double& north, double& east);

 private:
  struct Item {
    std::uint16_t command = 0;
    std::uint8_t frame = 0;
    std::int32_t x = 0, y = 0;
    float z = 0;
  };
  void request(port::Micros now);
  void fail(MissionClientError e, port::Micros now);
  void send_ack(mavlink::MissionResult result);
  void handle_count(const mavlink::MissionCount& m, port::Micros now);
  void handle_item(const mavlink::MissionItemInt& m, port::Micros now);
  void handle_command(const mavlink::CommandInt& c, const mavlink::Frame& f);
  void handle_target(const mavlink::SetPositionTargetLocalNed& t);
  void ack_command(const mavlink::Frame& f, std::uint16_t command, mavlink::MavResult result);
  /// Whether `frame` can be placed now: 0 yes, 1 it waits for origin or home, 2 never.
  [[nodiscard]] int placeable(std::uint8_t frame) const;
  /// The item's position in local ENU; false when not finite or not placeable.
  bool place(std::uint8_t frame, std::int32_t x, std::int32_t y, float z, Vec3& out) const;
  /// Turns the items into waypoints once every one can be placed.
  void finish_download(port::Micros now);
  [[nodiscard]] bool addressed_to_us(std::uint8_t sys, std::uint8_t comp) const {
    return sys == config_.sysid && (comp == config_.compid || comp == 0);
  }

  OffboardLink& link_;
  port::Clock& clock_;
  MissionClientConfig config_;

  MissionDownloadState state_ = MissionDownloadState::Idle;
  MissionClientError error_ = MissionClientError::None;
  bool start_ = false;
  std::uint16_t count_ = 0, next_ = 0;  ///< items expected, next asked for
  std::uint8_t attempts_ = 0;
  port::Micros deadline_ = 0;
  Item items_[kMaxItems];

  // Origin (GPS_GLOBAL_ORIGIN) and home (HOME_POSITION), asked for when a global item needs them.
  bool origin_known_ = false, home_known_ = false;
  double origin_lat_ = 0, origin_lon_ = 0, origin_alt_ = 0;  ///< deg, deg, m AMSL
  float home_up_ = 0;                                        ///< home's local altitude (ENU z)
  std::uint8_t place_attempts_ = 0;

  Vec3 waypoints_[kMaxWaypoints] = {};
  std::uint16_t waypoint_seq_[kMaxWaypoints] = {};
  std::size_t waypoint_count_ = 0;
  End end_ = End::None;
  bool mission_fresh_ = false;

  bool flying_ = false;
  std::uint16_t current_seq_ = 0;
  port::Micros next_current_ = 0;

  Vec3 goto_ = Vec3::Zero();
  bool goto_fresh_ = false;
  bool goto_allowed_ = true;

  MissionClientCounters counters_;
};

}  // namespace cella::drivers
