// cella_node's platform part: the devices a configuration names (serial port to the
// autopilot, SocketCAN, the UDP point feed) around the vehicle's VehicleStack (the tx2_uav or
// tx2_car profile: map, navigator, per-period policy) and the shared VehicleRuntime
// (drivers/vehicle_runtime.hpp: its static task table runs link, points, plan and status),
// plus the log lines. main.cpp only parses the command line, installs the signal handlers and
// calls open(), run() and shutdown(); everything here is testable in-process, and NodeDevices
// puts the simulator's devices in place of the real ones (the node-path test flies a shipped
// scenario through this code and compares the setpoint stream with cella-sim's).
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
#include "cella/drivers/point_source.hpp"
#include "cella/drivers/vehicle_runtime.hpp"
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

/// The runtime's counters (point batches from every source, plan steps, ...) and the node's own.
struct NodeCounters : drivers::RuntimeCounters {
  std::uint64_t obstacle_messages = 0;     ///< OBSTACLE_DISTANCE handed to the map
  std::uint64_t obstacle_rejected = 0;     ///< OBSTACLE_DISTANCE with a bad frame/increment, or no pose
  std::uint64_t obstacle_overwritten = 0;  ///< replaced by a newer one before the points task ran
  std::uint64_t vesc_status_warnings = 0;  ///< the VESC's status stream went missing (logged)
};

/// Devices to use instead of the ones the configuration names (tests, the simulator): each
/// one set replaces its device ([mavlink] device, [can] interface, [points]) and the clock.
/// They must outlive the loop.
struct NodeDevices {
  port::Clock* clock = nullptr;
  port::SerialStream* serial = nullptr;
  port::CanBus* can = nullptr;
  drivers::PointSource* points = nullptr;
};

class NodeLoop {
 public:
  using UavStack = VehicleStack<profile::Tx2Uav>;
  using CarStack = VehicleStack<profile::Tx2Car>;
  using UavRuntime = drivers::VehicleRuntime<profile::Tx2Uav>;
  using CarRuntime = drivers::VehicleRuntime<profile::Tx2Car>;

  /// Opens the serial device, the CAN interface and the UDP socket the configuration names
  /// (or takes `devices`), configures the stack and the runtime's schedule and asks the
  /// autopilot for offboard control (a car on CAN drives its actuators itself). nullptr with
  /// `error` (naming the key) on failure. Allocates; a few system calls.
  static std::unique_ptr<NodeLoop> open(const NodeConfig& config, OpenError& error,
                                        const NodeDevices& devices = {});
  ~NodeLoop();
  NodeLoop(const NodeLoop&) = delete;
  NodeLoop& operator=(const NodeLoop&) = delete;

  /// Runs the schedule in real time until `stop` is non-zero (checked every 50 ms). No heap.
  void run(const volatile std::sig_atomic_t& stop);
  /// Runs the schedule for `duration_us` on the loop's clock (tests). No heap.
  void run_for_us(std::uint64_t duration_us);
  /// Runs the schedule until `end_us` on the loop's clock (a simulator's virtual clock). No heap.
  void run_until_us(port::Micros end_us);
  /// Ends as [mission] end says. hold: neutral output, streamed for a few periods so it
  /// reaches the vehicle: the UAV holds position where it is now (position setpoint at the
  /// current pose, no yaw), the car gets zero throttle and centred steering (~0.3 s). land /
  /// rtl / disarm: the stream stops and the command goes out until the autopilot accepts it
  /// (at most 2 s; a car on CAN: neutral commands for 0.3 s). No heap. It is begin_shutdown(),
  /// then shutdown_step() every kShutdownStepUs until it returns false.
  void shutdown();
  static constexpr port::Micros kShutdownStepUs = 5000;
  /// Starts the end shutdown() describes (a simulator steps it with its own clock). O(1).
  void begin_shutdown();
  /// One step of the end begun: the hold or neutral output, the link and CAN polled; false
  /// (and the log's last lines written) once it is over. O(OffboardLink::poll).
  bool shutdown_step();

