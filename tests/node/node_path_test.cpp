// One stack: cella_node's own loop (NodeLoop, configured from an INI file) flown through a
// shipped scenario with the simulator's serial link, camera and simulated PX4 in place of its
// devices sends the autopilot the same setpoint stream, bit for bit, as `cella-sim run` of that
// scenario (whose companion is the shared VehicleRuntime of the tx2_uav profile). The hash is
// the simulated PX4's, over every SET_POSITION_TARGET_LOCAL_NED it received.
#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cella/sim/companion.hpp"
#include "cella/sim/run.hpp"
#include "cella/sim/scenario.hpp"
#include "node_config.hpp"
#include "node_loop.hpp"

namespace {

using namespace cella;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// cella_node's loop as the simulator's companion.
class NodeCompanion final : public sim::Companion {
 public:
  NodeCompanion(const std::string& conf_text, const sim::CompanionLinks& links) {
    node::ConfigError ce;
    auto ini = node::IniFile::parse(conf_text, "wall.conf", ce);
    if (!ini) throw std::runtime_error(ce.message);
    auto config = node::load_node_config(*ini, ce);
    if (!config) throw std::runtime_error(ce.message);
    node::NodeDevices d;
    d.clock = &links.clock;
    d.serial = &links.mavlink;
    d.points = &links.points;
    node::OpenError oe;
    loop_ = node::NodeLoop::open(*config, oe, d);
    if (!loop_) throw std::runtime_error(oe.message);
  }
  void run_until_us(port::Micros end_us) override { loop_->run_until_us(end_us); }
  std::uint64_t plan_periods() const override { return loop_->plan_periods(); }
  const drivers::PlanReport& last_plan() const override { return loop_->last_plan(); }

 private:
  std::unique_ptr<node::NodeLoop> loop_;
};

sim::RunResult fly_node(const sim::Scenario& s, std::uint64_t seed, const std::string& conf_text) {
  sim::RunOptions o;
  o.companion = [&](const sim::Scenario&, const sim::CompanionLinks& l) {
    return std::make_unique<NodeCompanion>(conf_text, l);
  };
  return sim::run_scenario(s, seed, o);
}

struct Flights {
  sim::Scenario scenario;
  std::string conf;
  sim::RunResult sim_run, node_run;
};

const Flights& flights() {
  static const Flights f = [] {
    Flights x;
    x.scenario = sim::load_scenario(CELLA_WALL_SCENARIO);
    x.conf = read_text(CELLA_WALL_CONF);
    x.sim_run = sim::run_scenario(x.scenario, x.scenario.seed, sim::RunOptions{});
    x.node_run = fly_node(x.scenario, x.scenario.seed, x.conf);
    return x;
  }();
  return f;
}

TEST(NodePath, ShippedWallScenarioArrivesThroughCellaNodesLoop) {
  const auto& f = flights();
  EXPECT_EQ(f.node_run.outcome, "arrived");
  EXPECT_EQ(f.node_run.collisions, 0);
  EXPECT_GT(f.node_run.setpoints_sent, 100u);
}

TEST(NodePath, SetpointStreamEqualsTheSimulatorsBitForBit) {
  const auto& f = flights();
  ASSERT_EQ(f.sim_run.outcome, "arrived");
  EXPECT_NE(f.sim_run.setpoint_hash, 0u);
  EXPECT_EQ(f.node_run.setpoints_sent, f.sim_run.setpoints_sent);
  EXPECT_EQ(f.node_run.setpoint_hash, f.sim_run.setpoint_hash)
      << "cella_node's loop and cella-sim's companion sent different setpoints";
  EXPECT_EQ(f.node_run.plan_steps, f.sim_run.plan_steps);
}

// The comparison sees a one-key difference: the same file with another safety margin.
TEST(NodePath, OneChangedKeyChangesTheStream) {
  const auto& f = flights();
  std::string conf = f.conf;
  const std::string key = "safety_margin = 0.3";
  const auto at = conf.find(key);
  ASSERT_NE(at, std::string::npos);
  conf.replace(at, key.size(), "safety_margin = 0.4");
  const sim::RunResult changed = fly_node(f.scenario, f.scenario.seed, conf);
  EXPECT_NE(changed.setpoint_hash, f.sim_run.setpoint_hash);
}

}  // namespace
