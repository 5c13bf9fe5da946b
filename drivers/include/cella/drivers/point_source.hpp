// Where a platform's depth points come from: cella_node's UDP feed (point_feed.hpp datagrams),
// the autopilot's OBSTACLE_DISTANCE, the simulator's camera. VehicleRuntime polls each source
// it is given every tick; a source never blocks.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/drivers/point_feed.hpp"
#include "cella/geometry.hpp"

namespace cella::drivers {

class PointSource {
 public:
  enum class Poll : std::uint8_t { Batch, Nothing, Dropped };

  /// Takes at most one waiting batch. Batch: `header` and `points[0..header.count)` hold it
  /// (header.count <= capacity). Nothing: none waiting. Dropped: one was discarded (the source
  /// counts why), `header` and `points` untouched. Never blocks; O(batch size).
  virtual Poll poll(PointBatchHeader& header, Vec3* points, std::size_t capacity) = 0;

 protected:
  ~PointSource() = default;
};

}  // namespace cella::drivers