  [[nodiscard]] NodeCounters counters() const;
  /// The UDP feed's counters and port (zero when NodeDevices gave the points).
  [[nodiscard]] UdpPointCounters point_counters() const {
    return udp_ ? udp_->counters() : UdpPointCounters{};
  }
  [[nodiscard]] std::uint16_t point_port() const { return udp_ ? udp_->port() : 0u; }
  /// The UAV's map (type = uav only; a car's is car_map()).
  [[nodiscard]] const UavStack::Map& map() const { return uav_->map(); }
  [[nodiscard]] const CarStack::Map& car_map() const { return car_->map(); }
  [[nodiscard]] MissionState mission_state() const;
  [[nodiscard]] const drivers::OffboardLink* link() const { return link_.get(); }
  [[nodiscard]] const drivers::MissionClient* mission_client() const { return mission_.get(); }
  [[nodiscard]] const drivers::CarActuation* actuation() const { return actuation_.get(); }
  [[nodiscard]] const Scheduler<UavRuntime::kTaskCount>& scheduler() const {
    return uav_rt_ ? uav_rt_->scheduler() : car_rt_->scheduler();
  }
  [[nodiscard]] std::uint32_t tick_us() const { return scheduler().tick_us(); }
  /// The plan report of the last plan period (simulator runs). O(1).
  [[nodiscard]] const drivers::PlanReport& last_plan() const { return observer_.last_plan; }
  [[nodiscard]] std::uint64_t plan_periods() const { return observer_.plan_periods; }

 private:
  NodeLoop() = default;

  // OBSTACLE_DISTANCE from the autopilot (the link's accepted frames) as a point source: the
  // newest message's points, placed with the pose at its arrival.
  class ObstaclePoints final : public drivers::AcceptedFrameSink, public drivers::PointSource {
   public:
    explicit ObstaclePoints(NodeLoop& loop) : loop_(loop) {}
    void on_frame(const drivers::mavlink::Frame& frame) override;
    Poll poll(drivers::PointBatchHeader& header, Vec3* points, std::size_t capacity) override;

   private:
    NodeLoop& loop_;
    Vec3 points_[drivers::mavlink::ObstacleDistance::kSectors];
    Vec3 origin_ = Vec3::Zero();
    std::size_t count_ = 0;
    bool pending_ = false;
  };

  // The log lines of what the runtime reports.
  class Log final : public drivers::RuntimeObserver {
   public:
    explicit Log(NodeLoop& loop) : loop_(loop) {}
    void on_link_event(const drivers::LinkEvent& e) override;
    void on_link_state(drivers::LinkState from, drivers::LinkState to) override;
    void on_goal(const Vec3& goal, bool accepted, GoalError error) override;
    void on_plan(const drivers::PlanReport& r) override;
    void on_status() override;
    void on_mission(const drivers::MissionNote& note) override;
    drivers::PlanReport last_plan{};
    std::uint64_t plan_periods = 0;  ///< reported plan periods (each with a pose)

   private:
    NodeLoop& loop_;
    MissionState last_state_ = MissionState::Idle;
  };

  bool pose(PoseEstimate& out) const;
  void status();
  /// Logs once each time the VESC's status stream goes missing (off on a default VESC).
  void watch_vesc_status();
  bool vesc_status_missing_ = false;

  NodeConfig config_;
  port::linux_port::PosixClock posix_clock_;
  port::Clock* clock_ = &posix_clock_;
  port::linux_port::TermiosSerial serial_;
  port::linux_port::SocketCan can_;
  std::unique_ptr<UdpPointSource> udp_;
  ObstaclePoints obstacle_points_{*this};
  Log observer_{*this};
  std::unique_ptr<drivers::OffboardLink> link_;
  std::unique_ptr<drivers::MissionClient> mission_;  ///< the autopilot's mission, a ground station's go-to
  std::unique_ptr<drivers::CarActuation> actuation_;

  std::unique_ptr<UavStack> uav_;  ///< the one of the two that the vehicle type names
  std::unique_ptr<CarStack> car_;
  std::unique_ptr<UavRuntime> uav_rt_;
  std::unique_ptr<CarRuntime> car_rt_;
  NodeCounters counters_;  ///< the node's own (obstacle_*)
  struct Stopping {
    bool active = false;
    bool by_link = false;  ///< the end command goes to the autopilot (not a car's own CAN)
    port::Micros deadline_us = 0;
    drivers::SetpointEnu hold{};
  } stop_;
};

/// Writes one line "cella_node: <text>\n" to stderr with a single write(2); printf format,
/// at most 300 characters. No heap.
void log_line(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace cella::node
