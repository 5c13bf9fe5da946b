// Fault injection hook points of the closed loop (run.hpp): host_sim/faults implements them
// to lose the pose, blind the sensor, take the CAN bus off, spray the serial line, switch the
// autopilot out of OFFBOARD or jump the clock. With RunOptions::faults null nothing changes.
#pragma once

#include "cella/port/sim/sim_can_bus.hpp"
#include "cella/port/sim/sim_serial_link.hpp"
#include "cella/sim/local_planner.hpp"
#include "cella/sim/sensors.hpp"

namespace cella::sim {

/// The simulated hardware a fault may act on; null when the run does not have it.
struct FaultTargets {
  port::sim::SimSerialLink<16384>* serial = nullptr;  ///< a: firmware side, b: autopilot side
  port::sim::SimCanBus<2, 64>* can = nullptr;         ///< node 0: firmware, node 1: actuators
};

class FaultHooks {
 public:
  virtual ~FaultHooks() = default;
  /// Before every firmware tick at simulated time t.
  virtual void on_tick(double /*t_s*/, const FaultTargets& /*targets*/) {}
  /// A sensor batch on its way to the firmware's map.
  virtual void on_batch(PointBatch& /*batch*/) {}
  /// The pose and time the firmware's planner is about to be given.
  virtual void on_plan_request(PlanRequest& /*request*/) {}
};

}  // namespace cella::sim
