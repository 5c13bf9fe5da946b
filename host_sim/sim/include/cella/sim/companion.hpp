// The companion computer of a linked run (uav.link: mavlink, car.link: can): what flies the
// vehicle over the simulated serial link to the simulated PX4 (which reports the pose) and, for
// a car, drives its VESC and steering servo on the simulated CAN bus, with the sensor's frames
// as its point source. The simulator's own (make_companion) is the shared drivers::VehicleRuntime of the
// scenario's profile, the loop cella_node runs on the TX2; the node-path test puts cella_node's
// own loop in its place (RunOptions::companion) and compares the setpoint streams.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "cella/drivers/point_source.hpp"
#include "cella/drivers/vehicle_runtime.hpp"
#include "cella/port/can_bus.hpp"
#include "cella/port/clock.hpp"
#include "cella/port/serial_stream.hpp"
#include "cella/sim/scenario.hpp"
#include "cella/sim/sensors.hpp"

namespace cella::sim {

/// The simulated VESC's speed scale: electrical RPM at car.max_speed (its SET_RPM mode).
inline constexpr float kSimVescErpmAtMaxSpeed = 20000.0f;

/// The sensor's frames (depth camera, range scanner) as a point source: each frame as batches of at most
/// PointFeed::kMaxPoints points, as the UDP feed carries them. A ray that returned nothing is a
/// point past the sensor's range (it clears free space up to max_range and marks nothing).
class SensorPoints final : public drivers::PointSource {
 public:
  void push(const PointBatch& frame);
  Poll poll(drivers::PointBatchHeader& header, Vec3* points, std::size_t capacity) override;

 private:
  struct Batch {
    Vec3 origin;
    std::vector<Vec3> points;
  };
  std::deque<Batch> queue_;
  std::uint32_t sequence_ = 0;
};

/// The points a frame gives the map: hits where they are, misses 5 % past their ray's end.
void frame_points(const PointBatch& frame, std::vector<Vec3>& out);

/// What the companion is given: the simulator's clock, its end of the serial link, the camera.
struct CompanionLinks {
  port::Clock& clock;
  port::SerialStream& mavlink;
  drivers::PointSource& points;
  port::CanBus* can = nullptr;  ///< a car's bus to its ESC and servo (null: a UAV)
};

class Companion {
 public:
  virtual ~Companion() = default;
  /// Runs the companion's schedule until `end_us` on the simulator's clock.
  virtual void run_until_us(port::Micros end_us) = 0;
  /// Plan periods reported so far (each with a pose), and the last one's report.
  [[nodiscard]] virtual std::uint64_t plan_periods() const = 0;
  [[nodiscard]] virtual const drivers::PlanReport& last_plan() const = 0;
  /// Why the navigator refuses the goal it is offered (e.g. "inside an obstacle"); "" once it took it.
  [[nodiscard]] virtual std::string goal_refused() const { return {}; }
  /// Centres of the map's occupied voxels (for plots); empty when not known.
  [[nodiscard]] virtual std::vector<Vec3d> learned_occupied() const { return {}; }
  [[nodiscard]] virtual double learned_resolution() const { return 0.0; }
  /// Host microseconds of each plan period's stack update (empty when not measured).
  std::vector<double> plan_us;
};

using CompanionFactory = std::function<std::unique_ptr<Companion>(const Scenario&, const CompanionLinks&)>;

/// The scenario's profile's VehicleStack in the shared VehicleRuntime (the one cella_node runs),
/// with the scenario's settings; throws std::runtime_error when the stack refuses them.
std::unique_ptr<Companion> make_companion(const Scenario& s, const CompanionLinks& links);

}  // namespace cella::sim
