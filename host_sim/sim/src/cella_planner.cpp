// The firmware's planning stack in the loop: cella::VoxelRing fed with the sensor batches and
// cella::UavNavigator / CarNavigator (Cell A*) on top, exactly as a target composes them.
#include <cmath>
#include <memory>
#include <stdexcept>

#include "cella/navigator.hpp"
#include "cella/sim/local_planner.hpp"
#include "cella/voxel_ring.hpp"

namespace cella::sim {
namespace {

using Map3 = VoxelRing<128, 128, 32>;  // 25.6 x 25.6 x 6.4 m at 0.2 m
using Map2 = VoxelRing<128, 128, 4>;   // the car's plane (a few voxels thick)

Vec3 f(const Vec3d& v) {
  return v.cast<float>();
}

const char* state_name(MissionState s) {
  switch (s) {
    case MissionState::Idle:
      return "idle";
    case MissionState::TakeOff:
      return "takeoff";
    case MissionState::Navigate:
      return "navigate";
    case MissionState::Arrived:
      return "arrived";
    case MissionState::Hold:
      return "hold";
  }
  return "?";
}

const char* mode_name(PlanMode m) {
  switch (m) {
    case PlanMode::Fast:
      return "fast";
    case PlanMode::Avoid:
      return "avoid";
    case PlanMode::Escape:
      return "escape";
    case PlanMode::Arrived:
      return "arrived";
    case PlanMode::NoPath:
      return "nopath";
  }
  return "?";
}

const char* goal_error_name(GoalError e) {
  switch (e) {
    case GoalError::None:
      return "none";
    case GoalError::NotFinite:
      return "not finite";
    case GoalError::NoPose:
      return "no pose";
    case GoalError::OutOfReach:
      return "out of reach";
    case GoalError::InsideObstacle:
      return "inside an obstacle";
    case GoalError::PlannerRejected:
      return "rejected by the planner";
  }
  return "?";
}

// The body volume marked free each step: the radius that must be known free plus half a voxel
// diagonal (the queries count every voxel whose cube comes within their radius).
float body_radius(float known_radius, const Scenario& s) {
  return known_radius + static_cast<float>(s.planner.map_resolution) * 0.87f;
}

// Shared: the map and the batch conversion. A ray that returned nothing is handed to the map
// as a point past its max_range, which clears free space up to max_range and marks nothing.
template <class Map>
class MapFeed {
 public:
  MapFeed(const Scenario& s, double sensor_range, const Vec3d& centre) {
    params_.max_range = static_cast<float>(sensor_range);
    map_ = std::make_unique<Map>();
    if (map_->configure(static_cast<float>(s.planner.map_resolution), params_, f(centre)) != MapError::None) {
      throw std::runtime_error(s.file + ": the map refuses planner.map_resolution / the sensor range");
    }
  }
  void insert(const PointBatch& b, float plane_z, bool planar) {
    pts_.clear();
    Vec3 o = f(b.origin);
    if (planar) o.z() = plane_z;
    (void)map_->recentre(o);
    for (std::size_t i = 0; i < b.end.size(); ++i) {
      Vec3 p = f(b.end[i]);
      if (planar) p.z() = plane_z;
      if (!b.hit[i]) p = o + (p - o) * 1.05f;
      pts_.push_back(p);
    }
    (void)map_->insert(o, pts_.data(), pts_.size());
  }
  // The vehicle's own volume: no sensor sees it, but nothing else can be there. Unknown voxels
  // within `radius` of the estimate become free (occupied ones stay), so the capsule queries
  // that start at the vehicle are not Unknown merely because the camera looks forward.
  void clear_body(const Vec3& position, float radius) { (void)map_->mark_free(position, radius); }
  std::vector<Vec3d> occupied() const {
    std::vector<Vec3d> out;
    const VoxelKey o = map_->window_origin();
    const double r = map_->resolution();
    for (std::int32_t z = 0; z < static_cast<std::int32_t>(Map::size_z()); ++z)
      for (std::int32_t y = 0; y < static_cast<std::int32_t>(Map::size_y()); ++y)
        for (std::int32_t x = 0; x < static_cast<std::int32_t>(Map::size_x()); ++x) {
          const VoxelKey k{o.x + x, o.y + y, o.z + z};
          if (map_->at_key(k) == Occupancy::Occupied) {
            out.emplace_back((k.x + 0.5) * r, (k.y + 0.5) * r, (k.z + 0.5) * r);
          }
        }
    return out;
  }
  const Map& map() const { return *map_; }
  Map& map() { return *map_; }

