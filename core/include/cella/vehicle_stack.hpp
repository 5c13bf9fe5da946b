// VehicleStack<Profile>: the one composition every entry point flies (the simulator, Monte
// Carlo and fault runs, cella_node on the TX2, the Cortex-M firmware, the benchmarks). It owns
// the profile's map and navigator and the per-period policy around them:
//
//   sense()   a batch of points from one sensor origin into the map; the window follows the
//             sensor; a car's points, origin and pose are projected onto its plane (plane_z)
//   update()  the vehicle's own volume is marked free in the map (no sensor sees it, nothing
//             else can be there; at the first pose the start spot: the take-off column,
//             start_clear_radius across and the body's height up to the take-off altitude), then
//             one navigator period; a requested goal is handed to the navigator as soon as it
//             has a pose, retried every period until accepted
//
// What the stack does not do is I/O: each platform's main reads its sensors and links and
// writes the setpoint out (drivers/vehicle_output.hpp turns the navigator's setpoint into the
// link's). The configuration's meaning is the same everywhere: body_radius is the vehicle's
// own radius, obstacles are inflated by body_radius + safety_margin, and only the body's own
// capsule must be known free for a committed segment (the margin may reach into Unknown).
//
// Memory: the map and the navigator live in the object (sizeof(VehicleStack) is the whole
// cost: static storage or one allocation at start-up). No heap, no exceptions.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "cella/car_search.hpp"
#include "cella/geometry.hpp"
#include "cella/mission.hpp"
#include "cella/navigator.hpp"
#include "cella/profiles.hpp"
#include "cella/result.hpp"
#include "cella/voxel_ring.hpp"

namespace cella {

/// Why VehicleStack::configure() refused a configuration.
enum class StackError : std::uint8_t {
  None = 0,
  BadMap = 1,        ///< the map refuses map_resolution / map (range, log-odds)
  BadNavigator = 2,  ///< the navigator refuses its limits
  BadGeometry = 3,   ///< a radius negative or not finite, or plane_z not finite
};

/// The navigator configuration of a profile's vehicle kind.
template <VehicleKind Kind>
using NavigatorConfigOf =
    std::conditional_t<Kind == VehicleKind::Uav, UavNavigatorConfig, CarNavigatorConfig>;

/// The tuning a vehicle's configuration file carries (cella_node's INI, a scenario's YAML),
/// with one meaning everywhere, in SI units; stack_config() turns it into a stack's Config.
struct VehicleSettings {
  float body_radius = 0.3f;    ///< m, the vehicle's own radius
  float safety_margin = 0.3f;  ///< m, added to body_radius for the inflation
  float map_resolution = 0.2f;
  float sensor_range = 8.0f;  ///< m, the map's max_range: longer rays clear free space and mark nothing
  float grid = 0.25f;         ///< m, the avoidance lattice (UAV) or primitive length (car)
  float big_step = 1.0f;      ///< m, the fast-mode step (UAV) or primitive length (car)
  int cell_size = 7;          ///< avoidance layers (UAV) or chained primitives (car)
  float avoidance_range = 3.0f;
  float goal_tolerance = 0.3f;
  float w1 = 1.0f, w2 = 0.6f;
  float max_speed = 1.0f;        ///< m/s (UAV: horizontal)
  float max_accel = 1.0f;        ///< m/s^2
  bool unknown_is_free = false;  ///< commit into Unknown (fully known maps only)
  /// Car: J per entry into a cell it was in, so it does not sweep to and fro before a gap (0:
  /// off). The UAV's dead ends are the escape's.
  float visit_weight = 0.2f;
  // UAV
  float max_yaw_rate = 1.5f;       ///< rad/s
  float view_half_angle = 0.75f;   ///< rad, half the depth camera's horizontal field
  std::uint16_t stall_steps = 40;  ///< steps without progress before the dead-end escape
  std::uint8_t escape_z_levels = 0;
  float takeoff_altitude = 0.0f;  ///< m (world z): a UAV on the ground climbs here first; 0: none
  // car
  float wheelbase = 0.33f;
  float max_steer = 0.45f;      ///< rad
  float max_steer_rate = 1.5f;  ///< rad/s
  float max_brake = 3.0f;       ///< m/s^2, what the car really brakes at
  float plane_z = 0.0f;         ///< m, the car's scan plane in the map frame
  // route guidance (profiles whose Guidance has it)
  bool route_guidance = true;  ///< false: the planner heads for the goal itself
  float guidance_cell = 0.0f;  ///< m, coarse cell edge; 0: body_radius + safety_margin (>= map_resolution)
};

/// The planner as published (profiles.hpp, kPaperRules): the sign follows each step's answer,
/// L is unsigned, no escape, no visit memory, no goal approach. O(1).
inline void apply_paper_rules(CellSearchConfig& c) {
  c.clear_steps_to_restore = 1;
  c.keep_side = false;
  c.approach_goal = false;
  c.escape_enabled = false;
  c.visit_weight = 0.0f;
}

/// The car planner as published: the sign follows each step's answer, no visit memory. O(1).
inline void apply_paper_rules(CarSearchConfig& c) {
  c.clear_steps_to_restore = 1;
  c.visit_weight = 0.0f;
}

template <class Profile>
class VehicleStack {
 public:
  using Map = typename Profile::Map;
  using Navigator = typename Profile::Navigator;
  using Search = typename Profile::Search;
  using NavigatorConfig = NavigatorConfigOf<Profile::kVehicle>;
  using Step = typename Navigator::Step;
  static constexpr bool kCar = Profile::kVehicle == VehicleKind::Car;

