// What the closed loop asks of the firmware's planning stack (map + navigator): take sensor
// batches, give the next setpoint. The real one wraps cella::VoxelRing and the Navigator;
// DirectPlanner flies straight at the goal with no map at all: a reference that shows what
// happens without avoidance (it collides), not a planner.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cella/mission.hpp"
#include "cella/planner_base.hpp"
#include "cella/sim/scenario.hpp"
#include "cella/sim/sensors.hpp"

namespace cella::sim {

struct PlanRequest {
  Vec3d position = Vec3d::Zero();  ///< the estimate
  double yaw = 0.0;
  double time_s = 0.0;
};

struct PlanReply {
  Vec3d setpoint = Vec3d::Zero();
  Vec3d velocity = Vec3d::Zero();      ///< feed-forward (UAV)
  Vec3d acceleration = Vec3d::Zero();  ///< feed-forward (UAV)
  double yaw = 0.0;                    ///< heading to hold, rad ENU
  bool has_car_command = false;        ///< the car's speed and steering come from the navigator
  double car_speed = 0.0, car_steer = 0.0;
  bool arrived = false;
  bool gave_up = false;  ///< no way forward: the run fails
  /// The goal is still offered: the navigator refused it this period (why, e.g. "inside an obstacle").
  std::string goal_refused;
  std::uint64_t nodes = 0;  ///< nodes evaluated by this step
  std::string state;        ///< the navigator's state, for the trajectory log
};

class LocalPlanner {
 public:
  virtual ~LocalPlanner() = default;
  /// Feeds one sensor batch into the map.
  virtual void insert(const PointBatch& batch) = 0;
  /// One planning period.
  virtual PlanReply plan(const PlanRequest& request) = 0;
  /// Centres of the voxels the map holds as occupied (for plots); empty when there is no map.
  virtual std::vector<Vec3d> learned_occupied() const = 0;
  virtual double learned_resolution() const = 0;
};

class DirectPlanner final : public LocalPlanner {
 public:
  explicit DirectPlanner(const Scenario& s)
      : goal_(s.goal), step_(s.planner.big_step), tol_(s.goal_tolerance) {}
  void insert(const PointBatch&) override {}
  PlanReply plan(const PlanRequest& r) override;
  std::vector<Vec3d> learned_occupied() const override { return {}; }
  double learned_resolution() const override { return 0.0; }

 private:
  Vec3d goal_;
  double step_, tol_;
};

/// The trajectory log's state: "navigate/avoid" (state/mode when the planner ran) or "hold".
std::string plan_state_text(MissionState state, bool planned, PlanMode mode);

/// The start spot the scenario's stack marks free at its first pose (VehicleStack::start_spot):
/// a vertical cylinder around the start, `radius` across, `below` under it to `above` over it,
/// m. A world must keep it clear, as an operator keeps the take-off area clear.
struct StartSpot {
  double radius = 0.0, below = 0.0, above = 0.0;
};
StartSpot start_spot(const Scenario& s);

/// The firmware's stack: VoxelRing + UavNavigator<CellSearch> or CarNavigator<CarSearch>.
std::unique_ptr<LocalPlanner> make_cell_astar(const Scenario& s);

/// The planner the scenario asks for (planner.kind). Throws std::runtime_error when the kind is
/// not available in this build.
std::unique_ptr<LocalPlanner> make_planner(const Scenario& s);

}  // namespace cella::sim
