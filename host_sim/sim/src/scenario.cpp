#include "cella/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

#include "cella/profiles.hpp"

namespace cella::sim {

ScenarioError::ScenarioError(std::string f, int l, std::string fld, const std::string& message)
    : std::runtime_error(f + ":" + std::to_string(l) + ": " + (fld.empty() ? "" : "field '" + fld + "': ") +
                         message),
      file(std::move(f)),
      field(std::move(fld)),
      line(l) {}

namespace {

// The avoidance layers a profile's planner holds: the limit of planner.cell_size.
std::size_t profile_max_cell_size(const std::string& name) {
  if (name == profile::McuUav::kName) return profile::McuUav::Search::kMaxCellSize;
  if (name == profile::PaperUav::kName) return profile::PaperUav::Search::kMaxCellSize;
  if (name == profile::Tx2Car::kName) return profile::Tx2Car::Search::kMaxLayers;
  if (name == profile::PaperCar::kName) return profile::PaperCar::Search::kMaxLayers;
  return profile::Tx2Uav::Search::kMaxCellSize;
}

// Reads typed fields from one YAML map, naming file, line and dotted field in every error.
class Fields {
 public:
  Fields(const YAML::Node& node, std::string file, std::string prefix)
      : node_(node), file_(std::move(file)), prefix_(std::move(prefix)) {
    if (!node_.IsMap()) fail(node_, prefix_, "expected a mapping (key: value lines)");
  }

  [[noreturn]] void fail(const YAML::Node& at, const std::string& field, const std::string& msg) const {
    throw ScenarioError(file_, at.Mark().line + 1, field, msg);
  }
  std::string path(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }

  /// Every key must be one of `allowed` (catches typos such as `rnage`).
  void only(std::initializer_list<const char*> allowed) const {
    std::set<std::string> ok(allowed.begin(), allowed.end());
    for (const auto& kv : node_) {
      const auto key = kv.first.as<std::string>();
      if (!ok.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(kv.first, path(key), "unknown key (allowed: " + list + ")");
      }
    }
  }

  bool has(const char* key) const { return static_cast<bool>(node_[key]); }
  YAML::Node get(const char* key) const { return node_[key]; }
  YAML::Node need(const char* key) const {
    if (!node_[key]) fail(node_, path(key), "missing");
    return node_[key];
  }

  double number(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(n, field, "expected a number");
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(n, field, "expected a finite number");
      return v;
    } catch (const YAML::Exception&) {
      fail(n, field, "expected a number, got '" + n.Scalar() + "'");
    }
  }
  /// Optional number with a lower bound (exclusive when `strict`).
  void num(const char* key, double& out, double min = -1e300, bool strict = false) const {
    if (!has(key)) return;
    const double v = number(get(key), path(key));
    if (strict ? !(v > min) : !(v >= min)) {
      std::ostringstream m;
      m << "must be " << (strict ? "> " : ">= ") << min << ", got " << v;
      fail(get(key), path(key), m.str());
    }
    out = v;
  }
  void integer(const char* key, int& out, int min) const {
    if (!has(key)) return;
    const double v = number(get(key), path(key));
    if (v != std::floor(v) || v < min || v > 1e6) {
      fail(get(key), path(key), "must be a whole number >= " + std::to_string(min));
    }
    out = static_cast<int>(v);
  }
  /// true or false.
  void boolean(const char* key, bool& out) const {
    if (!has(key)) return;
    const auto n = get(key);
    if (!n.IsScalar() || (n.Scalar() != "true" && n.Scalar() != "false")) {
      fail(n, path(key), "expected true or false");
    }
    out = n.Scalar() == "true";
  }
  void probability(const char* key, double& out) const {
    num(key, out, 0.0);
    if (has(key) && out >= 1.0) fail(get(key), path(key), "must be in [0, 1)");
  }
  std::string text(const char* key) const {
    const auto n = need(key);
    if (!n.IsScalar()) fail(n, path(key), "expected a string");
    return n.Scalar();
  }
  /// [x, y] or [x, y, z] (z defaults to `z_default`).
  Vec3d vec(const YAML::Node& n, const std::string& field, std::size_t min_len, std::size_t max_len,
            double z_default = 0.0) const {
    if (!n.IsSequence() || n.size() < min_len || n.size() > max_len) {
      fail(n, field,
           "expected a list of " + std::to_string(min_len) +
               (min_len == max_len ? "" : " or " + std::to_string(max_len)) + " numbers, e.g. [1, 2" +
               (max_len == 3 ? ", 3]" : "]"));
    }
    Vec3d v(0, 0, z_default);
    for (std::size_t i = 0; i < n.size(); ++i) {
      v[static_cast<Eigen::Index>(i)] = number(n[i], field + "[" + std::to_string(i) + "]");
    }
    return v;
  }
  const YAML::Node& node() const { return node_; }
  const std::string& file() const { return file_; }

