// The mission service of a simulated autopilot (what PX4's MavlinkMissionManager and
// ArduPilot's MissionItemProtocol do for a download, after mavlink.io "Mission Protocol"),
// written independently of the companion's MissionClient so the two check each other:
//   - MISSION_REQUEST_LIST -> MISSION_COUNT; MISSION_REQUEST_INT (seq) -> MISSION_ITEM_INT of
//     that seq; a request past the count -> MISSION_ACK INVALID_SEQUENCE; the companion's
//     MISSION_ACK ends the transfer (its result is kept);
//   - MAV_CMD_REQUEST_MESSAGE for GPS_GLOBAL_ORIGIN (49) / HOME_POSITION (242): COMMAND_ACK and
//     the message when it is set, else COMMAND_ACK FAILED;
//   - MISSION_CURRENT and MISSION_ITEM_REACHED from the companion are recorded (an autopilot
//     routes them on to the ground station);
//   - `drop_answers` loses that many answers (a lossy radio), to exercise the client's retries.
// Also the ground station's side: goto_command() is the COMMAND_INT MAV_CMD_DO_REPOSITION a
// GCS (sysid 255) sends to the companion, send_as_ground_station() what the autopilot routes
// on to it. Host only.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "cella/drivers/mavlink.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "cella/geometry.hpp"
#include "cella/port/serial_stream.hpp"

namespace cella::sim {

/// Writes `m` to `serial` as one MAVLink 2 frame from (sysid, compid), sequence `seq` (then
/// counted on): how the simulated autopilots and their routed ground station send. A full link
/// cuts the frame, as an overrun UART does. O(frame).
template <class M>
void write_mavlink(port::SerialStream& serial, std::uint8_t sysid, std::uint8_t compid, std::uint8_t& seq,
                   const M& m) {
  drivers::mavlink::FrameHeader h;
  h.seq = seq++;
  h.sysid = sysid;
  h.compid = compid;
  std::uint8_t buf[drivers::mavlink::kMaxFrameLen];
  const std::size_t n = drivers::mavlink::encode_message(h, m, buf, sizeof buf);
  std::size_t off = 0;
  while (off < n) {
    const auto io = serial.write(buf + off, n - off);
    if (io.status != port::SerialStatus::Ok || io.bytes == 0) break;
    off += io.bytes;
  }
}

class SimMission {
 public:
  // PX4 SITL's default origin (Zurich), for missions in global frames.
  static constexpr std::int32_t kOriginLatE7 = 473977420, kOriginLonE7 = 85455940, kOriginAltMm = 488000;
  static constexpr double kEarthRadius = 6371000.0, kPi = 3.14159265358979323846;

  /// NAV_WAYPOINT items at ENU positions in MAV_FRAME_LOCAL_NED (x, y in 1e-4 m), the way a
  /// ground station uploads a mission for a flight without GPS.
  static std::vector<drivers::mavlink::MissionItemInt> local_ned_waypoints(const std::vector<Vec3>& enu) {
    std::vector<drivers::mavlink::MissionItemInt> out;
    for (const Vec3& p : enu) {
      drivers::mavlink::MissionItemInt it;
      it.command = drivers::mavlink::kCmdNavWaypoint;
      it.frame = drivers::mavlink::kFrameLocalNed;
      it.x = local_int(p.y());  // north
      it.y = local_int(p.x());  // east
      it.z = -p.z();
      it.seq = static_cast<std::uint16_t>(out.size());
      out.push_back(it);
    }
    return out;
  }

  /// ArduPilot's form of the same mission: item 0 is home (AP_Mission keeps it there), the
  /// waypoints follow in MAV_FRAME_GLOBAL_RELATIVE_ALT_INT around `origin` (its EKF origin,
  /// also home here, so relative altitudes are ENU z); sets `origin` and `home` to match.
  std::vector<drivers::mavlink::MissionItemInt> ardupilot_waypoints(const std::vector<Vec3>& enu) {
    namespace mav = drivers::mavlink;
    has_origin = has_home = true;
    origin.latitude = home.latitude = kOriginLatE7;
    origin.longitude = home.longitude = kOriginLonE7;
    origin.altitude = home.altitude = kOriginAltMm;
    home.x = home.y = home.z = 0.0f;
    std::vector<mav::MissionItemInt> out(1);
    out[0].command = mav::kCmdNavWaypoint;
    out[0].frame = mav::kFrameGlobalInt;
    out[0].x = kOriginLatE7;
    out[0].y = kOriginLonE7;
    out[0].z = static_cast<float>(kOriginAltMm) * 1e-3f;
    const double lat0 = kOriginLatE7 * 1e-7 * kPi / 180.0;
    for (const Vec3& p : enu) {
      mav::MissionItemInt it;
      it.command = mav::kCmdNavWaypoint;
      it.frame = mav::kFrameGlobalRelativeAltInt;
      // Small offsets on a sphere of PX4's earth radius (what the companion projects with).
      it.x = kOriginLatE7 + static_cast<std::int32_t>(std::lround(p.y() / kEarthRadius * 180.0 / kPi * 1e7));
      it.y = kOriginLonE7 + static_cast<std::int32_t>(
                                std::lround(p.x() / (kEarthRadius * std::cos(lat0)) * 180.0 / kPi * 1e7));
      it.z = p.z();
      it.seq = static_cast<std::uint16_t>(out.size());
      out.push_back(it);
    }
    return out;
  }
  /// Writes `m` to the companion as a ground station's message (sysid 255, compid 190) that
  /// the autopilot routes on. O(frame).
  template <class M>
  static void send_as_ground_station(port::SerialStream& serial, std::uint8_t& seq, const M& m) {
    write_mavlink(serial, 255, 190, seq, m);  // MAV_COMP_ID_MISSIONPLANNER
  }

