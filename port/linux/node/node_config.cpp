#include "node_config.hpp"

#include <array>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "cella/profiles.hpp"

namespace cella::node {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::string where(const IniFile& ini, int line) {
  return ini.name() + ":" + std::to_string(line) + ": ";
}

// Typed readers: each returns false (with `error` set) on a present but bad value, and leaves
// `out` at its default when the key is absent.
class Reader {
 public:
  Reader(IniFile& ini, ConfigError& error) : ini_(ini), error_(error) {}

  bool number(const char* section, const char* key, double lo, double hi, double& out) {
    auto* e = ini_.find(section, key);
    if (e == nullptr) return true;
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(e->value.c_str(), &end);
    if (e->value.empty() || *end != '\0' || errno != 0 || !std::isfinite(v)) {
      return fail(*e, section, key, "'" + e->value + "' is not a number");
    }
    if (v < lo || v > hi) {
      std::ostringstream msg;
      msg << v << " is out of range [" << lo << ", " << hi << "]";
      return fail(*e, section, key, msg.str());
    }
    out = v;
    return true;
  }

  template <class Int>
  bool integer(const char* section, const char* key, long long lo, long long hi, Int& out) {
    auto* e = ini_.find(section, key);
    if (e == nullptr) return true;
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(e->value.c_str(), &end, 0);
    if (e->value.empty() || *end != '\0' || errno != 0) {
      return fail(*e, section, key, "'" + e->value + "' is not an integer");
    }
    if (v < lo || v > hi) {
      return fail(
          *e, section, key,
          std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    out = static_cast<Int>(v);
    return true;
  }

  bool text(const char* section, const char* key, std::string& out) {
    auto* e = ini_.find(section, key);
    if (e != nullptr) out = e->value;
    return true;
  }

  template <class Enum>
  bool choice(const char* section, const char* key, const std::map<std::string, Enum>& names, Enum& out) {
    auto* e = ini_.find(section, key);
    if (e == nullptr) return true;
    const auto it = names.find(e->value);
    if (it == names.end()) {
      std::string options;
      for (const auto& [name, value] : names) options += (options.empty() ? "" : ", ") + name;
      return fail(*e, section, key, "'" + e->value + "' is not one of " + options);
    }
    out = it->second;
    return true;
  }

  bool fail(const IniFile::Entry& e, const char* section, const char* key, const std::string& why) {
    error_.message = where(ini_, e.line) + "[" + section + "] " + key + ": " + why;
    return false;
  }

 private:
  IniFile& ini_;
  ConfigError& error_;
};

// 64 hex digits into the 32-byte key; false (key untouched) for anything else. O(1).
bool parse_hex_key(const std::string& s, drivers::MavlinkSigningKey& key) {
  if (s.size() != 2 * sizeof key.bytes) return false;
  drivers::MavlinkSigningKey k;
  for (std::size_t i = 0; i < sizeof k.bytes; ++i) {
    const std::string pair = s.substr(2 * i, 2);
    if (!std::isxdigit(static_cast<unsigned char>(pair[0])) ||
        !std::isxdigit(static_cast<unsigned char>(pair[1])))
      return false;
    k.bytes[i] = static_cast<std::uint8_t>(std::stoul(pair, nullptr, 16));
  }
  key = k;
  return true;
}

}  // namespace

std::optional<IniFile> IniFile::load(const std::string& path, ConfigError& error) {
  std::ifstream in(path);
  if (!in) {
    error.message = path + ": cannot open the configuration file";
    return std::nullopt;
  }
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), path, error);
}

