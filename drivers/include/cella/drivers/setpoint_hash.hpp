// SetpointHash: the fingerprint of a run as the autopilot sees it. FNV-1a over the bits of
// every SET_POSITION_TARGET_LOCAL_NED's x, y, z, vx, vy, vz and yaw, in order. The firmware
// computes it from the messages it sends, the simulated PX4 from the frames it receives, the
// host checks from frames decoded off the wire: equal hashes mean bit-equal setpoint streams.
// No heap; add() is O(1).
#pragma once

#include <cstdint>
#include <cstring>

#include "cella/drivers/mavlink_messages.hpp"

namespace cella::drivers {

class SetpointHash {
 public:
  void add(const mavlink::PositionTargetFields& m) {
    const float f[7] = {m.x, m.y, m.z, m.vx, m.vy, m.vz, m.yaw};
    for (float x : f) {
      std::uint32_t bits = 0;
      std::memcpy(&bits, &x, sizeof bits);
      for (int i = 0; i < 4; ++i) {
        h_ ^= (bits >> (8 * i)) & 0xFFu;
        h_ *= 16777619u;
      }
    }
    ++count_;
  }
  [[nodiscard]] std::uint32_t value() const { return h_; }
  [[nodiscard]] std::uint32_t count() const { return count_; }

 private:
  std::uint32_t h_ = 2166136261u;
  std::uint32_t count_ = 0;
};

}  // namespace cella::drivers
