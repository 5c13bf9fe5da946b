// bench_plan_step --json OUT: per-step wall time (us) and nodes evaluated of the navigators on a
// VoxelRing<64,64,32> at 0.2 m (12.8 x 12.8 x 6.4 m window, recentred on the vehicle every step)
// filled every step by a simulated spherical range sensor (1500 rays, 4.5 m) in box worlds.
// Only the navigator's update() is timed (thread CPU time, CLOCK_THREAD_CPUTIME_ID, so that
// preemption on a shared machine is not counted), not the sensor or the map update.
//   fast_3d : open corridor flight, steps that ran in fast mode; flown in a 20 m and a 200 m
//             world to show the cost does not depend on the world's size
//   avoid_3d: a row of the paper's walls, steps that ran in avoidance mode (cell size 7),
//             without the route guidance (it leads round the walls in fast mode)
//   car_2d  : the Ackermann car through a field of blocks, every planning step
// The navigators are configured as VehicleStack configures them (bench_settings below), and
// fast_3d and car_2d fly the TX2 profiles' route guidance (route_guidance.hpp) as the stack
// configures it; --no-guidance flies them without it (planner.route_guidance: false). With it,
// their figures add the guidance's expansions and map queries per planning step
// (guidance_expansions_p50/max, guidance_map_queries_p50/max), the search rounds
// (guidance_searches) and the periods from a round's start until the vehicle's cell is settled
// (guidance_settle_periods_p50/max).
// --replay N (default 0): each planning step is also run on N copies of the navigator with the
// same input, and the least of those times goes to us_p50_replay_min / us_p99_replay_min: the
// step's cost with warm caches and without the other processes' interference (on a loaded
// shared machine the single-run p99 mostly measures them). The copies' results are dropped.
// --only NAME (fast_3d, avoid_3d or car_2d): run that scenario alone (for profiling; the other
// scenarios report zero steps and "decisions" covers only the one run).
// "decisions": an FNV-1a hash over the bits of every setpoint of all runs. A pure speed change
// (map queries, planner bookkeeping) must leave it unchanged; any other change of it is a change
// of behaviour.
// Ends with one "goal missed: ..." line per goal missed (a scenario's single-run us_p99 above
// kStepP99GoalUs, a flight that does not arrive), or "every goal met". Exit status 0 either way;
// 1 when OUT cannot be written, 2 a bad command line.
#include <time.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cella/navigator.hpp"
#include "cella/profiles.hpp"
#include "cella/vehicle_stack.hpp"
#include "cella/voxel_ring.hpp"

namespace {

// The goal: every scenario's planning step p99 (single run, thread CPU time) within this.
constexpr double kStepP99GoalUs = 20.0;

using cella::Vec3;
// The planners the vehicles fly (profiles.hpp) on the benchmark's own small window.
using Ring = cella::VoxelRing<64, 64, 32>;
using UavStack = cella::VehicleStack<cella::profile::Tx2Uav>;
using CarStack = cella::VehicleStack<cella::profile::Tx2Car>;
using Uav = UavStack::Navigator;
using Car = CarStack::Navigator;

struct Box {
  Vec3 lo, hi;
};

// Slab test: distance along the unit ray to the first box hit, or -1.
float ray_hit(const std::vector<Box>& world, const Vec3& o, const Vec3& d, float range) {
  float best = -1.0f;
  for (const Box& b : world) {
    float t0 = 0.0f, t1 = range;
    bool miss = false;
    for (int i = 0; i < 3 && !miss; ++i) {
      if (std::fabs(d(i)) < 1e-9f) {
        if (o(i) < b.lo(i) || o(i) > b.hi(i)) miss = true;
        continue;
      }
      float a = (b.lo(i) - o(i)) / d(i), c = (b.hi(i) - o(i)) / d(i);
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
      if (t0 > t1) miss = true;
    }
    if (!miss && (best < 0.0f || t0 < best)) best = t0;
  }
  return best;
}

struct Sensor {
  std::vector<Vec3> dirs;
  std::vector<Vec3> points;
  explicit Sensor(int n) {
    const float golden = 2.39996323f;
    for (int i = 0; i < n; ++i) {
      const float z = 1.0f - 2.0f * (static_cast<float>(i) + 0.5f) / static_cast<float>(n);
      const float r = std::sqrt(1.0f - z * z);
      const float a = golden * static_cast<float>(i);
      dirs.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
  }
  void scan(Ring& map, const std::vector<Box>& world, const Vec3& o) {
    points.clear();
    for (const Vec3& d : dirs) {
      const float t = ray_hit(world, o, d, 4.5f);
      points.push_back(t >= 0.0f ? Vec3(o + d * (t + 0.01f)) : Vec3(o + d * 5.0f));
    }
    (void)map.recentre(o);
    (void)map.insert(o, points.data(), points.size());
  }
};

// FNV-1a over the object bytes of every value added (floats by their bits): the decision hash.
struct DecisionHash {
  std::uint32_t h = 2166136261u;
  template <class T>
  void add(const T& value) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof bytes);
    for (const unsigned char c : bytes) h = (h ^ c) * 16777619u;
  }
};

