// cella_node's platform part: the devices a configuration names around the vehicle's
// VehicleStack (the tx2_uav or tx2_car profile, vehicle_stack.hpp: map, navigator and the
// per-period policy), and the scheduler table that runs them. main.cpp only parses the command
// line, installs the signal handlers and calls open(), run() and shutdown(); everything here is
// testable in-process.
//
// Task table (base tick = the plan period split into ticks of at most 10 ms):
//   link    every tick       OffboardLink::poll (MAVLink in/out) and CarActuation::poll (CAN)
//   points  every tick       up to kDatagramsPerTick UDP point batches + OBSTACLE_DISTANCE -> map
//   plan    1 / rate_hz      navigator update -> setpoint to the link / actuators
//   status  1 s              one log line (states, counters)
// open() allocates (the stack holds the map: ~7 MiB for the UAV); after it the tasks never
// allocate.
#pragma once

#include <csignal>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "cella/drivers/car_actuation.hpp"
#include "cella/drivers/mavlink.hpp"
#include "cella/drivers/offboard_link.hpp"
#include "cella/navigator.hpp"
#include "cella/port/linux/posix_clock.hpp"
#include "cella/port/linux/socket_can.hpp"
#include "cella/port/linux/termios_serial.hpp"
#include "cella/profiles.hpp"
#include "cella/scheduler.hpp"
#include "cella/vehicle_stack.hpp"
#include "cella/voxel_ring.hpp"
#include "node_config.hpp"
#include "udp_point_source.hpp"

namespace cella::node {

/// cella_node's exit status.
enum class ExitCode : int {
  Ok = 0,           ///< stopped by SIGINT / SIGTERM after sending neutral setpoints
  Failure = 1,      ///< an unexpected failure at start-up (the message says which)
  BadConfig = 2,    ///< bad command line, unreadable file or bad value (the message names the key)
  DeviceError = 3,  ///< a configured device or socket could not be opened
};

struct OpenError {
  ExitCode code = ExitCode::Ok;
  std::string message;
};

struct NodeCounters {
  std::uint64_t point_batches = 0;         ///< UDP batches integrated into the map
  std::uint64_t points = 0;                ///< points in them
  std::uint64_t map_errors = 0;            ///< batches the map refused (origin outside the window, ...)
  std::uint64_t obstacle_messages = 0;     ///< OBSTACLE_DISTANCE integrated
  std::uint64_t obstacle_rejected = 0;     ///< OBSTACLE_DISTANCE with a bad frame/increment, or no yaw
  std::uint64_t obstacle_overwritten = 0;  ///< replaced by a newer one before the points task ran
  std::uint64_t plan_steps = 0;
  std::uint64_t goal_refusals = 0;
  std::uint64_t setpoints_refused = 0;
};

class NodeLoop {
 public:
  using UavStack = VehicleStack<profile::Tx2Uav>;
  using CarStack = VehicleStack<profile::Tx2Car>;
  static constexpr std::size_t kDatagramsPerTick = 4;
  static constexpr std::size_t kTasks = 4;

  /// Opens the serial device, the CAN interface and the UDP socket the configuration names,
  /// configures map, navigator and scheduler and asks the autopilot for offboard control (UAV).
  /// nullptr with `error` (naming the key) on failure. `can`: a bus to drive instead of
  /// opening [can] interface (tests). Allocates; a few system calls.
  static std::unique_ptr<NodeLoop> open(const NodeConfig& config, OpenError& error,
                                        port::CanBus* can = nullptr);
  ~NodeLoop();
  NodeLoop(const NodeLoop&) = delete;
  NodeLoop& operator=(const NodeLoop&) = delete;

  /// Runs the schedule in real time until `stop` is non-zero (checked every 50 ms). No heap.
  void run(const volatile std::sig_atomic_t& stop);
  /// Runs the schedule for `duration_us` of real time (tests). No heap.
  void run_for_us(std::uint64_t duration_us);
  /// Neutral output, streamed for a few periods so it reaches the vehicle: the UAV holds
  /// position where it is now (position setpoint at the current pose, no yaw), the car gets
  /// zero throttle and centred steering. Blocks ~0.3 s. No heap.
  void shutdown();

  [[nodiscard]] const NodeCounters& counters() const { return counters_; }
  [[nodiscard]] const UdpPointCounters& point_counters() const { return points_->counters(); }
  [[nodiscard]] std::uint16_t point_port() const { return points_->port(); }
  /// The UAV's map (type = uav only; a car's is car_map()).
  [[nodiscard]] const UavStack::Map& map() const { return uav_->map(); }
  [[nodiscard]] const CarStack::Map& car_map() const { return car_->map(); }
  [[nodiscard]] MissionState mission_state() const;
  [[nodiscard]] const drivers::OffboardLink* link() const { return link_.get(); }
  [[nodiscard]] const drivers::CarActuation* actuation() const { return actuation_.get(); }
  [[nodiscard]] const Scheduler<kTasks>& scheduler() const { return scheduler_; }
  [[nodiscard]] std::uint32_t tick_us() const { return scheduler_.tick_us(); }

 private:
  NodeLoop() = default;

  // The link's accepted frames: OBSTACLE_DISTANCE from the autopilot goes to the map.
  class ObstacleSink final : public drivers::AcceptedFrameSink {
   public:
    explicit ObstacleSink(NodeLoop& loop) : loop_(loop) {}
    void on_frame(const drivers::mavlink::Frame& frame) override;

   private:
    NodeLoop& loop_;
  };

  static void link_task(void* self);
  static void points_task(void* self);
  static void plan_task(void* self);
  static void status_task(void* self);
  void poll_links();
  void integrate_points();
  void plan();
  void status();
  bool pose(PoseEstimate& out) const;
  void on_obstacle_distance(const drivers::mavlink::ObstacleDistance& m);

  NodeConfig config_;
  drivers::MavlinkSigningKey signing_key_;  ///< valid when config_.signing_key is set
  port::linux_port::PosixClock clock_;
  port::linux_port::TermiosSerial serial_;
  ObstacleSink obstacle_sink_{*this};
  std::unique_ptr<drivers::OffboardLink> link_;
  port::linux_port::SocketCan can_;
  std::unique_ptr<drivers::CarActuation> actuation_;
  std::unique_ptr<UdpPointSource> points_;

  std::unique_ptr<UavStack> uav_;  ///< the one of the two that the vehicle type names
  std::unique_ptr<CarStack> car_;
  bool goal_requested_ = false;
  float last_yaw_ = 0.0f;
  bool have_yaw_ = false;
  MissionState last_state_ = MissionState::Idle;
  drivers::LinkState last_link_state_ = drivers::LinkState::WaitingForAutopilot;

  Vec3 batch_[drivers::PointFeed::kMaxPoints];
  Vec3 obstacle_points_[drivers::mavlink::ObstacleDistance::kSectors];
  std::size_t obstacle_count_ = 0;
  bool obstacle_pending_ = false;

  SchedulerTask tasks_[kTasks];
  Scheduler<kTasks> scheduler_;
  NodeCounters counters_;
};

/// Writes one line "cella_node: <text>\n" to stderr with a single write(2); printf format,
/// at most 300 characters. No heap.
void log_line(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace cella::node
