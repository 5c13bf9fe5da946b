#include "cella/drivers/car_actuation.hpp"

#include <cmath>

namespace cella::drivers {

const dronecan::DataTypeEntry CarActuation::kRxTypes[1] = {
    {dronecan::TransferKind::Message, dronecan::EscStatus::kId, dronecan::EscStatus::kSignature,
     static_cast<std::uint16_t>(dronecan::EscStatus::kMaxPayload)},
};

namespace {
bool positive_finite(float v) {
  return std::isfinite(v) && v > 0.0f;
}
}  // namespace

ActuationError validate(const CarActuationConfig& c) {
  if (c.command_period_us == 0 || c.command_period_us > 50000) return ActuationError::BadConfig;
  if (c.command_timeout_us >= 1000000 || c.node_status_period_us == 0 || c.node_status_period_us > 1000000) {
    return ActuationError::BadConfig;
  }
  if (c.node_id == 0 || c.node_id > 127 || c.esc_index >= dronecan::RawCommand::kMaxCmds || c.priority > 31) {
    return ActuationError::BadConfig;
  }
  if (!positive_finite(c.vesc_max_duty) || c.vesc_max_duty > 1.0f || !positive_finite(c.vesc_max_current_a) ||
      !positive_finite(c.vesc_max_erpm)) {
    return ActuationError::BadConfig;
  }
  return ActuationError::None;
}

CarActuation::CarActuation(port::CanBus& bus, port::Clock& clock, const CarActuationConfig& config)
    : bus_(bus),
      clock_(clock),
      config_(config),
      config_error_(validate(config)),
      start_us_(clock.now_us()),
      receiver_(kRxTypes, 1, config.node_id) {
  raw_command_.priority = config.priority;
  array_command_.priority = config.priority;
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
    if (config_.drive == DriveBackend::Vesc && vesc_telemetry_.update(f, config_.vesc_controller_id)) {
      ++counters_.vesc_status_received;
      continue;
    }
    if (receiver_.accept(f, now, transfer_) == dronecan::Accept::Complete) {
      dronecan::EscStatus s;
      if (dronecan::EscStatus::decode(transfer_.payload, transfer_.len, s) &&
          s.esc_index == config_.esc_index) {
        esc_status_ = s;
        ++counters_.esc_status_received;
      }
    }
  }
}

void CarActuation::poll() {
  if (config_error_ != ActuationError::None) return;
  const port::Micros now = clock_.now_us();
  receive(now);
  if (now >= next_command_) {
    send_period(now);
    next_command_ += config_.command_period_us;
    if (next_command_ <= now) next_command_ = now + config_.command_period_us;
  }
  if (now >= next_status_) {
    dronecan::NodeStatus ns;
    ns.uptime_sec = static_cast<std::uint32_t>((now - start_us_) / 1000000u);
    std::uint8_t payload[dronecan::NodeStatus::kMaxPayload];
    port::CanFrame frame;
    const std::size_t n = ns.encode(payload, sizeof payload);
    if (send_frames(&frame, node_status_.encode(config_.node_id, payload, n, &frame, 1))) {
      ++counters_.node_status_sent;
    }
    next_status_ += config_.node_status_period_us;
    if (next_status_ <= now) next_status_ = now + config_.node_status_period_us;
  }
}

}  // namespace cella::drivers
