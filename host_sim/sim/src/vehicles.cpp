#include "cella/sim/vehicles.hpp"

#include <algorithm>
#include <cmath>

namespace cella::sim {
namespace {
double wrap_pi(double a) {
  while (a > M_PI) a -= 2.0 * M_PI;
  while (a < -M_PI) a += 2.0 * M_PI;
  return a;
}
Vec3d limit_xy(Vec3d v, double max_xy) {
  const double n = v.head<2>().norm();
  if (n > max_xy) v.head<2>() *= max_xy / n;
  return v;
}

// PX4's ControlMath::constrainXY: v0 (the position term) has priority; as much of v1 (the
// feed-forward) is added as keeps the sum within `max`.
Vec3d constrain_xy(const Vec3d& v0, const Vec3d& v1, double max) {
  const Eigen::Vector2d a = v0.head<2>(), b = v1.head<2>();
  Eigen::Vector2d out = a + b;
  if (out.norm() > max) {
    if (a.norm() >= max || (b - a).norm() < 1e-3) {
      out = a.normalized() * max;
    } else if (a.norm() < 1e-3) {
      out = b.normalized() * max;
    } else {
      const Eigen::Vector2d u = b.normalized();
      const double m = u.dot(a), c = a.dot(a) - max * max;
      out = a + u * (-m + std::sqrt(m * m - c));
    }
  }
  return {out.x(), out.y(), 0.0};
}

}  // namespace

UavModel::UavModel(const UavConfig& config, const Vec3d& start, double yaw)
    : c_(config), p_(start), yaw_(yaw) {}

void UavModel::step(const UavSetpoint& sp, const Vec3d& est_position, double dt) {
  // Position loop (P) with feed-forward, limited as PX4's PositionControl::_positionControl
  // does: horizontally to MPC_XY_VEL_MAX with the position term first, vertically per side.
  const Vec3d est_err = sp.position - est_position;
  const Vec3d vel_pos(c_.pos_gain_xy * est_err.x(), c_.pos_gain_xy * est_err.y(),
                      c_.pos_gain_z * est_err.z());
  Vec3d vel_sp = constrain_xy(vel_pos, sp.velocity, c_.max_speed_xy);
  vel_sp.z() = std::clamp(vel_pos.z() + sp.velocity.z(), -c_.max_speed_down, c_.max_speed_up);

  // Velocity loop as PX4's _velocityControl: P and I on the error, D on the measured
  // acceleration; acceleration limited by the tilt and thrust margins.
  Vec3d vel_err = vel_sp - v_;
  const Vec3d vel_dot = a_ - c_.drag * v_;  // what the estimator's acceleration shows
  Vec3d acc_sp(c_.vel_p_xy * vel_err.x() + vel_int_.x() - c_.vel_d_xy * vel_dot.x(),
               c_.vel_p_xy * vel_err.y() + vel_int_.y() - c_.vel_d_xy * vel_dot.y(),
               c_.vel_p_z * vel_err.z() + vel_int_.z() - c_.vel_d_z * vel_dot.z());
  acc_sp += sp.acceleration;  // the setpoint's acceleration feed-forward
  const double max_xy = kGravity * std::tan(c_.max_tilt_deg * M_PI / 180.0);
  const Vec3d unclamped = acc_sp;
  acc_sp = limit_xy(acc_sp, max_xy);
  acc_sp.z() = std::clamp(acc_sp.z(), -0.7 * kGravity, 0.7 * kGravity);
  // Anti-windup: horizontally PX4's tracking anti-windup (the integrator is driven back by
  // 2 / P times what the saturation cut off); vertically no integration while saturated.
  vel_err.head<2>() -= (2.0 / c_.vel_p_xy) * (unclamped - acc_sp).head<2>();
  if (std::abs(acc_sp.z() - unclamped.z()) > 1e-9) vel_err.z() = 0.0;
  vel_int_ += Vec3d(c_.vel_i_xy * vel_err.x(), c_.vel_i_xy * vel_err.y(), c_.vel_i_z * vel_err.z()) * dt;

  // Attitude + thrust respond as a first-order lag; linear drag.
  a_ += (acc_sp - a_) * std::min(1.0, dt / c_.thrust_tau);
  v_ += (a_ - c_.drag * v_) * dt;
  p_ += v_ * dt;

  // Yaw follows the setpoint at up to 90 deg/s (MPC_YAWRAUTO_MAX).
  const double max_step = 0.5 * M_PI * dt;
  yaw_ = wrap_pi(yaw_ + std::clamp(wrap_pi(sp.yaw - yaw_), -max_step, max_step));
}

void UavModel::ground_contact(double ground_z) {
  if (p_.z() > ground_z) return;
  p_.z() = ground_z;
  v_.z() = std::max(0.0, v_.z());
  a_.z() = std::max(0.0, a_.z());
  vel_int_.z() = std::max(0.0, vel_int_.z());
}

CarModel::CarModel(const CarConfig& config, const Vec3d& start, double yaw)
    : c_(config), x_(start.x()), y_(start.y()), theta_(yaw) {}

void CarModel::step(const CarCommand& cmd, double dt) {
  const double max_steer = c_.max_steer_deg * M_PI / 180.0;
  const double target_steer = std::clamp(cmd.steer, -max_steer, max_steer);
  const double max_dsteer = c_.max_steer_rate_deg * M_PI / 180.0 * dt;
  delta_ += std::clamp(target_steer - delta_, -max_dsteer, max_dsteer);
  const double target_v = std::clamp(cmd.speed, -c_.max_speed, c_.max_speed);
  const bool slowing = std::abs(target_v) < std::abs(v_) || target_v * v_ < 0.0;
  const double decel = cmd.max_decel > 0.0 ? std::min(cmd.max_decel, c_.max_accel) : c_.max_accel;
  const double max_dv = (slowing ? decel : c_.max_accel) * dt;
  v_ += std::clamp(target_v - v_, -max_dv, max_dv);
  // Rear-axle bicycle: x' = v cos(theta), y' = v sin(theta), theta' = v tan(delta) / L.
  x_ += v_ * std::cos(theta_) * dt;
  y_ += v_ * std::sin(theta_) * dt;
  theta_ = wrap_pi(theta_ + v_ * std::tan(delta_) / c_.wheelbase * dt);
}

CarCommand pursue(const CarConfig& config, const Vec3d& est_position, double est_yaw, const Vec3d& target,
                  double speed_limit) {
  CarCommand cmd;
  const Vec3d d = target - est_position;
  const double dist = d.head<2>().norm();
  if (dist < 1e-6) return cmd;
  double alpha = wrap_pi(std::atan2(d.y(), d.x()) - est_yaw);
  double dir = 1.0;
  if (std::abs(alpha) > 0.6 * M_PI) {  // well behind: back up toward it
    dir = -1.0;
    alpha = wrap_pi(alpha + M_PI);
  }
  const double lookahead = std::max(dist, 0.5);
  cmd.steer = dir * std::atan2(2.0 * config.wheelbase * std::sin(alpha), lookahead);
  const double max_steer = config.max_steer_deg * M_PI / 180.0;
  const double turn = std::min(std::abs(cmd.steer) / max_steer, 1.0);
  cmd.speed = dir * std::min(speed_limit, config.max_speed) * (1.0 - 0.6 * turn);
  return cmd;
}

}  // namespace cella::sim
