// cella_node's composition (NodeLoop) in-process, on a real pty pair and real UDP sockets:
//   - the scheduled loop does not allocate while it takes OFFBOARD, maps and flies (the
//     vehicle side runs in a forked child, so its allocations are not counted here);
//   - the UDP point feed's rules, seen at the map: datagrams from a source not allowed, or
//     malformed, oversized or non-finite, are counted and leave every voxel untouched;
//   - OBSTACLE_DISTANCE from the autopilot reaches the map;
//   - the car: pose from MAVLink ODOMETRY on the pty, scanner points over UDP, throttle and
//     steering over CAN (a simulated bus: this host kernel has no SocketCAN) to host_sim's
//     VESC + DroneCAN servo; it reaches the goal and the stop leaves zero throttle, centred
//     steering.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <cstring>
#include <vector>

#include "alloc_guard.hpp"
#include "cella/drivers/mavlink_messages.hpp"
#include "cella/drivers/point_feed.hpp"
#include "cella/port/linux/posix_clock.hpp"
#include "cella/port/sim/sim_can_bus.hpp"
#include "cella/sim/sim_car_can.hpp"
#include "flight_peer.hpp"
#include "node_loop.hpp"

namespace {

using namespace cella;
using namespace cella::node;

struct Pty {
  Pty() {
    EXPECT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
    termios raw{};
    tcgetattr(slave, &raw);
    cfmakeraw(&raw);
    tcsetattr(slave, TCSANOW, &raw);
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  }
  ~Pty() {
    ::close(master);
    ::close(slave);
  }
  int master = -1, slave = -1;
  char name[128] = {};
};

NodeConfig config_for(const Pty& pty) {
  NodeConfig c;
  c.mavlink_device = pty.name;
  c.points_port = 0;  // any free port (NodeLoop::point_port() says which)
  c.goal_x = 9, c.goal_y = 0, c.goal_z = 2.5, c.goal_set = true;
  c.radius_m = 0.3;  // inflated by 0.45 m in all
  c.safety_margin_m = 0.15;
  c.max_speed_mps = 1.5;
  c.max_accel_mps2 = 1.0;
  c.map_max_range_m = 6.0;
  return c;
}

std::unique_ptr<NodeLoop> open_loop(const NodeConfig& c) {
  OpenError e;
  auto loop = NodeLoop::open(c, e);
  EXPECT_TRUE(loop) << e.message;
  return loop;
}

std::size_t known_voxels(const Tx2VoxelRing& map) {
  std::size_t n = 0;
  const VoxelKey o = map.window_origin();
  for (std::int32_t z = 0; z < static_cast<std::int32_t>(Tx2VoxelRing::size_z()); ++z)
    for (std::int32_t y = 0; y < static_cast<std::int32_t>(Tx2VoxelRing::size_y()); ++y)
      for (std::int32_t x = 0; x < static_cast<std::int32_t>(Tx2VoxelRing::size_x()); ++x)
        if (map.at_key(VoxelKey{o.x + x, o.y + y, o.z + z}) != Occupancy::Unknown) ++n;
  return n;
}

std::vector<std::uint8_t> datagram(const std::vector<Vec3>& pts, const Vec3& origin) {
  drivers::PointBatchHeader h;
  h.origin = origin;
  std::vector<std::uint8_t> out(drivers::PointFeed::kMaxDatagramBytes);
  out.resize(drivers::encode_point_feed(h, pts.data(), pts.size(), out.data(), out.size()));
  return out;
}

bool send_from(const char* source, std::uint16_t port, const std::vector<std::uint8_t>& bytes) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in src{}, dst{};
  src.sin_family = dst.sin_family = AF_INET;
  inet_pton(AF_INET, source, &src.sin_addr);
  inet_pton(AF_INET, "127.0.0.1", &dst.sin_addr);
  dst.sin_port = htons(port);
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&src), sizeof src) == 0 &&
                  ::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&dst),
                           sizeof dst) == static_cast<ssize_t>(bytes.size());
  ::close(fd);
  return ok;
}