 private:
  MapParams params_;
  std::unique_ptr<Map> map_;
  std::vector<Vec3> pts_;
};

class UavCellAstar final : public LocalPlanner {
 public:
  explicit UavCellAstar(const Scenario& s) : s_(s), feed_(s, s.camera.range, s.start) {
    UavNavigatorConfig c;
    c.search.grid = static_cast<float>(s.planner.grid);
    c.search.big_step = static_cast<float>(s.planner.big_step);
    c.search.vehicle_radius = static_cast<float>(s.uav.radius + s.planner.safety_margin);
    c.search.avoidance_range = static_cast<float>(s.planner.avoidance_range);
    c.search.goal_tolerance = static_cast<float>(s.goal_tolerance);
    c.search.w1 = static_cast<float>(s.planner.w1);
    c.search.w2 = static_cast<float>(s.planner.w2);
    c.search.cell_size = static_cast<std::uint8_t>(s.planner.cell_size);
    c.search.commit_unknown = s.planner.unknown_is_free;
    c.search.known_radius = static_cast<float>(s.uav.radius);
    c.search.stall_steps = static_cast<std::uint16_t>(s.planner.stall_steps);
    c.search.escape_z_levels = static_cast<std::uint8_t>(s.planner.escape_z_levels);
    c.max_speed = static_cast<float>(s.uav.max_speed_xy);
    c.max_accel = static_cast<float>(s.planner.max_accel);
    c.max_yaw_rate = 1.5f;
    c.view_half_angle = static_cast<float>(s.camera.fov_h_deg * M_PI / 360.0);  // the depth camera's
    c.body_radius = static_cast<float>(s.uav.radius);
    body_radius_ = body_radius(c.search.known_radius, s);
    nav_ = std::make_unique<UavNavigator<CellSearch<15>>>();
    if (!nav_->configure(c))
      throw std::runtime_error(s.file + ": the navigator refuses the planner/uav limits");
  }
  void insert(const PointBatch& b) override { feed_.insert(b, 0.0f, false); }
  PlanReply plan(const PlanRequest& r) override {
    const cella::PoseEstimate pose{static_cast<std::uint64_t>(std::llround(r.time_s * 1e6)), f(r.position),
                                   static_cast<float>(r.yaw)};
    feed_.clear_body(pose.position, body_radius_);
    auto step = nav_->update(pose, feed_.map(), pose.stamp_us);
    if (!goal_set_) {
      const GoalError e = nav_->set_goal(f(s_.goal), feed_.map(), pose.stamp_us);
      if (e != GoalError::None)
        throw std::runtime_error(s_.file + ": the navigator refused the goal: " + goal_error_name(e));
      goal_set_ = true;
      step = nav_->update(pose, feed_.map(), pose.stamp_us);
    }
    PlanReply out;
    out.setpoint = step.setpoint.position.cast<double>();
    out.velocity = step.setpoint.velocity.cast<double>();
    out.acceleration = step.setpoint.acceleration.cast<double>();
    out.yaw = step.setpoint.yaw;
    out.arrived = step.state == MissionState::Arrived;
    out.nodes = step.planned ? step.plan.nodes_evaluated : 0;
    out.state = step.planned ? std::string(state_name(step.state)) + "/" + mode_name(step.plan.mode)
                             : std::string(state_name(step.state));
    return out;
  }
  std::vector<Vec3d> learned_occupied() const override { return feed_.occupied(); }
  double learned_resolution() const override { return s_.planner.map_resolution; }

