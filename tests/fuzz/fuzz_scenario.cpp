// Fuzzes the simulator's scenario reader (YAML) with arbitrary text. The contract: a bad
// scenario throws ScenarioError naming file, line and field; nothing else escapes, and an
// accepted scenario has finite start / goal and positive rates and limits. Inputs that name a
// file (world.grid.file, world.octomap.file) are skipped: the fuzzer must not read the disk.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "cella/sim/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (text.find("file") != std::string::npos) return 0;
  try {
    const cella::sim::Scenario s = cella::sim::parse_scenario(text, "/nonexistent/fuzz.yaml");
    if (!s.start.allFinite() || !s.goal.allFinite()) std::abort();
    if (!(s.time_limit > 0) || !(s.physics_hz > 0) || !(s.planner.rate_hz > 0)) std::abort();
    if (!(s.goal_tolerance > 0) || !std::isfinite(s.goal_tolerance)) std::abort();
  } catch (const cella::sim::ScenarioError& e) {
    if (e.file.empty()) std::abort();
  }
  return 0;
}