  struct Config {
    /// Limits and planner tuning. configure() sets its inflation (search.vehicle_radius), the
    /// known-free body (search.known_radius, UAV) and the stopping check's body (body_radius)
    /// from the two radii below, and the profile's kPlanar and kEscapeLookahead (a UAV's
    /// search.planar is forced on, escape_lookahead capped); every other field is used as given.
    NavigatorConfig navigator{};
    float body_radius = 0.3f;    ///< m, the vehicle's own radius
    float safety_margin = 0.3f;  ///< m, added to body_radius for the planner's inflation
    float map_resolution = 0.2f;
    MapParams map{};
    float plane_z = 0.0f;  ///< car: height of its plane (the scan plane) in the map frame
    /// m: the start spot's radius, kept clear before the vehicle starts (the take-off area,
    /// where the car is set down). At the first good pose the unknown voxels of a vertical
    /// cylinder become free (known ones stay as they are): this radius across, and from the
    /// body's height below the pose to the body's height above it (for a UAV on the ground, above
    /// the take-off altitude). A forward camera never sees the band just above and below the
    /// body: a point r above the course is in view only from r / tan(half vertical FOV) behind
    /// it (0.63 m for a 0.35 m body and a 58 degree field), so without the start spot the first
    /// step could never be known free. Nothing above or below that band is assumed: a climb or
    /// descent goes only into space the camera has seen. 0: twice body_radius (that distance for
    /// a vertical field of 53 degrees or more).
    float start_clear_radius = 0.0f;
  };

  /// What one update() did: the navigator's step, and what became of a requested goal.
  struct Update {
    Step step{};
    bool goal_accepted = false;              ///< the requested goal was accepted in this update
    GoalError goal_error = GoalError::None;  ///< why it was refused in this update (retried)
  };

  /// The start spot of `config` for a first pose at height `z` (m): the column marked free at
  /// that pose, `radius` across, from `below` under the pose to `above` over it.
  struct StartSpot {
    float radius = 0.0f;
    float below = 0.0f;
    float above = 0.0f;
  };
  /// O(1); the values configure() and update() use (a test or a scenario generator that must
  /// keep the spot clear reads them here).
  static StartSpot start_spot(const Config& config, float z) {
    StartSpot s;
    s.radius = (config.start_clear_radius > 0.0f ? config.start_clear_radius : 2.0f * config.body_radius) +
               0.87f * config.map_resolution;
    s.below = body_free_radius(config);
    float climb = 0.0f;  // a UAV on the ground: the column reaches the take-off altitude
    if constexpr (!kCar) climb = config.navigator.takeoff_altitude - z;
    s.above = s.below + (climb > 0.0f ? climb : 0.0f);
    return s;
  }
  /// The radius marked free around every pose (m): what must be known free around the vehicle
  /// (the body's capsule; a car's primitives need all of the inflation) plus half a voxel
  /// diagonal, since the queries count every voxel whose cube comes within their radius. O(1).
  static float body_free_radius(const Config& config) {
    return (kCar ? config.body_radius + config.safety_margin : config.body_radius) +
           0.87f * config.map_resolution;
  }

