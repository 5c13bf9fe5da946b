// Dead-end escape of CellSearch (beyond the paper; cell_search.hpp): when the best distance to
// the goal has stopped dropping, a best-first search (priority g + heuristic_weight * h) over
// the lattice around the vehicle (spacing `grid`, z_levels layers up and down, at most Nodes
// nodes, StepExpansions expansions per step so a step stays bounded; the vehicle holds while
// it runs). Its target is the first expanded node that makes real progress (H < best H -
// progress_min).
//  - through_unknown (the default): the search crosses Unknown space as if it were free (D*
//    Lite's free-space assumption), so its path heads round the obstacle toward the goal, not
//    to the nearest frontier. When its node budget (search_nodes) is spent first, the target is
//    its most promising open node, and every node it expanded learns h >= (f* - g) / weight
//    (RTAA*; a bounded LearnedCost table of LearnSlots cells, visit_memory.hpp, h = H +
//    learned), so the next search from there does not lead back into the same pocket and a big
//    dead end is escaped by a chain of searches instead of a cycle. Only the prefix of the path
//    whose segments are known free is ever committed; when the next segment is not free (newly
//    seen obstacle, still unknown) it searches again from there.
//  - Without it, the search stays on the known-free lattice; failing a progress node (search
//    space exhausted), the target is the frontier node (next to Unknown or the window's edge)
//    of least H + path_weight * g, skipping the last 16 frontier targets already reached.
// The vehicle follows the path; at a target that is not real progress it searches again from
// there (the navigator turns to look while a search runs, so the unknown there becomes known),
// keeping the best H of the dead end. At real progress the planner takes over again from the
// target (Outcome::Progress).
//
// The planner hands in what the search needs of it, explicitly: the map (in_window), its
// segment query under its unknown-space and recovery policy (a callable (a, b) -> Occupancy),
// the goal, the best H so far, and its node counter with the step's bound.
//
// Memory: about 24 bytes per node (node, hash slots, heap, path), plus two bytes per learned
// slot. No heap, no exceptions, no libm transcendentals.
#pragma once

#include <cstddef>
#include <cstdint>

#include "cella/geometry.hpp"
#include "cella/lattice.hpp"
#include "cella/map_query.hpp"
#include "cella/planner_base.hpp"
#include "cella/visit_memory.hpp"

namespace cella {

/// Tuning of one DeadEndEscape, resolved by its planner (no zero-means-default values).
struct EscapeSettings {
  float grid = 0.3f;              ///< lattice spacing, m (> 0)
  std::uint8_t z_levels = 1;      ///< lattice layers above and below (3-D only)
  bool planar = false;            ///< 8 directions on a plane instead of 26
  float progress_min = 0.3f;      ///< "real progress": H below best H by at least this, m
  float path_weight = 0.5f;       ///< trade of path length against H for frontier targets
  bool through_unknown = true;    ///< plan through Unknown (commit only known-free segments)
  float heuristic_weight = 1.0f;  ///< weight of h in the priority (>= 1)
  std::size_t search_nodes = 8;   ///< nodes one search may create (<= Nodes)
  std::size_t lookahead = 2;      ///< waypoints ahead tried straight (string pulling)
};

/// The escape search with its own node store, open list, hash, path and learned cost.
/// Nodes < 32768; StepExpansions >= 1; LearnSlots a power of two or 0.
template <std::size_t Nodes, std::size_t StepExpansions, std::size_t LearnSlots>
class DeadEndEscape {
  static_assert(Nodes >= 8 && Nodes < 32768, "escape nodes must be 8..32767");
  static_assert(StepExpansions >= 1, "escape step expansions must be positive");

 public:
  /// What a step of the escape came to.
  enum class Outcome : std::uint8_t {
    Hold,      ///< searching: nothing to commit, the vehicle holds
    Follow,    ///< following the path: `path` holds the committed waypoints
    Failed,    ///< nothing better reachable: the escape is off, the planner plans normally
    Progress,  ///< the target (real progress) is reached: off; the planner re-anchors there
  };

  /// Forgets everything of the last mission: off, counters, learned cost. O(LearnSlots).
  void clear(const EscapeSettings& settings) {
    set_ = settings;
    state_ = State::Off;
    started_ = 0;
    legs_ = 0;
    visited_count_ = 0;
    learned_.clear();
  }

