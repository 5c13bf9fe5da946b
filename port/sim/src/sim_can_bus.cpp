#include "cella/port/sim/sim_can_bus.hpp"

namespace cella::port::sim {

CanResult SimCanNode::send(const CanFrame& frame) {
  if (!frame.valid()) return CanResult::InvalidFrame;
  if (state_ == CanState::BusOff || state_ == CanState::Down) {
    ++counters_.dropped;
    return state_ == CanState::BusOff ? CanResult::BusOff : CanResult::Down;
  }
  ++counters_.sent;
  wire_->transmit(*this, frame);
  return CanResult::Ok;
}

CanResult SimCanNode::receive(CanFrame& out) {
  if (state_ == CanState::Down) return CanResult::Down;
  if (count_ == 0u || slots_[head_].ready_us > wire_->clock_.now_us()) return CanResult::WouldBlock;
  out = slots_[head_].frame;
  head_ = (head_ + 1u) % capacity_;
  --count_;
  ++counters_.received;
  return CanResult::Ok;
}

void SimCanNode::deliver(const CanFrame& frame, Micros ready_us) {
  if (state_ == CanState::BusOff || state_ == CanState::Down) return;
  if (!filter_.accepts(frame)) return;
  if (count_ == capacity_) {
    ++counters_.dropped;
    return;
  }
  Slot& slot = slots_[(head_ + count_) % capacity_];
  slot.frame = frame;
  slot.ready_us = ready_us;
  ++count_;
}

void SimCanWire::set_state(std::size_t node, CanState state) {
  if (node >= node_count_) return;
  SimCanNode& n = nodes_[node];
  if (n.state_ == state) return;
  n.state_ = state;
  ++n.counters_.errors;
  if (state == CanState::BusOff || state == CanState::Down) {
    n.counters_.dropped += static_cast<std::uint32_t>(n.count_);
    n.head_ = 0u;
    n.count_ = 0u;
  }
}

void SimCanWire::transmit(const SimCanNode& from, const CanFrame& frame) {
  ++stats_.frames;
  if (drop_next_ > 0u) {
    --drop_next_;
    ++stats_.dropped;
    return;
  }
  if (rng_.chance_ppm(faults_.drop_ppm)) {
    ++stats_.dropped;
    return;
  }
  CanFrame wire_frame = frame;
  if (rng_.chance_ppm(faults_.corrupt_ppm)) {
    ++stats_.corrupted;
    if (wire_frame.dlc > 0u) {
      const std::uint32_t bit = rng_.below(8u * wire_frame.dlc);
      wire_frame.data[bit / 8u] = static_cast<std::uint8_t>(wire_frame.data[bit / 8u] ^ (1u << (bit % 8u)));
    } else {
      wire_frame.id ^= 1u;
    }
  }
  const Micros ready = clock_.now_us() + faults_.delay_us;
  for (std::size_t i = 0; i < node_count_; ++i) {
    if (&nodes_[i] != &from) nodes_[i].deliver(wire_frame, ready);
  }
}

}  // namespace cella::port::sim