// Frames from the autopilot's side (system 1, component 1), with the project's encoder.
// With `key`, frames are signed (link 0) with timestamps from the wall clock, as a signing
// autopilot stamps them.
struct AutopilotFrames {
  std::vector<std::uint8_t>& wire;
  const drivers::MavlinkSigningKey* key = nullptr;
  std::uint8_t seq = 0;
  std::uint64_t last_ts = 0;
  template <class M>
  void operator()(const M& m, bool sign = true) {
    drivers::mavlink::FrameHeader h;
    h.sysid = 1;
    h.compid = 1;
    h.seq = seq++;
    std::uint8_t buf[drivers::mavlink::kMaxFrameLen];
    drivers::mavlink::SigningContext ctx;
    ctx.key = key;
    timespec now{};
    clock_gettime(CLOCK_REALTIME, &now);
    ctx.timestamp = static_cast<std::uint64_t>(now.tv_sec - 1420070400) * 100000u +
                    static_cast<std::uint64_t>(now.tv_nsec / 10000);
    if (ctx.timestamp <= last_ts) ctx.timestamp = last_ts + 1;
    last_ts = ctx.timestamp;
    const std::size_t n =
        drivers::mavlink::encode_message(h, m, buf, sizeof buf, key != nullptr && sign ? &ctx : nullptr);
    wire.insert(wire.end(), buf, buf + n);
  }
};

TEST(NodeLoop, FliesWithoutAllocatingAfterStartUp) {
  Pty pty;
  auto loop = open_loop(config_for(pty));
  ASSERT_TRUE(loop);
  const pid_t child = fork();
  if (child == 0) {  // the vehicle: simulated PX4 + multicopter + depth camera, 14 s
    const sim::Scenario s = sim::load_scenario(CELLA_NODE_SCENARIO);
    port::linux_port::PosixClock clock;
    test::FlightPeer peer(s, pty.master, loop->point_port());
    const port::Micros end = clock.now_us() + 14000000u;
    for (port::Micros t = clock.now_us(); t < end; t += 5000u) {
      clock.sleep_until_us(t);
      peer.step(clock.now_us(), 0.005);
    }
    _exit(0);
  }
  ASSERT_GT(child, 0);
  {
    test::AllocationGuard guard("NodeLoop::run_for_us (handshake, mapping, planning)");
    loop->run_for_us(12000000u);
  }
  {
    test::AllocationGuard guard("NodeLoop::shutdown (neutral setpoints)");
    loop->shutdown();
  }
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  ASSERT_NE(loop->link(), nullptr);
  EXPECT_EQ(loop->link()->state(), drivers::LinkState::Active);
  EXPECT_TRUE(loop->mission_state() == MissionState::Navigate ||
              loop->mission_state() == MissionState::Arrived);
  EXPECT_GT(loop->counters().point_batches, 50u);  // 10 Hz camera for ~10 s
  EXPECT_EQ(loop->counters().map_errors, 0u);
  EXPECT_GT(loop->counters().plan_steps, 100u);
  EXPECT_GT(loop->link()->pose().position.x(), 1.0f);  // it moved toward the goal
  EXPECT_GT(known_voxels(loop->map()), 1000u);
  EXPECT_GT(loop->scheduler().task_stats(2).runs, 100u);
}

TEST(NodeLoop, DroppedDatagramsLeaveTheMapUntouched) {
  Pty pty;
  NodeConfig c = config_for(pty);  // bind 127.0.0.1, allow_from 127.0.0.1: the defaults
  auto loop = open_loop(c);
  ASSERT_TRUE(loop);
  const std::uint16_t port = loop->point_port();
  const Vec3 origin(0.0f, 0.0f, 1.0f);
  const std::vector<Vec3> pts = {Vec3(2.0f, 0.0f, 1.0f), Vec3(2.0f, 0.5f, 1.0f)};
  const auto good = datagram(pts, origin);
  ASSERT_FALSE(good.empty());

  ASSERT_TRUE(send_from("127.0.0.2", port, good));  // well-formed, but not an allowed source
  auto bad_magic = good;
  bad_magic[0] = 'X';
  ASSERT_TRUE(send_from("127.0.0.1", port, bad_magic));
  auto short_one = good;
  short_one.pop_back();  // 32 + 12n + 11 bytes: length mismatch
  ASSERT_TRUE(send_from("127.0.0.1", port, short_one));
  auto nan_point = good;
  const float nan = std::nanf("");
  std::memcpy(&nan_point[32], &nan, 4);  // the first point's x
  ASSERT_TRUE(send_from("127.0.0.1", port, nan_point));
  ASSERT_TRUE(
      send_from("127.0.0.1", port, std::vector<std::uint8_t>(drivers::PointFeed::kMaxDatagramBytes + 12, 0)));
  {
    test::AllocationGuard guard("NodeLoop points task");
    loop->run_for_us(200000u);
  }
  const UdpPointCounters& u = loop->point_counters();
  EXPECT_EQ(u.disallowed_source, 1u);
  EXPECT_EQ(u.malformed, 3u);
  EXPECT_EQ(u.oversized, 1u);
  EXPECT_EQ(u.accepted, 0u);
  EXPECT_EQ(loop->counters().point_batches, 0u);
  EXPECT_EQ(known_voxels(loop->map()), 0u) << "a dropped datagram touched the map";

  ASSERT_TRUE(send_from("127.0.0.1", port, good));
  loop->run_for_us(100000u);
  EXPECT_EQ(loop->point_counters().accepted, 1u);
  EXPECT_EQ(loop->counters().point_batches, 1u);
  EXPECT_EQ(loop->map().at(pts[0]), Occupancy::Occupied);
  EXPECT_EQ(loop->map().at(Vec3(1.0f, 0.0f, 1.0f)), Occupancy::Free);  // on the ray
}

