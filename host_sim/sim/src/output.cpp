#include "cella/sim/output.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cella::sim {
namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}
std::string str(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}
std::string vec(const Vec3d& v) {
  return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]";
}

std::ofstream open(const std::string& path) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  return f;
}

}  // namespace

std::string summary_json(const RunResult& r, bool with_timing) {
  std::ostringstream o;
  o << "{\"name\": " << str(r.name) << ", \"vehicle\": " << str(r.vehicle)
    << ", \"planner\": " << str(r.planner) << ", \"success\": " << (r.success ? "true" : "false")
    << ", \"outcome\": " << str(r.outcome)
    << ", \"refused_why\": " << (r.refused_why.empty() ? "null" : str(r.refused_why))
    << ", \"collisions\": " << r.collisions << ", \"min_clearance_m\": " << num(r.min_clearance_m)
    << ", \"path_length_m\": " << num(r.path_length_m) << ", \"straight_line_m\": " << num(r.straight_line_m)
    << ", \"mission_time_s\": " << num(r.mission_time_s) << ", \"final_error_m\": " << num(r.final_error_m)
    << ", \"nodes_evaluated\": " << r.nodes_evaluated << ", \"plan_steps\": " << r.plan_steps;
  if (with_timing) {
    o << ", \"plan_step_us\": {\"p50\": " << num(r.plan_step_us.p50)
      << ", \"p99\": " << num(r.plan_step_us.p99) << ", \"max\": " << num(r.plan_step_us.max) << "}";
  }
  o << ", \"setpoints_sent\": " << r.setpoints_sent;
  if (r.setpoint_hash != 0) {
    char hash[16];
    std::snprintf(hash, sizeof hash, "0x%08x", static_cast<unsigned>(r.setpoint_hash));
    o << ", \"setpoint_hash\": \"" << hash << "\"";
  }
  o << ", \"sensor_batches\": " << r.sensor_batches << ", \"rays\": " << r.rays
    << ", \"mavlink_capture\": " << (r.mavlink_capture.empty() ? "null" : str(r.mavlink_capture))
    << ", \"can_capture\": " << (r.can_capture.empty() ? "null" : str(r.can_capture));
  if (with_timing) {
    o << ", \"wall_time_s\": " << num(r.wall_time_s)
      << ", \"realtime_factor\": " << num(r.wall_time_s > 0 ? r.mission_time_s / r.wall_time_s : 0.0);
  }
  o << "}";
  return o.str();
}

void write_summary(const std::string& dir, const std::vector<RunResult>& runs, const std::string& seed_text) {
  std::filesystem::create_directories(dir);
  auto f = open(dir + "/summary.json");
  f << "{\"seed\": " << str(seed_text) << ",\n \"scenarios\": [\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    f << "  " << summary_json(runs[i]) << (i + 1 < runs.size() ? ",\n" : "\n");
  }
  f << " ]}\n";
}

void write_run_files(const std::string& dir, const Scenario& s, const RunResult& r) {
  std::filesystem::create_directories(dir);
  {
    auto f = open(dir + "/trajectory.csv");
    f << "t,x,y,z,est_x,est_y,est_z,sp_x,sp_y,sp_z,yaw,speed,clearance,state\n";
    for (const auto& t : r.trajectory) {
      f << fixed(t.t, 3) << ',' << fixed(t.truth.x(), 4) << ',' << fixed(t.truth.y(), 4) << ','
        << fixed(t.truth.z(), 4) << ',' << fixed(t.estimate.x(), 4) << ',' << fixed(t.estimate.y(), 4) << ','
        << fixed(t.estimate.z(), 4) << ',' << fixed(t.setpoint.x(), 4) << ',' << fixed(t.setpoint.y(), 4)
        << ',' << fixed(t.setpoint.z(), 4) << ',' << fixed(t.yaw, 4) << ',' << fixed(t.speed, 4) << ','
        << fixed(t.clearance, 4) << ',' << t.state << '\n';
    }
  }
  // The region the plots show: the run plus a margin.
  Bounds view;
  view.grow(s.start);
  view.grow(s.goal);
  for (const auto& t : r.trajectory) view.grow(t.truth);
  view.min -= Vec3d(6, 6, 3);
  view.max += Vec3d(6, 6, 3);
  if (s.vehicle == VehicleKind::Uav) view.min.z() = std::max(view.min.z(), s.world.ground_z.value_or(-1e9));
  {
    auto f = open(dir + "/world.json");
    f << "{\"name\": " << str(s.name) << ", \"vehicle\": " << str(r.vehicle)
      << ", \"start\": " << vec(s.start) << ", \"goal\": " << vec(s.goal)
      << ", \"view_min\": " << vec(view.min) << ", \"view_max\": " << vec(view.max)
      << ", \"radius\": " << num(s.vehicle == VehicleKind::Uav ? s.uav.radius : s.car.radius)
      << ", \"ground\": " << (s.world.ground_z ? num(*s.world.ground_z) : "null") << ",\n \"boxes\": [";
    for (std::size_t i = 0; i < s.world.boxes.size(); ++i) {
      const auto& b = s.world.boxes[i];
      f << (i ? ", " : "") << "{\"center\": " << vec(b.center) << ", \"half_size\": " << vec(b.half_size)
        << ", \"yaw\": " << num(b.yaw) << "}";
    }
    f << "],\n \"cylinders\": [";
    for (std::size_t i = 0; i < s.world.cylinders.size(); ++i) {
      const auto& c = s.world.cylinders[i];
      f << (i ? ", " : "") << "{\"x\": " << num(c.x) << ", \"y\": " << num(c.y)
        << ", \"radius\": " << num(c.radius) << ", \"z_min\": " << num(c.z_min)
        << ", \"z_max\": " << num(c.z_max) << "}";
    }
    f << "],\n \"grid\": ";
    if (s.world.grid) {
      const auto& g = *s.world.grid;
      f << "{\"cell\": " << num(g.cell()) << ", \"height\": " << num(g.height()) << ", \"blocked\": [";
      bool first = true;
      for (long row = 0; row < g.height_cells(); ++row) {
        for (long col = 0; col < g.width(); ++col) {
          if (!g.blocked(col, row)) continue;
          const double x = g.x0() + static_cast<double>(col) * g.cell(),
                       y = g.y0() + static_cast<double>(row) * g.cell();
          if (x > view.max.x() || y > view.max.y() || x + g.cell() < view.min.x() ||
              y + g.cell() < view.min.y())
            continue;
          f << (first ? "" : ", ") << "[" << num(x) << ", " << num(y) << "]";
          first = false;
        }
      }
      f << "]}";
    } else {
      f << "null";
    }
    f << ",\n \"octree_resolution\": " << (s.world.octree ? num(s.world.octree->resolution()) : "null")
      << "}\n";
  }
  {
    auto f = open(dir + "/world_voxels.csv");
    f << "x,y,z\n";
    if (s.world.octree) {
      for (const auto& p : s.world.octree->occupied_centers(view)) {
        f << fixed(p.x(), 3) << ',' << fixed(p.y(), 3) << ',' << fixed(p.z(), 3) << '\n';
      }
    }
  }
  {
    auto f = open(dir + "/map.csv");
    f << "x,y,z,resolution\n";
    for (const auto& p : r.learned_occupied) {
      f << fixed(p.x(), 3) << ',' << fixed(p.y(), 3) << ',' << fixed(p.z(), 3) << ','
        << num(r.learned_resolution) << '\n';
    }
  }
}

}  // namespace cella::sim