std::optional<IniFile> IniFile::parse(const std::string& text, const std::string& name, ConfigError& error) {
  IniFile ini;
  ini.name_ = name;
  std::istringstream in(text);
  std::string raw, section;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const auto hash = raw.find('#');
    const std::string s = trim(hash == std::string::npos ? raw : raw.substr(0, hash));
    if (s.empty()) continue;
    if (s.front() == '[') {
      if (s.back() != ']' || s.size() < 3) {
        error.message = where(ini, line) + "malformed section header '" + s + "'";
        return std::nullopt;
      }
      section = trim(s.substr(1, s.size() - 2));
      continue;
    }
    const auto eq = s.find('=');
    if (eq == std::string::npos) {
      error.message = where(ini, line) + "expected 'key = value', got '" + s + "'";
      return std::nullopt;
    }
    if (section.empty()) {
      error.message = where(ini, line) + "key outside any [section]";
      return std::nullopt;
    }
    const std::string key = trim(s.substr(0, eq));
    if (key.empty()) {
      error.message = where(ini, line) + "empty key";
      return std::nullopt;
    }
    auto& entries = ini.sections_[section];
    if (entries.count(key) != 0) {
      error.message = where(ini, line) + "[" + section + "] " + key + ": duplicate (first on line " +
                      std::to_string(entries[key].line) + ")";
      return std::nullopt;
    }
    entries[key] = Entry{trim(s.substr(eq + 1)), line, false};
  }
  return ini;
}

IniFile::Entry* IniFile::find(const std::string& section, const std::string& key) {
  auto s = sections_.find(section);
  if (s == sections_.end()) return nullptr;
  auto k = s->second.find(key);
  if (k == s->second.end()) return nullptr;
  k->second.used = true;
  return &k->second;
}

std::vector<std::string> IniFile::unused() const {
  std::vector<std::string> out;
  for (const auto& [section, entries] : sections_) {
    for (const auto& [key, e] : entries) {
      if (!e.used)
        out.push_back(name_ + ":" + std::to_string(e.line) + ": [" + section + "] " + key + ": unknown key");
    }
  }
  return out;
}

std::size_t max_cell_size(VehicleType vehicle) {
  return vehicle == VehicleType::Uav ? profile::Tx2Uav::Search::kMaxCellSize
                                     : profile::Tx2Car::Search::kMaxLayers;
}