TEST(NodeLoop, OtherSourcesOnlyWhenConfigured) {
  Pty pty;
  NodeConfig c = config_for(pty);
  c.points_bind = "0.0.0.0";
  c.points_allow_from = {"127.0.0.2"};
  auto loop = open_loop(c);
  ASSERT_TRUE(loop);
  const auto good = datagram({Vec3(2.0f, 0.0f, 1.0f)}, Vec3(0.0f, 0.0f, 1.0f));
  ASSERT_TRUE(send_from("127.0.0.1", loop->point_port(), good));  // loopback itself is now foreign
  ASSERT_TRUE(send_from("127.0.0.2", loop->point_port(), good));
  loop->run_for_us(200000u);
  EXPECT_EQ(loop->point_counters().disallowed_source, 1u);
  EXPECT_EQ(loop->point_counters().accepted, 1u);
  EXPECT_EQ(loop->map().at(Vec3(2.0f, 0.0f, 1.0f)), Occupancy::Occupied);
}

// The autopilot's side, framed with the project's encoder: a PX4 heartbeat, a pose 2.5 m up
// (NED z = -2.5), and from round `obstacle_from` on an obstacle 3 m to the north-east (sector 9
// of 5 degrees) in MAV_FRAME_LOCAL_NED. With `frames.key`, heartbeat and pose are signed and the
// obstacle only when `sign_obstacle`. Returns every byte the node wrote back.
std::vector<std::uint8_t> play_autopilot(NodeLoop& loop, const Pty& pty, AutopilotFrames& put, int rounds,
                                         int obstacle_from, bool sign_obstacle) {
  drivers::mavlink::Heartbeat hb;
  hb.type = 2;        // MAV_TYPE_QUADROTOR
  hb.autopilot = 12;  // MAV_AUTOPILOT_PX4
  drivers::mavlink::LocalPositionNed lp;
  lp.z = -2.5f;
  drivers::mavlink::ObstacleDistance od;
  for (auto& d : od.distances) d = 0xFFFFu;
  od.distances[9] = 300;
  od.min_distance = 20;
  od.max_distance = 1000;
  od.increment = 5;
  od.frame = 1;
  std::vector<std::uint8_t> from_node;
  for (int round = 0; round < rounds; ++round) {  // 50 ms each: heartbeat and pose kept fresh
    put.wire.clear();
    put(hb);
    put(lp);
    if (round >= obstacle_from) put(od, sign_obstacle);
    EXPECT_EQ(::write(pty.master, put.wire.data(), put.wire.size()), static_cast<ssize_t>(put.wire.size()));
    loop.run_for_us(50000u);
    std::uint8_t buf[4096];
    for (ssize_t n; (n = ::read(pty.master, buf, sizeof buf)) > 0;)
      from_node.insert(from_node.end(), buf, buf + n);
  }
  return from_node;
}

const Vec3 kObstacleSeen(3.0f * 0.70710678f, 3.0f * 0.70710678f, 2.5f);