  /// The navigator's configuration as configure() hands it over: `config.navigator` with the
  /// inflation, the bodies and the profile's rules set from the rest of `config` (see Config).
  /// A benchmark that drives the navigator alone takes its configuration here. O(1).
  static NavigatorConfig navigator_config(const Config& config) {
    NavigatorConfig n = config.navigator;
    n.search.vehicle_radius = config.body_radius + config.safety_margin;
    n.body_radius = config.body_radius;
    n.guidance.vehicle_radius = n.search.vehicle_radius;
    if constexpr (!kCar) {
      n.search.known_radius = config.body_radius;
      n.search.planar = n.search.planar || Profile::kPlanar;
      if (n.search.planar) n.guidance.levels = 1;
      if (n.search.escape_lookahead == 0 || n.search.escape_lookahead > Profile::kEscapeLookahead) {
        n.search.escape_lookahead = Profile::kEscapeLookahead;
      }
    }
    if constexpr (kCar) {
      n.guidance.levels = 1;
      n.guidance.quadrants = false;
    }
    if constexpr (Profile::kPaperRules) apply_paper_rules(n.search);
    return n;
  }

  /// Takes the configuration, centres the map window on `centre` (all unknown) and resets the
  /// navigator (Idle, no goal). Everything is checked first: on error nothing changes (a
  /// running mission goes on). O(map size).
  StackError configure(const Config& config, const Vec3& centre) {
    if (!(config.body_radius >= 0.0f) || !(config.safety_margin >= 0.0f) || !(config.body_radius < 1.0e3f) ||
        !(config.safety_margin < 1.0e3f) || !std::isfinite(config.plane_z) || !all_finite(centre) ||
        !(config.start_clear_radius >= 0.0f) || !(config.start_clear_radius < 1.0e2f)) {
      return StackError::BadGeometry;
    }
    Config next = config;
    next.navigator = navigator_config(config);
    const NavigatorConfig& n = next.navigator;
    if (!Navigator::valid(n)) return StackError::BadNavigator;
    const Vec3 c = kCar ? Vec3(centre.x(), centre.y(), config.plane_z) : centre;
    if (map_.configure(config.map_resolution, config.map, c) != MapError::None) return StackError::BadMap;
    (void)nav_.configure(n);  // valid(n): cannot refuse
    cfg_ = next;
    body_free_radius_ = body_free_radius(config);
    started_ = false;
    goal_pending_ = false;
    return StackError::None;
  }

  /// Integrates `count` points seen from `origin` (map frame, ENU): the window first moves so
  /// that `origin` is at its centre. A car's origin and points are projected onto its plane
  /// (the points in place, so `points` is written). Cost: VoxelRing::recentre + insert.
  Result<InsertStats, MapError> sense(const Vec3& origin, Vec3* points, std::size_t count) {
    const Vec3 o = on_plane(origin);
    if constexpr (kCar) {
      if (points != nullptr) {
        for (std::size_t i = 0; i < count; ++i) points[i].z() = cfg_.plane_z;
      }
    }
    (void)map_.recentre(o);
    return map_.insert(o, points, count);
  }

  /// Asks for `goal` (ENU; a car's z is its plane's): handed to the navigator in the next
  /// update() with a good pose, and in every later one until it is accepted. O(1).
  void request_goal(const Vec3& goal) {
    goal_ = on_plane(goal);
    goal_pending_ = true;
  }

  /// Drops the goal (pending or accepted): the navigator goes Idle. O(1).
  void cancel(std::uint64_t now_us) {
    goal_pending_ = false;
    nav_.cancel(now_us);
  }

