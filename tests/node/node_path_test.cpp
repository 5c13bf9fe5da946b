// One stack: cella_node's own loop (NodeLoop, configured from an INI file) flown through a
// shipped scenario with the simulator's serial link, CAN bus, sensor and simulated PX4 / VESC in
// place of its devices sends the vehicle the same stream, bit for bit, as `cella-sim run` of
// that scenario (whose companion is the shared VehicleRuntime of the tx2_uav / tx2_car
// profile). The hash is the vehicle's: the simulated PX4's over every
// SET_POSITION_TARGET_LOCAL_NED it received, the simulated VESC and servo's over every CAN
// frame.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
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
    auto ini = node::IniFile::parse(conf_text, "node.conf", ce);
    if (!ini) throw std::runtime_error(ce.message);
    auto config = node::load_node_config(*ini, ce);
    if (!config) throw std::runtime_error(ce.message);
    node::NodeDevices d;
    d.clock = &links.clock;
    d.serial = &links.mavlink;
    d.points = &links.points;
    d.can = links.can;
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

// The shipped scenario and its vehicle in cella_node's keys, flown both ways once.
const Flights& flights(const std::string& scenario, const std::string& conf) {
  static std::map<std::string, Flights> cache;
  auto it = cache.find(scenario);
  if (it != cache.end()) return it->second;
  Flights x;
  x.scenario = sim::load_scenario(std::string(CELLA_SCENARIOS) + "/" + scenario + ".yaml");
  x.conf = read_text(std::string(CELLA_NODE_CONFS) + "/" + conf);
  x.sim_run = sim::run_scenario(x.scenario, x.scenario.seed, sim::RunOptions{});
  x.node_run = fly_node(x.scenario, x.scenario.seed, x.conf);
  return cache.emplace(scenario, std::move(x)).first->second;
}

struct Case {
  const char* scenario;
  const char* conf;
  const char* changed_key;  ///< a line of the file and its replacement
  const char* changed_to;
};

class NodePath : public ::testing::TestWithParam<Case> {};

TEST_P(NodePath, ShippedScenarioArrivesThroughCellaNodesLoop) {
  const auto& f = flights(GetParam().scenario, GetParam().conf);
  EXPECT_EQ(f.node_run.outcome, "arrived");
  EXPECT_EQ(f.node_run.collisions, 0);
  EXPECT_GT(f.node_run.setpoints_sent, 100u);
}

TEST_P(NodePath, StreamEqualsTheSimulatorsBitForBit) {
  const auto& f = flights(GetParam().scenario, GetParam().conf);
  ASSERT_EQ(f.sim_run.outcome, "arrived");
  EXPECT_NE(f.sim_run.setpoint_hash, 0u);
  EXPECT_EQ(f.node_run.setpoints_sent, f.sim_run.setpoints_sent);
  EXPECT_EQ(f.node_run.setpoint_hash, f.sim_run.setpoint_hash)
      << "cella_node's loop and cella-sim's companion sent different streams";
  EXPECT_EQ(f.node_run.plan_steps, f.sim_run.plan_steps);
}

// The comparison sees a one-key difference in the file.
TEST_P(NodePath, OneChangedKeyChangesTheStream) {
  const auto& f = flights(GetParam().scenario, GetParam().conf);
  std::string conf = f.conf;
  const std::string key = GetParam().changed_key;
  const auto at = conf.find(key);
  ASSERT_NE(at, std::string::npos);
  conf.replace(at, key.size(), GetParam().changed_to);
  const sim::RunResult changed = fly_node(f.scenario, f.scenario.seed, conf);
  EXPECT_NE(changed.setpoint_hash, f.sim_run.setpoint_hash);
}

INSTANTIATE_TEST_SUITE_P(
    Shipped, NodePath,
    ::testing::Values(Case{"wall", "wall.conf", "safety_margin = 0.3", "safety_margin = 0.4"},
                      Case{"car_goal_30_43", "car_goal_30_43.conf", "safety_margin = 0.3",
                           "safety_margin = 0.4"}),
    [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.scenario); });

}  // namespace
