// cella_node's configuration file: INI sections of `key = value` lines, `#` comments.
// Host code (TX2 Linux), so it may allocate at start-up; nothing here runs in the loop.
// The format, every key, its unit and default are documented in example.conf beside this file.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cella/drivers/car_actuation.hpp"
#include "cella/drivers/mavlink_signing.hpp"
#include "cella/drivers/offboard_link.hpp"

namespace cella::node {

/// A parse or validation error, naming file, line and key ("node.conf:12: [vehicle] radius: ...").
struct ConfigError {
  std::string message;
};

/// The raw INI file: section -> key -> (value, line). Later duplicates are errors.
class IniFile {
 public:
  /// Reads and tokenises `path`. Returns an error for unreadable files, lines that are not
  /// `[section]`, `key = value`, blank or comment, keys outside a section, and duplicates.
  static std::optional<IniFile> load(const std::string& path, ConfigError& error);
  static std::optional<IniFile> parse(const std::string& text, const std::string& name, ConfigError& error);

  struct Entry {
    std::string value;
    int line = 0;
    bool used = false;
  };
  /// The entry for section.key, marking it used; nullptr when absent.
  Entry* find(const std::string& section, const std::string& key);
  /// Entries never asked for: every one is a typo or an unsupported key.
  std::vector<std::string> unused() const;
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::map<std::string, std::map<std::string, Entry>> sections_;
};

enum class VehicleType : std::uint8_t { Uav, Car };
enum class AutopilotProfile : std::uint8_t { Px4, ArduPilot };
enum class CarActuation : std::uint8_t { VescAndDroneCanServo, DroneCanBoth };

/// A mission's waypoints at most, [goal] included (drivers::VehicleRuntime's capacity).
inline constexpr std::size_t kMaxMissionWaypoints = 16;

struct NodeConfig {
  // [node]
  double rate_hz = 50.0;   ///< planner / setpoint rate
  int fifo_priority = 50;  ///< SCHED_FIFO priority to ask for; 0: never ask (plain priority)
  // [mavlink]
  std::string mavlink_device;  ///< serial device to the flight controller; empty: none
  std::uint32_t mavlink_baud = 921600;
  std::uint8_t system_id = 1;
  std::uint8_t component_id = 191;  ///< MAV_COMP_ID_ONBOARD_COMPUTER
  AutopilotProfile autopilot = AutopilotProfile::Px4;
  std::string signing_key_hex;                            ///< 64 hex digits; empty: signing off
  std::optional<drivers::MavlinkSigningKey> signing_key;  ///< parsed from signing_key_hex
  // [can]
  std::string can_interface;  ///< SocketCAN interface to the ESC and servo; empty: none
  CarActuation actuation = CarActuation::VescAndDroneCanServo;
  std::uint8_t vesc_id = 1;
  drivers::VescDriveMode vesc_mode = drivers::VescDriveMode::Duty;  ///< what throttle 1 commands
  double vesc_max_duty = 0.3;                                       ///< duty at throttle 1 (vesc_mode = duty)
  double vesc_max_erpm = 20000.0;      ///< electrical RPM at throttle 1 (vesc_mode = rpm)
  double vesc_max_current_a = 20.0;    ///< motor current at throttle 1 (vesc_mode = current)
  std::uint8_t servo_actuator_id = 1;  ///< AP_Periph counts actuators from 1 (SERVO1)
  std::uint8_t dronecan_node_id = 100;
  // [points]
  std::string points_bind = "127.0.0.1";
  std::uint16_t points_port = 14660;
  std::vector<std::string> points_allow_from = {"127.0.0.1"};
  // [vehicle]
  VehicleType vehicle = VehicleType::Uav;
  double radius_m = 0.3;  ///< the vehicle's own radius; obstacles are inflated by radius + safety_margin
  double max_speed_mps = 2.0;
  double max_accel_mps2 = 2.0;
  double max_yaw_rate_rps = 1.0;
  double view_half_angle_rad = 0.75;  ///< UAV: half the depth sensor's horizontal FOV; >= pi: 360
  double wheelbase_m = 0.33;
  double max_steer_rad = 0.45;
  double max_steer_rate_rps = 1.5;  ///< car: rad/s the steering turns at
  double max_brake_mps2 = 3.0;      ///< car: m/s^2 it really brakes at
  // [map]
  double map_resolution_m = 0.1;  ///< voxel edge; the window is 256 x 256 x 64 voxels
  double map_max_range_m = 8.0;   ///< longer rays clear free space up to this and mark nothing
  double map_plane_z_m = 0.0;     ///< car: height of its scan plane in the map frame
  // [planner]
  double w1 = 1.0;
  double w2 = 0.5;
  double big_step_m = 1.0;
  double grid_m = 0.3;
  double avoidance_range_m = 3.0;
  double goal_tolerance_m = 0.3;
  double safety_margin_m = 0.3;  ///< added to [vehicle] radius for the planner's inflation
  int cell_size = 7;             ///< avoidance layers (2 .. the profile's capacity)
  double visit_weight = 0.2;     ///< car: J added per entry into a cell it was in (0: off)
  int stall_steps = 40;          ///< UAV: plan steps without progress before the dead-end escape
  int escape_z_levels = 0;       ///< UAV: escape lattice layers above and below the vehicle
  bool route_guidance = true;    ///< the profile's route guidance above Cell A* (off: comparisons)
  // [mission]
  /// config: [mission] waypoints then [goal]; autopilot: the autopilot's own mission, downloaded
  /// with the MAVLink mission protocol once it is up ([goal] and waypoints are not used then).
  enum class MissionSource : std::uint8_t { Config, Autopilot } mission_source = MissionSource::Config;
  std::vector<std::array<double, 3>> waypoints;                 ///< flown in order before [goal] (ENU, m)
  drivers::MissionEnd mission_end = drivers::MissionEnd::Hold;  ///< at the goal and on shutdown
  double give_up_after_s = 0.0;  ///< no progress for this long ends the mission (0: never)
  /// UAV starting on the ground: the altitude (m, ENU z above home) it takes off to (ArduCopter:
  /// NAV_TAKEOFF; PX4: the navigator's TakeOff climb in OFFBOARD). 0: it starts in the air.
  double takeoff_altitude_m = 0.0;
  // [goal] ENU, metres
  double goal_x = 0.0, goal_y = 0.0, goal_z = 0.0;
  bool goal_set = false;
};

/// The avoidance layers the vehicle's profile holds (profiles.hpp: tx2_uav, tx2_car): the
/// limit of [planner] cell_size.
std::size_t max_cell_size(VehicleType vehicle);

/// Parses and validates a configuration. Every value is range-checked; unknown keys, missing
/// required keys ([goal] x/y/z, at least one of [mavlink] device or [can] interface) and
/// out-of-range values are errors naming file, line and key.
std::optional<NodeConfig> load_node_config(IniFile& ini, ConfigError& error);
std::optional<NodeConfig> load_node_config(const std::string& path, ConfigError& error);

}  // namespace cella::node
