// bench_monte_carlo: N seeded random worlds for the UAV and N for the car (monte_carlo.hpp).
//   bench_monte_carlo --json OUT [--worlds N] [--first-seed S] [--out-dir DIR] [--vehicles uav|car|both]
// Writes {"monte_carlo": {"uav": {worlds, success_rate, collisions, arrived, no_path_exists,
// planner_failed, mean_mission_time_s, mean_path_ratio, min_clearance_m (the least body
// clearance over all worlds, truth) and min_clearance_seed, collision_seeds, no_path_seeds,
// planner_failed_seeds, replay}, "car": {...}}} and the scenario of every failed world and of the one with
// the least clearance as DIR/<vehicle>_<seed>.yaml, so that
//   cella-sim run DIR/uav_17.yaml --seed 17
// replays it exactly (the same world and the same run seed).
//   bench_monte_carlo --json OUT --scans DIR [--flights N] [--only A,B] [--first-seed S] [--out-dir DIR]
// flies N flights (default 200) over the five OctoMap scans in DIR instead (monte_carlo.hpp:
// shipped_scans, run_scan_flight), N/5 per scan (only the scans named by --only, if given), and
// writes {"monte_carlo_scans": {flights,
// arrived, success_rate, collisions, min_clearance_m and min_clearance_flight, mean_path_ratio
// (walked / the reachability search's path), failures {collision, gave_up, timeout, refused},
// unreachable_drawn, wall_time_s, realtime_factor, failed_flights, replay, scans: {<name>: the
// same per scan}}}, with the scenario of every failed flight and of the least clearance's as
// DIR/scan_<name>_<seed>.yaml.
// Ends with one "goal missed: ..." line per goal below that a vehicle misses (or "every goal
// met"); exit status 0 either way, 1 only when the results cannot be written, 2 a bad command line.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cella/monte_carlo/monte_carlo.hpp"

namespace mc = cella::monte_carlo;

