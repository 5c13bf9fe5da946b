#include "flight_peer.hpp"

#include <arpa/inet.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/point_feed.hpp"

namespace cella::test {

port::SerialIo FdStream::write(const std::uint8_t* data, std::size_t n) {
  const ssize_t w = ::write(fd_, data, n);
  if (w < 0) {
    if (errno == EAGAIN || errno == EINTR) return {0, port::SerialStatus::Ok};
    // EIO: nobody has the slave open (the node not started yet, or gone).
    return {0, errno == EIO ? port::SerialStatus::Closed : port::SerialStatus::IoError};
  }
  counters_.bytes_written += static_cast<std::uint64_t>(w);
  return {static_cast<std::size_t>(w), port::SerialStatus::Ok};
}

port::SerialIo FdStream::read(std::uint8_t* out, std::size_t capacity) {
  const ssize_t r = ::read(fd_, out, capacity);
  if (r < 0) {
    if (errno == EAGAIN || errno == EINTR) return {0, port::SerialStatus::Ok};
    return {0, errno == EIO ? port::SerialStatus::Closed : port::SerialStatus::IoError};
  }
  counters_.bytes_read += static_cast<std::uint64_t>(r);
  return {static_cast<std::size_t>(r), port::SerialStatus::Ok};
}

FlightPeer::FlightPeer(const sim::Scenario& s, int pty_master, std::uint16_t node_points_port)
    : s_(s),
      pty_(pty_master),
      tap_(pty_, tap_clock_, *this),
      px4_(tap_),
      uav_(s.uav, s.start, s.start_yaw),
      camera_(s.camera),
      rng_(s.seed) {
  udp_ = ::socket(AF_INET, SOCK_DGRAM, 0);
  node_.sin_family = AF_INET;
  node_.sin_port = htons(node_points_port);
  inet_pton(AF_INET, "127.0.0.1", &node_.sin_addr);
}

FlightPeer::~FlightPeer() {
  if (udp_ >= 0) ::close(udp_);
}

void FlightPeer::on_bytes(port::Micros t, port::Direction dir, const std::uint8_t* data, std::size_t n) {
  if (dir != port::Direction::Rx) return;  // only what the node sent
  parser_.push(data, n, [&](const drivers::mavlink::Frame& f, drivers::mavlink::ParseResult r) {
    drivers::mavlink::SetPositionTargetLocalNed m;
    if (r != drivers::mavlink::ParseResult::Frame || !drivers::mavlink::decode_message(f, m)) return;
    SetpointSeen sp;
    sp.t_s = static_cast<double>(t) * 1e-6;
    sp.type_mask = m.type_mask;
    sp.position = sim::Vec3d(m.y, m.x, -m.z);  // NED -> ENU, independently of the driver's conversion
    setpoints_.push_back(sp);
  });
}

bool FlightPeer::send_raw(const std::vector<std::uint8_t>& bytes, const char* source) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in src{};
  src.sin_family = AF_INET;
  inet_pton(AF_INET, source, &src.sin_addr);
  bool ok = fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&src), sizeof src) == 0 &&
            ::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&node_),
                     sizeof node_) == static_cast<ssize_t>(bytes.size());
  if (fd >= 0) ::close(fd);
  return ok;
}

void FlightPeer::step(port::Micros now, double dt) {
  now_ = now;
  const double t = static_cast<double>(now) * 1e-6;
  px4_.poll(now, uav_.position(), uav_.velocity(), uav_.yaw());
  uav_.step(px4_.setpoint(), uav_.position(), dt);
  min_clearance_ = std::min(min_clearance_, s_.world.clearance(uav_.position(), 2.0) - s_.uav.radius);
  if (t < next_frame_s_) return;
  next_frame_s_ = t + 1.0 / s_.camera.rate_hz;
  const sim::SensorPose pose{uav_.position(), uav_.yaw()};
  camera_.capture(s_.world, pose, pose, rng_, batch_);
  // Rays without a return go just past the range: the node's map clears free space up to its
  // max_range along them and marks nothing (port/README.md, CPF1).
  std::vector<Vec3> pts;
  for (std::size_t i = 0; i < batch_.end.size(); ++i) {
    sim::Vec3d p = batch_.end[i];
    if (!batch_.hit[i]) p = batch_.origin + (p - batch_.origin) * 1.05;
    pts.push_back(p.cast<float>());
  }
  std::vector<std::uint8_t> out(drivers::PointFeed::kMaxDatagramBytes);
  for (std::size_t first = 0; first < pts.size(); first += drivers::PointFeed::kMaxPoints) {
    const std::size_t n = std::min(pts.size() - first, drivers::PointFeed::kMaxPoints);
    drivers::PointBatchHeader h;
    h.sequence = sequence_++;
    h.timestamp_us = now;
    h.origin = batch_.origin.cast<float>();
    const std::size_t len = drivers::encode_point_feed(h, pts.data() + first, n, out.data(), out.size());
    if (len > 0 && ::sendto(udp_, out.data(), len, 0, reinterpret_cast<const sockaddr*>(&node_),
                            sizeof node_) == static_cast<ssize_t>(len))
      ++frames_sent_;
  }
}

}  // namespace cella::test
