#include "sim_hybrid_car.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "cella/baselines/hybrid_astar.hpp"
#include "cella/voxel_ring.hpp"

namespace cella::bench {

namespace {

using baselines::HybridAStar;
using baselines::HybridAStarConfig;
using baselines::Pose2;
using sim::Vec3d;

class SimHybridCar final : public sim::LocalPlanner {
 public:
  SimHybridCar(const sim::Scenario& s, std::size_t budget)
      : s_(s), z_(float(s.scanner.mount_height)), search_(config(s, budget)) {
    MapParams params;
    params.max_range = float(s.scanner.range);
    map_ = std::make_unique<Map>();
    if (map_->configure(float(s.planner.map_resolution), params,
                        Vec3(float(s.start.x()), float(s.start.y()), z_)) != MapError::None)
      throw std::runtime_error(s.file + ": the map refuses planner.map_resolution / the scanner range");
  }

  void insert(const sim::PointBatch& b) override {
    // As the firmware's feed: the car's plane, and a ray without a return clears to max range.
    Vec3 o = b.origin.cast<float>();
    o.z() = z_;
    (void)map_->recentre(o);
    pts_.clear();
    for (std::size_t i = 0; i < b.end.size(); ++i) {
      Vec3 p = b.end[i].cast<float>();
      p.z() = z_;
      if (!b.hit[i]) p = o + (p - o) * 1.05f;
      pts_.push_back(p);
    }
    (void)map_->insert(o, pts_.data(), pts_.size());
  }

  sim::PlanReply plan(const sim::PlanRequest& r) override {
    sim::PlanReply out;
    out.has_car_command = true;
    out.yaw = r.yaw;
    out.setpoint = r.position;
    out.setpoint.z() = 0.0;
    const double dist = std::hypot(s_.goal.x() - r.position.x(), s_.goal.y() - r.position.y());
    if (dist < s_.goal_tolerance) {
      out.arrived = true;
      out.state = "arrived";
      return out;
    }
    const float radius = float(s_.car.radius + s_.planner.safety_margin);
    const HybridAStar::SegmentFree free = [&](const Pose2& a, const Pose2& b) {
      return map_->along(Vec3(float(a.x), float(a.y), z_), Vec3(float(b.x), float(b.y), z_), radius) !=
             Occupancy::Occupied;
    };
    const baselines::HybridPlan p =
        search_.plan(Pose2{r.position.x(), r.position.y(), r.yaw}, s_.goal.x(), s_.goal.y(), free);
    out.nodes = p.generated;
    if (p.path.empty()) {
      out.state = "hybrid/none";  // boxed in: stand still, try again next period
      return out;
    }
    out.car_speed = p.dir[0] * std::min(s_.car.max_speed, std::max(0.4, dist));
    out.car_steer = p.steer[0];
    out.setpoint = Vec3d(p.path[0].x, p.path[0].y, 0.0);
    out.state = p.reached_goal ? "hybrid/goal" : "hybrid/local";
    return out;
  }

  std::vector<Vec3d> learned_occupied() const override { return {}; }
  double learned_resolution() const override { return s_.planner.map_resolution; }

 private:
  using Map = VoxelRing<128, 128, 4>;  // the same window as the firmware's car map

  static HybridAStarConfig config(const sim::Scenario& s, std::size_t budget) {
    HybridAStarConfig c;
    c.step = s.planner.big_step;
    c.wheelbase = s.car.wheelbase;
    c.max_steer = s.car.max_steer_deg * M_PI / 180.0;
    c.steer_samples = 5;
    c.xy_bin = s.planner.grid;
    c.heading_bins = 16;
    c.budget = budget;
    c.goal_tolerance = s.goal_tolerance;
    c.horizon = s.scanner.range;
    c.collision_step = std::min(0.25, s.planner.map_resolution);
    return c;
  }

  const sim::Scenario& s_;
  float z_;
  HybridAStar search_;
  std::unique_ptr<Map> map_;
  std::vector<Vec3> pts_;
};

}  // namespace

std::unique_ptr<sim::LocalPlanner> make_sim_hybrid_car(const sim::Scenario& scenario, std::size_t budget) {
  return std::make_unique<SimHybridCar>(scenario, budget);
}

}  // namespace cella::bench
