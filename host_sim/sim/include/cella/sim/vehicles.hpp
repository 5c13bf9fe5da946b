// Simulated vehicles. UavModel: translational dynamics under a PX4-like cascaded position
// controller (position P + velocity feed-forward, limited as PX4 limits it -> velocity PID with
// D on the measured acceleration -> tilt-limited acceleration -> first-order thrust response).
// CarModel: a kinematic bicycle (rear axle reference) with steering angle, steering rate and
// acceleration limits. Both are deterministic (no randomness inside).
#pragma once

#include "cella/sim/scenario.hpp"

namespace cella::sim {

constexpr double kGravity = 9.80665;

/// What an offboard position setpoint carries (PX4 SET_POSITION_TARGET_LOCAL_NED, in ENU).
struct UavSetpoint {
  Vec3d position = Vec3d::Zero();
  Vec3d velocity = Vec3d::Zero();      ///< feed-forward
  Vec3d acceleration = Vec3d::Zero();  ///< feed-forward, added to the velocity controller's output
  double yaw = 0.0;
};

class UavModel {
 public:
  UavModel(const UavConfig& config, const Vec3d& start, double yaw);
  /// One control + integration step of dt. The controller closes the loop on `est_position`
  /// (what the flight controller believes); the true state integrates the response. O(1).
  void step(const UavSetpoint& sp, const Vec3d& est_position, double dt);
  /// The ground at `ground_z` carries the vehicle: it never sinks below it, and there it has no
  /// downward speed or acceleration. O(1).
  void ground_contact(double ground_z);
  /// On the ground with its motors idle: still where it is. O(1).
  void rest() { v_ = a_ = vel_int_ = Vec3d::Zero(); }
  [[nodiscard]] const Vec3d& position() const { return p_; }
  [[nodiscard]] const Vec3d& velocity() const { return v_; }
  [[nodiscard]] double yaw() const { return yaw_; }

 private:
  UavConfig c_;
  Vec3d p_, v_ = Vec3d::Zero(), a_ = Vec3d::Zero(), vel_int_ = Vec3d::Zero();
  double yaw_;
};

/// Speed and steering demand (what the VESC and the steering servo are asked for).
struct CarCommand {
  double speed = 0.0;  ///< m/s, negative reverses
  double steer = 0.0;  ///< front wheel angle, rad, positive turns left
  /// m/s^2 at most while slowing down; 0: the drive's own limit (car.max_accel). The VESC's
  /// timeout sets its brake (or, with the motor released, the rolling resistance) here.
  double max_decel = 0.0;
};

class CarModel {
 public:
  CarModel(const CarConfig& config, const Vec3d& start, double yaw);
  /// Rate-limits steering, acceleration-limits speed, integrates the bicycle. O(1).
  void step(const CarCommand& cmd, double dt);
  [[nodiscard]] Vec3d position() const { return {x_, y_, 0.0}; }
  [[nodiscard]] double yaw() const { return theta_; }
  [[nodiscard]] double speed() const { return v_; }
  [[nodiscard]] double steer() const { return delta_; }

 private:
  CarConfig c_;
  double x_, y_, theta_, v_ = 0.0, delta_ = 0.0;
};

/// Pure pursuit toward `target` from the believed pose: the car's low-level tracker of the
/// planner's setpoints. Reverses when the target lies well behind. O(1).
CarCommand pursue(const CarConfig& config, const Vec3d& est_position, double est_yaw, const Vec3d& target,
                  double speed_limit);

}  // namespace cella::sim