namespace {

// The goals, per vehicle: arrive in at least this share of the worlds, and never collide.
constexpr double kSuccessGoal = 0.995;
constexpr int kCollisionsGoal = 0;
// Over the scans: arrive in at least this share of the flights, and never collide.
constexpr double kScanSuccessGoal = 0.95;

struct VehicleResult {
  std::string json;
  double success_rate = 0.0;
  int arrived = 0, worlds = 0, collisions = 0;
};

std::string list(const std::vector<std::uint64_t>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

VehicleResult run_vehicle(mc::Vehicle v, int worlds, std::uint64_t first, const std::string& dir) {
  const char* name = v == mc::Vehicle::Uav ? "uav" : "car";
  int ok = 0, collisions = 0, thin = 0, thin_ok = 0, thin_collisions = 0;
  std::vector<std::uint64_t> collided, no_path, failed;
  double time_sum = 0, ratio_sum = 0, least = 1e9;
  std::uint64_t least_seed = 0;
  std::string profile;
  for (int i = 0; i < worlds; ++i) {
    const std::uint64_t seed = first + static_cast<std::uint64_t>(i);
    const mc::WorldRun w = mc::run_world(v, seed);
    collisions += w.collisions;
    thin += w.thin;
    thin_ok += w.thin && w.success;
    thin_collisions += w.thin ? w.collisions : 0;
    profile = w.profile;
    if (w.min_clearance_m < least) least = w.min_clearance_m, least_seed = seed;
    if (w.collisions > 0) collided.push_back(seed);
    if (w.success) {
      ++ok;
      time_sum += w.mission_time_s;
      ratio_sum += w.path_length_m / w.straight_line_m;
    } else {
      (w.failure == "no_path_exists" ? no_path : failed).push_back(seed);
      std::ofstream(dir + "/" + name + "_" + std::to_string(seed) + ".yaml") << mc::world_yaml(v, seed);
    }
    std::printf("%s %4llu %-8s collisions %d oracle %s%s %s\n", name, static_cast<unsigned long long>(seed),
                w.outcome.c_str(), w.collisions, w.oracle_path ? "path" : "none", w.thin ? " thin" : "",
                w.failure.c_str());
    std::fflush(stdout);
  }
  // The tightest world too, so its closest pass can be replayed.
  std::ofstream(dir + "/" + name + "_" + std::to_string(least_seed) + ".yaml")
      << mc::world_yaml(v, least_seed);
  const double success_rate = worlds ? static_cast<double>(ok) / worlds : 0.0;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "\"%s\": {\"profile\": \"%s\", \"worlds\": %d, \"success_rate\": %.4f, \"collisions\": %d, "
                "\"arrived\": %d, "
                "\"no_path_exists\": %zu, \"planner_failed\": %zu, \"mean_mission_time_s\": %.2f, "
                "\"mean_path_ratio\": %.3f, \"min_clearance_m\": %.3f, \"min_clearance_seed\": %llu, ",
                name, profile.c_str(), worlds, success_rate, collisions, ok, no_path.size(), failed.size(),
                ok ? time_sum / ok : 0.0, ok ? ratio_sum / ok : 0.0, least,
                static_cast<unsigned long long>(least_seed));
  char thin_buf[160];
  std::snprintf(thin_buf, sizeof thin_buf,
                "\"thin_worlds\": %d, \"thin_arrived\": %d, \"thin_collisions\": %d, ", thin, thin_ok,
                thin_collisions);
  std::printf(
      "%s: %d of %d worlds arrived, %d collisions; with thin obstacles %d of %d arrived, %d collisions\n",
      name, ok, worlds, collisions, thin_ok, thin, thin_collisions);
  const std::string json = std::string(buf) + thin_buf + "\"collision_seeds\": " + list(collided) +
                           ", \"no_path_seeds\": " + list(no_path) +
                           ", \"planner_failed_seeds\": " + list(failed) + ", \"replay\": \"cella-sim run " +
                           dir + "/" + name + "_<seed>.yaml --seed <seed>\"}";
  return {json, success_rate, ok, worlds, collisions};
}

// Prints one "goal missed:" line per goal the vehicle misses; returns how many.
int print_missed_goals(const char* vehicle, const VehicleResult& r) {
  int missed = 0;
  if (r.success_rate < kSuccessGoal) {
    std::printf("goal missed: %s success %.3f < %.3f (%d of %d worlds)\n", vehicle, r.success_rate,
                kSuccessGoal, r.arrived, r.worlds);
    ++missed;
  }
  if (r.collisions > kCollisionsGoal) {
    std::printf("goal missed: %s collisions %d > %d\n", vehicle, r.collisions, kCollisionsGoal);
    ++missed;
  }
  return missed;
}

// Totals of a set of scan flights, as JSON fields.
struct ScanTotals {
  int flights = 0, arrived = 0, collisions = 0, unreachable = 0;
  std::map<std::string, int> failures{{"collision", 0}, {"gave_up", 0}, {"timeout", 0}, {"refused", 0}};
  double ratio_sum = 0, wall = 0, simulated = 0, least = 1e9;
  std::string least_flight;
  void add(const mc::ScanFlight& f) {
    ++flights;
    arrived += f.success;
    collisions += f.collisions;
    unreachable += f.pair.unreachable_drawn;
    if (!f.success) ++failures[f.failure];
    if (f.success) ratio_sum += f.path_length_m / f.pair.reference_m;
    wall += f.wall_time_s;
    simulated += f.mission_time_s;
    if (f.min_clearance_m < least)
      least = f.min_clearance_m, least_flight = f.scan + " " + std::to_string(f.seed);
  }
  [[nodiscard]] double success_rate() const { return flights ? static_cast<double>(arrived) / flights : 0.0; }
  [[nodiscard]] std::string json() const {
    char buf[640];
    std::snprintf(buf, sizeof buf,
                  "\"flights\": %d, \"arrived\": %d, \"success_rate\": %.4f, \"collisions\": %d, "
                  "\"min_clearance_m\": %.3f, \"min_clearance_flight\": \"%s\", \"mean_path_ratio\": %.3f, "
                  "\"failures\": {\"collision\": %d, \"gave_up\": %d, \"timeout\": %d, \"refused\": %d}, "
                  "\"unreachable_drawn\": %d, "
                  "\"wall_time_s\": %.1f, \"realtime_factor\": %.2f",
                  flights, arrived, success_rate(), collisions, least, least_flight.c_str(),
                  arrived ? ratio_sum / arrived : 0.0, failures.at("collision"), failures.at("gave_up"),
                  failures.at("timeout"), failures.at("refused"), unreachable, wall,
                  wall > 0 ? simulated / wall : 0.0);
    return buf;
  }
};

// The scan flights; returns whether every scan could be read.
bool run_scans(const std::string& scan_dir, int flights, const std::string& only, std::uint64_t first,
               const std::string& dir, std::ostream& out) {
  std::vector<mc::Scan> scans = mc::shipped_scans(scan_dir);
  const int per_scan = (flights + static_cast<int>(scans.size()) - 1) / static_cast<int>(scans.size());
  if (!only.empty()) {
    const std::string list = "," + only + ",";
    scans.erase(
        std::remove_if(scans.begin(), scans.end(),
                       [&](const mc::Scan& s) { return list.find("," + s.name + ",") == std::string::npos; }),
        scans.end());
  }
  ScanTotals total;
  std::string per, failed, profile;
  for (const mc::Scan& scan : scans) {
    std::unique_ptr<cella::sim::OctreeLayer> layer;
    try {
      layer = std::make_unique<cella::sim::OctreeLayer>(scan.file, cella::sim::Vec3d::Zero());
    } catch (const std::exception& e) {
      std::cerr << "bench_monte_carlo: " << e.what() << "\n";
      return false;
    }
    ScanTotals t;
    for (int i = 0; i < per_scan; ++i) {
      const std::uint64_t seed = first + static_cast<std::uint64_t>(i);
      const mc::ScanFlight f = mc::run_scan_flight(scan, *layer, seed);
      const bool least = f.min_clearance_m < total.least;
      t.add(f);
      total.add(f);
      profile = f.profile;
      if (!f.success || least)
        std::ofstream(dir + "/scan_" + scan.name + "_" + std::to_string(seed) + ".yaml")
            << mc::scan_yaml(scan, f.pair, seed);
      if (!f.success)
        failed += std::string(failed.empty() ? "" : ", ") + "\"" + scan.name + " " + std::to_string(seed) +
                  " " + f.failure + "\"";
      std::printf(
          "%-13s %4llu %-8s collisions %d clearance %.3f path %.1f m / reference %.1f m wall %.1f s %s %s\n",
          scan.name.c_str(), static_cast<unsigned long long>(seed), f.outcome.c_str(), f.collisions,
          f.min_clearance_m, f.path_length_m, f.pair.reference_m, f.wall_time_s, f.failure.c_str(),
          f.detail.c_str());
      std::fflush(stdout);
    }
    std::printf("%s: %d of %d flights arrived, %d collisions\n", scan.name.c_str(), t.arrived, t.flights,
                t.collisions);
    per += std::string(per.empty() ? "" : ",\n    ") + "\"" + scan.name +
           "\": {\"indoor\": " + (scan.indoor ? "true" : "false") + ", " + t.json() + "}";
  }
  out << "{\"monte_carlo_scans\": {\"profile\": \"" << profile << "\", " << total.json()
      << ", \"failed_flights\": [" << failed << "], \"replay\": \"cella-sim run " << dir
      << "/scan_<scan>_<seed>.yaml --seed <seed>\",\n  \"scans\": {" << per << "}}}\n";
  std::printf("scans: %d of %d flights arrived, %d collisions, least clearance %.3f m (%s)\n", total.arrived,
              total.flights, total.collisions, total.least, total.least_flight.c_str());
  if (total.success_rate() < kScanSuccessGoal)
    std::printf("goal missed: scan flights success %.3f < %.3f (%d of %d)\n", total.success_rate(),
                kScanSuccessGoal, total.arrived, total.flights);
  if (total.collisions > kCollisionsGoal)
    std::printf("goal missed: scan flights collisions %d > %d\n", total.collisions, kCollisionsGoal);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json_path, dir = "out/bench/monte_carlo";
  int worlds = 1000;
  std::uint64_t first = 1;
  std::string vehicles = "both", scan_dir, only;
  int flights = 200;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
    } else if (a == "--worlds" && i + 1 < argc) {
      worlds = std::atoi(argv[++i]);
    } else if (a == "--first-seed" && i + 1 < argc) {
      first = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--out-dir" && i + 1 < argc) {
      dir = argv[++i];
    } else if (a == "--vehicles" && i + 1 < argc) {
      vehicles = argv[++i];
    } else if (a == "--scans" && i + 1 < argc) {
      scan_dir = argv[++i];
    } else if (a == "--only" && i + 1 < argc) {
      only = argv[++i];
    } else if (a == "--flights" && i + 1 < argc) {
      flights = std::atoi(argv[++i]);
    } else {
      json_path.clear();
      break;
    }
  }
  if (json_path.empty() || worlds < 1 || flights < 1 ||
      (vehicles != "uav" && vehicles != "car" && vehicles != "both")) {
    std::cerr << "usage: bench_monte_carlo --json OUT [--worlds N] [--first-seed S] [--out-dir DIR] "
                 "[--vehicles uav|car|both]\n"
                 "       bench_monte_carlo --json OUT --scans DIR [--flights N] [--only A,B] "
                 "[--first-seed S] [--out-dir DIR]\n";
    return 2;
  }
  std::ofstream out(json_path);  // opened first: an unwritable OUT fails before the long run
  if (!out) {
    std::cerr << "bench_monte_carlo: cannot write " << json_path << "\n";
    return 1;
  }
  std::filesystem::create_directories(dir);
  if (!scan_dir.empty()) {
    if (!run_scans(scan_dir, flights, only, first, dir, out)) return 1;
    out.close();
    if (!out) {
      std::cerr << "bench_monte_carlo: cannot write " << json_path << "\n";
      return 1;
    }
    return 0;
  }
  const bool do_uav = vehicles != "car", do_car = vehicles != "uav";
  const VehicleResult uav = do_uav ? run_vehicle(mc::Vehicle::Uav, worlds, first, dir) : VehicleResult{};
  const VehicleResult car = do_car ? run_vehicle(mc::Vehicle::Car, worlds, first, dir) : VehicleResult{};
  out << "{\"monte_carlo\": {" << uav.json << (do_uav && do_car ? ",\n  " : "") << car.json << "}}\n";
  out.close();
  if (!out) {
    std::cerr << "bench_monte_carlo: cannot write " << json_path << "\n";
    return 1;
  }
  const int missed =
      (do_uav ? print_missed_goals("UAV", uav) : 0) + (do_car ? print_missed_goals("car", car) : 0);
  if (missed == 0)
    std::printf("bench_monte_carlo: every goal met (success >= %.3f, collisions <= %d per vehicle)\n",
                kSuccessGoal, kCollisionsGoal);
  return 0;
}