TEST(NodeLoop, ObstacleDistanceFromTheAutopilotReachesTheMap) {
  Pty pty;
  auto loop = open_loop(config_for(pty));
  ASSERT_TRUE(loop);
  std::vector<std::uint8_t> wire;
  AutopilotFrames put{wire};
  play_autopilot(*loop, pty, put, 20, 5, true);
  EXPECT_GT(loop->counters().obstacle_messages, 5u);
  EXPECT_EQ(loop->counters().obstacle_rejected, 0u);
  const Vec3 d = kObstacleSeen;
  EXPECT_EQ(loop->map().at(d), Occupancy::Occupied);
  EXPECT_EQ(loop->map().at(Vec3(d.x() / 2, d.y() / 2, 2.5f)), Occupancy::Free);  // on the ray
  EXPECT_EQ(loop->map().at(Vec3(-d.x(), d.y(), 2.5f)), Occupancy::Unknown);      // no sector there
}

// [mavlink] signing_key: every frame the node sends is signed with the key (checked with a
// separate verifier), and an unsigned OBSTACLE_DISTANCE from the autopilot's system id is
// ignored while a signed one reaches the map.
TEST(NodeLoop, SignedLinkSignsEveryFrameAndIgnoresUnsignedObstacles) {
  Pty pty;
  NodeConfig c = config_for(pty);
  drivers::MavlinkSigningKey key;
  for (std::size_t i = 0; i < sizeof key.bytes; ++i) key.bytes[i] = static_cast<std::uint8_t>(0x11 * i + 3);
  c.signing_key = key;
  auto loop = open_loop(c);
  ASSERT_TRUE(loop);
  std::vector<std::uint8_t> wire;
  AutopilotFrames put{wire, &key};
  std::vector<std::uint8_t> out = play_autopilot(*loop, pty, put, 20, 0, false);
  EXPECT_EQ(loop->map().at(kObstacleSeen), Occupancy::Unknown);
  EXPECT_EQ(loop->counters().obstacle_messages, 0u);
  const auto more = play_autopilot(*loop, pty, put, 10, 0, true);
  out.insert(out.end(), more.begin(), more.end());
  EXPECT_EQ(loop->map().at(kObstacleSeen), Occupancy::Occupied);

  drivers::mavlink::Parser parser;
  drivers::MavlinkSignatureVerifier<2> verifier(key);
  std::size_t frames = 0, ok = 0;
  parser.push(out.data(), out.size(), [&](const drivers::mavlink::Frame& f, drivers::mavlink::ParseResult r) {
    if (r != drivers::mavlink::ParseResult::Frame) return;
    ++frames;
    std::uint8_t buf[drivers::mavlink::kMaxFrameLen];
    const std::size_t n = f.to_wire(buf, sizeof buf);
    if (verifier.verify(buf, n) == drivers::SignatureCheck::Ok) ++ok;
  });
  EXPECT_GE(frames, 2u);  // at least heartbeats in 1.5 s
  EXPECT_EQ(ok, frames);
  EXPECT_GT(loop->link()->signing_counters().accepted, 0u);  // the signed heartbeats and poses
}