 private:
  const Scenario& s_;
  MapFeed<Map3> feed_;
  float body_radius_ = 0.0f;
  std::unique_ptr<UavNavigator<CellSearch<15>>> nav_;
  bool goal_set_ = false;
};

class CarCellAstar final : public LocalPlanner {
 public:
  explicit CarCellAstar(const Scenario& s)
      : s_(s),
        z_(static_cast<float>(s.scanner.mount_height)),
        feed_(s, s.scanner.range, Vec3d(s.start.x(), s.start.y(), s.scanner.mount_height)) {
    CarNavigatorConfig c;
    c.search.wheelbase = static_cast<float>(s.car.wheelbase);
    c.search.max_steer = static_cast<float>(s.car.max_steer_deg * M_PI / 180.0);
    c.search.step_length = static_cast<float>(s.planner.grid);
    c.search.fast_length = static_cast<float>(s.planner.big_step);
    c.search.vehicle_radius = static_cast<float>(s.car.radius + s.planner.safety_margin);
    c.search.avoidance_range = static_cast<float>(s.planner.avoidance_range);
    c.search.goal_tolerance = static_cast<float>(s.goal_tolerance);
    c.search.w1 = static_cast<float>(s.planner.w1);
    c.search.w2 = static_cast<float>(s.planner.w2);
    c.search.layers = static_cast<std::uint8_t>(std::min(s.planner.cell_size, 8));
    c.search.commit_unknown = s.planner.unknown_is_free;
    c.search.visit_weight = static_cast<float>(s.planner.visit_weight);
    c.max_speed = static_cast<float>(s.car.max_speed);
    c.max_accel = static_cast<float>(s.car.max_accel);
    c.max_brake =
        static_cast<float>(s.car.max_accel);  // the bicycle model brakes no harder than it accelerates
    c.max_steer_rate = static_cast<float>(s.car.max_steer_rate_deg * M_PI / 180.0);
    c.body_radius = static_cast<float>(s.car.radius);
    body_radius_ = body_radius(c.search.vehicle_radius, s);
    nav_ = std::make_unique<CarNavigator<CarSearch<8, 7, 4096>>>();
    if (!nav_->configure(c))
      throw std::runtime_error(s.file + ": the navigator refuses the planner/car limits");
  }
  void insert(const PointBatch& b) override { feed_.insert(b, z_, true); }
  PlanReply plan(const PlanRequest& r) override {
    Vec3 p = f(r.position);
    p.z() = z_;
    const cella::PoseEstimate pose{static_cast<std::uint64_t>(std::llround(r.time_s * 1e6)), p,
                                   static_cast<float>(r.yaw)};
    feed_.clear_body(pose.position, body_radius_);
    auto step = nav_->update(pose, PlanarSlice<Map2>(feed_.map()), pose.stamp_us);
    if (!goal_set_) {
      Vec3 g = f(s_.goal);
      g.z() = z_;
      const GoalError e = nav_->set_goal(g, PlanarSlice<Map2>(feed_.map()), pose.stamp_us);
      if (e != GoalError::None)
        throw std::runtime_error(s_.file + ": the navigator refused the goal: " + goal_error_name(e));
      goal_set_ = true;
      step = nav_->update(pose, PlanarSlice<Map2>(feed_.map()), pose.stamp_us);
    }
    PlanReply out;
    out.car_speed = step.setpoint.speed;
    out.car_steer = step.setpoint.steer;
    out.has_car_command = true;
    out.setpoint =
        step.planned && !step.plan.path.empty() ? step.plan.path[0].position.cast<double>() : r.position;
    out.setpoint.z() = 0.0;
    out.yaw = r.yaw;
    out.arrived = step.state == MissionState::Arrived;
    out.nodes = step.planned ? step.plan.nodes_evaluated : 0;
    out.state = step.planned ? std::string(state_name(step.state)) + "/" + mode_name(step.plan.mode)
                             : std::string(state_name(step.state));
    return out;
  }
  std::vector<Vec3d> learned_occupied() const override {
    auto v = feed_.occupied();
    for (auto& p : v) p.z() = 0.0;
    return v;
  }
  double learned_resolution() const override { return s_.planner.map_resolution; }

 private:
  const Scenario& s_;
  float z_;
  MapFeed<Map2> feed_;
  float body_radius_ = 0.0f;
  std::unique_ptr<CarNavigator<CarSearch<8, 7, 4096>>> nav_;
  bool goal_set_ = false;
};

}  // namespace

std::unique_ptr<LocalPlanner> make_cell_astar(const Scenario& s) {
  if (s.vehicle == VehicleKind::Uav) return std::make_unique<UavCellAstar>(s);
  return std::make_unique<CarCellAstar>(s);
}

}  // namespace cella::sim
