#include "cella/sim/sim_car_can.hpp"

#include <cmath>

namespace cella::sim {
namespace dc = drivers::dronecan;

namespace {
std::int32_t be32(const std::uint8_t* p) {
  return static_cast<std::int32_t>((static_cast<std::uint32_t>(p[0]) << 24) |
                                   (static_cast<std::uint32_t>(p[1]) << 16) |
                                   (static_cast<std::uint32_t>(p[2]) << 8) | p[3]);
}
constexpr std::uint8_t kVescId = 1;
constexpr std::uint8_t kSteeringActuatorId = 1;  // AP_Periph's SERVO1, the driver's default
}  // namespace

SimCarCan::SimCarCan(port::CanBus& bus, const CarConfig& car, double erpm_at_max_speed,
                     double duty_at_max_speed)
    : bus_(bus),
      car_(car),
      erpm_at_max_(erpm_at_max_speed),
      duty_at_max_(duty_at_max_speed),
      types_{{dc::TransferKind::Message, dc::ArrayCommand::kId, dc::ArrayCommand::kSignature,
              static_cast<std::uint16_t>(dc::ArrayCommand::kMaxPayload)}},
      rx_(types_, 1, 20) {}

// FNV-1a over the id, format, length and data of each frame, in order.
void SimCarCan::add_to_hash(const port::CanFrame& f) {
  const std::uint8_t head[6] = {static_cast<std::uint8_t>(f.id),
                                static_cast<std::uint8_t>(f.id >> 8),
                                static_cast<std::uint8_t>(f.id >> 16),
                                static_cast<std::uint8_t>(f.id >> 24),
                                static_cast<std::uint8_t>(f.extended ? 1 : 0),
                                f.dlc};
  auto add = [&](std::uint8_t b) {
    hash_ ^= b;
    hash_ *= 16777619u;
  };
  for (std::uint8_t b : head) add(b);
  for (std::uint8_t i = 0; i < f.dlc && i < 8; ++i) add(f.data[i]);
  ++frames_;
}

void SimCarCan::poll(port::Micros now) {
  port::CanFrame f;
  while (bus_.receive(f) == port::CanResult::Ok) {
    add_to_hash(f);
    if (f.extended && (f.id & 0xFFu) == kVescId && f.dlc >= 4 && (f.id >> 8) <= 0xFFu) {
      const auto packet = static_cast<std::uint8_t>(f.id >> 8);
      const double v = be32(f.data);
      bool known = true;
      if (packet == 3) {  // SET_RPM, erpm
        cmd_.speed = v / erpm_at_max_ * car_.max_speed;
      } else if (packet == 0) {  // SET_DUTY, 1e5 per unit
        cmd_.speed = v / 1e5 / duty_at_max_ * car_.max_speed;
      } else if (packet == 1) {  // SET_CURRENT, mA: zero current coasts; treated as a stop demand
        cmd_.speed = v == 0 ? 0.0 : cmd_.speed;
      } else {
        known = false;
      }
      if (known) {
        ++counters_.vesc_commands;
        cmd_.max_decel = 0.0;  // driven again: the motor controller's own limits
        last_drive_us_ = now;
        driving_ = true;
        continue;
      }
    }
    dc::Transfer<64> t;
    if (rx_.accept(f, now, t) == dc::Accept::Complete) {
      dc::ArrayCommand a;
      if (t.meta.data_type_id == dc::ArrayCommand::kId && dc::ArrayCommand::decode(t.payload, t.len, a)) {
        for (const auto& c : a.commands) {
          if (c.actuator_id == kSteeringActuatorId && c.command_type == dc::ActuatorCommand::kUnitless) {
            const double u = std::fmax(-1.0, std::fmin(1.0, static_cast<double>(c.command_value)));
            cmd_.steer = u * car_.max_steer_deg * M_PI / 180.0;
            ++counters_.servo_commands;
          }
        }
      }
    } else {
      ++counters_.other_frames;
    }
  }
  // The VESC's own command timeout (app config timeout_msec, then timeout_brake_current).
  const auto timeout_us = static_cast<port::Micros>(car_.esc_timeout_s * 1e6);
  if (driving_ && now - last_drive_us_ > timeout_us) {
    cmd_.speed = 0.0;
    cmd_.max_decel = car_.esc_timeout_brake > 0.0 ? car_.esc_timeout_brake : car_.coast_decel;
    driving_ = false;
    ++counters_.timeouts;
  }
}

}  // namespace cella::sim
