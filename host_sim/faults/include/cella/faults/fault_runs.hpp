// Fault injection runs: one closed-loop flight or drive (run.hpp) with one fault injected
// through the loop's hook points (fault_hooks.hpp), checked at the wire: the MAVLink frames
// the firmware's OffboardLink emitted (the run's .tlog) and the CAN frames its CarActuation
// emitted (the run's candump -L log) are decoded again and every setpoint is checked.
// Host only.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cella::faults {

enum class Fault {
  PoseLost,       ///< UAV: the pose estimate is NaN for 2 s, then returns
  DepthDropout,   ///< UAV: the depth camera returns nothing for 3 s
  CanBusOff,      ///< car: the firmware CAN node is bus-off for 3 s, then recovers
  SerialGarbage,  ///< UAV: 5 s of garbage bursts, byte loss and bit flips both ways (serial)
  OffboardExit,   ///< UAV: a ground station switches the autopilot to POSCTL mid-flight
  ClockJump,      ///< UAV: the companion's clock leaps 10 s ahead, later 10 s back
};

const char* fault_name(Fault f);
std::vector<Fault> all_faults();

/// What the wire showed.
struct WireCheck {
  int setpoints = 0;         ///< SET_POSITION_TARGET_LOCAL_NED frames, or VESC + servo commands
  int nonfinite = 0;         ///< setpoints with a NaN / Inf field
  int limit_violations = 0;  ///< outside the limits listed in fault_runs.cpp
  int bad_frames = 0;        ///< capture records that do not parse
};

struct FaultRun {
  std::string fault;
  std::uint64_t seed = 0;
  std::string outcome;  ///< the run's: arrived, timeout, gave_up
  int collisions = 0;
  WireCheck wire;
  bool recovered = false;               ///< the mission arrived after the fault (OffboardExit: see `held`)
  bool held = false;                    ///< the vehicle stopped / held while the fault lasted
  double hold_latency_s = -1.0;         ///< PoseLost: fault start to the navigator's Hold; else -1
  double max_speed_during_fault = 0.0;  ///< true speed, m/s
  double speed_at_fault = 0.0;          ///< true speed when the fault began, m/s
  std::string behaviour;                ///< one line: what the vehicle did
  double first_contact_s = -1.0;        ///< first trajectory sample touching an obstacle; -1: none
  std::string states;                   ///< "t:state" at every change of the loop's state string
};

/// Runs `fault` with `seed`; captures go to `capture_dir` (created). O(one simulated run).
FaultRun run_fault(Fault fault, std::uint64_t seed, const std::string& capture_dir);

}  // namespace cella::faults
