// What cella_node's configuration makes of its devices, in one place for the daemon's loop
// (node_loop.cpp) and the bring-up check (bring_up_check.cpp): the offboard link's and the car
// actuation's settings, and the devices' open errors as text. Host code (TX2 Linux).
#pragma once

#include <cstdint>

#include "cella/drivers/car_actuation.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/port/clock.hpp"
#include "cella/port/linux/socket_can.hpp"
#include "cella/port/linux/termios_serial.hpp"
#include "node_config.hpp"

namespace cella::node {

/// The OffboardLink settings of `config` ([mavlink], [vehicle] type). With a signing key, the
/// signature time starts from the wall clock (the link copies the key). O(1).
drivers::OffboardConfig offboard_config(const NodeConfig& config, port::Clock& clock);

/// The CarActuation settings of `config` ([can]). O(1).
drivers::CarActuationConfig actuation_config(const NodeConfig& config);

/// The open errors of the serial port and the CAN interface, as a user reads them. O(1).
const char* serial_error_text(port::linux_port::SerialOpenError e);
const char* can_error_text(port::linux_port::CanOpenError e);

}  // namespace cella::node