struct Stats {
  std::vector<double> us;
  std::vector<double> nodes;
  std::vector<double> queries;
  std::vector<double> replay_min;
  std::vector<double> guidance_expansions;
  std::vector<double> guidance_queries;
  std::uint32_t searches = 0;          // route guidance search rounds over the flight
  std::vector<double> settle_periods;  // periods from a round's start to the vehicle's cell settled
  // Call after every update: notes when a search round starts and when it settles.
  struct SettleClock {
    std::uint32_t searches = 0;
    int started = 0;
    bool pending = false;
  } settle_clock;
  void note_search(std::uint32_t searches_now, bool settled, int period) {
    SettleClock& c = settle_clock;
    if (searches_now != c.searches) {
      c.searches = searches_now;
      c.started = period;
      c.pending = true;
    }
    if (c.pending && settled) {
      settle_periods.push_back(period - c.started + 1);
      c.pending = false;
    }
  }
  void add(double t, double n, double q, double replay) {
    us.push_back(t);
    nodes.push_back(n);
    queries.push_back(q);
    if (replay >= 0.0) replay_min.push_back(replay);
  }
  void add_guidance(const cella::GuidanceStep& g) {
    guidance_expansions.push_back(g.expansions);
    guidance_queries.push_back(g.map_queries);
  }
  static double quantile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t i = static_cast<std::size_t>(
        std::min<double>(static_cast<double>(v.size() - 1), std::floor(q * static_cast<double>(v.size()))));
    return v[i];
  }
  std::string json(const std::string& extra = "") const {
    char buf[768];
    std::snprintf(
        buf, sizeof buf,
        "{\"us_p50\": %.3f, \"us_p99\": %.3f, \"us_max\": %.3f, \"nodes_p50\": %.0f, \"nodes_max\": %.0f, "
        "\"map_queries_p50\": %.0f, \"map_queries_max\": %.0f, \"steps\": %zu%s}",
        quantile(us, 0.5), quantile(us, 0.99), quantile(us, 1.0), quantile(nodes, 0.5), quantile(nodes, 1.0),
        quantile(queries, 0.5), quantile(queries, 1.0), us.size(), extra.c_str());
    std::string out = buf;
    if (!guidance_expansions.empty()) {
      std::snprintf(buf, sizeof buf,
                    ", \"guidance_expansions_p50\": %.0f, \"guidance_expansions_max\": %.0f, "
                    "\"guidance_map_queries_p50\": %.0f, \"guidance_map_queries_max\": %.0f, "
                    "\"guidance_searches\": %u, \"guidance_settle_periods_p50\": %.0f, "
                    "\"guidance_settle_periods_max\": %.0f}",
                    quantile(guidance_expansions, 0.5), quantile(guidance_expansions, 1.0),
                    quantile(guidance_queries, 0.5), quantile(guidance_queries, 1.0), searches,
                    quantile(settle_periods, 0.5), quantile(settle_periods, 1.0));
      out = out.substr(0, out.size() - 1) + buf;
    }
    if (!replay_min.empty()) {
      std::snprintf(buf, sizeof buf, ", \"us_p50_replay_min\": %.3f, \"us_p99_replay_min\": %.3f}",
                    quantile(replay_min, 0.5), quantile(replay_min, 0.99));
      out = out.substr(0, out.size() - 1) + buf;
    }
    return out;
  }
};