  std::vector<drivers::mavlink::MissionItemInt> items;
  bool has_origin = false;
  drivers::mavlink::GpsGlobalOrigin origin;
  bool has_home = false;
  drivers::mavlink::HomePosition home;
  int drop_answers = 0;

  // What the companion did.
  std::uint32_t list_requests = 0, item_requests = 0, message_requests = 0;
  int last_ack = -1;                   ///< the companion's last MISSION_ACK type, -1 none
  std::vector<std::uint16_t> reached;  ///< MISSION_ITEM_REACHED seqs, in order
  std::vector<std::uint16_t> current;  ///< distinct MISSION_CURRENT seqs, in order

  /// Handles one frame from the companion; `send(message)` writes an answer as the autopilot.
  /// True when the frame belonged to the mission service.
  template <class Send>
  bool handle(const drivers::mavlink::Frame& f, Send&& send) {
    namespace mav = drivers::mavlink;
    mav::MissionRequestList list;
    mav::MissionRequestInt req;
    mav::MissionAck ack;
    mav::MissionItemReached reach;
    mav::MissionCurrent cur;
    mav::CommandLong cmd;
    if (mav::decode_message(f, list)) {
      ++list_requests;
      if (lose()) return true;
      mav::MissionCount c;
      c.count = static_cast<std::uint16_t>(items.size());
      c.target_system = f.sysid;
      c.target_component = f.compid;
      send(c);
      return true;
    }
    if (mav::decode_message(f, req)) {
      ++item_requests;
      if (lose()) return true;
      if (req.seq >= items.size()) {
        mav::MissionAck a;
        a.target_system = f.sysid;
        a.target_component = f.compid;
        a.type = static_cast<std::uint8_t>(mav::MissionResult::InvalidSequence);
        send(a);
        return true;
      }
      mav::MissionItemInt it = items[req.seq];
      it.seq = req.seq;
      it.target_system = f.sysid;
      it.target_component = f.compid;
      send(it);
      return true;
    }
    if (mav::decode_message(f, ack)) {
      last_ack = ack.type;
      return true;
    }
    if (mav::decode_message(f, reach)) {
      reached.push_back(reach.seq);
      return true;
    }
    if (mav::decode_message(f, cur)) {
      if (current.empty() || current.back() != cur.seq) current.push_back(cur.seq);
      return true;
    }
    if (mav::decode_message(f, cmd) && cmd.command == mav::kCmdRequestMessage) {
      ++message_requests;
      const auto id = static_cast<std::uint32_t>(cmd.param[0]);
      const bool known =
          (id == mav::GpsGlobalOrigin::kId && has_origin) || (id == mav::HomePosition::kId && has_home);
      mav::CommandAck a;
      a.command = cmd.command;
      a.result = static_cast<std::uint8_t>(known ? mav::MavResult::Accepted : mav::MavResult::Failed);
      a.target_system = f.sysid;
      a.target_component = f.compid;
      send(a);
      if (known && id == mav::GpsGlobalOrigin::kId) send(origin);
      if (known && id == mav::HomePosition::kId) send(home);
      return true;
    }
    return false;
  }

  /// The ground station's go-to for the companion (sysid, compid), to a local ENU position.
  static drivers::mavlink::CommandInt goto_command(std::uint8_t sysid, std::uint8_t compid, const Vec3& enu) {
    drivers::mavlink::CommandInt c;
    c.command = drivers::mavlink::kCmdDoReposition;
    c.target_system = sysid;
    c.target_component = compid;
    c.frame = drivers::mavlink::kFrameLocalNed;
    c.param1 = -1.0f;          // the default ground speed
    c.param4 = std::nanf("");  // keep the yaw
    c.x = local_int(enu.y());
    c.y = local_int(enu.x());
    c.z = -enu.z();
    return c;
  }

 private:
  static std::int32_t local_int(float metres) {
    return static_cast<std::int32_t>(std::lround(static_cast<double>(metres) * 1e4));
  }
  bool lose() {
    if (drop_answers <= 0) return false;
    --drop_answers;
    return true;
  }
};

}  // namespace cella::sim
