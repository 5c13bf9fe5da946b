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
}  // namespace

UavModel::UavModel(const UavConfig& config, const Vec3d& start, double yaw)
    : c_(config), p_(start), yaw_(yaw) {}

void UavModel::step(const UavSetpoint& sp, const Vec3d& est_position, double dt) {
  // Position loop (P) with feed-forward, then PX4's velocity limits.
  const Vec3d est_err = sp.position - est_position;
  Vec3d vel_sp(c_.pos_gain_xy * est_err.x(), c_.pos_gain_xy * est_err.y(), c_.pos_gain_z * est_err.z());
  vel_sp += sp.velocity;
  vel_sp = limit_xy(vel_sp, c_.max_speed_xy);
  vel_sp.z() = std::clamp(vel_sp.z(), -c_.max_speed_down, c_.max_speed_up);

  // Velocity loop (PID on the error), acceleration limited by the tilt and thrust margins.
  const Vec3d vel_err = vel_sp - v_;
  const Vec3d d_err = dt > 0 ? Vec3d((vel_err - prev_vel_err_) / dt) : Vec3d::Zero();
  prev_vel_err_ = vel_err;
  Vec3d acc_sp(c_.vel_p_xy * vel_err.x() + c_.vel_i_xy * vel_int_.x() + c_.vel_d_xy * d_err.x(),
               c_.vel_p_xy * vel_err.y() + c_.vel_i_xy * vel_int_.y() + c_.vel_d_xy * d_err.y(),
               c_.vel_p_z * vel_err.z() + c_.vel_i_z * vel_int_.z() + c_.vel_d_z * d_err.z());
  const double max_xy = kGravity * std::tan(c_.max_tilt_deg * M_PI / 180.0);
  const Vec3d unclamped = acc_sp;
  acc_sp = limit_xy(acc_sp, max_xy);
  acc_sp.z() = std::clamp(acc_sp.z(), -0.7 * kGravity, 0.7 * kGravity);
  // Anti-windup: integrate only while the output is not saturated.
  if ((acc_sp - unclamped).norm() < 1e-9) vel_int_ += vel_err * dt;

  // Attitude + thrust respond as a first-order lag; linear drag.
  a_ += (acc_sp - a_) * std::min(1.0, dt / c_.thrust_tau);
  v_ += (a_ - c_.drag * v_) * dt;
  p_ += v_ * dt;

  // Yaw follows the setpoint at up to 90 deg/s (MPC_YAWRAUTO_MAX).
  const double max_step = 0.5 * M_PI * dt;
  yaw_ = wrap_pi(yaw_ + std::clamp(wrap_pi(sp.yaw - yaw_), -max_step, max_step));
}

CarModel::CarModel(const CarConfig& config, const Vec3d& start, double yaw)
    : c_(config), x_(start.x()), y_(start.y()), theta_(yaw) {}

void CarModel::step(const CarCommand& cmd, double dt) {
  const double max_steer = c_.max_steer_deg * M_PI / 180.0;
  const double target_steer = std::clamp(cmd.steer, -max_steer, max_steer);
  const double max_dsteer = c_.max_steer_rate_deg * M_PI / 180.0 * dt;
  delta_ += std::clamp(target_steer - delta_, -max_dsteer, max_dsteer);
  const double target_v = std::clamp(cmd.speed, -c_.max_speed, c_.max_speed);
  const double max_dv = c_.max_accel * dt;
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
