#include "cella/drivers/car_actuation.hpp"

#include <cmath>

namespace cella::drivers {

const dronecan::DataTypeEntry CarActuation::kRxTypes[2] = {
    {dronecan::TransferKind::Message, dronecan::EscStatus::kId, dronecan::EscStatus::kSignature,
     static_cast<std::uint16_t>(dronecan::EscStatus::kMaxPayload)},
    dronecan::NodeInfoServer::kRequestType,
};

namespace {
bool positive_finite(float v) {
  return std::isfinite(v) && v > 0.0f;
}

// What GetNodeInfo answers, from the configuration (an invalid name leaves it empty: the
// configuration is then refused and nothing is ever sent).
dronecan::GetNodeInfoResponse identity(const CarActuationConfig& c) {
  dronecan::GetNodeInfoResponse r;
  (void)r.set_name(c.node_name);
  r.software_version.major = c.software_version_major;
  r.software_version.minor = c.software_version_minor;
  if (c.has_vcs_commit) {
    r.software_version.optional_field_flags = dronecan::SoftwareVersion::kFlagVcsCommit;
    r.software_version.vcs_commit = c.vcs_commit;
  }
  r.hardware_version.major = c.hardware_version_major;
  r.hardware_version.minor = c.hardware_version_minor;
  for (std::size_t i = 0; i < sizeof r.hardware_version.unique_id; ++i)
    r.hardware_version.unique_id[i] = c.unique_id[i];
  return r;
}
}  // namespace

ConfigError check(const CarActuationConfig& c) {
  if (c.command_period_us == 0 || c.command_period_us > 50000) return ConfigError::CommandPeriod;
  if (c.command_timeout_us >= 1000000) return ConfigError::CommandTimeout;
  if (c.node_status_period_us == 0 || c.node_status_period_us > 1000000) return ConfigError::NodeStatusPeriod;
  if (c.node_id == 0 || c.node_id > kMaxNodeId) return ConfigError::NodeId;
  if (c.esc_index >= dronecan::RawCommand::kMaxCmds) return ConfigError::EscIndex;
  if (c.priority > 31) return ConfigError::Priority;
  if (!positive_finite(c.vesc_max_duty) || c.vesc_max_duty > 1.0f || !positive_finite(c.vesc_max_current_a) ||
      !positive_finite(c.vesc_max_erpm)) {
    return ConfigError::VescLimits;
  }
  if (!vesc::valid_controller_id(c.vesc_controller_id)) return ConfigError::VescControllerId;
  if (c.steering_actuator_id < kMinSteeringActuatorId || c.steering_actuator_id > kMaxSteeringActuatorId) {
    return ConfigError::SteeringActuatorId;
  }
  if (c.vesc_status_timeout_us != 0 &&
      (c.vesc_status_timeout_us < 1000 || c.vesc_status_timeout_us > 60000000)) {
    return ConfigError::VescStatusTimeout;
  }
  if (!dronecan::valid_node_name(c.node_name)) return ConfigError::NodeName;
  return ConfigError::None;
}

const char* describe(ConfigError e) {
  switch (e) {
    case ConfigError::None:
      return "configuration accepted";
    case ConfigError::CommandPeriod:
      return "command period must be 1..50000 us: the VESC releases the motor after 1 s without a command";
    case ConfigError::CommandTimeout:
      return "command timeout must be below 1 s, the VESC's own command timeout";
    case ConfigError::NodeStatusPeriod:
      return "NodeStatus period must be 1..1000000 us (DroneCAN: at least once a second)";
    case ConfigError::NodeId:
      return "DroneCAN node id must be 1..125 (0 is anonymous, 126 and 127 belong to maintenance tools)";
    case ConfigError::EscIndex:
      return "DroneCAN ESC index must be 0..19 (esc.RawCommand holds 20 channels)";
    case ConfigError::Priority:
      return "DroneCAN priority must be 0..31";
    case ConfigError::VescLimits:
      return "VESC maxima must be positive and finite, duty at most 1";
    case ConfigError::VescControllerId:
      return "VESC controller id must be 0..254: 255 is the broadcast id, it would drive every VESC";
    case ConfigError::SteeringActuatorId:
      return "steering actuator id must be 1..16: AP_Periph drives SERVOn with function RCIN<id>, "
             "id 1 = SERVO1 by default, id 0 drives nothing";
    case ConfigError::VescStatusTimeout:
      return "VESC status timeout must be 0 (no status expected) or 1 ms..60 s";
    case ConfigError::NodeName:
      return "DroneCAN node name must be 1..80 characters of a-z 0-9 . - _";
  }
  return "unknown configuration error";
}

ActuationError validate(const CarActuationConfig& c) {
  return check(c) == ConfigError::None ? ActuationError::None : ActuationError::BadConfig;
}

CarActuation::CarActuation(port::CanBus& bus, port::Clock& clock, const CarActuationConfig& config)
    : bus_(bus),
      clock_(clock),
      config_(config),
      config_check_(check(config)),
      config_error_(config_check_ == ConfigError::None ? ActuationError::None : ActuationError::BadConfig),
      start_us_(clock.now_us()),
      receiver_(kRxTypes, 2, config.node_id),
      node_info_(identity(config), config.node_id),
      vesc_watch_(config.drive == DriveBackend::Vesc ? config.vesc_status_timeout_us : 0, start_us_) {
  config_.node_name = nullptr;  // copied into node_info_; the caller's string need not outlive us
  raw_command_.priority = config.priority;
  array_command_.priority = config.priority;
}

bool CarActuation::set_health(dronecan::Health health, dronecan::Mode mode) {
  const auto h = static_cast<std::uint8_t>(health), m = static_cast<std::uint8_t>(mode);
  if (h > 3 || m > 7 || (m > 3 && m < 7)) return false;
  stack_health_ = health;
  stack_mode_ = mode;
  return true;
}

dronecan::NodeStatus CarActuation::node_status() const {
  dronecan::Health own = dronecan::Health::Ok;
  std::uint16_t bits = 0;
  if (vesc_watch_.missing()) {
    own = dronecan::Health::Warning;
    bits |= kStatusVescStatusMissing;
  }
  const port::CanState bus_state = bus_.state();
  if (bus_state == port::CanState::ErrorPassive) {
    own = dronecan::worse(own, dronecan::Health::Warning);
    bits |= kStatusCanErrorPassive;
  } else if (bus_state == port::CanState::BusOff || bus_state == port::CanState::Down) {
    own = dronecan::worse(own, dronecan::Health::Error);
    bits |= kStatusCanBusOff;
  }
  dronecan::NodeStatus ns;
  ns.uptime_sec = static_cast<std::uint32_t>((clock_.now_us() - start_us_) / 1000000u);
  ns.health = static_cast<std::uint8_t>(dronecan::worse(stack_health_, own));
  ns.mode = static_cast<std::uint8_t>(stack_mode_);
  ns.vendor_specific_status_code = bits;
  return ns;
}

ActuationError CarActuation::command(float throttle, float steering) {
  if (config_error_ != ActuationError::None) return config_error_;
  if (!std::isfinite(throttle) || !std::isfinite(steering)) {
    ++counters_.commands_rejected;
    return ActuationError::NotFinite;
  }
  if (std::fabs(throttle) > 1.0f || std::fabs(steering) > 1.0f) {
    ++counters_.commands_rejected;
    return ActuationError::OutOfRange;
  }
  throttle_ = throttle;
  steering_ = steering;
  commanded_at_ = clock_.now_us();
  have_command_ = true;
  return ActuationError::None;
}

bool CarActuation::send_frames(const port::CanFrame* frames, std::size_t n) {
  if (n == 0) {
    ++counters_.tx_failed;
    return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (bus_.send(frames[i]) != port::CanResult::Ok) {
      ++counters_.tx_failed;  // receivers drop the incomplete transfer
      return false;
    }
  }
  return true;
}

void CarActuation::send_period(port::Micros now) {
  const bool fresh = have_command_ && now - commanded_at_ <= config_.command_timeout_us;
  const float throttle = fresh ? throttle_ : 0.0f;
  const float steering = fresh ? steering_ : 0.0f;
  if (!fresh) ++counters_.neutral_periods;

  if (config_.drive == DriveBackend::Vesc) {
    const std::uint8_t id = config_.vesc_controller_id;
    Result<port::CanFrame, vesc::VescError> f = vesc::set_current(id, 0.0f, config_.vesc_rounding);
    if (fresh && config_.vesc_mode == VescDriveMode::Duty) {
      f = vesc::set_duty(id, throttle * config_.vesc_max_duty, config_.vesc_rounding);
    } else if (fresh && config_.vesc_mode == VescDriveMode::Current) {
      f = vesc::set_current(id, throttle * config_.vesc_max_current_a, config_.vesc_rounding);
    } else if (fresh && config_.vesc_mode == VescDriveMode::Rpm) {
      f = vesc::set_rpm(id, throttle * config_.vesc_max_erpm, config_.vesc_rounding);
    }
    if (f && send_frames(&f.value(), 1)) ++counters_.drive_frames;
  } else {
    dronecan::RawCommand raw;
    for (std::size_t i = 0; i <= config_.esc_index; ++i) {
      float v = i == config_.esc_index ? throttle * 8191.0f : 0.0f;
      v = v >= 0.0f ? v + 0.5f : v - 0.5f;  // nearest, ties away from zero; |v| <= 8191.5
      (void)raw.cmd.push_back(static_cast<std::int16_t>(v));
    }
    std::uint8_t payload[dronecan::RawCommand::kMaxPayload];
    port::CanFrame frames[dronecan::frames_for(dronecan::RawCommand::kMaxPayload)];
    const std::size_t n = raw.encode(payload, sizeof payload);
    const std::size_t k =
        raw_command_.encode(config_.node_id, payload, n, frames, sizeof frames / sizeof frames[0]);
    if (send_frames(frames, k)) counters_.drive_frames += static_cast<std::uint32_t>(k);
  }

  dronecan::ArrayCommand steer;
  (void)steer.commands.push_back(dronecan::ActuatorCommand{config_.steering_actuator_id,
                                                           dronecan::ActuatorCommand::kUnitless, steering});
  std::uint8_t payload[8];
  port::CanFrame frames[2];
  const std::size_t n = steer.encode(payload, sizeof payload);
  if (send_frames(frames, array_command_.encode(config_.node_id, payload, n, frames, 2))) {
    ++counters_.steering_transfers;
  }
}

void CarActuation::receive(port::Micros now) {
  port::CanFrame f;
  for (std::size_t i = 0; i < kMaxRxPerPoll && bus_.receive(f) == port::CanResult::Ok; ++i) {
    ++counters_.frames_received;
    if (config_.drive == DriveBackend::Vesc) {
      if (vesc_telemetry_.update(f, config_.vesc_controller_id)) {
        ++counters_.vesc_status_received;
        vesc_watch_.on_frame(now);
        continue;
      }
      const auto other = vesc::decode_status(f);
      if (other) {
        ++counters_.vesc_status_other_id;
        other_vesc_id_ = other.value().controller_id;
        continue;
      }
    }
    if (receiver_.accept(f, now, transfer_) != dronecan::Accept::Complete) continue;
    if (transfer_.meta.kind == dronecan::TransferKind::Request) {
      (void)node_info_.accept(transfer_.meta, node_status());
      continue;
    }
    dronecan::EscStatus s;
    if (dronecan::EscStatus::decode(transfer_.payload, transfer_.len, s) &&
        s.esc_index == config_.esc_index) {
      esc_status_ = s;
      ++counters_.esc_status_received;
    }
  }
}

void CarActuation::poll() {
  if (config_error_ != ActuationError::None) return;
  const port::Micros now = clock_.now_us();
  (void)vesc_watch_.update(now);  // first, so a GetNodeInfo answered below carries it
  receive(now);
  if (now >= next_command_) {
    send_period(now);
    next_command_ += config_.command_period_us;
    if (next_command_ <= now) next_command_ = now + config_.command_period_us;
  }
  if (now >= next_status_) {
    const dronecan::NodeStatus ns = node_status();
    std::uint8_t payload[dronecan::NodeStatus::kMaxPayload];
    port::CanFrame frame;
    const std::size_t n = ns.encode(payload, sizeof payload);
    if (send_frames(&frame, node_status_.encode(config_.node_id, payload, n, &frame, 1))) {
      ++counters_.node_status_sent;
    }
    next_status_ += config_.node_status_period_us;
    if (next_status_ <= now) next_status_ = now + config_.node_status_period_us;
  }
  node_info_.flush(bus_);  // after the commands: a long response never delays them
}

}  // namespace cella::drivers