  /// Starts a search from `p` (a new escape when off, another leg when on). O(Nodes) (the
  /// hash table, at most 4 * Nodes slots, and the closed set are cleared).
  void begin(const Vec3& p, const Vec3& goal) {
    if (state_ == State::Off) {
      ++started_;
      visited_count_ = 0;
      visited_next_ = 0;
    }
    state_ = State::Searching;
    ++legs_;
    origin_ = p;
    for (std::size_t i = 0; i < kHashSize; ++i) hash_[i] = 0;
    nodes_[0] = Node{0, 0, 0, 0, 0.0f, (p - goal).norm()};
    for (std::uint8_t& b : closed_) b = 0;
    (void)hash_insert(0, 0, 0, 0);
    count_ = 1;
    heap_size_ = 0;
    heap_push(0);
    best_ = -1;
    best_score_ = 0.0f;
    progress_ = false;
    path_len_ = 0;
    path_cursor_ = 0;
  }

  /// One step of the escape for the vehicle at `p`: a slice of the search (at most
  /// StepExpansions expansions, 26 nodes each, while `nodes` + 26 <= node_limit), or following
  /// its path (at most lookahead + 1 segment checks, counted in `nodes` as well). `along(a, b)`
  /// is the planner's segment query. Cost: the nodes counted; in the step a search through
  /// Unknown ends, one O(1) learned-cost write per node it expanded (at most Nodes).
  template <class Map, class Along, class Path>
  Outcome step(const Map& map, const Along& along, const Vec3& p, const Vec3& goal, float best_h,
               std::uint16_t& nodes, std::size_t node_limit, Path& path) {
    if (state_ == State::Searching) return search(map, along, goal, best_h, nodes, node_limit);
    return follow(along, p, goal, nodes, path);
  }

  /// Ends the escape (its planner takes over from here); the learned cost stays. O(1).
  void stop() {
    state_ = State::Off;
    visited_count_ = 0;
  }

  /// Whether a search runs or its path is followed. O(1).
  [[nodiscard]] bool active() const { return state_ != State::Off; }
  /// Escapes started since clear() (one per detected dead end). O(1).
  [[nodiscard]] std::uint32_t started() const { return started_; }
  /// Searches run since clear() (one escape searches again from every frontier it reaches). O(1).
  [[nodiscard]] std::uint32_t legs() const { return legs_; }
  /// The current target (valid after Outcome::Progress). O(1).
  [[nodiscard]] Vec3 target() const { return pos(nodes_[static_cast<std::size_t>(best_ < 0 ? 0 : best_)]); }

 private:
  enum class State : std::uint8_t { Off, Searching, Following };
  struct Node {
    std::int16_t x, y, z;
    std::uint16_t parent;  // index into nodes_; the root is its own parent
    float g;               // path length from the root, m
    float f;               // priority: g + weight * h
  };
  static constexpr std::size_t kHashSize = [] {
    std::size_t n = 1;
    while (n < 2 * Nodes) n <<= 1;
    return n;
  }();
  static constexpr std::size_t kVisitedFrontiers = 16;

  [[nodiscard]] std::size_t direction_count() const {
    return set_.planar ? kPlanarDirections : kSpaceDirections;
  }

  template <class Map, class Along>
  Outcome search(const Map& map, const Along& along, const Vec3& goal, float best_h, std::uint16_t& nodes,
                 std::size_t node_limit) {
    const std::size_t n = direction_count();
    const int zl = static_cast<int>(set_.z_levels);
    const bool optimistic = set_.through_unknown;
    bool done = false;
    for (std::size_t e = 0; e < StepExpansions && heap_size_ > 0 && !done && nodes + n <= node_limit; ++e) {
      if (optimistic && count_ >= set_.search_nodes) {
        // Budget spent: head for the most promising open node (least g + weight * h), and
        // learn (RTAA*) so the next search from there does not lead back here.
        best_ = static_cast<int>(heap_[0]);
        progress_ = (pos(nodes_[heap_[0]]) - goal).norm() < best_h - set_.progress_min;
        learn(nodes_[heap_[0]].f, goal);
        done = true;
        break;
      }
      const std::size_t u = heap_pop();
      closed_[u / 8] = static_cast<std::uint8_t>(closed_[u / 8] | (1u << (u % 8)));
      const Node cur = nodes_[u];
      const Vec3 upos = pos(cur);
      if (u != 0 && (upos - goal).norm() < best_h - set_.progress_min) {
        best_ = static_cast<int>(u);  // real progress: go there
        progress_ = true;
        if (optimistic) learn(cur.f, goal);
        done = true;
        break;
      }
      bool frontier = false;
      for (std::size_t i = 0; i < n; ++i) {
        const LatticeOffset& d = lattice_direction(i);
        const int x = cur.x + d.x, y = cur.y + d.y, z = cur.z + d.z;
        if (z > zl || z < -zl) continue;
        if (x > 30000 || x < -30000 || y > 30000 || y < -30000) continue;
        if (hash_find(x, y, z) >= 0) continue;
        bump(nodes, 1);
        const float g = cur.g + to_vec(d).norm() * set_.grid;
        Node next{static_cast<std::int16_t>(x),
                  static_cast<std::int16_t>(y),
                  static_cast<std::int16_t>(z),
                  static_cast<std::uint16_t>(u),
                  g,
                  0.0f};
        const Vec3 vpos = pos(next);
        if (!map.in_window(vpos)) {
          frontier = true;
          continue;
        }
        const Occupancy o = along(upos, vpos);
        if (o == Occupancy::Unknown) frontier = true;
        const bool passable = o == Occupancy::Free || (o == Occupancy::Unknown && set_.through_unknown);
        if (!passable || count_ >= Nodes) continue;
        next.f = g + set_.heuristic_weight * h_of(vpos, goal);
        nodes_[count_] = next;
        (void)hash_insert(x, y, z, count_);
        heap_push(count_);
        ++count_;
      }
      if (frontier && !optimistic && u != 0) consider_frontier(u, goal);
    }
    if (!done && heap_size_ > 0) return Outcome::Hold;  // keep searching next step
    if (best_ <= 0) {                                   // nothing better reachable
      state_ = State::Off;
      return Outcome::Failed;
    }
    // Extract the path root -> target (stored reversed, followed from the back).
    path_len_ = 0;
    for (int v = best_; v != 0 && path_len_ < Nodes; v = nodes_[v].parent) {
      path_[path_len_++] = static_cast<std::uint16_t>(v);
    }
    path_cursor_ = path_len_;  // next waypoint is path_[path_cursor_ - 1]
    state_ = State::Following;
    return Outcome::Hold;
  }

