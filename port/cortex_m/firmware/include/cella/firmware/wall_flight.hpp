// The firmware's built-in scenario: the paper's wall test (Hao et al., fig. 6; the same wall,
// start, goal, planner tuning and vehicle lag as tests/planner/scenario.hpp), flown by the
// mcu_uav profile's VehicleStack (profiles.hpp). Every period the vehicle's simulated range fan
// scans the compiled-in BoxWorld into the stack's map, the stack plans, and the simulated
// vehicle moves 35 % of the way to the position setpoint.
//
// Time is logical (period k is at 1 s + k * 50 ms), never read from a clock, so the setpoint
// sequence depends only on the code and the float arithmetic: the host, the TX2 and both
// Cortex-M boards run this same header and must produce the same bits. The firmware drives
// step() from its scheduler; a late or skipped scheduler tick delays a period but never
// changes what it computes.
//
// No heap; sizeof(WallFlight) is the whole cost (about 80 KB: place it in static storage).
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/firmware/box_world.hpp"
#include "cella/navigator.hpp"
#include "cella/profiles.hpp"
#include "cella/vehicle_stack.hpp"
#include "cella/voxel_ring.hpp"

namespace cella::firmware {

/// What one control period produced.
struct FlightStep {
  UavSetpoint setpoint{};
  MissionState state = MissionState::Idle;
  bool planned = false;
  PlanMode mode = PlanMode::NoPath;
  std::uint16_t nodes_evaluated = 0;
  std::uint16_t map_queries = 0;  ///< the planner's and the stopping check's map queries this period
  std::uint32_t time_ms = 0;      ///< logical time of the period
};

class WallFlight {
 public:
  using Profile = profile::McuUav;
  using Stack = VehicleStack<Profile>;
  using Map = Stack::Map;
  using Search = Stack::Search;
  using Nav = Stack::Navigator;
  using Fan = RangeFan<72, 9>;
  using World = BoxWorld<4>;

  static constexpr std::uint64_t kPeriodUs = 50000;  ///< 20 Hz control
  static constexpr std::uint32_t kSenseEvery = 2;    ///< the fan scans at 10 Hz
  static constexpr std::uint32_t kMaxSteps = 1200;   ///< 60 s; the flight takes about 15 s
  static constexpr float kResolution = 0.2f;         ///< m per voxel: 12.8 x 12.8 x 1.6 m window
  static constexpr float kVehicleLag = 0.35f;        ///< share of the setpoint error closed per period
  static constexpr float kGoalTolerance = 0.2f;      ///< the planner's (CellSearchConfig default)
  static constexpr float kFanRange = 4.0f;           ///< m, the range fan's reach

  static Vec3 start() { return Vec3(0.0f, 0.0f, 2.5f); }
  static Vec3 goal() { return Vec3(7.0f, 0.0f, 2.5f); }

  /// The wall between start and goal: 0.4 m thick, 4 m wide, full height.
  static void build_world(World& w) {
    w.clear();
    (void)w.add_box(Vec3(3.3f, -2.0f, -1.0f), Vec3(3.7f, 2.0f, 6.0f));
  }

  /// The stack's configuration: the planner and shaping limits of tests/planner's
  /// scenario_uav_config() (an inflation of 0.35 m); the mcu_uav profile makes it planar with
  /// a short escape look-ahead.
  static Stack::Config stack_config() {
    Stack::Config sc;
    sc.body_radius = 0.2f;
    sc.safety_margin = 0.15f;
    sc.map_resolution = kResolution;
    sc.map.max_range = kFanRange;
    UavNavigatorConfig& c = sc.navigator;
    c.search.grid = 0.3f;
    c.search.big_step = 0.6f;
    c.search.goal_tolerance = kGoalTolerance;
    c.max_speed = 1.0f;
    c.max_accel = 1.5f;
    c.max_yaw_rate = 1.0f;
    return sc;
  }

  /// Builds the world, configures map, fan and navigator at the start pose, takes the first
  /// scan and sets the goal. False if any part refused (nothing flies then). O(map size).
  bool begin() {
    build_world(world_);
    fan_.configure(kFanRange, 1.3f);
    if (stack_.configure(stack_config(), start()) != StackError::None) return false;
    position_ = start();
    steps_ = 0;
    arrived_ = false;
    min_clearance_ = world_.clearance(position_, 2.0f);
    scan();
    const std::uint64_t now = time_us();
    stack_.request_goal(goal());
    return stack_.update(pose(now), now).goal_accepted;
  }

  /// Sensing part of a period: on every kSenseEvery-th period the map follows the vehicle and
  /// takes one scan. Cost: O(rays * boxes) + the VoxelRing insert (O(voxels traversed)).
  void sense() {
    if (steps_ % kSenseEvery == 0) scan();
  }

  /// Planning part of a period: one navigator update at this period's logical time. Cost: one
  /// planner step (Search::kMaxNodesPerStep) plus O(path).
  FlightStep plan() {
    const std::uint64_t now = time_us() + kPeriodUs;
    const auto s = stack_.update(pose(now), now).step;
    FlightStep out;
    out.setpoint = s.setpoint;
    out.state = s.state;
    out.planned = s.planned;
    out.mode = s.plan.mode;
    out.nodes_evaluated = s.plan.nodes_evaluated;
    out.map_queries = static_cast<std::uint16_t>(s.plan.map_queries + s.guard_queries);
    out.time_ms = static_cast<std::uint32_t>(now / 1000u);
    return out;
  }

  /// Vehicle part of a period: the simulated vehicle follows the setpoint; ends the period.
  /// O(boxes).
  void move(const FlightStep& s) {
    position_ += (s.setpoint.position - position_) * kVehicleLag;
    const float c = world_.clearance(position_, 2.0f);
    if (c < min_clearance_) min_clearance_ = c;
    ++steps_;
    if (s.state == MissionState::Arrived) arrived_ = true;
  }

  /// One whole period (sense, plan, move).
  FlightStep step() {
    sense();
    const FlightStep s = plan();
    move(s);
    return s;
  }

  [[nodiscard]] bool finished() const { return arrived_ || steps_ >= kMaxSteps; }
  [[nodiscard]] bool arrived() const { return arrived_; }
  [[nodiscard]] std::uint32_t steps() const { return steps_; }
  [[nodiscard]] const Vec3& position() const { return position_; }
  /// Smallest distance of the simulated vehicle to the wall so far (the collision oracle).
  [[nodiscard]] float min_clearance() const { return min_clearance_; }
  [[nodiscard]] const InsertStats& last_insert() const { return last_insert_; }
  [[nodiscard]] const Map& map() const { return stack_.map(); }
  [[nodiscard]] const Nav& navigator() const { return stack_.navigator(); }

 private:
  [[nodiscard]] std::uint64_t time_us() const { return 1000000u + kPeriodUs * steps_; }
  [[nodiscard]] PoseEstimate pose(std::uint64_t now) const {
    PoseEstimate p;
    p.stamp_us = now;
    p.position = position_;
    return p;
  }
  void scan() {
    const std::size_t n = fan_.scan(world_, position_, points_);
    const auto r = stack_.sense(position_, points_, n);
    if (r) last_insert_ = r.value();
  }

  World world_;
  Fan fan_;
  Stack stack_;
  Vec3 points_[Fan::kRays] = {};
  Vec3 position_ = Vec3::Zero();
  std::uint32_t steps_ = 0;
  bool arrived_ = false;
  float min_clearance_ = 0.0f;
  InsertStats last_insert_{};
};

}  // namespace cella::firmware
