// Fuzzes cella_node's configuration reader (INI, port/linux/node/node_config) with arbitrary
// text: every input is either refused with a message naming the file, or accepted with every
// value inside the ranges the node relies on (finite, positive rates and limits, a 64-digit
// hex signing key or none, a mavlink device or a CAN interface).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "node_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  cella::node::ConfigError error;
  auto ini = cella::node::IniFile::parse(text, "fuzz.conf", error);
  if (!ini) {
    if (error.message.find("fuzz.conf") == std::string::npos) std::abort();
    return 0;
  }
  cella::node::ConfigError error2;
  const auto cfg = cella::node::load_node_config(*ini, error2);
  if (!cfg) {
    if (error2.message.find("fuzz.conf") == std::string::npos) std::abort();
    return 0;
  }
  const cella::node::NodeConfig& c = *cfg;
  for (double v :
       {c.rate_hz, c.radius_m, c.max_speed_mps, c.max_accel_mps2, c.max_yaw_rate_rps, c.wheelbase_m,
        c.max_steer_rad, c.big_step_m, c.grid_m, c.avoidance_range_m, c.goal_tolerance_m}) {
    if (!std::isfinite(v) || !(v > 0)) std::abort();
  }
  if (!std::isfinite(c.goal_x) || !std::isfinite(c.goal_y) || !std::isfinite(c.goal_z)) std::abort();
  if (!c.signing_key_hex.empty() && c.signing_key_hex.size() != 64) std::abort();
  if (c.mavlink_device.empty() && c.can_interface.empty()) std::abort();
  return 0;
}