  // Following: advance past reached waypoints, pull the string as far as the map allows.
  template <class Along, class Path>
  Outcome follow(const Along& along, const Vec3& p, const Vec3& goal, std::uint16_t& nodes, Path& path) {
    const float reach = set_.grid * 0.6f;
    while (path_cursor_ > 0 && (waypoint(path_cursor_ - 1) - p).norm() < reach) --path_cursor_;
    if (path_cursor_ == 0) {
      if (!progress_) {  // a frontier reached: look again from here, same best H
        remember_frontier(target());
        begin(p, goal);
        return Outcome::Hold;
      }
      state_ = State::Off;  // real progress: hand back to the planner
      visited_count_ = 0;
      return Outcome::Progress;
    }
    std::size_t first = path_cursor_;  // 1-based position of the first waypoint to commit
    const std::size_t look = set_.lookahead;
    std::size_t checks = 0;  // at most look + 1 per step
    for (std::size_t j = (path_cursor_ > look ? path_cursor_ - look : 1); j < path_cursor_; ++j) {
      ++checks;
      if (along(p, waypoint(j - 1)) == Occupancy::Free) {
        first = j;
        break;
      }
    }
    if (first == path_cursor_) {
      ++checks;
      if (along(p, waypoint(first - 1)) != Occupancy::Free) {
        bump(nodes, checks);
        begin(p, goal);  // the path got blocked (newly seen obstacle): search again from here
        return Outcome::Hold;
      }
    }
    path_cursor_ = first;
    (void)path.push_back(waypoint(first - 1));
    // The rest of the path may run through Unknown (through_unknown): commit further
    // waypoints only while their segments are known free, within the same check budget.
    for (std::size_t j = first - 1; j > 0 && !path.full() && checks < look + 1; --j) {
      ++checks;
      if (along(waypoint(j), waypoint(j - 1)) != Occupancy::Free) break;
      (void)path.push_back(waypoint(j - 1));
    }
    bump(nodes, checks);
    return Outcome::Follow;
  }

  [[nodiscard]] Vec3 pos(const Node& e) const {
    return origin_ +
           Vec3(static_cast<float>(e.x), static_cast<float>(e.y), static_cast<float>(e.z)) * set_.grid;
  }
  [[nodiscard]] Vec3 waypoint(std::size_t i) const { return pos(nodes_[path_[i]]); }

  static std::uint32_t hash_of(int x, int y, int z) {
    std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u;
    h ^= static_cast<std::uint32_t>(y) * 19349663u;
    h ^= static_cast<std::uint32_t>(z) * 83492791u;
    return h;
  }
  // Returns the node index or -1. Bounded probe: the table is at most half full.
  [[nodiscard]] int hash_find(int x, int y, int z) const {
    std::size_t slot = hash_of(x, y, z) & (kHashSize - 1);
    for (std::size_t probe = 0; probe < kHashSize; ++probe) {
      const std::uint16_t v = hash_[slot];
      if (v == 0) return -1;
      const Node& e = nodes_[v - 1u];
      if (e.x == x && e.y == y && e.z == z) return static_cast<int>(v - 1u);
      slot = (slot + 1) & (kHashSize - 1);
    }
    return -1;
  }
  bool hash_insert(int x, int y, int z, std::size_t index) {
    std::size_t slot = hash_of(x, y, z) & (kHashSize - 1);
    for (std::size_t probe = 0; probe < kHashSize; ++probe) {
      if (hash_[slot] == 0) {
        hash_[slot] = static_cast<std::uint16_t>(index + 1);
        return true;
      }
      slot = (slot + 1) & (kHashSize - 1);
    }
    return false;
  }

