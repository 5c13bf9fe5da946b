#include "cella/baselines/hybrid_astar.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <unordered_map>
#include <utility>

namespace cella::baselines {

namespace {

constexpr double kTwoPi = 6.283185307179586;

double wrap(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0.0 ? a + kTwoPi : a;
}

struct Node {
  Pose2 pose;
  double g = 0.0, h = 0.0;
  int parent = -1;
  double steer = 0.0;
  int dir = 1;
};

}  // namespace

bool HybridAStar::simulate(const Pose2& from, double steer, int dir, const SegmentFree& free, Pose2& end,
                           std::vector<Pose2>* samples) const {
  const int pieces = std::max(1, int(std::ceil(cfg_.step / cfg_.collision_step - 1e-9)));
  const double ds = cfg_.step / pieces * dir;
  const double k = std::tan(steer) / cfg_.wheelbase;
  Pose2 p = from;
  for (int i = 0; i < pieces; ++i) {
    Pose2 q;
    // Midpoint heading: second-order accurate arc integration.
    const double mid = p.theta + 0.5 * ds * k;
    q.x = p.x + ds * std::cos(mid);
    q.y = p.y + ds * std::sin(mid);
    q.theta = wrap(p.theta + ds * k);
    if (!free(p, q)) return false;
    if (samples) samples->push_back(q);
    p = q;
  }
  end = p;
  return true;
}

HybridPlan HybridAStar::plan(const Pose2& start, double gx, double gy, const SegmentFree& free) const {
  HybridPlan out;
  std::vector<Node> nodes;
  nodes.reserve(cfg_.budget * std::size_t(cfg_.steer_samples) * 2 + 1);
  auto dist_goal = [&](const Pose2& p) { return std::hypot(p.x - gx, p.y - gy); };
  auto key = [&](const Pose2& p) {
    const auto ix = std::int64_t(std::floor(p.x / cfg_.xy_bin));
    const auto iy = std::int64_t(std::floor(p.y / cfg_.xy_bin));
    const auto it = std::int64_t(std::floor(wrap(p.theta) / kTwoPi * cfg_.heading_bins)) % cfg_.heading_bins;
    return ((ix & 0xFFFFFF) << 40) ^ ((iy & 0xFFFFFF) << 16) ^ it;
  };
  Node root;
  root.pose = start;
  root.pose.theta = wrap(start.theta);
  root.h = dist_goal(start);
  nodes.push_back(root);
  using Entry = std::pair<double, int>;  // f, index
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  std::unordered_map<std::int64_t, double> best_g;
  open.push({root.h, 0});
  best_g[key(root.pose)] = 0.0;
  int target = -1;
  const int n_steer = std::max(3, cfg_.steer_samples | 1);
  while (!open.empty() && out.expanded < cfg_.budget && target < 0) {
    const auto [f, u] = open.top();
    open.pop();
    const Node cur = nodes[std::size_t(u)];
    if (f > cur.g + cur.h + 1e-9) continue;  // stale entry
    if (u != 0 && cfg_.horizon > 0.0 && std::hypot(cur.pose.x - start.x, cur.pose.y - start.y) > cfg_.horizon)
      continue;  // a leaf of the local search
    ++out.expanded;
    for (int d = 1; d >= (cfg_.reverse ? -1 : 1); d -= 2) {
      for (int s = 0; s < n_steer; ++s) {
        const double steer = -cfg_.max_steer + 2.0 * cfg_.max_steer * s / (n_steer - 1);
        Pose2 end;
        if (!simulate(cur.pose, steer, d, free, end, nullptr)) continue;
        ++out.generated;
        Node next;
        next.pose = end;
        next.g =
            cur.g + cfg_.step * (d < 0 ? cfg_.reverse_penalty : 1.0) + cfg_.steer_penalty * std::abs(steer);
        next.h = dist_goal(end);
        next.parent = u;
        next.steer = steer;
        next.dir = d;
        const std::int64_t k = key(end);
        const auto it = best_g.find(k);
        if (it != best_g.end() && it->second <= next.g) continue;
        best_g[k] = next.g;
        nodes.push_back(next);
        const int idx = int(nodes.size() - 1);
        if (next.h <= cfg_.goal_tolerance) {
          target = idx;
          break;
        }
        open.push({next.g + next.h, idx});
      }
      if (target >= 0) break;
    }
  }
  out.reached_goal = target >= 0;
  if (target < 0) {
    // Budget spent: lead toward the generated node closest to the goal (ties: the cheaper).
    for (std::size_t i = 1; i < nodes.size(); ++i) {
      if (target < 0 || nodes[i].h < nodes[std::size_t(target)].h - 1e-9 ||
          (std::abs(nodes[i].h - nodes[std::size_t(target)].h) <= 1e-9 &&
           nodes[i].g < nodes[std::size_t(target)].g))
        target = int(i);
    }
  }
  out.bytes = nodes.capacity() * sizeof(Node) + best_g.size() * (sizeof(std::int64_t) + sizeof(double) + 16) +
              best_g.bucket_count() * sizeof(void*) + open.size() * sizeof(Entry);
  if (target < 0) return out;
  for (int v = target; v != 0; v = nodes[std::size_t(v)].parent) {
    out.path.push_back(nodes[std::size_t(v)].pose);
    out.steer.push_back(nodes[std::size_t(v)].steer);
    out.dir.push_back(nodes[std::size_t(v)].dir);
  }
  std::reverse(out.path.begin(), out.path.end());
  std::reverse(out.steer.begin(), out.steer.end());
  std::reverse(out.dir.begin(), out.dir.end());
  Pose2 from = nodes[0].pose;
  for (std::size_t i = 0; i < out.path.size(); ++i) {
    Pose2 end;
    simulate(from, out.steer[i], out.dir[i], free, end, &out.samples);
    from = end;
  }
  return out;
}

}  // namespace cella::baselines
