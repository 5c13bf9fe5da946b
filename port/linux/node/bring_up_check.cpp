#include "bring_up_check.hpp"

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "cella/drivers/mavlink_messages.hpp"
#include "cella/port/linux/posix_clock.hpp"
#include "cella/port/linux/socket_can.hpp"
#include "cella/port/linux/termios_serial.hpp"
#include "node_devices.hpp"
#include "node_loop.hpp"

namespace cella::node {
namespace {

namespace mav = drivers::mavlink;
constexpr std::uint8_t kMavCompIdAutopilot1 = 1;
constexpr double kListenS = static_cast<double>(BringUpCheck::kListenUs) * 1e-6;

std::uint32_t signing_dropped(const drivers::SigningCounters& c) {
  return c.unsigned_frames + c.malformed + c.bad_signature + c.replayed + c.too_old + c.table_full;
}

bool is_ground_vehicle(std::uint8_t mav_type) {
  return mav_type == mav::kMavTypeGroundRover || mav_type == mav::kMavTypeSurfaceBoat;
}

const char* autopilot_name(std::uint8_t kind) {
  if (kind == mav::kMavAutopilotPx4) return "PX4";
  if (kind == mav::kMavAutopilotArdupilotmega) return "ArduPilot";
  return "another autopilot";
}

const char* profile_key(AutopilotProfile p) {
  return p == AutopilotProfile::Px4 ? "px4" : "ardupilot";
}

}  // namespace

double BringUpCheck::Stream::rate_hz() const {
  if (frames < 2 || last_us <= first_us) return 0.0;
  return static_cast<double>(frames - 1u) / (static_cast<double>(last_us - first_us) * 1e-6);
}

void BringUpCheck::StreamCounter::on_frame(const mav::Frame& frame) {
  BringUpCheck& c = check_;
  const port::Micros now = c.clock_.now_us();
  if (frame.sysid != c.link_.autopilot_sysid()) {
    mav::Heartbeat hb;
    if (mav::decode_message(frame, hb) && frame.compid == kMavCompIdAutopilot1 &&
        hb.autopilot != mav::kMavAutopilotInvalid && hb.type != mav::kMavTypeGcs) {
      ++c.other_heartbeats_;
      c.other_sysid_ = frame.sysid;
    }
    return;
  }
  Stream* s = frame.msgid == mav::LocalPositionNed::kId ? &c.local_position_
              : frame.msgid == mav::Attitude::kId       ? &c.attitude_
              : frame.msgid == mav::Odometry::kId       ? &c.odometry_
                                                        : nullptr;
  if (s == nullptr) return;
  if (s->frames++ == 0) s->first_us = now;
  s->last_us = now;
}

BringUpCheck::BringUpCheck(const NodeConfig& config, port::SerialStream& serial, port::Clock& clock,
                           port::CanBus* can)
    : config_(config),
      clock_(clock),
      can_(can),
      start_us_(clock.now_us()),
      link_(serial, clock, offboard_config(config, clock)) {
  link_.add_frame_sink(&counter_);
  drivers::MissionClientConfig mc;
  mc.sysid = static_cast<std::uint8_t>(config_.system_id);
  mc.compid = static_cast<std::uint8_t>(config_.component_id);
  (void)mission_.configure(mc);
  link_.add_frame_sink(&mission_);
  if (can_ != nullptr && config_.vehicle == VehicleType::Car) {
    const drivers::CarActuationConfig ac = actuation_config(config_);
    actuation_error_ = drivers::check(ac);
    if (actuation_error_ == drivers::ConfigError::None) actuation_.emplace(*can_, clock_, ac);
  }
}

void BringUpCheck::poll() {
  link_.poll();
  if (config_.mission_source == NodeConfig::MissionSource::Autopilot) {
    mission_.poll();
    if (!download_asked_) download_asked_ = mission_.download() == drivers::MissionClientError::None;
  }
  take_events();
  if (actuation_) actuation_->poll();
}

bool BringUpCheck::listening() {
  return clock_.now_us() - start_us_ < kListenUs;
}

void BringUpCheck::take_events() {
  drivers::LinkEvent e;
  while (link_.next_event(e)) {
    switch (e.kind) {
      case drivers::LinkEvent::Kind::StatusText:
        if (notes_ < kMaxNotes) {
          ++notes_;
          add(CheckLine::Kind::Note, "note: autopilot says (severity %u): %s",
              static_cast<unsigned>(e.severity), e.text);
        }
        break;
      case drivers::LinkEvent::Kind::StreamRefused:
      case drivers::LinkEvent::Kind::StreamUnanswered: {
        const Request r =
            e.kind == drivers::LinkEvent::Kind::StreamRefused ? Request::Refused : Request::Unanswered;
        if (e.message_id == mav::LocalPositionNed::kId) {
          position_request_ = r;
          position_result_ = e.result;
        } else if (e.message_id == mav::Attitude::kId) {
          attitude_request_ = r;
          attitude_result_ = e.result;
        }
        break;
      }
      case drivers::LinkEvent::Kind::CommandAck:
        if (e.command == mav::kCmdSetMessageInterval) ++interval_acks_;
        break;
      default:  // the autopilot kind: finish() reads it from the link
        break;
    }
  }
}

void BringUpCheck::add(CheckLine::Kind kind, const char* format, ...) {
  if (line_count_ == kMaxLines) return;
  CheckLine& l = lines_[line_count_++];
  l.kind = kind;
  va_list args;
  va_start(args, format);
  std::vsnprintf(l.text, sizeof l.text, format, args);
  va_end(args);
}

void BringUpCheck::finish() {
  if (finished_) return;
  finished_ = true;
  take_events();
  check_autopilot();
  check_can();
  check_mission();
}

void BringUpCheck::check_mission() {
  if (config_.mission_source != NodeConfig::MissionSource::Autopilot ||
      link_.counters().autopilot_heartbeats == 0)
    return;
  Vec3 wp[drivers::MissionClient::kMaxWaypoints];
  std::size_t n = 0;
  drivers::MissionClient::End end = drivers::MissionClient::End::None;
  if (mission_.take_mission(wp, n, end)) {
    add(CheckLine::Kind::Ok, "ok: the autopilot's mission: %zu waypoints of %u items, then %s", n,
        static_cast<unsigned>(mission_.item_count()),
        end == drivers::MissionClient::End::Land             ? "land (its NAV_LAND)"
        : end == drivers::MissionClient::End::ReturnToLaunch ? "rtl (its NAV_RETURN_TO_LAUNCH)"
                                                             : "[mission] end");
  } else if (mission_.state() == drivers::MissionDownloadState::Failed) {
    add(CheckLine::Kind::Fail,
        "FAIL: the autopilot's mission cannot be flown: %s; upload a mission of NAV_WAYPOINTs (local "
        "frame, or global with the EKF origin set) from the ground station, or set [mission] source = config",
        drivers::to_string(mission_.error()));
  } else {
    add(CheckLine::Kind::Fail,
        "FAIL: the autopilot's mission did not download in %.1f s (%u requests, %u items): check that "
        "the autopilot forwards the mission protocol on this port",
        kListenS, static_cast<unsigned>(mission_.counters().requests_sent),
        static_cast<unsigned>(mission_.counters().items_received));
  }
}

void BringUpCheck::check_autopilot() {
  const drivers::OffboardCounters& lc = link_.counters();
  if (lc.autopilot_heartbeats == 0) {
    const mav::ParserCounters& pc = link_.parser_counters();
    if (pc.bytes_in == 0) {
      add(CheckLine::Kind::Fail,
          "FAIL: no HEARTBEAT from the autopilot in %.1f s: nothing received on %s at %u baud; check "
          "[mavlink] device, the wiring (its TX to our RX) and the port's MAVLink (PX4: MAV_n_CONFIG; "
          "ArduPilot: SERIALn_PROTOCOL = 2)",
          kListenS, config_.mavlink_device.c_str(), static_cast<unsigned>(config_.mavlink_baud));
    } else if (const std::uint32_t dropped = signing_dropped(link_.signing_counters()); dropped > 0) {
      const drivers::SigningCounters& sc = link_.signing_counters();
      add(CheckLine::Kind::Fail,
          "FAIL: no HEARTBEAT from the autopilot in %.1f s: MAVLink signing dropped %u frames (%u unsigned, "
          "%u with a bad signature, %u replayed or too old): give the autopilot the same [mavlink] "
          "signing_key, or leave the key out here",
          kListenS, static_cast<unsigned>(dropped), static_cast<unsigned>(sc.unsigned_frames),
          static_cast<unsigned>(sc.bad_signature + sc.malformed),
          static_cast<unsigned>(sc.replayed + sc.too_old));
    } else if (pc.frames_ok == 0) {
      add(CheckLine::Kind::Fail,
          "FAIL: no HEARTBEAT from the autopilot in %.1f s: %llu bytes but no MAVLink 2 frame on %s; "
          "check [mavlink] baud = %u against the port's rate (PX4: SER_*_BAUD; ArduPilot: SERIALn_BAUD, "
          "SERIALn_PROTOCOL = 2)",
          kListenS, static_cast<unsigned long long>(pc.bytes_in), config_.mavlink_device.c_str(),
          static_cast<unsigned>(config_.mavlink_baud));
    } else {
      add(CheckLine::Kind::Fail,
          "FAIL: no HEARTBEAT from the autopilot in %.1f s: %u MAVLink frames but none an autopilot's "
          "HEARTBEAT (component 1); check that %s is the flight controller's port",
          kListenS, static_cast<unsigned>(pc.frames_ok), config_.mavlink_device.c_str());
    }
    return;
  }
  const std::uint8_t kind = link_.autopilot_kind();
  const std::uint8_t sysid = link_.autopilot_sysid();
  add(CheckLine::Kind::Ok, "ok: HEARTBEAT from %s (MAV_AUTOPILOT %u, MAV_TYPE %u), system %u: %u in %.1f s",
      autopilot_name(kind), static_cast<unsigned>(kind), static_cast<unsigned>(link_.vehicle_type()),
      static_cast<unsigned>(sysid), static_cast<unsigned>(lc.autopilot_heartbeats), kListenS);

  const bool want_px4 = config_.autopilot == AutopilotProfile::Px4;
  const bool is_px4 = kind == mav::kMavAutopilotPx4, is_ardupilot = kind == mav::kMavAutopilotArdupilotmega;
  if ((want_px4 && is_px4) || (!want_px4 && is_ardupilot)) {
    add(CheckLine::Kind::Ok, "ok: autopilot %s matches [mavlink] autopilot = %s", autopilot_name(kind),
        profile_key(config_.autopilot));
  } else if (is_px4 || is_ardupilot) {
    add(CheckLine::Kind::Fail,
        "FAIL: the autopilot is %s (MAV_AUTOPILOT %u) but [mavlink] autopilot = %s: set autopilot = %s",
        autopilot_name(kind), static_cast<unsigned>(kind), profile_key(config_.autopilot),
        is_px4 ? "px4" : "ardupilot");
  } else {
    add(CheckLine::Kind::Fail,
        "FAIL: the autopilot's MAV_AUTOPILOT %u is neither PX4 (12) nor ArduPilot (3); cella_node "
        "speaks to those two",
        static_cast<unsigned>(kind));
  }

  const bool car = config_.vehicle == VehicleType::Car;
  if (is_ground_vehicle(link_.vehicle_type()) != car) {
    add(CheckLine::Kind::Fail,
        "FAIL: the autopilot is %s (MAV_TYPE %u) but [vehicle] type = %s: set type = %s, or use the "
        "vehicle's %s firmware",
        car ? "not a ground vehicle" : "a ground vehicle", static_cast<unsigned>(link_.vehicle_type()),
        car ? "car" : "uav", car ? "uav" : "car", car ? "rover" : "copter / plane");
  }

  if (sysid == config_.system_id) {
    add(CheckLine::Kind::Ok, "ok: autopilot system id %u matches [mavlink] system_id",
        static_cast<unsigned>(sysid));
  } else {
    add(CheckLine::Kind::Fail,
        "FAIL: the autopilot is system %u but [mavlink] system_id = %u (cella_node takes the autopilot's "
        "system id): set system_id = %u, or the autopilot's %s to %u",
        static_cast<unsigned>(sysid), static_cast<unsigned>(config_.system_id), static_cast<unsigned>(sysid),
        want_px4 ? "MAV_SYS_ID" : "SYSID_THISMAV", static_cast<unsigned>(config_.system_id));
  }
  if (other_heartbeats_ > 0) {
    add(CheckLine::Kind::Note, "note: %u autopilot HEARTBEATs also came from system %u (not used)",
        static_cast<unsigned>(other_heartbeats_), static_cast<unsigned>(other_sysid_));
  }

  check_stream("pose", local_position_, mav::LocalPositionNed::kId, position_request_, position_result_,
               "SRn_POSITION");
  check_stream("attitude", attitude_, mav::Attitude::kId, attitude_request_, attitude_result_, "SRn_EXTRA1");
}

void BringUpCheck::check_stream(const char* what, const Stream& own, std::uint16_t own_id, Request request,
                                std::uint8_t result, const char* ardupilot_param) {
  const char* own_name = own_id == mav::LocalPositionNed::kId ? "LOCAL_POSITION_NED" : "ATTITUDE";
  if (own.frames > 0 || odometry_.frames > 0) {
    const bool by_own = own.frames > 0;
    add(CheckLine::Kind::Ok, "ok: %s: %s at %.0f Hz", what, by_own ? own_name : "ODOMETRY",
        (by_own ? own : odometry_).rate_hz());
    return;
  }
  char hint[128];
  if (config_.autopilot == AutopilotProfile::Px4) {
    std::snprintf(hint, sizeof hint, "on PX4 set MAV_n_MODE = Onboard for this port%s",
                  own_id == mav::LocalPositionNed::kId ? " and check it has a local position estimate" : "");
  } else {
    std::snprintf(hint, sizeof hint, "on ArduPilot set %s > 0 for this port%s", ardupilot_param,
                  own_id == mav::LocalPositionNed::kId ? " and check the EKF has an origin" : "");
  }
  if (request == Request::Refused) {
    add(CheckLine::Kind::Fail,
        "FAIL: no %s in %.1f s: the autopilot refused the %s stream (SET_MESSAGE_INTERVAL: %s); %s", what,
        kListenS, own_name, drivers::mav_result_name(result), hint);
  } else if (request == Request::Unanswered) {
    add(CheckLine::Kind::Fail,
        "FAIL: no %s in %.1f s: the %s stream was never granted (SET_MESSAGE_INTERVAL unanswered); %s", what,
        kListenS, own_name, hint);
  } else if (link_.counters().stream_requests_sent > 0 && interval_acks_ == 0) {
    add(CheckLine::Kind::Fail,
        "FAIL: no %s in %.1f s: %s never came and its stream was never granted (%u SET_MESSAGE_INTERVAL, "
        "none answered); %s",
        what, kListenS, own_name, static_cast<unsigned>(link_.counters().stream_requests_sent), hint);
  } else {
    add(CheckLine::Kind::Fail, "FAIL: no %s in %.1f s: %s never came and its stream was never granted; %s",
        what, kListenS, own_name, hint);
  }
}

void BringUpCheck::check_can() {
  if (config_.vehicle == VehicleType::Uav) {
    if (!config_.can_interface.empty())
      add(CheckLine::Kind::Fail, "FAIL: [can] interface: only a car (type = car) is driven over CAN");
    return;
  }
  if (can_ == nullptr) return;
  if (actuation_error_ != drivers::ConfigError::None) {
    add(CheckLine::Kind::Fail, "FAIL: [can] %s", drivers::describe(actuation_error_));
    return;
  }
  const port::CanState state = can_->state();
  if (state == port::CanState::BusOff || state == port::CanState::Down) {
    add(CheckLine::Kind::Fail,
        "FAIL: CAN %s is %s: check that the interface is up at the bus's bitrate and the bus is terminated",
        config_.can_interface.c_str(), state == port::CanState::BusOff ? "bus-off" : "down");
  }
  const drivers::ActuationCounters& ac = actuation_->counters();
  if (config_.actuation == CarActuation::DroneCanBoth) {
    if (ac.esc_status_received > 0) {
      add(CheckLine::Kind::Ok, "ok: esc.Status from the DroneCAN ESC: %u in %.1f s",
          static_cast<unsigned>(ac.esc_status_received), kListenS);
    } else {
      add(CheckLine::Kind::Note, "note: no esc.Status from the DroneCAN ESC in %.1f s (not needed to drive)",
          kListenS);
    }
    return;
  }
  const std::uint32_t frames = actuation_->vesc_status_watch().frames();
  const unsigned id = config_.vesc_id;
  if (frames > 0) {
    add(CheckLine::Kind::Ok, "ok: VESC %u status: %u frames in %.1f s", id, static_cast<unsigned>(frames),
        kListenS);
  } else if (ac.vesc_status_other_id > 0) {
    const unsigned other = actuation_->other_vesc_id();
    add(CheckLine::Kind::Fail,
        "FAIL: no VESC status from controller %u, but from controller %u: set [can] vesc_id = %u", id, other,
        other);
  } else {
    add(CheckLine::Kind::Fail,
        "FAIL: no VESC status from controller %u in %.1f s (%u CAN frames received): turn its CAN status "
        "messages on (VESC Tool: App Settings > General > CAN Status Message Mode, STATUS 1), and check "
        "[can] vesc_id and the bus bitrate",
        id, kListenS, static_cast<unsigned>(ac.frames_received));
  }
}

bool BringUpCheck::passed() const {
  for (std::size_t i = 0; i < line_count_; ++i)
    if (lines_[i].kind == CheckLine::Kind::Fail) return false;
  return true;
}

int run_bring_up_check(const NodeConfig& config, port::SerialStream& serial, port::Clock& clock,
                       port::CanBus* can) {
  log_line("check: listening %.1f s to %s%s%s; nothing is engaged", kListenS, config.mavlink_device.c_str(),
           can != nullptr ? " and CAN " : "", can != nullptr ? config.can_interface.c_str() : "");
  BringUpCheck check(config, serial, clock, can);
  port::Micros next = clock.now_us();
  while (check.listening()) {
    check.poll();
    next += BringUpCheck::kPollPeriodUs;
    clock.sleep_until_us(next);
  }
  check.finish();
  std::size_t fails = 0;
  for (std::size_t i = 0; i < check.line_count(); ++i) {
    log_line("check: %s", check.line(i).text);
    if (check.line(i).kind == CheckLine::Kind::Fail) ++fails;
  }
  if (fails == 0) {
    log_line("check: passed");
    return static_cast<int>(ExitCode::Ok);
  }
  log_line("check: failed (%zu finding%s)", fails, fails == 1 ? "" : "s");
  return static_cast<int>(ExitCode::BadConfig);
}

int run_bring_up_check(const NodeConfig& config, const char* config_path) {
  port::linux_port::PosixClock clock;
  port::linux_port::TermiosSerial serial;
  const auto se = serial.open(config.mavlink_device.c_str(), config.mavlink_baud);
  if (se != port::linux_port::SerialOpenError::None) {
    const int err = errno;
    log_line("%s: [mavlink] device: %s: %s%s%s%s", config_path, config.mavlink_device.c_str(),
             serial_error_text(se), se == port::linux_port::SerialOpenError::OpenFailed ? " (" : "",
             se == port::linux_port::SerialOpenError::OpenFailed ? std::strerror(err) : "",
             se == port::linux_port::SerialOpenError::OpenFailed ? ")" : "");
    return static_cast<int>(ExitCode::DeviceError);
  }
  port::linux_port::SocketCan can;
  const bool use_can = !config.can_interface.empty() && config.vehicle == VehicleType::Car;
  if (use_can) {
    const auto ce = can.open(config.can_interface.c_str());
    if (ce != port::linux_port::CanOpenError::None) {
      log_line("%s: [can] interface: %s: %s", config_path, config.can_interface.c_str(), can_error_text(ce));
      return static_cast<int>(ExitCode::DeviceError);
    }
  }
  return run_bring_up_check(config, serial, clock, use_can ? &can : nullptr);
}

}  // namespace cella::node
