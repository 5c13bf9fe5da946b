// Cortex-M image: flies the fixed wall scenario (scenario.hpp) with the UAV navigator and
// drives the car scenario, checks arrival and compares the setpoint-sequence hashes with the
// values the host and tx2 tests compare against (expected_hash.hpp).
#include "expected_hash.hpp"
#include "mcu_check.hpp"
#include "scenario.hpp"

namespace {

cella::test::WallWorld g_world(cella::test::wall_world_origin(), 0.2f);
cella::UavNavigator<cella::test::ScenarioSearch> g_uav;
cella::CarNavigator<cella::test::ScenarioCarSearch> g_car;

}  // namespace

int main() {
  cella::board::uart_init();
  cella::board::uart_write("cella planner on " CELLA_MCU_NAME "\r\n");

  const cella::test::UavRun uav = cella::test::run_wall_scenario(g_uav, g_world);
  cella::board::uart_write("wall scenario hash ");
  cella::board::uart_write_hex(uav.hash);
  cella::board::uart_write(" steps ");
  cella::board::uart_write_u32(static_cast<std::uint32_t>(uav.steps));
  cella::board::uart_write("\r\n");
  MCU_CHECK(uav.arrived);
  MCU_CHECK(uav.min_clearance >= 0.3f);
  MCU_CHECK(uav.hash == cella::test::kWallScenarioSetpointHash);

  const cella::test::CarRun car = cella::test::run_car_scenario(g_car, g_world);
  cella::board::uart_write("car scenario hash ");
  cella::board::uart_write_hex(car.hash);
  cella::board::uart_write("\r\n");
  MCU_CHECK(car.arrived);
  MCU_CHECK(car.hash == cella::test::kCarScenarioSetpointHash);
  return cella::mcu_test::finish("planner");
}