  // The heuristic: distance to the goal plus what earlier searches learned about the cell.
  [[nodiscard]] float learn_unit() const { return set_.grid * 0.125f; }
  [[nodiscard]] float h_of(const Vec3& p, const Vec3& goal) const {
    return (p - goal).norm() + learned_.cost(p, set_.grid, learn_unit());
  }
  // RTAA* update after a search through Unknown: every expanded node s learns
  // h(s) >= (f* - g(s)) / weight, f* the priority of the node the search settled on. One O(1)
  // table write per node (at most Nodes), in the step the search ends.
  void learn(float f_star, const Vec3& goal) {
    if (LearnSlots == 0) return;
    for (std::size_t i = 0; i < count_; ++i) {
      if ((closed_[i / 8] & (1u << (i % 8))) == 0) continue;
      const Vec3 p = pos(nodes_[i]);
      const float h = (f_star - nodes_[i].g) / set_.heuristic_weight;
      learned_.raise(p, set_.grid, learn_unit(), h - (p - goal).norm());
    }
  }

  // Frontier targets already reached in this escape (bounded: the oldest is overwritten), so
  // a frontier that stays a frontier after the vehicle looked from it is not chosen again.
  void remember_frontier(const Vec3& target) {
    visited_[visited_next_] = target;
    visited_next_ = (visited_next_ + 1) % kVisitedFrontiers;
    if (visited_count_ < kVisitedFrontiers) ++visited_count_;
  }
  [[nodiscard]] bool near_visited(const Vec3& p) const {
    const float r = 2.0f * set_.grid;
    for (std::size_t i = 0; i < visited_count_; ++i) {
      if ((visited_[i] - p).squaredNorm() < r * r) return true;
    }
    return false;
  }
  void consider_frontier(std::size_t index, const Vec3& goal) {
    const Vec3 p = pos(nodes_[index]);
    const float h = (p - goal).norm();
    if (near_visited(p)) return;
    const float score = h + set_.path_weight * nodes_[index].g;
    if (best_ < 0 || score < best_score_) {
      best_ = static_cast<int>(index);
      best_score_ = score;
    }
  }

  // Binary min-heap of node indices by f (the open list). O(log n).
  void heap_push(std::size_t index) {
    std::size_t i = heap_size_++;
    heap_[i] = static_cast<std::uint16_t>(index);
    while (i > 0) {
      const std::size_t up = (i - 1) / 2;
      if (!(nodes_[heap_[i]].f < nodes_[heap_[up]].f)) break;
      const std::uint16_t t = heap_[i];
      heap_[i] = heap_[up];
      heap_[up] = t;
      i = up;
    }
  }
  std::size_t heap_pop() {
    const std::size_t top = heap_[0];
    heap_[0] = heap_[--heap_size_];
    std::size_t i = 0;
    for (;;) {
      const std::size_t l = 2 * i + 1, r = l + 1;
      std::size_t m = i;
      if (l < heap_size_ && nodes_[heap_[l]].f < nodes_[heap_[m]].f) m = l;
      if (r < heap_size_ && nodes_[heap_[r]].f < nodes_[heap_[m]].f) m = r;
      if (m == i) break;
      const std::uint16_t t = heap_[i];
      heap_[i] = heap_[m];
      heap_[m] = t;
      i = m;
    }
    return top;
  }

  EscapeSettings set_{};
  State state_ = State::Off;
  std::uint32_t started_ = 0;
  std::uint32_t legs_ = 0;
  LearnedCost<LearnSlots> learned_{};       // empty when LearnSlots is 0
  std::uint8_t closed_[(Nodes + 7) / 8]{};  // nodes expanded in this search (bitset)
  Vec3 origin_ = Vec3::Zero();
  Node nodes_[Nodes]{};
  std::uint16_t hash_[kHashSize]{};
  std::uint16_t path_[Nodes]{};
  std::uint16_t heap_[Nodes]{};
  std::size_t heap_size_ = 0;
  std::size_t count_ = 0;
  int best_ = -1;
  float best_score_ = 0.0f;
  bool progress_ = false;  // the target makes real progress (else it is a frontier)
  Vec3 visited_[kVisitedFrontiers]{};
  std::size_t visited_count_ = 0;
  std::size_t visited_next_ = 0;
  std::size_t path_len_ = 0;
  std::size_t path_cursor_ = 0;
};

}  // namespace cella
