// Fuzzes both navigators with arbitrary inputs: poses (NaN, Inf, huge, jumping), goals, time
// stamps that run backwards, stand still or leap ahead, cancels and map updates. After every
// update the setpoint must be finite and inside its limits (UAV: |v| <= max_speed, yaw in
// [-pi, pi]; car: |speed| <= max_speed, |steer| <= max_steer): the navigator is the last
// stop before the actuator drivers, so nothing else may reach them.
// Input: a sequence of 21-byte records: op (1), four floats (16), a signed time step (4, us).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "cella/navigator.hpp"
#include "cella/voxel_ring.hpp"

namespace {

using Map = cella::VoxelRing<64, 64, 16>;
Map map;
cella::UavNavigator<cella::CellSearch<>> uav;
struct FuzzCarCapacity : cella::CarSearchCapacity {
  static constexpr std::size_t max_layers = 8;
  static constexpr std::size_t steer_samples = 5;
};
cella::CarNavigator<cella::CarSearch<FuzzCarCapacity>> car;

constexpr float kMaxSpeed = 2.0f, kMaxSteer = 0.45f, kPi = 3.14159265f;

void check_uav(const cella::UavSetpoint& sp) {
  if (!cella::all_finite(sp.position) || !cella::all_finite(sp.velocity) || !std::isfinite(sp.yaw))
    std::abort();
  if (sp.velocity.norm() > kMaxSpeed * 1.001f + 1e-4f) std::abort();
  if (std::fabs(sp.yaw) > kPi + 1e-3f) std::abort();
}

void check_car(const cella::CarSetpoint& sp) {
  if (!std::isfinite(sp.speed) || !std::isfinite(sp.steer)) std::abort();
  if (std::fabs(sp.speed) > kMaxSpeed * 1.001f + 1e-4f) std::abort();
  if (std::fabs(sp.steer) > kMaxSteer + 1e-4f) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)map.configure(0.2f, cella::MapParams{}, cella::Vec3::Zero());
  {
    cella::UavNavigatorConfig c;
    c.max_speed = kMaxSpeed;
    c.max_accel = 1.5f;
    c.search.commit_unknown = true;
    if (!uav.configure(c)) std::abort();
  }
  {
    cella::CarNavigatorConfig c;
    c.max_speed = kMaxSpeed;
    c.search.max_steer = kMaxSteer;
    if (!car.configure(c)) std::abort();
  }
  std::uint64_t now = 1000000000ull;
  constexpr std::size_t kRecord = 21;
  for (; size >= kRecord; data += kRecord, size -= kRecord) {
    const std::uint8_t op = data[0];
    float f[4];
    std::memcpy(f, data + 1, sizeof f);
    std::int32_t dt;
    std::memcpy(&dt, data + 17, sizeof dt);
    // Mostly forward in 20 ms steps; the fuzzer's dt as given when op says so (a clock jump).
    if (op & 0x40u) {
      now = dt < 0 && static_cast<std::uint64_t>(-static_cast<std::int64_t>(dt)) > now
                ? 0
                : static_cast<std::uint64_t>(static_cast<std::int64_t>(now) + dt);
    } else {
      now += 20000u;
    }
    const cella::Vec3 v(f[0], f[1], f[2]);
    switch (op & 0x07u) {
      case 0:
      case 1:
      case 2: {  // a pose; stamped now, or with the fuzzed offset (stale / future stamps)
        cella::PoseEstimate pose;
        pose.stamp_us = (op & 0x20u) ? now + static_cast<std::uint64_t>(static_cast<std::int64_t>(dt)) : now;
        pose.position = v;
        pose.yaw = f[3];
        check_uav(uav.update(pose, map, now).setpoint);
        check_car(car.update(pose, map, now).setpoint);
        break;
      }
      case 3:
        (void)uav.set_goal(v, map, now);
        (void)car.set_goal(v, map, now);
        break;
      case 4:
        uav.cancel(now);
        car.cancel(now);
        break;
      case 5: {  // an obstacle point seen from the origin
        const cella::Vec3 p[1] = {v};
        (void)map.insert(cella::Vec3(0.1f, 0.1f, 0.1f), p, 1);
        break;
      }
      default: {  // a run of good poses along a straight line (lets plans get going)
        for (int i = 0; i < 10; ++i) {
          now += 20000u;
          cella::PoseEstimate pose;
          pose.stamp_us = now;
          pose.position = uav.setpoint().position;
          if (!cella::all_finite(pose.position)) std::abort();
          check_uav(uav.update(pose, map, now).setpoint);
          check_car(car.update(pose, map, now).setpoint);
        }
        break;
      }
    }
    check_uav(uav.setpoint());
  }
  return 0;
}
