// The one expected setpoint-sequence hash of the fixed scenario (scenario.hpp, wall test with a
// fully known map), shared by the host and tx2 gtests and the Cortex-M image. Generated once by
// running the scenario; all targets must reproduce it bit for bit.
#pragma once

#include <cstdint>

namespace cella::test {
inline constexpr std::uint32_t kWallScenarioSetpointHash = 0x45f8c07bu;
inline constexpr std::uint32_t kCarScenarioSetpointHash = 0x09575008u;
}  // namespace cella::test