// Thread CPU time: the machine is shared, and wall time would mostly measure preemption.
struct Clock {
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
  }
};

int g_replays = 0;
const char* g_only = nullptr;  // --only: the one scenario to run, or all

bool runs(const char* name) {
  return g_only == nullptr || std::strcmp(g_only, name) == 0;
}

// Replays of one step: save() the navigator before its real update, then min_time() runs
// g_replays copies of that saved state with the same arguments and returns the least time
// (-1 when off). The real update runs first, so its own time stays the cold single run.
template <class Nav>
struct Replayer {
  Nav saved;
  Nav copy;
  void save(const Nav& nav) {
    if (g_replays > 0) saved = nav;
  }
  template <class... Args>
  double min_time(const Args&... args) {
    double best = -1.0;
    for (int r = 0; r < g_replays; ++r) {
      copy = saved;
      const double t0 = Clock::now();
      (void)copy.update(args...);
      const double t = Clock::now() - t0;
      if (best < 0.0 || t < best) best = t;
    }
    return best;
  }
};

bool g_guidance = true;  // --no-guidance: the navigators without route guidance

// The navigators' configurations as a vehicle's configuration file gives them and the stack
// hands them over (stack_config, VehicleStack::navigator_config): the settings below, the
// others at their defaults. The sensor's 4.5 m range is the map's and the guidance's refresh.
cella::VehicleSettings bench_settings() {
  cella::VehicleSettings v;
  v.map_resolution = 0.2f;
  v.sensor_range = 4.5f;
  v.route_guidance = g_guidance;
  return v;
}

UavStack::Config uav_stack_config() {
  cella::VehicleSettings v = bench_settings();
  v.body_radius = 0.2f;  // inflated 0.35 m
  v.safety_margin = 0.15f;
  v.grid = 0.3f;
  v.big_step = 0.6f;
  v.cell_size = 7;
  v.max_speed = 1.5f;
  v.max_accel = 1.5f;
  return cella::stack_config<UavStack>(v);
}

CarStack::Config car_stack_config() {
  cella::VehicleSettings v = bench_settings();
  v.body_radius = 0.15f;  // inflated 0.3 m
  v.safety_margin = 0.15f;
  v.wheelbase = 0.33f;
  v.max_steer = 0.45f;
  v.cell_size = 5;  // the shipped car scenarios' chained primitives
  return cella::stack_config<CarStack>(v);
}