TEST(NodeLoop, DrivesTheCarOverCanAndStopsNeutral) {
  const sim::Scenario s = sim::load_scenario(CELLA_NODE_CAR_SCENARIO);
  Pty pty;
  NodeConfig c = config_for(pty);
  c.vehicle = VehicleType::Car;
  c.autopilot = AutopilotProfile::ArduPilot;
  c.radius_m = s.car.radius;
  c.safety_margin_m = s.planner.safety_margin;
  c.max_speed_mps = s.car.max_speed;
  c.max_accel_mps2 = s.car.max_accel;
  c.wheelbase_m = s.car.wheelbase;
  c.max_steer_rad = s.car.max_steer_deg * M_PI / 180.0;
  c.grid_m = s.planner.grid;
  c.big_step_m = s.planner.big_step;
  c.cell_size = s.planner.cell_size;
  c.avoidance_range_m = s.planner.avoidance_range;
  c.goal_tolerance_m = s.goal_tolerance;
  c.map_max_range_m = s.scanner.range;
  c.goal_x = s.goal.x(), c.goal_y = s.goal.y(), c.goal_z = s.scanner.mount_height;

  port::linux_port::PosixClock clock;
  port::sim::SimCanBus<2, 64> bus(clock);
  OpenError e;
  NodeDevices devices;
  devices.can = &bus.node(0);
  auto loop = NodeLoop::open(c, e, devices);
  ASSERT_TRUE(loop) << e.message;
  ASSERT_NE(loop->actuation(), nullptr);
  sim::SimCarCan actuators(bus.node(1), s.car, 20000.0, 0.3);  // the node drives VESC duty, 0.3 = full
  sim::CarModel car(s.car, s.start, s.start_yaw);
  sim::RangeScanner scanner(s.scanner);
  sim::Rng rng(s.seed);
  sim::PointBatch batch;
  test::FdStream udp_less(pty.master);
  std::vector<std::uint8_t> wire;
  AutopilotFrames put{wire};
  drivers::mavlink::Heartbeat hb;
  hb.type = 10;      // MAV_TYPE_GROUND_ROVER
  hb.autopilot = 3;  // MAV_AUTOPILOT_ARDUPILOTMEGA
  const double mount = s.scanner.mount_height;
  double min_clearance = 1e9, t = 0, next_scan = 0, next_hb = 0;
  port::Micros last = clock.now_us();
  bool arrived = false;
  while (t < 40.0 && !arrived) {
    loop->run_for_us(10000u);
    const port::Micros now = clock.now_us();
    const double dt = static_cast<double>(now - last) * 1e-6;
    last = now;
    t += dt;
    actuators.poll(now);
    car.step(actuators.command(), dt);
    // The autopilot's pose: ODOMETRY, NED position, FRD-to-NED attitude, body velocity.
    wire.clear();
    if (t >= next_hb) {
      put(hb);
      next_hb = t + 1.0;
    }
    drivers::mavlink::Odometry od;
    const sim::Vec3d p = car.position();
    od.x = static_cast<float>(p.y()), od.y = static_cast<float>(p.x()), od.z = static_cast<float>(-mount);
    const double yaw_ned = M_PI / 2 - car.yaw();
    od.q[0] = static_cast<float>(std::cos(yaw_ned / 2)), od.q[3] = static_cast<float>(std::sin(yaw_ned / 2));
    od.vx = static_cast<float>(car.speed());
    od.frame_id = 1;         // MAV_FRAME_LOCAL_NED
    od.child_frame_id = 12;  // MAV_FRAME_BODY_FRD
    put(od);
    ASSERT_EQ(::write(pty.master, wire.data(), wire.size()), static_cast<ssize_t>(wire.size()));
    std::uint8_t sink[4096];
    while (udp_less.read(sink, sizeof sink).bytes > 0) {
    }
    if (t >= next_scan) {  // 10 Hz scans to the node's UDP port
      next_scan = t + 1.0 / s.scanner.rate_hz;
      const sim::SensorPose pose{p, car.yaw()};
      scanner.capture(s.world, pose, pose, rng, batch);
      std::vector<Vec3> pts;
      for (std::size_t i = 0; i < batch.end.size(); ++i)
        pts.push_back((batch.hit[i] ? batch.end[i] : batch.origin + (batch.end[i] - batch.origin) * 1.05)
                          .cast<float>());
      ASSERT_TRUE(send_from("127.0.0.1", loop->point_port(), datagram(pts, batch.origin.cast<float>())));
    }
    sim::Vec3d body = p;
    body.z() = mount;
    min_clearance = std::min(min_clearance, s.world.clearance(body, 2.0, false) - s.car.radius);
    arrived = loop->mission_state() == MissionState::Arrived;
  }
  EXPECT_TRUE(arrived) << "after " << t << " s at (" << car.position().x() << ", " << car.position().y()
                       << ")";
  EXPECT_LT((car.position().head<2>() - s.goal.head<2>()).norm(), s.goal_tolerance + 0.3);
  EXPECT_GT(min_clearance, 0.0);
  EXPECT_GT(loop->counters().point_batches, 30u);
  EXPECT_GT(loop->actuation()->counters().drive_frames, 100u);
  EXPECT_GT(actuators.counters().vesc_commands, 100u);
  EXPECT_GT(actuators.counters().servo_commands, 100u);
  // The stop: zero throttle and centred steering reach the VESC and the servo.
  loop->shutdown();
  actuators.poll(clock.now_us());
  EXPECT_EQ(actuators.command().speed, 0.0);
  EXPECT_EQ(actuators.command().steer, 0.0);
  EXPECT_EQ(actuators.counters().timeouts, 0u);
}

}  // namespace