 private:
  YAML::Node node_;
  std::string file_, prefix_;
};

std::string resolve(const std::string& base_file, const std::string& rel) {
  namespace fs = std::filesystem;
  fs::path p(rel);
  if (p.is_absolute()) return p.string();
  return (fs::path(base_file).parent_path() / p).lexically_normal().string();
}

void z_range(const Fields& f, const char* key, const std::string& field, double& z0, double& z1) {
  const Vec3d z = f.vec(f.need(key), field, 2, 2);
  if (!(z.y() > z.x())) f.fail(f.get(key), field, "expected [z_min, z_max] with z_max > z_min");
  z0 = z.x();
  z1 = z.y();
}

void read_primitive(World& w, const YAML::Node& item, const std::string& file, const std::string& field) {
  if (!item.IsMap() || item.size() != 1) {
    throw ScenarioError(file, item.Mark().line + 1, field,
                        "each primitive is one of: box: {...}, cylinder: {...}, wall: {...}, pole: {...}, "
                        "beam: {...}, wire: {...}, door_frame: {...}");
  }
  const auto kind = item.begin()->first.as<std::string>();
  const std::string p = field + "." + kind;
  const Fields f(item.begin()->second, file, p);
  if (kind == "box") {
    f.only({"min", "max", "center", "size", "yaw_deg"});
    Box b;
    if (f.has("min") || f.has("max")) {
      const Vec3d lo = f.vec(f.need("min"), p + ".min", 3, 3), hi = f.vec(f.need("max"), p + ".max", 3, 3);
      if (!(hi.array() > lo.array()).all())
        f.fail(f.get("max"), p + ".max", "every component must exceed min's");
      b.center = 0.5 * (lo + hi);
      b.half_size = 0.5 * (hi - lo);
    } else {
      b.center = f.vec(f.need("center"), p + ".center", 3, 3);
      const Vec3d s = f.vec(f.need("size"), p + ".size", 3, 3);
      if (!(s.array() > 0).all()) f.fail(f.get("size"), p + ".size", "sizes must be > 0");
      b.half_size = 0.5 * s;
    }
    double yaw = 0;
    f.num("yaw_deg", yaw);
    b.yaw = yaw * M_PI / 180.0;
    w.boxes.push_back(b);
  } else if (kind == "cylinder") {
    f.only({"center", "radius", "z"});
    Cylinder c;
    const Vec3d xy = f.vec(f.need("center"), p + ".center", 2, 2);
    c.x = xy.x();
    c.y = xy.y();
    f.need("radius");
    f.num("radius", c.radius, 0.0, true);
    z_range(f, "z", p + ".z", c.z_min, c.z_max);
    w.cylinders.push_back(c);
  } else if (kind == "wall") {
    f.only({"from", "to", "thickness", "z"});
    const Vec3d a = f.vec(f.need("from"), p + ".from", 2, 2), b = f.vec(f.need("to"), p + ".to", 2, 2);
    if ((a - b).norm() == 0) f.fail(f.get("to"), p + ".to", "a wall needs from != to");
    double t = 0.2, z0 = 0, z1 = 0;
    f.num("thickness", t, 0.0, true);
    z_range(f, "z", p + ".z", z0, z1);
    w.add_wall(a.x(), a.y(), b.x(), b.y(), t, z0, z1);
  } else if (kind == "pole") {
    f.only({"center", "diameter", "z"});
    Cylinder c;
    const Vec3d xy = f.vec(f.need("center"), p + ".center", 2, 2);
    c.x = xy.x();
    c.y = xy.y();
    double d = 0.05;
    f.num("diameter", d, 0.0, true);
    c.radius = 0.5 * d;
    z_range(f, "z", p + ".z", c.z_min, c.z_max);
    w.cylinders.push_back(c);
  } else if (kind == "beam") {
    f.only({"from", "to", "z", "width", "depth"});
    const Vec3d a = f.vec(f.need("from"), p + ".from", 2, 2), b = f.vec(f.need("to"), p + ".to", 2, 2);
    if ((a - b).norm() == 0) f.fail(f.get("to"), p + ".to", "a beam needs from != to");
    double z = 0, width = 0.1, depth = 0.1;
    f.need("z");
    f.num("z", z);
    f.num("width", width, 0.0, true);
    f.num("depth", depth, 0.0, true);
    w.add_beam(a.x(), a.y(), b.x(), b.y(), z, width, depth);
  } else if (kind == "wire") {
    f.only({"from", "to", "diameter"});
    Wire x;
    x.a = f.vec(f.need("from"), p + ".from", 3, 3);
    x.b = f.vec(f.need("to"), p + ".to", 3, 3);
    double d = 0.02;
    f.num("diameter", d, 0.0, true);
    x.radius = 0.5 * d;
    w.wires.push_back(x);
  } else if (kind == "door_frame") {
    f.only({"center", "yaw_deg", "width", "height", "thickness", "floor"});
    const Vec3d xy = f.vec(f.need("center"), p + ".center", 2, 2);
    double yaw = 0, width = 0.9, height = 2.0, thickness = 0.1, floor = 0;
    f.num("yaw_deg", yaw);
    f.num("width", width, 0.0, true);
    f.num("height", height, 0.0, true);
    f.num("thickness", thickness, 0.0, true);
    f.num("floor", floor);
    w.add_door_frame(xy.x(), xy.y(), yaw * M_PI / 180.0, width, height, thickness, floor);
  } else {
    f.fail(item.begin()->first, field,
           "unknown primitive '" + kind + "' (box, cylinder, wall, pole, beam, wire, door_frame)");
  }
}

void read_world(Scenario& s, const Fields& f) {
  f.only({"ground", "primitives", "grid", "octomap"});
  if (f.has("ground")) s.world.ground_z = f.number(f.get("ground"), "world.ground");
  if (f.has("primitives")) {
    const auto list = f.get("primitives");
    if (!list.IsSequence()) f.fail(list, "world.primitives", "expected a list");
    for (std::size_t i = 0; i < list.size(); ++i) {
      read_primitive(s.world, list[i], f.file(), "world.primitives[" + std::to_string(i) + "]");
    }
  }
  if (f.has("grid")) {
    const Fields g(f.get("grid"), f.file(), "world.grid");
    g.only({"file", "cell", "height", "origin"});
    double cell = 1.0, height = 3.0;
    g.num("cell", cell, 0.0, true);
    g.num("height", height, 0.0, true);
    const Vec3d o = g.has("origin") ? g.vec(g.get("origin"), "world.grid.origin", 2, 2) : Vec3d::Zero();
    const auto path = resolve(f.file(), g.text("file"));
    try {
      s.world.grid = std::make_shared<GridLayer>(path, cell, height, o.x(), o.y());
    } catch (const std::runtime_error& e) {
      g.fail(g.get("file"), "world.grid.file", e.what());
    }
  }
  if (f.has("octomap")) {
    const Fields g(f.get("octomap"), f.file(), "world.octomap");
    g.only({"file", "offset"});
    const Vec3d o = g.has("offset") ? g.vec(g.get("offset"), "world.octomap.offset", 3, 3) : Vec3d::Zero();
    const auto path = resolve(f.file(), g.text("file"));
    try {
      s.world.octree = std::make_shared<OctreeLayer>(path, o);
    } catch (const std::runtime_error& e) {
      g.fail(g.get("file"), "world.octomap.file", e.what());
    }
  }
}

Scenario from_yaml(const YAML::Node& root, const std::string& file) {
  Scenario s;
  s.file = file;
  const Fields f(root, file, "");
  f.only({"name",          "vehicle",        "seed",           "start",      "goal",
          "start_yaw_deg", "goal_tolerance", "time_limit",     "physics_hz", "world",
          "sensor",        "estimate",       "planner",        "uav",        "car",
          "mission_end",   "waypoints",      "mission_source", "goto",       "start_on_ground",
          "autopilot",     "give_up_after"});
  s.name = f.has("name") ? f.text("name") : std::filesystem::path(file).stem().string();
  const auto v = f.text("vehicle");
  if (v == "uav") {
    s.vehicle = VehicleKind::Uav;
  } else if (v == "car") {
    s.vehicle = VehicleKind::Car;
  } else {
    f.fail(f.get("vehicle"), "vehicle", "must be 'uav' or 'car', got '" + v + "'");
  }
  if (f.has("seed")) {
    double seed = 0;
    f.num("seed", seed, 0.0);
    if (!(seed < 18446744073709551616.0) ||
        seed != std::floor(seed)) {  // 2^64: beyond it the cast is undefined
      f.fail(f.get("seed"), "seed", "must be a whole number below 2^64");
    }
    s.seed = static_cast<std::uint64_t>(seed);
  }
  const std::size_t dims = s.vehicle == VehicleKind::Car ? 2 : 3;
  s.start = f.vec(f.need("start"), "start", dims, 3);
  s.goal = f.vec(f.need("goal"), "goal", dims, 3);
  if (s.vehicle == VehicleKind::Car) s.start.z() = s.goal.z() = 0.0;
  if (f.has("waypoints")) {
    const auto list = f.get("waypoints");
    if (!list.IsSequence() || list.size() + 1 > kMaxMissionWaypoints)
      f.fail(list, "waypoints",
             "expected a list of at most " + std::to_string(kMaxMissionWaypoints - 1) +
                 " points (the goal is the mission's last)");
    for (std::size_t i = 0; i < list.size(); ++i) {
      Vec3d w = f.vec(list[i], "waypoints[" + std::to_string(i) + "]", dims, 3);
      if (s.vehicle == VehicleKind::Car) w.z() = 0.0;
      s.waypoints.push_back(w);
    }
  }
  double yaw = 0;
  f.num("start_yaw_deg", yaw);
  s.start_yaw = yaw * M_PI / 180.0;
  f.num("goal_tolerance", s.goal_tolerance, 0.0, true);
  f.num("time_limit", s.time_limit, 0.0, true);
  if (f.has("mission_end")) {
    s.mission_end = f.text("mission_end");
    const bool uav = s.vehicle == VehicleKind::Uav;
    const bool known = s.mission_end == "hold" ||
                       (uav ? s.mission_end == "land" || s.mission_end == "rtl" : s.mission_end == "disarm");
    if (!known)
      f.fail(f.get("mission_end"), "mission_end",
             uav ? "a uav ends with 'hold', 'land' or 'rtl'" : "a car ends with 'hold' or 'disarm'");
  }
  if (f.has("mission_source")) {
    s.mission_source = f.text("mission_source");
    if (s.mission_source != "config" && s.mission_source != "autopilot")
      f.fail(f.get("mission_source"), "mission_source", "must be 'config' or 'autopilot'");
  }
  f.num("give_up_after", s.give_up_after, 0.0);
  if (s.give_up_after != 0.0 && !(s.give_up_after >= 1.0 && s.give_up_after <= 3600.0))
    f.fail(f.get("give_up_after"), "give_up_after", "must be 0 (never) or 1 .. 3600 s");
  if (f.has("goto")) {
    const Fields g(f.get("goto"), file, "goto");
    g.only({"time", "position"});
    (void)g.need("time");
    g.num("time", s.goto_time_s, 0.0);
    s.goto_position = g.vec(g.need("position"), "goto.position", dims, 3);
    if (s.vehicle == VehicleKind::Car) s.goto_position.z() = 0.0;
  }
  if (f.has("start_on_ground")) {
    if (s.vehicle != VehicleKind::Uav)
      f.fail(f.get("start_on_ground"), "start_on_ground", "only for vehicle: uav");
    f.boolean("start_on_ground", s.start_on_ground);
    if (s.start_on_ground) s.start.z() = 0.0;
  }
  if (f.has("autopilot")) {
    s.autopilot = f.text("autopilot");
    if (s.autopilot != "px4" && s.autopilot != "ardupilot")
      f.fail(f.get("autopilot"), "autopilot", "must be 'px4' or 'ardupilot'");
  }
  f.num("physics_hz", s.physics_hz, 20.0);
  read_world(s, Fields(f.need("world"), file, "world"));

  if (f.has("sensor")) {
    const Fields g(f.get("sensor"), file, "sensor");
    if (s.vehicle == VehicleKind::Uav) {
      g.only({"type", "fov_deg", "resolution", "range", "rate_hz", "noise_std", "subpixel", "baseline",
              "dropout"});
      if (g.has("type") && g.text("type") != "depth_camera") {
        g.fail(g.get("type"), "sensor.type", "a uav carries a depth_camera");
      }
      auto& c = s.camera;
      if (g.has("fov_deg")) {
        const Vec3d fov = g.vec(g.get("fov_deg"), "sensor.fov_deg", 2, 2);
        if (!(fov.x() > 0 && fov.x() < 170 && fov.y() > 0 && fov.y() < 170)) {
          g.fail(g.get("fov_deg"), "sensor.fov_deg", "each angle must be in (0, 170) degrees");
        }
        c.fov_h_deg = fov.x();
        c.fov_v_deg = fov.y();
      }
      if (g.has("resolution")) {
        const Vec3d r = g.vec(g.get("resolution"), "sensor.resolution", 2, 2);
        if (r.x() < 2 || r.y() < 2 || r.x() > 4096 || r.y() > 4096 || r.x() != std::floor(r.x()) ||
            r.y() != std::floor(r.y())) {
          g.fail(g.get("resolution"), "sensor.resolution", "expected [width, height] in pixels, 2..4096");
        }
        c.width = static_cast<int>(r.x());
        c.height = static_cast<int>(r.y());
      }
      g.num("range", c.range, 0.0, true);
      g.num("rate_hz", c.rate_hz, 0.0, true);
      g.num("noise_std", c.noise_std, 0.0);
      g.num("subpixel", c.subpixel, 0.0);
      g.num("baseline", c.baseline, 0.0, true);
      g.probability("dropout", c.dropout);
    } else {
      g.only({"type", "beams", "fov_deg", "range", "rate_hz", "noise_std", "dropout", "mount_height"});
      if (g.has("type") && g.text("type") != "range_scanner") {
        g.fail(g.get("type"), "sensor.type", "a car carries a range_scanner");
      }
      auto& c = s.scanner;
      g.integer("beams", c.beams, 2);
      g.num("fov_deg", c.fov_deg, 0.0, true);
      if (c.fov_deg > 360) g.fail(g.get("fov_deg"), "sensor.fov_deg", "must be <= 360");
      g.num("range", c.range, 0.0, true);
      g.num("rate_hz", c.rate_hz, 0.0, true);
      g.num("noise_std", c.noise_std, 0.0);
      g.probability("dropout", c.dropout);
      g.num("mount_height", c.mount_height, 0.0, true);
    }
  }
  if (f.has("estimate")) {
    const Fields g(f.get("estimate"), file, "estimate");
    g.only({"noise_std", "drift_std"});
    g.num("noise_std", s.estimate.noise_std, 0.0);
    g.num("drift_std", s.estimate.drift_std, 0.0);
  }
  s.planner.profile = s.vehicle == VehicleKind::Uav ? profile::Tx2Uav::kName : profile::Tx2Car::kName;
  if (f.has("planner")) {
    const Fields g(f.get("planner"), file, "planner");
    g.only({"kind", "profile", "rate_hz", "grid", "big_step", "cell_size", "avoidance_range", "w1", "w2",
            "map_resolution", "max_accel", "unknown_is_free", "safety_margin", "stall_steps",
            "escape_z_levels", "visit_weight", "route_guidance"});
    auto& p = s.planner;
    if (g.has("kind")) {
      p.kind = g.text("kind");
      if (p.kind != "cell_astar" && p.kind != "direct") {
        g.fail(g.get("kind"), "planner.kind", "must be 'cell_astar' or 'direct'");
      }
    }
    g.num("rate_hz", p.rate_hz, 0.0, true);
    g.num("grid", p.grid, 0.0, true);
    g.num("big_step", p.big_step, 0.0, true);
    if (g.has("profile")) {
      p.profile = g.text("profile");
      const bool known = s.vehicle == VehicleKind::Uav
                             ? p.profile == profile::Tx2Uav::kName || p.profile == profile::McuUav::kName ||
                                   p.profile == profile::PaperUav::kName
                             : p.profile == profile::Tx2Car::kName || p.profile == profile::PaperCar::kName;
      if (!known) {
        g.fail(g.get("profile"), "planner.profile",
               s.vehicle == VehicleKind::Uav ? "a uav flies 'tx2_uav', 'mcu_uav' or 'paper_uav'"
                                             : "a car drives 'tx2_car' or 'paper_car'");
      }
    }
    g.integer("cell_size", p.cell_size, 3);
    const std::size_t max_cell = profile_max_cell_size(p.profile);
    if (static_cast<std::size_t>(p.cell_size) > max_cell) {
      g.fail(g.get("cell_size"), "planner.cell_size",
             "must be <= " + std::to_string(max_cell) + " (the " + p.profile + " profile's capacity)");
    }
    g.num("avoidance_range", p.avoidance_range, 0.0, true);
    g.num("w1", p.w1, 0.0);
    g.num("w2", p.w2, 0.0);
    g.num("map_resolution", p.map_resolution, 0.01);
    g.num("max_accel", p.max_accel, 0.0, true);
    g.num("safety_margin", p.safety_margin, 0.0);
    g.integer("stall_steps", p.stall_steps, 1);
    if (p.stall_steps > 60000) g.fail(g.get("stall_steps"), "planner.stall_steps", "must be <= 60000");
    g.integer("escape_z_levels", p.escape_z_levels, 0);
    g.num("visit_weight", p.visit_weight, 0.0);
    if (p.escape_z_levels > 8) g.fail(g.get("escape_z_levels"), "planner.escape_z_levels", "must be <= 8");
    g.boolean("unknown_is_free", p.unknown_is_free);
    g.boolean("route_guidance", p.route_guidance);
  }
  if (f.has("uav")) {
    if (s.vehicle != VehicleKind::Uav) f.fail(f.get("uav"), "uav", "only for vehicle: uav");
    const Fields g(f.get("uav"), file, "uav");
    g.only({"radius", "max_speed_xy", "max_speed_up", "max_speed_down", "max_tilt_deg", "pos_gain_xy",
            "pos_gain_z", "vel_p_xy", "vel_i_xy", "vel_d_xy", "vel_p_z", "vel_i_z", "vel_d_z", "thrust_tau",
            "drag", "link", "max_yaw_rate"});
    auto& u = s.uav;
    g.num("radius", u.radius, 0.0, true);
    g.num("max_speed_xy", u.max_speed_xy, 0.0, true);
    g.num("max_speed_up", u.max_speed_up, 0.0, true);
    g.num("max_speed_down", u.max_speed_down, 0.0, true);
    g.num("max_tilt_deg", u.max_tilt_deg, 0.0, true);
    if (u.max_tilt_deg >= 89) g.fail(g.get("max_tilt_deg"), "uav.max_tilt_deg", "must be < 89");
    g.num("pos_gain_xy", u.pos_gain_xy, 0.0, true);
    g.num("pos_gain_z", u.pos_gain_z, 0.0, true);
    g.num("vel_p_xy", u.vel_p_xy, 0.0, true);
    g.num("vel_i_xy", u.vel_i_xy, 0.0);
    g.num("vel_d_xy", u.vel_d_xy, 0.0);
    g.num("vel_p_z", u.vel_p_z, 0.0, true);
    g.num("vel_i_z", u.vel_i_z, 0.0);
    g.num("vel_d_z", u.vel_d_z, 0.0);
    g.num("thrust_tau", u.thrust_tau, 0.0, true);
    g.num("drag", u.drag, 0.0);
    g.num("max_yaw_rate", u.max_yaw_rate, 0.0, true);
    if (g.has("link")) {
      u.link = g.text("link");
      if (u.link != "mavlink" && u.link != "direct")
        g.fail(g.get("link"), "uav.link", "must be 'mavlink' or 'direct'");
    }
  }
  if (f.has("car")) {
    if (s.vehicle != VehicleKind::Car) f.fail(f.get("car"), "car", "only for vehicle: car");
    const Fields g(f.get("car"), file, "car");
    g.only({"radius", "wheelbase", "max_steer_deg", "max_steer_rate_deg", "max_accel", "max_speed", "link",
            "esc_timeout_ms", "esc_timeout_brake", "coast_decel"});
    auto& c = s.car;
    g.num("radius", c.radius, 0.0, true);
    g.num("wheelbase", c.wheelbase, 0.0, true);
    g.num("max_steer_deg", c.max_steer_deg, 0.0, true);
    if (c.max_steer_deg >= 80) g.fail(g.get("max_steer_deg"), "car.max_steer_deg", "must be < 80");
    g.num("max_steer_rate_deg", c.max_steer_rate_deg, 0.0, true);
    g.num("max_accel", c.max_accel, 0.0, true);
    g.num("max_speed", c.max_speed, 0.0, true);
    double timeout_ms = c.esc_timeout_s * 1000.0;
    g.num("esc_timeout_ms", timeout_ms, 0.0, true);
    c.esc_timeout_s = timeout_ms / 1000.0;
    g.num("esc_timeout_brake", c.esc_timeout_brake, 0.0);
    g.num("coast_decel", c.coast_decel, 0.0, true);
    if (g.has("link")) {
      c.link = g.text("link");
      if (c.link != "can" && c.link != "mavlink" && c.link != "direct")
        g.fail(g.get("link"), "car.link", "must be 'can', 'mavlink' or 'direct'");
      if (c.link == "mavlink" && s.autopilot != "ardupilot")
        g.fail(g.get("link"), "car.link", "a car on mavlink is driven by 'autopilot: ardupilot' (ArduRover)");
    }
  }

  // A goal (or start) inside an obstacle is refused, not flown.
  const double radius = s.vehicle == VehicleKind::Uav ? s.uav.radius : s.car.radius;
  const bool ground = s.vehicle == VehicleKind::Uav;
  auto probe = [&](const Vec3d& p) {
    return s.vehicle == VehicleKind::Car ? Vec3d(p.x(), p.y(), s.scanner.mount_height) : p;
  };
  if (s.world.clearance(probe(s.goal), radius, ground) < radius) {
    f.fail(f.get("goal"), "goal", "lies inside an obstacle (closer than the vehicle radius); refused");
  }
  if (s.world.clearance(probe(s.start), radius, ground && !s.start_on_ground) < radius) {
    f.fail(f.get("start"), "start", "lies inside an obstacle (closer than the vehicle radius); refused");
  }
  return s;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw ScenarioError(file, e.mark.line + 1, "", "YAML syntax: " + e.msg);
  }
  if (!root || root.IsNull()) throw ScenarioError(file, 1, "", "empty scenario");
  try {
    return from_yaml(root, file);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(file, e.mark.line + 1, "", e.msg);
  }
}

Scenario load_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioError(path, 0, "", "cannot open the scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path);
}

}  // namespace cella::sim