// Flies start -> goal; adds the timing of the steps whose plan mode is `mode` to `out`.
bool fly(Ring& map, Sensor& sensor, const std::vector<Box>& world, const Vec3& start, const Vec3& goal,
         cella::PlanMode mode, Stats& out, DecisionHash& hash, int max_steps) {
  auto nav = std::make_unique<Uav>();
  auto replayer = std::make_unique<Replayer<Uav>>();
  const UavStack::Config stack = uav_stack_config();
  cella::UavNavigatorConfig config = UavStack::navigator_config(stack);
  // The route guidance leads round the walls, so the avoidance mode would hardly run: the
  // avoid_3d flight measures Cell A*'s avoidance steps without it.
  if (mode == cella::PlanMode::Avoid) config.guidance.enabled = false;
  if (!nav->configure(config)) return false;
  (void)map.configure(stack.map_resolution, stack.map, start);
  Vec3 p = start;
  std::uint64_t now = 1000000;
  cella::PoseEstimate pose;
  pose.stamp_us = now;
  pose.position = p;
  sensor.scan(map, world, p);
  (void)nav->update(pose, map, now);
  if (nav->set_goal(goal, map, now) != cella::GoalError::None) return false;
  for (int i = 0; i < max_steps; ++i) {
    now += 50000;
    pose.stamp_us = now;
    pose.position = p;
    sensor.scan(map, world, p);
    replayer->save(*nav);
    const auto t0 = Clock::now();
    const auto s = nav->update(pose, map, now);
    const auto t1 = Clock::now();
    const double replay = replayer->min_time(pose, map, now);
    if (s.planned && s.plan.mode == mode) {
      out.add(t1 - t0, s.plan.nodes_evaluated, s.plan.map_queries + s.guard_queries, replay);
      if (config.guidance.enabled) out.add_guidance(s.guidance);
    }
    if (config.guidance.enabled) out.note_search(nav->guidance().searches(), nav->guidance().settled(), i);
    hash.add(s.setpoint.position);
    hash.add(s.setpoint.velocity);
    hash.add(s.setpoint.yaw);
    hash.add(s.plan.mode);
    for (const Vec3& n : s.plan.path) hash.add(n);
    p += (s.setpoint.position - p) * 0.35f;
    if (s.state == cella::MissionState::Arrived) {
      out.searches += nav->guidance().searches();
      return true;
    }
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  const char* out_path = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--json") == 0 && i + 1 < argc) out_path = argv[++i];
    if (std::strcmp(argv[i], "--replay") == 0 && i + 1 < argc) g_replays = std::atoi(argv[++i]);
    if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc) g_only = argv[++i];
    if (std::strcmp(argv[i], "--no-guidance") == 0) g_guidance = false;
  }
  if (out_path == nullptr ||
      (g_only != nullptr && !runs("fast_3d") && !runs("avoid_3d") && !runs("car_2d"))) {
    std::fprintf(
        stderr,
        "usage: bench_plan_step --json OUT [--replay N] [--only fast_3d|avoid_3d|car_2d] [--no-guidance]\n");
    return 2;
  }
  auto map = std::make_unique<Ring>();
  Sensor sensor(1500);

  // fast_3d: corridor with trees off the line, 20 m and 200 m long.
  Stats fast_small, fast_large;
  DecisionHash hash;
  bool ok = true;
  for (int pass = 0; pass < 2 && runs("fast_3d"); ++pass) {
    const float length = pass == 0 ? 20.0f : 200.0f;
    std::vector<Box> world;
    for (float x = 3.0f; x < length; x += 4.0f) {
      world.push_back({Vec3(x, 2.0f, 0.0f), Vec3(x + 0.4f, 2.4f, 5.0f)});
      world.push_back({Vec3(x + 2.0f, -2.4f, 0.0f), Vec3(x + 2.4f, -2.0f, 5.0f)});
    }
    ok &= fly(*map, sensor, world, Vec3(0.0f, 0.0f, 2.5f), Vec3(length, 0.0f, 2.5f), cella::PlanMode::Fast,
              pass == 0 ? fast_small : fast_large, hash, 20000);
  }
  // avoid_3d: a row of the paper's walls (4 m wide, full height), alternating offsets.
  Stats avoid;
  if (runs("avoid_3d")) {
    std::vector<Box> world;
    for (int k = 0; k < 6; ++k) {
      const float x = 3.5f + 8.0f * static_cast<float>(k);
      const float y = (k % 2 == 0) ? 0.0f : 0.8f;
      world.push_back({Vec3(x - 0.2f, y - 2.0f, -1.0f), Vec3(x + 0.2f, y + 2.0f, 8.0f)});
    }
    ok &= fly(*map, sensor, world, Vec3(0.0f, 0.0f, 2.5f), Vec3(50.0f, 0.0f, 2.5f), cella::PlanMode::Avoid,
              avoid, hash, 20000);
  }
  // car_2d: blocks, several goals.
  Stats car_stats;
  int car_arrived = runs("car_2d") ? 0 : 1;
  if (runs("car_2d")) {
    std::vector<Box> world;
    for (int k = 0; k < 5; ++k) {
      const float x = 3.0f + 4.0f * static_cast<float>(k);
      const float y = (k % 2 == 0) ? -0.5f : 0.8f;
      world.push_back({Vec3(x, y - 1.0f, -1.0f), Vec3(x + 0.6f, y + 1.0f, 3.0f)});
    }
    auto car = std::make_unique<Car>();
    auto replayer = std::make_unique<Replayer<Car>>();
    const CarStack::Config stack = car_stack_config();
    const cella::CarNavigatorConfig cc = CarStack::navigator_config(stack);
    if (!car->configure(cc)) ok = false;
    Vec3 p(0.0f, 0.0f, 1.0f);
    float theta = 0.0f;
    (void)map->configure(stack.map_resolution, stack.map, p);
    std::uint64_t now = 1000000;
    cella::PoseEstimate pose;
    pose.stamp_us = now;
    pose.position = p;
    sensor.scan(*map, world, p);
    (void)car->update(pose, *map, now);
    if (car->set_goal(Vec3(24.0f, 0.0f, 1.0f), *map, now) != cella::GoalError::None) ok = false;
    for (int i = 0; i < 20000; ++i) {
      now += 50000;
      pose.stamp_us = now;
      pose.position = p;
      pose.yaw = theta;
      sensor.scan(*map, world, p);
      replayer->save(*car);
      const auto t0 = Clock::now();
      const auto s = car->update(pose, *map, now);
      const auto t1 = Clock::now();
      const double replay = replayer->min_time(pose, *map, now);
      if (s.planned) {
        car_stats.add(t1 - t0, s.plan.nodes_evaluated, s.plan.map_queries + s.guard_queries, replay);
        if (cc.guidance.enabled) car_stats.add_guidance(s.guidance);
      }
      if (cc.guidance.enabled)
        car_stats.note_search(car->guidance().searches(), car->guidance().settled(), i);
      hash.add(s.setpoint.speed);
      hash.add(s.setpoint.steer);
      hash.add(s.plan.mode);
      for (const auto& n : s.plan.path) hash.add(n.position);
      const float dl = s.setpoint.speed * 0.05f;
      p += Vec3(dl * std::cos(theta), dl * std::sin(theta), 0.0f);
      theta += dl * std::tan(s.setpoint.steer) / cc.search.wheelbase;
      if (s.state == cella::MissionState::Arrived) {
        car_stats.searches += car->guidance().searches();
        ++car_arrived;
        break;
      }
    }
  }

  char decisions[32];
  std::snprintf(decisions, sizeof decisions, "\"0x%08x\"", static_cast<unsigned>(hash.h));
  char extra[256];
  std::snprintf(extra, sizeof extra, ", \"us_p99_world_20m\": %.3f, \"us_p99_world_200m\": %.3f",
                Stats::quantile(fast_small.us, 0.99), Stats::quantile(fast_large.us, 0.99));
  std::string json = "{\"plan_step\": {\"fast_3d\": " + fast_large.json(extra) +
                     ", \"avoid_3d\": " + avoid.json(", \"cell_size\": 7") +
                     ", \"car_2d\": " + car_stats.json() +
                     ", \"all_arrived\": " + ((ok && car_arrived == 1) ? "true" : "false") +
                     ", \"decisions\": " + decisions + "}}\n";
  std::FILE* f = std::fopen(out_path, "w");
  if (f == nullptr || std::fputs(json.c_str(), f) < 0 || std::fclose(f) != 0) {
    std::fprintf(stderr, "bench_plan_step: cannot write %s\n", out_path);
    return 1;
  }
  std::fputs(json.c_str(), stdout);
  int missed = 0;
  const struct {
    const char* name;
    const Stats& stats;
  } scenarios[] = {{"fast_3d", fast_large}, {"avoid_3d", avoid}, {"car_2d", car_stats}};
  for (const auto& s : scenarios) {
    const double p99 = Stats::quantile(s.stats.us, 0.99);
    if (!s.stats.us.empty() && p99 > kStepP99GoalUs) {
      std::printf("goal missed: plan_step %s p99 %.1f us > %.1f us\n", s.name, p99, kStepP99GoalUs);
      ++missed;
    }
  }
  if (!(ok && car_arrived == 1)) {
    std::printf("goal missed: plan_step flights did not all arrive (their step figures are partial)\n");
    ++missed;
  }
  if (missed == 0) std::printf("bench_plan_step: every goal met (step p99 <= %.1f us)\n", kStepP99GoalUs);
  return 0;
}
