// The closed loop: world, sensors, pose estimate and vehicle (the simulated side) around the
// firmware's planning stack, on a virtual clock driven by core's fixed-rate Scheduler. A run
// is deterministic for (scenario, seed): only the plan_step_us timings vary.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cella/sim/companion.hpp"
#include "cella/sim/local_planner.hpp"
#include "cella/sim/scenario.hpp"

namespace cella::sim {

class FaultHooks;  // fault_hooks.hpp

struct TrajectorySample {
  double t = 0.0;
  Vec3d truth = Vec3d::Zero(), estimate = Vec3d::Zero(), setpoint = Vec3d::Zero();
  double yaw = 0.0, speed = 0.0;
  double clearance = 0.0;  ///< body clearance (centre distance minus radius), capped
  std::string state;
};

struct PlanTimes {
  double p50 = 0.0, p99 = 0.0, max = 0.0;  ///< host microseconds per planning step
};

struct RunResult {
  /// outcome: arrived, timeout, gave_up, or refused (the navigator never took the goal: the
  /// time limit passed with it refused, `refused_why` says why, e.g. "inside an obstacle")
  std::string name, vehicle, outcome;
  std::string refused_why;
  bool success = false;          ///< arrived with zero collisions
  int collisions = 0;            ///< separate contacts (free -> touching transitions)
  double min_clearance_m = 0.0;  ///< least body clearance seen (capped at clearance_cap)
  double path_length_m = 0.0, straight_line_m = 0.0, mission_time_s = 0.0;
  double final_error_m = 0.0;  ///< true distance to the goal at the end
  std::uint64_t nodes_evaluated = 0;
  PlanTimes plan_step_us;
  /// setpoints_sent: what reached the vehicle (linked runs: setpoints the simulated PX4 received,
  /// drive commands the simulated VESC received).
  std::uint64_t plan_steps = 0, setpoints_sent = 0, sensor_batches = 0, rays = 0;
  std::string mavlink_capture, can_capture;  ///< capture paths ("" when that link is not in the loop)
  /// A linked run's output as the vehicle received it: a UAV's drivers::SetpointHash of every
  /// setpoint the simulated PX4 received, a car's SimCarCan::frame_hash() of every CAN frame
  /// its actuators received; 0 for an in-process run.
  std::uint32_t setpoint_hash = 0;
  std::string planner;
  double wall_time_s = 0.0;
  std::vector<TrajectorySample> trajectory;
  std::vector<Vec3d> learned_occupied;
  double learned_resolution = 0.0;
};

struct RunOptions {
  std::string capture_dir;  ///< where link captures go ("" = none)
  double clearance_cap = 2.0;
  /// Replaces make_planner(scenario) when set (the benchmarks' baselines, e.g. hybrid A*).
  std::function<std::unique_ptr<LocalPlanner>(const Scenario&)> planner;
  FaultHooks* faults = nullptr;  ///< fault injection (host_sim/faults); null: none
  /// Replaces make_companion() in a linked UAV run (the node-path test flies cella_node's loop).
  CompanionFactory companion;
};

/// Runs the scenario to arrival, give-up or its time limit. Throws std::runtime_error when the
/// scenario's planner kind is not available.
RunResult run_scenario(const Scenario& scenario, std::uint64_t seed, const RunOptions& options);

}  // namespace cella::sim
