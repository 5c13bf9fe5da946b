// Taps for captures: decorators that forward every call to the real CanBus / SerialStream
// and hand a copy of each frame / byte run that actually went over the wire to a sink. The
// sink formats (drivers/capture.hpp) and stores (host code); the tap itself only forwards.
// No heap; each call costs the wrapped call plus the sink's.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/port/can_bus.hpp"
#include "cella/port/clock.hpp"
#include "cella/port/serial_stream.hpp"

namespace cella::port {

enum class Direction : std::uint8_t { Tx, Rx };

class CanFrameSink {
 public:
  /// One frame the bus accepted (Tx) or delivered (Rx) at time t.
  virtual void on_can_frame(Micros t, Direction dir, const CanFrame& frame) = 0;

 protected:
  ~CanFrameSink() = default;
};

class ByteSink {
 public:
  /// Bytes the stream accepted (Tx) or delivered (Rx) at time t, in wire order.
  virtual void on_bytes(Micros t, Direction dir, const std::uint8_t* data, std::size_t n) = 0;

 protected:
  ~ByteSink() = default;
};

class CanTap final : public CanBus {
 public:
  CanTap(CanBus& inner, Clock& clock, CanFrameSink& sink) : inner_(inner), clock_(clock), sink_(sink) {}
  CanResult send(const CanFrame& frame) override {
    const CanResult r = inner_.send(frame);
    if (r == CanResult::Ok) sink_.on_can_frame(clock_.now_us(), Direction::Tx, frame);
    return r;
  }
  CanResult receive(CanFrame& out) override {
    const CanResult r = inner_.receive(out);
    if (r == CanResult::Ok) sink_.on_can_frame(clock_.now_us(), Direction::Rx, out);
    return r;
  }
  CanState state() const override { return inner_.state(); }
  CanCounters counters() const override { return inner_.counters(); }

 private:
  CanBus& inner_;
  Clock& clock_;
  CanFrameSink& sink_;
};

class SerialTap final : public SerialStream {
 public:
  SerialTap(SerialStream& inner, Clock& clock, ByteSink& sink) : inner_(inner), clock_(clock), sink_(sink) {}
  SerialIo write(const std::uint8_t* data, std::size_t n) override {
    const SerialIo io = inner_.write(data, n);
    if (io.bytes > 0) sink_.on_bytes(clock_.now_us(), Direction::Tx, data, io.bytes);
    return io;
  }
  SerialIo read(std::uint8_t* out, std::size_t capacity) override {
    const SerialIo io = inner_.read(out, capacity);
    if (io.bytes > 0) sink_.on_bytes(clock_.now_us(), Direction::Rx, out, io.bytes);
    return io;
  }
  SerialCounters counters() const override { return inner_.counters(); }

 private:
  SerialStream& inner_;
  Clock& clock_;
  ByteSink& sink_;
};

}  // namespace cella::port