  /// One control period from the latest pose estimate at `now_us` (the caller's clock). Marks
  /// the body's volume free, runs the navigator and, with a goal pending, offers it (after a
  /// first good pose) and runs the navigator again at the same time so the goal's first plan
  /// is this period's. Cost: VoxelRing::mark_free (O((2 * body_free_radius / resolution)^3);
  /// at the first pose mark_free_column over the start spot) plus one or two navigator updates (each one
  /// planner step, Search::kMaxNodesPerStep, plus the stopping check's map queries). No heap.
  Update update(const PoseEstimate& pose, std::uint64_t now_us) {
    PoseEstimate p = pose;
    p.position = on_plane(pose.position);
    if (!started_ && all_finite(p.position)) {
      const StartSpot spot = start_spot(cfg_, p.position.z());
      (void)map_.mark_free_column(p.position, spot.radius, spot.below, spot.above);
      started_ = true;
    }
    (void)map_.mark_free(p.position, body_free_radius_);
    Update out;
    out.step = run(p, now_us);
    if (goal_pending_) {
      out.goal_error = offer_goal(now_us);
      if (out.goal_error == GoalError::None) {
        goal_pending_ = false;
        out.goal_accepted = true;
        out.step = run(p, now_us);
      }
    }
    return out;
  }

  [[nodiscard]] const Map& map() const { return map_; }
  [[nodiscard]] const Navigator& navigator() const { return nav_; }
  [[nodiscard]] const Config& config() const { return cfg_; }
  [[nodiscard]] bool goal_pending() const { return goal_pending_; }
  /// The radius marked free around the pose every update (m).
  [[nodiscard]] float body_free_radius() const { return body_free_radius_; }

 private:
  [[nodiscard]] Vec3 on_plane(const Vec3& p) const {
    if constexpr (kCar) return Vec3(p.x(), p.y(), cfg_.plane_z);
    return p;
  }

  Step run(const PoseEstimate& pose, std::uint64_t now_us) {
    if constexpr (kCar) return nav_.update(pose, PlanarSlice<Map>(map_), now_us);
    return nav_.update(pose, map_, now_us);
  }

  GoalError offer_goal(std::uint64_t now_us) {
    if constexpr (kCar) return nav_.set_goal(goal_, PlanarSlice<Map>(map_), now_us);
    return nav_.set_goal(goal_, map_, now_us);
  }

  Config cfg_{};
  Map map_{};
  Navigator nav_{};
  float body_free_radius_ = 0.0f;
  bool started_ = false;
  Vec3 goal_ = Vec3::Zero();
  bool goal_pending_ = false;
};

/// `settings` as the configuration of a VehicleStack<Profile> (Stack): the one mapping of the
/// configuration files' keys onto the stack, the navigator and the planner. O(1).
template <class Stack>
typename Stack::Config stack_config(const VehicleSettings& v) {
  typename Stack::Config sc;
  sc.body_radius = v.body_radius;
  sc.safety_margin = v.safety_margin;
  sc.map_resolution = v.map_resolution;
  sc.map.max_range = v.sensor_range;
  sc.plane_z = v.plane_z;
  auto& c = sc.navigator;
  c.search.avoidance_range = v.avoidance_range;
  c.search.goal_tolerance = v.goal_tolerance;
  c.search.w1 = v.w1;
  c.search.w2 = v.w2;
  c.search.commit_unknown = v.unknown_is_free;
  c.max_speed = v.max_speed;
  c.max_accel = v.max_accel;
  const float inflated = v.body_radius + v.safety_margin;
  c.guidance.enabled = v.route_guidance;
  c.guidance.cell =
      v.guidance_cell > 0.0f ? v.guidance_cell : (inflated > v.map_resolution ? inflated : v.map_resolution);
  c.guidance.refresh_radius = v.sensor_range;
  c.guidance.level_step = inflated;
  const auto layers =
      static_cast<std::uint8_t>(v.cell_size < 0 ? 0 : (v.cell_size > 255 ? 255 : v.cell_size));
  if constexpr (Stack::kCar) {
    c.search.wheelbase = v.wheelbase;
    c.search.max_steer = v.max_steer;
    c.search.step_length = v.grid;
    c.search.fast_length = v.big_step;
    c.search.layers = layers;
    c.search.visit_weight = v.visit_weight;
    c.max_brake = v.max_brake;
    c.max_steer_rate = v.max_steer_rate;
  } else {
    c.search.grid = v.grid;
    c.search.big_step = v.big_step;
    c.search.cell_size = layers;
    c.search.stall_steps = v.stall_steps;
    c.search.escape_z_levels = v.escape_z_levels;
    c.guidance.levels = 3;  // the stack keeps one for a planar UAV
    c.max_yaw_rate = v.max_yaw_rate;
    c.view_half_angle = v.view_half_angle;
    c.takeoff_altitude = v.takeoff_altitude;
  }
  return sc;
}

}  // namespace cella
