#include "node_devices.hpp"

#include <ctime>

namespace cella::node {
namespace {

// Signature time (10 us units since 2015-01-01 UTC) at monotonic time 0, from the wall clock:
// signed frames must carry timestamps later than any the autopilot has seen.
std::uint64_t signing_epoch_units(port::Micros monotonic_now_us) {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  constexpr std::int64_t kEpoch2015 = 1420070400;
  const std::int64_t units = (static_cast<std::int64_t>(ts.tv_sec) - kEpoch2015) * 100000 +
                             ts.tv_nsec / 10000 - static_cast<std::int64_t>(monotonic_now_us / 10u);
  return units > 0 ? static_cast<std::uint64_t>(units) : 0u;
}

}  // namespace

drivers::OffboardConfig offboard_config(const NodeConfig& c, port::Clock& clock) {
  drivers::OffboardConfig oc;
  oc.profile = c.autopilot == AutopilotProfile::Px4 ? drivers::AutopilotProfile::Px4
               : c.vehicle == VehicleType::Uav      ? drivers::AutopilotProfile::ArduCopter
                                                    : drivers::AutopilotProfile::ArduRover;
  oc.sysid = c.system_id;
  oc.compid = c.component_id;
  oc.takeoff_altitude = static_cast<float>(c.takeoff_altitude_m);
  if (c.signing_key) {
    oc.signing_key = &*c.signing_key;  // the link keeps a copy
    oc.signing_epoch_units = signing_epoch_units(clock.now_us());
  }
  return oc;
}

drivers::CarActuationConfig actuation_config(const NodeConfig& c) {
  drivers::CarActuationConfig ac;
  ac.drive = c.actuation == CarActuation::VescAndDroneCanServo ? drivers::DriveBackend::Vesc
                                                               : drivers::DriveBackend::DroneCanEsc;
  ac.vesc_controller_id = c.vesc_id;
  ac.vesc_mode = c.vesc_mode;
  ac.vesc_max_duty = static_cast<float>(c.vesc_max_duty);
  ac.vesc_max_erpm = static_cast<float>(c.vesc_max_erpm);
  ac.vesc_max_current_a = static_cast<float>(c.vesc_max_current_a);
  ac.steering_actuator_id = c.servo_actuator_id;
  ac.node_id = c.dronecan_node_id;
  return ac;
}

const char* serial_error_text(port::linux_port::SerialOpenError e) {
  using E = port::linux_port::SerialOpenError;
  switch (e) {
    case E::None:
      return "ok";
    case E::UnsupportedBaud:
      return "unsupported baud rate";
    case E::OpenFailed:
      return "cannot open";
    case E::NotATerminal:
      return "not a serial device (tty)";
    case E::ConfigFailed:
      return "cannot set raw 8N1";
  }
  return "?";
}

const char* can_error_text(port::linux_port::CanOpenError e) {
  using E = port::linux_port::CanOpenError;
  switch (e) {
    case E::None:
      return "ok";
    case E::BadName:
      return "bad interface name";
    case E::TooManyFilters:
      return "too many filters";
    case E::SocketFailed:
      return "no SocketCAN in this kernel (can, can-raw modules)";
    case E::NoSuchDevice:
      return "no such interface";
    case E::SetupFailed:
      return "socket setup failed";
  }
  return "?";
}

}  // namespace cella::node
