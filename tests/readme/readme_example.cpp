// The usage example of README.md ("Using the stack from C++"); readme_example_matches checks
// that the README shows this file unchanged, readme_example runs it.
#include <cmath>
#include <cstdio>
#include <memory>

#include "cella/profiles.hpp"
#include "cella/vehicle_stack.hpp"

using Stack = cella::VehicleStack<cella::profile::Tx2Uav>;  // the TX2's UAV: map, Cell A*, navigator

// A stand-in depth camera at `eye` looking along `yaw` (90 x 53 degrees, 81 x 41 rays): a ray
// hits a 2 x 2 m wall at x = 3 m or ends 8 m out, past the map's 4.5 m range (it clears free
// space and marks nothing).
std::size_t look(const cella::Vec3& eye, float yaw, cella::Vec3* points) {
  std::size_t n = 0;
  const float c = std::cos(yaw), s = std::sin(yaw);
  for (int i = -40; i <= 40; ++i) {
    for (int k = -20; k <= 20; ++k) {
      const float fwd = 8.0f, left = 0.2f * float(i);
      const cella::Vec3 ray(c * fwd - s * left, s * fwd + c * left, 0.2f * float(k));
      const float t = ray.x() > 0.0f ? (3.0f - eye.x()) / ray.x() : -1.0f;  // where it meets x = 3
      const cella::Vec3 hit = eye + ray * t;
      const bool wall = t > 0.0f && t < 1.0f && std::fabs(hit.y()) < 1.0f && std::fabs(hit.z() - 2.0f) < 1.0f;
      points[n++] = wall ? hit : cella::Vec3(eye + ray);
    }
  }
  return n;
}

int main() {
  auto stack = std::make_unique<Stack>();  // about 7 MB: allocate once, at start-up
  Stack::Config config;                    // defaults; set the limits and tuning you fly with
  config.body_radius = 0.3f;               // m, the vehicle itself
  config.safety_margin = 0.3f;             // m, obstacles are inflated by body + margin
  config.navigator.max_speed = 1.0f;       // m/s of the setpoint
  cella::Vec3 position(0.0f, 0.0f, 2.0f);  // ENU, metres
  float yaw = 0.0f;                        // rad from +x (east)
  if (stack->configure(config, position) != cella::StackError::None) return 1;
  stack->request_goal(cella::Vec3(6.0f, 0.0f, 2.0f));  // accepted at the first good pose

  static cella::Vec3 points[81 * 41];
  std::uint64_t now_us = 1000000;
  for (int period = 0; period < 400; ++period, now_us += 100000) {  // 10 Hz
    const std::size_t n = look(position, yaw, points);
    (void)stack->sense(position, points, n);                // one sensor batch into the map
    const cella::PoseEstimate pose{now_us, position, yaw};  // the vehicle's estimate
    const Stack::Update u = stack->update(pose, now_us);    // one planning period
    if (u.goal_error != cella::GoalError::None) return 2;   // refused: out of limits, occupied
    const cella::UavSetpoint& sp = u.step.setpoint;         // position, velocity, accel, yaw
    position = sp.position;                                 // a vehicle that follows exactly
    yaw = sp.yaw;
    const bool touches = std::fabs(position.x() - 3.0f) < 0.3f && std::fabs(position.y()) < 1.3f &&
                         std::fabs(position.z() - 2.0f) < 1.3f;
    if (touches) return 4;  // within the body radius of the wall
    if (u.step.state == cella::MissionState::Arrived) {
      std::printf("arrived after %d periods at (%.2f, %.2f, %.2f)\n", period, double(position.x()),
                  double(position.y()), double(position.z()));
      return 0;
    }
  }
  return 3;  // did not arrive
}
