// Scenario files (YAML): vehicle, start, goal, world, sensor, pose estimate, planner and
// vehicle parameters, seed. The format is documented in host_sim/README.md ("## Scenario format").
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "cella/sim/world.hpp"

namespace cella::sim {

/// A bad scenario: names the file, the 1-based line and the field (dotted path).
class ScenarioError : public std::runtime_error {
 public:
  ScenarioError(std::string file, int line, std::string field, const std::string& message);
  std::string file, field;
  int line;
};

enum class VehicleKind { Uav, Car };

/// A RealSense D435-class stereo depth camera by default: 320 x 240 rays over 87 x 58 degrees.
/// Depth noise is a stereo matcher's: a disparity error of `subpixel` pixels gives a depth
/// error sigma = z^2 * subpixel / (focal_px * baseline), focal_px = width / (2 tan(fov_h / 2)).
struct DepthCameraConfig {
  double fov_h_deg = 87.0, fov_v_deg = 58.0;  ///< full field of view
  int width = 320, height = 240;              ///< rays per frame (pixels)
  double range = 8.0;                         ///< returns beyond this are reported as free rays
  double rate_hz = 15.0;
  double subpixel = 0.08;  ///< stereo disparity error std, pixels
  double baseline = 0.05;  ///< stereo baseline, m
  /// Depth noise std at 1 m (grows with z^2); negative: the stereo model's (noise_at_1m()).
  double noise_std = -1.0;
  double dropout = 0.01;  ///< probability that a pixel has no depth
  [[nodiscard]] double focal_px() const;
  /// sigma at z = 1 m: noise_std when set, else subpixel / (focal_px * baseline).
  [[nodiscard]] double noise_at_1m() const;
};

struct RangeScannerConfig {
  int beams = 181;
  double fov_deg = 270.0;
  double range = 12.0;
  double rate_hz = 10.0;
  double noise_std = 0.02;  ///< range noise std, m
  double dropout = 0.0;
  double mount_height = 0.3;  ///< scan plane height above the ground, m
};

struct PoseEstimateConfig {
  double noise_std = 0.0;  ///< white position noise std, m
  double drift_std = 0.0;  ///< random-walk position drift, m per sqrt(s)
};

/// PX4-like cascaded position control (names follow PX4's MPC_* parameters).
struct UavConfig {
  double radius = 0.35;                                   ///< collision radius, m
  double max_speed_xy = 2.0;                              ///< MPC_XY_VEL_MAX
  double max_speed_up = 1.0;                              ///< MPC_Z_VEL_MAX_UP
  double max_speed_down = 1.0;                            ///< MPC_Z_VEL_MAX_DN
  double max_tilt_deg = 35.0;                             ///< MPC_TILTMAX_AIR
  double pos_gain_xy = 0.95, pos_gain_z = 1.0;            ///< MPC_XY_P, MPC_Z_P
  double vel_p_xy = 1.8, vel_i_xy = 0.4, vel_d_xy = 0.2;  ///< MPC_XY_VEL_*_ACC
  double vel_p_z = 4.0, vel_i_z = 2.0, vel_d_z = 0.0;     ///< MPC_Z_VEL_*_ACC
  double thrust_tau = 0.08;                               ///< attitude + thrust response time constant, s
  double drag = 0.15;                                     ///< linear drag, 1/s
  double max_yaw_rate = 1.5;  ///< rad/s, the navigator's yaw-rate limit (cella_node: [vehicle] max_yaw_rate)
  /// mavlink: setpoints go through the firmware's OffboardLink, a simulated serial link and the
  /// simulated PX4 (handshake included); direct: handed to the vehicle model in-process.
  std::string link = "mavlink";
};

/// Kinematic bicycle (rear axle reference) with actuator limits.
struct CarConfig {
  double radius = 0.4;     ///< collision radius, m
  double wheelbase = 0.5;  ///< m
  double max_steer_deg = 30.0;
  double max_steer_rate_deg = 180.0;  ///< deg/s
  double max_accel = 2.0;             ///< m/s^2, speeding up and braking
  double max_speed = 2.0;             ///< m/s
  /// The VESC's app configuration: timeout_msec (s here; VESC default 1000 ms) without a drive
  /// command, then timeout_brake_current, given here as the deceleration it brakes at (m/s^2,
  /// at most max_accel); 0, the VESC default, releases the motor and the car rolls to a stop
  /// at coast_decel.
  double esc_timeout_s = 1.0;
  double esc_timeout_brake = 0.0;
  double coast_decel = 0.5;  ///< m/s^2 rolling resistance with the motor released
  /// can: speed and steering go through the firmware's CarActuation on a simulated CAN bus to
  /// a simulated VESC and DroneCAN servo; mavlink: velocity setpoints through the firmware's
  /// OffboardLink to a simulated ArduRover (autopilot: ardupilot), which drives the car;
  /// direct: handed to the bicycle model in-process.
  std::string link = "can";
};

/// The sim's side of the planner: its rate and the Cell A* parameters it passes on.
struct PlannerConfig {
  std::string kind = "cell_astar";  ///< cell_astar (the vehicle stack) or direct (no avoidance, a reference)
  /// The vehicle stack's profile (core/include/cella/profiles.hpp): tx2_uav, mcu_uav or
  /// paper_uav (the planner as published) for a UAV, tx2_car or paper_car for a car. Empty in the file: the
  /// TX2 profile of the scenario's vehicle.
  std::string profile;
  double rate_hz = 10.0;
  double grid = 0.25;            ///< lattice spacing g, m
  double big_step = 1.0;         ///< fast-mode step, m
  int cell_size = 7;             ///< maximum layers in avoidance mode (at most the profile's capacity)
  double avoidance_range = 3.0;  ///< m
  double w1 = 1.0, w2 = 0.6;     ///< J = w1*H + s*w2*L
  double map_resolution = 0.2;   ///< VoxelRing voxel edge, m
  int stall_steps = 40;          ///< planning steps without progress before the dead-end escape
  /// Escape lattice layers above and below the vehicle (UAV). 0: the escape explores at the
  /// altitude it stalled at; the camera cannot see straight up or down, so climbing legs are
  /// slow to map and leave the vehicle far above the goal.
  int escape_z_levels = 0;
  double safety_margin = 0.3;  ///< added to the vehicle radius for the planner's inflation, m
  /// The car's visit memory: J added per entry into a cell it has been in (CarSearchConfig).
  double visit_weight = 0.2;
  double max_accel = 1.0;  ///< the navigator's setpoint acceleration limit, m/s^2
  /// Cell A*'s commit_unknown. false (the default, the documented policy): committed segments
  /// lie in known-free space; the vehicle's own volume is marked free every step and the UAV
  /// turns to look when it has no path. true: optimistic, Unknown counts as Free (PX4-Avoidance
  /// style); only for comparisons.
  bool unknown_is_free = false;
  /// The profile's route guidance (core/include/cella/route_guidance.hpp) above Cell A*. false:
  /// Cell A* heads for the goal itself, for comparisons; profiles without guidance ignore it.
  bool route_guidance = true;
};

/// A mission's waypoints at most, the goal included (drivers::VehicleRuntime's capacity).
inline constexpr std::size_t kMaxMissionWaypoints = 16;

struct Scenario {
  std::string file;  ///< path it was read from
  std::string name;
  VehicleKind vehicle = VehicleKind::Uav;
  std::uint64_t seed = 1;
  Vec3d start = Vec3d::Zero(), goal = Vec3d::Zero();
  double start_yaw = 0.0;       ///< rad, ENU
  double goal_tolerance = 0.3;  ///< m
  double time_limit = 300.0;    ///< simulated s before the run is a failure
  /// Waypoints flown in order before `goal` (the mission's last); cella_node: [mission]
  /// waypoints.
  std::vector<Vec3d> waypoints;
  /// At the goal: hold (stream the hold), land or rtl (a UAV: the autopilot lands it, the run
  /// ends once it disarmed), disarm (a car). cella_node: [mission] end.
  std::string mission_end = "hold";
  /// config: the companion is given `waypoints` and `goal`; autopilot (linked runs): they are
  /// the simulated autopilot's mission, which the companion downloads (cella_node: [mission]
  /// source).
  std::string mission_source = "config";
  /// s without progress toward the waypoint flown to before the planner gives up and the
  /// mission ends as mission_end says (linked runs; 0: never). cella_node: [mission] give_up_after.
  double give_up_after = 0.0;
  /// A ground station's go-to (linked runs): at `goto_time_s` (>= 0) the companion is sent to
  /// `goto_position`, which becomes the mission's end.
  double goto_time_s = -1.0;
  Vec3d goto_position = Vec3d::Zero();
  /// A UAV that starts on the ground at the start's x, y (z = 0), disarmed: the autopilot takes
  /// it off (ArduCopter: NAV_TAKEOFF; PX4: OFFBOARD with a climb setpoint) to the mission's
  /// altitude (its first waypoint's z). false: it hovers at the start. cella_node: [mission]
  /// takeoff_altitude.
  bool start_on_ground = false;
  /// The simulated flight controller: px4 (SimPx4) or ardupilot (SimArduPilot: ArduCopter for
  /// a UAV, ArduRover for a car on car.link: mavlink). cella_node: [mavlink] autopilot.
  std::string autopilot = "px4";
  double physics_hz = 200.0;
  World world;
  DepthCameraConfig camera;    ///< the UAV's sensor
  RangeScannerConfig scanner;  ///< the car's sensor
  PoseEstimateConfig estimate;
  UavConfig uav;
  CarConfig car;
  PlannerConfig planner;
};

/// Reads and checks a scenario; throws ScenarioError (file, line, field) on any mistake,
/// including unknown keys, and when the start or goal lies inside an obstacle (inflated by the
/// vehicle radius). Relative paths inside are relative to the scenario file's folder.
Scenario load_scenario(const std::string& path);

/// The same from text (`file` only names it in errors and anchors relative paths).
Scenario parse_scenario(const std::string& text, const std::string& file);

}  // namespace cella::sim
