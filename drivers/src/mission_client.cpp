#include "cella/drivers/mission_client.hpp"

#include <cmath>

namespace cella::drivers {

namespace mav = mavlink;

namespace {
constexpr double kDegE7 = 1e-7;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr double kLocalScale = 1e-4;                // MISSION_ITEM_INT / COMMAND_INT x, y in local frames
constexpr std::uint16_t kPositionIgnoreBits = 0x7;  // SET_POSITION_TARGET type_mask x, y, z
constexpr std::uint8_t kMissionModeMission = 1;
bool global_frame(std::uint8_t f) {
  return f == mav::kFrameGlobal || f == mav::kFrameGlobalInt || f == mav::kFrameGlobalRelativeAlt ||
         f == mav::kFrameGlobalRelativeAltInt;
}
bool relative_frame(std::uint8_t f) {
  return f == mav::kFrameGlobalRelativeAlt || f == mav::kFrameGlobalRelativeAltInt;
}
}  // namespace

const char* to_string(MissionClientError e) {
  switch (e) {
    case MissionClientError::None:
      return "none";
    case MissionClientError::BadConfig:
      return "bad configuration";
    case MissionClientError::NoAutopilot:
      return "no autopilot yet";
    case MissionClientError::Busy:
      return "a download is running";
    case MissionClientError::Timeout:
      return "the autopilot did not answer";
    case MissionClientError::TooManyItems:
      return "more items than the client holds";
    case MissionClientError::UnsupportedFrame:
      return "an item in an unsupported frame";
    case MissionClientError::InvalidItem:
      return "an item with a non-finite position";
    case MissionClientError::NoWaypoints:
      return "no NAV_WAYPOINT in the mission";
    case MissionClientError::TooManyWaypoints:
      return "more waypoints than the runtime flies";
    case MissionClientError::Refused:
      return "the autopilot refused the transfer";
  }
  return "?";
}

MissionClientError MissionClient::configure(const MissionClientConfig& config) {
  if (config.timeout_us < 10000 || config.timeout_us > 10000000 || config.max_attempts < 1 ||
      config.max_attempts > 20 || config.current_period_us < 10000 || config.current_period_us > 10000000) {
    return MissionClientError::BadConfig;
  }
  config_ = config;
  return MissionClientError::None;
}

MissionClientError MissionClient::download() {
  if (state_ == MissionDownloadState::Counting || state_ == MissionDownloadState::Items ||
      state_ == MissionDownloadState::Placing || start_) {
    return MissionClientError::Busy;
  }
  if (link_.autopilot_sysid() == 0) return MissionClientError::NoAutopilot;
  start_ = true;
  return MissionClientError::None;
}

void MissionClient::request(port::Micros now) {
  const std::uint8_t sys = link_.autopilot_sysid(), comp = config_.autopilot_compid;
  if (state_ == MissionDownloadState::Counting) {
    mav::MissionRequestList m;
    m.target_system = sys;
    m.target_component = comp;
    (void)link_.send_message(m);
  } else if (state_ == MissionDownloadState::Items) {
    mav::MissionRequestInt m;
    m.seq = next_;
    m.target_system = sys;
    m.target_component = comp;
    (void)link_.send_message(m);
  } else if (state_ == MissionDownloadState::Placing) {
    // MAV_CMD_REQUEST_MESSAGE for what the global items still need.
    mav::CommandLong c;
    c.command = mav::kCmdRequestMessage;
    c.target_system = sys;
    c.target_component = comp;
    if (!origin_known_) {
      c.param[0] = static_cast<float>(mav::GpsGlobalOrigin::kId);
      (void)link_.send_message(c);
    }
    if (!home_known_) {
      c.param[0] = static_cast<float>(mav::HomePosition::kId);
      (void)link_.send_message(c);
    }
  }
  ++counters_.requests_sent;
  deadline_ = now + config_.timeout_us;
}

void MissionClient::fail(MissionClientError e, port::Micros now) {
  (void)now;
  state_ = MissionDownloadState::Failed;
  error_ = e;
}

void MissionClient::send_ack(mav::MissionResult result) {
  mav::MissionAck a;
  a.target_system = link_.autopilot_sysid();
  a.target_component = config_.autopilot_compid;
  a.type = static_cast<std::uint8_t>(result);
  (void)link_.send_message(a);
}

void MissionClient::poll() {
  const port::Micros now = clock_.now_us();
  if (start_) {
    start_ = false;
    state_ = MissionDownloadState::Counting;
    error_ = MissionClientError::None;
    attempts_ = 1;
    place_attempts_ = 0;
    request(now);
  } else if ((state_ == MissionDownloadState::Counting || state_ == MissionDownloadState::Items ||
              state_ == MissionDownloadState::Placing) &&
             now >= deadline_) {
    if (attempts_ >= config_.max_attempts) {
      if (state_ == MissionDownloadState::Items) send_ack(mav::MissionResult::OperationCancelled);
      fail(MissionClientError::Timeout, now);
    } else {
      ++attempts_;
      ++counters_.retries;
      request(now);
    }
  }
  if (flying_ && now >= next_current_) {
    mav::MissionCurrent m;
    m.seq = current_seq_;
    m.total = count_;
    m.mission_state = mav::kMissionStateActive;
    m.mission_mode = kMissionModeMission;
    if (link_.send_message(m)) ++counters_.current_sent;
    next_current_ = now + config_.current_period_us;
  }
}

void MissionClient::on_frame(const mav::Frame& f) {
  const port::Micros now = clock_.now_us();
  const bool from_autopilot = f.sysid == link_.autopilot_sysid() && f.sysid != 0;
  if (from_autopilot) {
    mav::MissionCount count;
    mav::MissionItemInt item;
    mav::MissionAck ack;
    mav::GpsGlobalOrigin origin;
    mav::HomePosition home;
    if (mav::decode_message(f, count)) {
      if (addressed_to_us(count.target_system, count.target_component) &&
          count.mission_type == mav::kMissionTypeMission) {
        handle_count(count, now);
      }
    } else if (mav::decode_message(f, item)) {
      if (addressed_to_us(item.target_system, item.target_component) &&
          item.mission_type == mav::kMissionTypeMission) {
        handle_item(item, now);
      }
    } else if (mav::decode_message(f, ack)) {
      // An error ack during a download ends it (the autopilot gave up on it).
      const bool running = state_ == MissionDownloadState::Counting || state_ == MissionDownloadState::Items;
      if (running && addressed_to_us(ack.target_system, ack.target_component) &&
          ack.type != static_cast<std::uint8_t>(mav::MissionResult::Accepted)) {
        fail(MissionClientError::Refused, now);
      }
    } else if (mav::decode_message(f, origin)) {
      origin_known_ = true;
      origin_lat_ = static_cast<double>(origin.latitude) * kDegE7;
      origin_lon_ = static_cast<double>(origin.longitude) * kDegE7;
      origin_alt_ = static_cast<double>(origin.altitude) * 1e-3;
      if (state_ == MissionDownloadState::Placing) finish_download(now);
    } else if (mav::decode_message(f, home)) {
      if (std::isfinite(home.z)) {
        home_known_ = true;
        home_up_ = -home.z;
      }
      if (state_ == MissionDownloadState::Placing) finish_download(now);
    }
  }
  // Go-to: from anyone (a ground station, or the autopilot forwarding one), addressed to us.
  mav::CommandInt cmd;
  mav::SetPositionTargetLocalNed target;
  if (mav::decode_message(f, cmd)) {
    if (addressed_to_us(cmd.target_system, cmd.target_component)) handle_command(cmd, f);
  } else if (mav::decode_message(f, target)) {
    if (addressed_to_us(target.target_system, target.target_component)) handle_target(target);
  }
}

void MissionClient::handle_count(const mav::MissionCount& m, port::Micros now) {
  if (state_ != MissionDownloadState::Counting) return;  // a late duplicate
  if (m.count > kMaxItems) {
    send_ack(mav::MissionResult::NoSpace);
    fail(MissionClientError::TooManyItems, now);
    return;
  }
  count_ = m.count;
  next_ = 0;
  if (count_ == 0) {
    send_ack(mav::MissionResult::Accepted);
    fail(MissionClientError::NoWaypoints, now);
    return;
  }
  state_ = MissionDownloadState::Items;
  attempts_ = 1;
  request(now);
}

void MissionClient::handle_item(const mav::MissionItemInt& m, port::Micros now) {
  if (state_ != MissionDownloadState::Items) return;
  if (m.seq != next_) {
    ++counters_.items_out_of_order;
    return;
  }
  ++counters_.items_received;
  if (m.command == mav::kCmdNavWaypoint) {
    if (placeable(m.frame) == 2) {
      send_ack(mav::MissionResult::UnsupportedFrame);
      fail(MissionClientError::UnsupportedFrame, now);
      return;
    }
    if (!std::isfinite(m.z)) {
      send_ack(mav::MissionResult::Invalid);
      fail(MissionClientError::InvalidItem, now);
      return;
    }
  }
  items_[next_] = Item{m.command, m.frame, m.x, m.y, m.z};
  ++next_;
  if (next_ < count_) {
    attempts_ = 1;
    request(now);
    return;
  }
  send_ack(mav::MissionResult::Accepted);
  state_ = MissionDownloadState::Placing;
  attempts_ = 1;
  finish_download(now);
}

int MissionClient::placeable(std::uint8_t frame) const {
  if (frame == mav::kFrameLocalNed || frame == mav::kFrameLocalEnu) return 0;
  if (!global_frame(frame)) return 2;
  if (!origin_known_) return 1;
  if (relative_frame(frame) && !home_known_) return 1;
  return 0;
}

bool MissionClient::place(std::uint8_t frame, std::int32_t x, std::int32_t y, float z, Vec3& out) const {
  if (!std::isfinite(z) || placeable(frame) != 0) return false;
  if (frame == mav::kFrameLocalNed) {
    out = Vec3(static_cast<float>(static_cast<double>(y) * kLocalScale),
               static_cast<float>(static_cast<double>(x) * kLocalScale), -z);
    return true;
  }
  if (frame == mav::kFrameLocalEnu) {
    out = Vec3(static_cast<float>(static_cast<double>(x) * kLocalScale),
               static_cast<float>(static_cast<double>(y) * kLocalScale), z);
    return true;
  }
  double north = 0, east = 0;
  project(origin_lat_, origin_lon_, static_cast<double>(x) * kDegE7, static_cast<double>(y) * kDegE7, north,
          east);
  const double up = relative_frame(frame) ? static_cast<double>(home_up_) + static_cast<double>(z)
                                          : static_cast<double>(z) - origin_alt_;
  out = Vec3(static_cast<float>(east), static_cast<float>(north), static_cast<float>(up));
  return std::isfinite(out.x()) && std::isfinite(out.y()) && std::isfinite(out.z());
}

void MissionClient::finish_download(port::Micros now) {
  const bool ardupilot = link_.autopilot_kind() == mav::kMavAutopilotArdupilotmega;
  bool waiting = false;
  for (std::uint16_t i = ardupilot ? 1 : 0; i < count_; ++i) {
    if (items_[i].command == mav::kCmdNavWaypoint && placeable(items_[i].frame) == 1) waiting = true;
  }
  if (waiting) {
    if (place_attempts_ == 0) {
      place_attempts_ = 1;
      request(now);  // asks for the origin / home; poll() retries
    }
    return;
  }
  Vec3 wp[kMaxWaypoints];
  std::uint16_t seq[kMaxWaypoints];
  std::size_t n = 0;
  End end = End::None;
  std::uint32_t skipped = 0;
  for (std::uint16_t i = 0; i < count_; ++i) {
    const Item& it = items_[i];
    if ((ardupilot && i == 0) || it.command != mav::kCmdNavWaypoint) {
      if (it.command == mav::kCmdNavLand && i + 1 == count_) end = End::Land;
      if (it.command == mav::kCmdNavReturnToLaunch && i + 1 == count_) end = End::ReturnToLaunch;
      ++skipped;
      continue;
    }
    if (n == kMaxWaypoints) {
      fail(MissionClientError::TooManyWaypoints, now);
      return;
    }
    if (!place(it.frame, it.x, it.y, it.z, wp[n])) {
      fail(MissionClientError::InvalidItem, now);
      return;
    }
    seq[n++] = i;
  }
  if (n == 0) {
    fail(MissionClientError::NoWaypoints, now);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    waypoints_[i] = wp[i];
    waypoint_seq_[i] = seq[i];
  }
  waypoint_count_ = n;
  end_ = end;
  counters_.items_skipped += skipped;
  ++counters_.downloads;
  mission_fresh_ = true;
  state_ = MissionDownloadState::Done;
}

bool MissionClient::take_mission(Vec3* out, std::size_t& count, End& end) {
  if (!mission_fresh_ || out == nullptr) return false;
  for (std::size_t i = 0; i < waypoint_count_; ++i) out[i] = waypoints_[i];
  count = waypoint_count_;
  end = end_;
  mission_fresh_ = false;
  set_current(0);
  return true;
}

bool MissionClient::take_goto(Vec3& out) {
  if (!goto_fresh_) return false;
  out = goto_;
  goto_fresh_ = false;
  return true;
}

void MissionClient::set_current(std::size_t index) {
  if (index >= waypoint_count_) return;
  current_seq_ = waypoint_seq_[index];
  flying_ = true;
  next_current_ = 0;  // tell at once
}

void MissionClient::reached(std::size_t index) {
  if (index >= waypoint_count_) return;
  mav::MissionItemReached m;
  m.seq = waypoint_seq_[index];
  if (link_.send_message(m)) ++counters_.reached_sent;
}

void MissionClient::ack_command(const mav::Frame& f, std::uint16_t command, mav::MavResult result) {
  mav::CommandAck a;
  a.command = command;
  a.result = static_cast<std::uint8_t>(result);
  a.target_system = f.sysid;
  a.target_component = f.compid;
  (void)link_.send_message(a);
}

void MissionClient::handle_command(const mav::CommandInt& c, const mav::Frame& f) {
  if (c.command != mav::kCmdDoReposition) return;  // not ours to answer
  Vec3 p;
  if (!goto_allowed_) {
    ++counters_.goto_refused;
    ack_command(f, c.command, mav::MavResult::Denied);
    return;
  }
  if (placeable(c.frame) == 1) {
    ++counters_.goto_refused;
    ack_command(f, c.command, mav::MavResult::TemporarilyRejected);
    if (link_.autopilot_sysid() != 0) {
      mav::CommandLong rq;  // ask for what it needs; the ground station retries the command
      rq.command = mav::kCmdRequestMessage;
      rq.target_system = link_.autopilot_sysid();
      rq.target_component = config_.autopilot_compid;
      rq.param[0] = static_cast<float>(mav::GpsGlobalOrigin::kId);
      if (!origin_known_) (void)link_.send_message(rq);
      rq.param[0] = static_cast<float>(mav::HomePosition::kId);
      if (!home_known_) (void)link_.send_message(rq);
    }
    return;
  }
  if (!place(c.frame, c.x, c.y, c.z, p)) {
    ++counters_.goto_refused;
    ack_command(f, c.command, mav::MavResult::Denied);
    return;
  }
  goto_ = p;
  goto_fresh_ = true;
  ++counters_.goto_accepted;
  ack_command(f, c.command, mav::MavResult::Accepted);
}

void MissionClient::handle_target(const mav::SetPositionTargetLocalNed& t) {
  if (t.coordinate_frame != mav::kFrameLocalNed || (t.type_mask & kPositionIgnoreBits) != 0) return;
  const Vec3 p = ned_to_enu(Vec3(t.x, t.y, t.z));
  if (!goto_allowed_ || !std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
    ++counters_.goto_refused;
    return;
  }
  goto_ = p;
  goto_fresh_ = true;
  ++counters_.goto_accepted;
}

void MissionClient::project(double lat0, double lon0, double lat, double lon, double& north, double& east) {
  const double lat0_r = lat0 * kDegToRad, lon0_r = lon0 * kDegToRad;
  const double lat_r = lat * kDegToRad, lon_r = lon * kDegToRad;
  const double sin_lat0 = std::sin(lat0_r), cos_lat0 = std::cos(lat0_r);
  const double sin_lat = std::sin(lat_r), cos_lat = std::cos(lat_r);
  const double cos_d_lon = std::cos(lon_r - lon0_r);
  double arg = sin_lat0 * sin_lat + cos_lat0 * cos_lat * cos_d_lon;
  arg = arg > 1.0 ? 1.0 : (arg < -1.0 ? -1.0 : arg);
  const double c = std::acos(arg);
  const double k = std::fabs(c) > 0.0 ? c / std::sin(c) : 1.0;
  north = k * (cos_lat0 * sin_lat - sin_lat0 * cos_lat * cos_d_lon) * kEarthRadius;
  east = k * cos_lat * std::sin(lon_r - lon0_r) * kEarthRadius;
}

}  // namespace cella::drivers
