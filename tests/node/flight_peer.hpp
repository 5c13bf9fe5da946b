// The vehicle side of cella_node's end-to-end tests (test code, host only): the simulator's
// PX4 (host_sim/sim SimPx4) and multicopter model on the master side of a real pty pair, a
// depth camera ray-cast against the scenario's world whose frames go to the node as CPF1
// datagrams over UDP, and a recorder of every SET_POSITION_TARGET_LOCAL_NED the node sent.
#pragma once

#include <netinet/in.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cella/drivers/mavlink.hpp"
#include "cella/port/capture_tap.hpp"
#include "cella/port/serial_stream.hpp"
#include "cella/sim/scenario.hpp"
#include "cella/sim/sensors.hpp"
#include "cella/sim/sim_px4.hpp"
#include "cella/sim/vehicles.hpp"

namespace cella::test {

/// A pty master (or any non-blocking fd) as a SerialStream.
class FdStream final : public port::SerialStream {
 public:
  explicit FdStream(int fd) : fd_(fd) {}
  port::SerialIo write(const std::uint8_t* data, std::size_t n) override;
  port::SerialIo read(std::uint8_t* out, std::size_t capacity) override;
  port::SerialCounters counters() const override { return counters_; }

 private:
  int fd_;
  port::SerialCounters counters_{};
};

/// One setpoint as it arrived from the node, converted to ENU.
struct SetpointSeen {
  double t_s = 0;
  std::uint16_t type_mask = 0;
  sim::Vec3d position = sim::Vec3d::Zero();
  bool position_only() const { return (type_mask & 0x7u) == 0 && (type_mask & 0x38u) == 0x38u; }
  bool yaw_ignored() const { return (type_mask & 0x400u) != 0; }
};

class FlightPeer : public port::ByteSink {
 public:
  /// `pty_master`: the master fd (non-blocking); `node_points_port`: where the node listens.
  FlightPeer(const sim::Scenario& s, int pty_master, std::uint16_t node_points_port);
  ~FlightPeer();
  /// One physics step of dt at time now: PX4 reads/sends, the model integrates, the camera
  /// sends a frame when one is due, the clearance is checked.
  void step(port::Micros now, double dt);
  /// Sends raw bytes to the node's point port from `source` (a 127/8 address).
  bool send_raw(const std::vector<std::uint8_t>& bytes, const char* source = "127.0.0.1");

  void on_bytes(port::Micros t, port::Direction dir, const std::uint8_t* data, std::size_t n) override;

  [[nodiscard]] sim::Vec3d position() const { return uav_.position(); }
  [[nodiscard]] double speed() const { return uav_.velocity().norm(); }
  [[nodiscard]] bool offboard() const { return px4_.offboard() && px4_.armed(); }
  [[nodiscard]] double min_clearance() const { return min_clearance_; }
  [[nodiscard]] const std::vector<SetpointSeen>& setpoints() const { return setpoints_; }
  [[nodiscard]] std::size_t frames_sent() const { return frames_sent_; }
  [[nodiscard]] const sim::Scenario& scenario() const { return s_; }

 private:
  const sim::Scenario& s_;
  FdStream pty_;
  port::Micros now_ = 0;
  struct NullClock final : port::Clock {
    port::Micros* now;
    explicit NullClock(port::Micros* n) : now(n) {}
    port::Micros now_us() override { return *now; }
    void sleep_until_us(port::Micros) override {}
  } tap_clock_{&now_};
  port::SerialTap tap_;
  sim::SimPx4 px4_;
  sim::UavModel uav_;
  sim::DepthCamera camera_;
  sim::Rng rng_;
  sim::PointBatch batch_;
  drivers::mavlink::Parser parser_;
  int udp_ = -1;
  sockaddr_in node_{};
  double next_frame_s_ = 0;
  std::uint32_t sequence_ = 0;
  std::size_t frames_sent_ = 0;
  double min_clearance_ = 1e9;
  std::vector<SetpointSeen> setpoints_;
};

}  // namespace cella::test
