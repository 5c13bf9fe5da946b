// An in-memory classic CAN bus with several nodes and fault injection (drop, corrupt, delay,
// bus-off, down). Every node is a cella::port::CanBus, so a driver under test cannot tell it
// from SocketCAN. No heap: SimCanBus<kNodes, kQueueDepth> holds all its storage.
//
// Semantics (chosen to match SocketCAN's defaults):
// - a frame sent by one node reaches every OTHER node (no receive of one's own frames);
// - each node has a FIFO receive queue of kQueueDepth; a frame for a full queue is lost and
//   counted in that node's `dropped`;
// - a frame becomes receivable `delay_us` after it was sent (on the bus's clock);
// - faults are drawn once per frame on the wire (a dropped frame is lost for every receiver, a
//   corrupted one arrives corrupted everywhere) from a SimRandom seeded at construction, so a
//   seed gives the same faults every run;
// - a node in BusOff or Down neither sends nor receives; ErrorPassive still does both.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/port/can_bus.hpp"
#include "cella/port/clock.hpp"
#include "cella/port/sim/sim_random.hpp"

namespace cella::port::sim {

struct CanFaults {
  std::uint32_t drop_ppm = 0u;     ///< a frame on the wire is lost for every receiver
  std::uint32_t corrupt_ppm = 0u;  ///< one random bit of the payload (or of the id when dlc is 0) flips
  Micros delay_us = 0u;            ///< latency from send() to the frame being receivable
};

/// What the wire did, summed over every frame sent.
struct CanWireStats {
  std::uint32_t frames = 0u;     ///< frames put on the wire
  std::uint32_t dropped = 0u;    ///< frames lost by drop faults (drop_ppm or drop_next)
  std::uint32_t corrupted = 0u;  ///< frames corrupted by corrupt_ppm
};

using cella::port::CanFilter;

class SimCanWire;

/// One node on a SimCanBus. Use it through the CanBus interface.
class SimCanNode final : public CanBus {
 public:
  /// Puts the frame on the wire for every other node. Never blocks. O(nodes).
  /// InvalidFrame for a bad id/dlc, BusOff/Down in those states (counted as dropped).
  CanResult send(const CanFrame& frame) override;
  /// Takes the oldest frame whose delay has elapsed. Never blocks. O(1).
  CanResult receive(CanFrame& out) override;
  /// O(1).
  CanState state() const override { return state_; }
  /// O(1).
  CanCounters counters() const override { return counters_; }
  /// Frames waiting (including those still in flight). O(1).
  [[nodiscard]] std::size_t queued() const { return count_; }
  /// Receive filter of this node (one acceptance filter, like a simple controller). O(1).
  void set_filter(const CanFilter& filter) { filter_ = filter; }

  struct Slot {
    CanFrame frame;
    Micros ready_us = 0u;
  };

 private:
  friend class SimCanWire;
  void attach(SimCanWire* wire, Slot* slots, std::size_t capacity) {
    wire_ = wire;
    slots_ = slots;
    capacity_ = capacity;
  }
  void deliver(const CanFrame& frame, Micros ready_us);

  SimCanWire* wire_ = nullptr;
  Slot* slots_ = nullptr;
  std::size_t capacity_ = 0u;
  std::size_t head_ = 0u;
  std::size_t count_ = 0u;
  CanState state_ = CanState::ErrorActive;
  CanCounters counters_{};
  CanFilter filter_{};
};

/// The medium shared by the nodes: clock, faults, random source. SimCanBus owns the storage.
class SimCanWire {
 public:
  /// Fault settings for every frame sent from now on. O(1).
  void set_faults(const CanFaults& faults) { faults_ = faults; }
  [[nodiscard]] const CanFaults& faults() const { return faults_; }
  /// Deterministically loses the next n frames put on the wire (besides drop_ppm). O(1).
  void drop_next(std::uint32_t n) { drop_next_ = n; }
  /// Forces a node into a state: BusOff or Down (it stops sending and receiving; its queue is
  /// flushed, as a controller reset would), ErrorPassive, or ErrorActive (recovery). Each
  /// change counts one error-state event in the node's `errors`. O(queue) when flushing.
  void set_state(std::size_t node, CanState state);
  [[nodiscard]] const CanWireStats& stats() const { return stats_; }

  /// The node at index i (0 <= i < node_count()). O(1).
  SimCanNode& node(std::size_t i) { return nodes_[i]; }
  [[nodiscard]] std::size_t node_count() const { return node_count_; }

 protected:
  SimCanWire(Clock& clock, std::uint64_t seed, SimCanNode* nodes, std::size_t node_count)
      : clock_(clock), rng_(seed), nodes_(nodes), node_count_(node_count) {}
  ~SimCanWire() = default;
  SimCanWire(const SimCanWire&) = delete;
  static void attach(SimCanNode& node, SimCanWire* wire, SimCanNode::Slot* slots, std::size_t capacity) {
    node.attach(wire, slots, capacity);
  }
  SimCanWire& operator=(const SimCanWire&) = delete;

 private:
  friend class SimCanNode;
  void transmit(const SimCanNode& from, const CanFrame& frame);

  Clock& clock_;
  SimRandom rng_;
  SimCanNode* nodes_;
  std::size_t node_count_;
  CanFaults faults_{};
  CanWireStats stats_{};
  std::uint32_t drop_next_ = 0u;
};

/// A bus of kNodes nodes, each with a receive queue of kQueueDepth frames, on `clock`.
template <std::size_t kNodes, std::size_t kQueueDepth>
class SimCanBus final : public SimCanWire {
  static_assert(kNodes >= 2, "a bus needs at least two nodes");
  static_assert(kQueueDepth >= 1, "a node needs a receive queue");

 public:
  /// O(kNodes * kQueueDepth) to zero the storage; `seed` fixes the fault sequence.
  explicit SimCanBus(Clock& clock, std::uint64_t seed = 1u) : SimCanWire(clock, seed, nodes_, kNodes) {
    for (std::size_t i = 0; i < kNodes; ++i) attach(nodes_[i], this, slots_[i], kQueueDepth);
  }

 private:
  SimCanNode nodes_[kNodes];
  SimCanNode::Slot slots_[kNodes][kQueueDepth];
};

}  // namespace cella::port::sim