std::optional<NodeConfig> load_node_config(IniFile& ini, ConfigError& error) {
  NodeConfig c;
  Reader r(ini, error);
  std::string allow, waypoints;
  const bool ok =
      r.number("node", "rate_hz", 1.0, 400.0, c.rate_hz) &&
      r.integer("node", "fifo_priority", 0, 99, c.fifo_priority) &&
      r.text("mavlink", "device", c.mavlink_device) &&
      r.integer("mavlink", "baud", 1200, 4000000, c.mavlink_baud) &&
      r.integer("mavlink", "system_id", 1, 255, c.system_id) &&
      r.integer("mavlink", "component_id", 1, 255, c.component_id) &&
      r.choice("mavlink", "autopilot",
               std::map<std::string, AutopilotProfile>{{"px4", AutopilotProfile::Px4},
                                                       {"ardupilot", AutopilotProfile::ArduPilot}},
               c.autopilot) &&
      r.text("mavlink", "signing_key", c.signing_key_hex) && r.text("can", "interface", c.can_interface) &&
      r.choice("can", "actuation",
               std::map<std::string, CarActuation>{{"vesc+dronecan", CarActuation::VescAndDroneCanServo},
                                                   {"dronecan", CarActuation::DroneCanBoth}},
               c.actuation) &&
      r.integer("can", "vesc_id", 0, 255, c.vesc_id) &&
      r.choice("can", "vesc_mode",
               std::map<std::string, drivers::VescDriveMode>{{"duty", drivers::VescDriveMode::Duty},
                                                             {"rpm", drivers::VescDriveMode::Rpm},
                                                             {"current", drivers::VescDriveMode::Current}},
               c.vesc_mode) &&
      r.number("can", "vesc_max_duty", 0.01, 0.95, c.vesc_max_duty) &&
      r.number("can", "vesc_max_erpm", 100.0, 200000.0, c.vesc_max_erpm) &&
      r.number("can", "vesc_max_current", 0.1, 200.0, c.vesc_max_current_a) &&
      r.integer("can", "servo_actuator_id", 1, 16, c.servo_actuator_id) &&
      r.integer("can", "node_id", 1, 125, c.dronecan_node_id) && r.text("points", "bind", c.points_bind) &&
      r.integer("points", "port", 1, 65535, c.points_port) && r.text("points", "allow_from", allow) &&
      r.choice("vehicle", "type",
               std::map<std::string, VehicleType>{{"uav", VehicleType::Uav}, {"car", VehicleType::Car}},
               c.vehicle) &&
      r.number("vehicle", "radius", 0.01, 5.0, c.radius_m) &&
      r.number("vehicle", "max_speed", 0.05, 30.0, c.max_speed_mps) &&
      r.number("vehicle", "max_accel", 0.05, 30.0, c.max_accel_mps2) &&
      r.number("vehicle", "max_yaw_rate", 0.05, 10.0, c.max_yaw_rate_rps) &&
      r.number("vehicle", "view_half_angle", 0.05, 3.15, c.view_half_angle_rad) &&
      r.number("vehicle", "wheelbase", 0.05, 5.0, c.wheelbase_m) &&
      r.number("vehicle", "max_steer", 0.01, 1.2, c.max_steer_rad) &&
      r.number("vehicle", "max_steer_rate", 0.01, 20.0, c.max_steer_rate_rps) &&
      r.number("vehicle", "max_brake", 0.1, 20.0, c.max_brake_mps2) &&
      r.number("map", "resolution", 0.05, 0.5, c.map_resolution_m) &&
      r.number("map", "max_range", 0.5, 50.0, c.map_max_range_m) &&
      r.number("map", "plane_z", -100.0, 100.0, c.map_plane_z_m) &&
      r.number("planner", "w1", 0.0, 100.0, c.w1) && r.number("planner", "w2", 0.0, 100.0, c.w2) &&
      r.number("planner", "big_step", 0.05, 10.0, c.big_step_m) &&
      r.number("planner", "grid", 0.05, 5.0, c.grid_m) &&
      r.number("planner", "avoidance_range", 0.1, 50.0, c.avoidance_range_m) &&
      r.number("planner", "goal_tolerance", 0.01, 10.0, c.goal_tolerance_m) &&
      r.number("planner", "safety_margin", 0.0, 5.0, c.safety_margin_m) &&
      r.integer("planner", "cell_size", 2, static_cast<int>(max_cell_size(c.vehicle)), c.cell_size) &&
      r.number("planner", "visit_weight", 0.0, 100.0, c.visit_weight) &&
      r.integer("planner", "stall_steps", 1, 60000, c.stall_steps) &&
      r.integer("planner", "escape_z_levels", 0, 8, c.escape_z_levels) &&
      r.choice("planner", "route_guidance", std::map<std::string, bool>{{"on", true}, {"off", false}},
               c.route_guidance) &&
      r.text("mission", "waypoints", waypoints) &&
      r.choice("mission", "source",
               std::map<std::string, NodeConfig::MissionSource>{
                   {"config", NodeConfig::MissionSource::Config},
                   {"autopilot", NodeConfig::MissionSource::Autopilot}},
               c.mission_source) &&
      r.number("mission", "takeoff_altitude", 0.0, 1e4, c.takeoff_altitude_m) &&
      r.number("mission", "give_up_after", 0.0, 3600.0, c.give_up_after_s) &&
      r.choice("mission", "end",
               std::map<std::string, drivers::MissionEnd>{{"hold", drivers::MissionEnd::Hold},
                                                          {"land", drivers::MissionEnd::Land},
                                                          {"rtl", drivers::MissionEnd::ReturnToLaunch},
                                                          {"disarm", drivers::MissionEnd::Disarm}},
               c.mission_end) &&
      r.number("goal", "x", -1e5, 1e5, c.goal_x) && r.number("goal", "y", -1e5, 1e5, c.goal_y) &&
      r.number("goal", "z", -1e4, 1e4, c.goal_z);
  if (!ok) return std::nullopt;

  if (c.give_up_after_s > 0.0 && c.give_up_after_s < 1.0) {
    error.message = where(ini, ini.find("mission", "give_up_after")->line) +
                    "[mission] give_up_after: 0 (never) or 1 .. 3600 s";
    return std::nullopt;
  }
  const bool from_autopilot = c.mission_source == NodeConfig::MissionSource::Autopilot;
  if (from_autopilot && ini.find("mission", "waypoints") != nullptr) {
    error.message = where(ini, ini.find("mission", "waypoints")->line) +
                    "[mission] waypoints: not with source = autopilot (the autopilot's mission is flown)";
    return std::nullopt;
  }
  const bool goal_given = ini.find("goal", "x") != nullptr && ini.find("goal", "y") != nullptr &&
                          ini.find("goal", "z") != nullptr;
  if (!goal_given && !from_autopilot) {
    error.message = ini.name() + ": [goal] x, y and z are required (or [mission] source = autopilot)";
    return std::nullopt;
  }
  c.goal_set = goal_given;
  const bool uav = c.vehicle == VehicleType::Uav;
  if (uav ? c.mission_end == drivers::MissionEnd::Disarm
          : c.mission_end == drivers::MissionEnd::Land ||
                c.mission_end == drivers::MissionEnd::ReturnToLaunch) {
    error.message = where(ini, ini.find("mission", "end")->line) + "[mission] end: " +
                    (uav ? "a uav ends with hold, land or rtl" : "a car ends with hold or disarm");
    return std::nullopt;
  }
  if (!uav && c.takeoff_altitude_m > 0.0) {
    error.message = where(ini, ini.find("mission", "takeoff_altitude")->line) +
                    "[mission] takeoff_altitude: only a uav takes off";
    return std::nullopt;
  }
  if (c.mavlink_device.empty() && c.can_interface.empty()) {
    error.message = ini.name() + ": nothing to drive: set [mavlink] device or [can] interface";
    return std::nullopt;
  }
  if (c.mavlink_device.empty()) {
    // The pose comes from the autopilot (LOCAL_POSITION_NED / ODOMETRY), for the car too.
    error.message = ini.name() + ": [mavlink] device: required for the vehicle's pose (type " +
                    (c.vehicle == VehicleType::Uav ? "uav" : "car") + ")";
    return std::nullopt;
  }
  if (!c.signing_key_hex.empty()) {
    drivers::MavlinkSigningKey key;
    if (!parse_hex_key(c.signing_key_hex, key)) {
      error.message = where(ini, ini.find("mavlink", "signing_key")->line) +
                      "[mavlink] signing_key: must be 64 hex digits";
      return std::nullopt;
    }
    c.signing_key = key;
  }
  if (ini.find("points", "allow_from") != nullptr) {
    c.points_allow_from.clear();
    std::istringstream list(allow);
    std::string item;
    while (std::getline(list, item, ',')) {
      if (!trim(item).empty()) c.points_allow_from.push_back(trim(item));
    }
  }
  if (ini.find("mission", "waypoints") != nullptr) {
    // "x, y, z; x, y, z; ..." (ENU, m), flown in order before [goal].
    const int line = ini.find("mission", "waypoints")->line;
    std::istringstream list(waypoints);
    std::string item;
    while (std::getline(list, item, ';')) {
      if (trim(item).empty()) continue;
      std::istringstream xyz(item);
      std::array<double, 3> w{};
      char comma1 = 0, comma2 = 0;
      std::string rest;
      if (!(xyz >> w[0] >> comma1 >> w[1] >> comma2 >> w[2]) || comma1 != ',' || comma2 != ',' ||
          (xyz >> rest) || !std::isfinite(w[0]) || !std::isfinite(w[1]) || !std::isfinite(w[2]) ||
          std::fabs(w[0]) > 1e5 || std::fabs(w[1]) > 1e5 || std::fabs(w[2]) > 1e4) {
        error.message = where(ini, line) + "[mission] waypoints: '" + trim(item) +
                        "' is not 'x, y, z' (m, ENU, within the [goal] limits)";
        return std::nullopt;
      }
      c.waypoints.push_back(w);
    }
    if (c.waypoints.size() + 1 > kMaxMissionWaypoints) {
      error.message = where(ini, line) + "[mission] waypoints: at most " +
                      std::to_string(kMaxMissionWaypoints - 1) + " (the goal is the mission's last)";
      return std::nullopt;
    }
  }
  const auto unknown = ini.unused();
  if (!unknown.empty()) {
    error.message = unknown.front();
    return std::nullopt;
  }
  return c;
}

std::optional<NodeConfig> load_node_config(const std::string& path, ConfigError& error) {
  auto ini = IniFile::load(path, error);
  if (!ini) return std::nullopt;
  return load_node_config(*ini, error);
}

}  // namespace cella::node
