// Cell A* for a car-like vehicle on a plane (the paper's section III.A): state (x, y, theta, d)
// with the rear axle as the centre of rotation, bicycle-model primitives of arc length l for
// SteerSamples steering angles evenly spread over [-max_steer, +max_steer], direction
// d = +1 (forward) or -1 (reverse).
//
//   J = w1 * H + s * w2 * L
//
// (The paper's car cost adds wg * g, g the local path length. Here every candidate of one
// layer has the same g, and chains are compared by depth, so that term never changes a pick;
// the planner leaves it out. Reverse is chosen by depth alone: a reverse chain wins when it
// grows deeper than the forward one.)
//
// Fast mode (way ahead clear): one layer of forward primitives of length fast_length; the
// valid one of least J is committed. Avoidance mode: a chain of up to `layers` successive
// primitives of length step_length, each the least-J valid successor of the previous one
// (never changing direction inside a chain). The chain starts forward; when it cannot
// reach the full depth (a pocket ahead), a chain starting in reverse is grown too and wins if
// it gets deeper (the paper's "change the sign of d"). A chain that stops short is retried
// as a constant-curvature arc and then from the next first primitive in J order (at most
// 2 * SteerSamples chains per direction), so a hard turn that clears the obstacle is found
// even when the greedy picks run into it. Once reversing, the car keeps backing
// out for reverse_min_distance so it does not dither. The first layers - 1 picks are committed.
// Visit memory (VisitSlots > 0, visit_weight > 0): J is raised where the car has already been,
// as in CellSearch (visit_memory.hpp), so it does not sweep to and fro before a gap for ever.
// The step prologue (NaN pose, Arrived, the recovery from inside the inflation: primitives
// leaving the car's own spot are swept by the radius it still clears and must end one level
// further out), the way ahead and the sign flip with hysteresis are shared with CellSearch
// (planner_base.hpp); the unknown-space policy is CellSearch's (cell_search.hpp) with
// known_radius = vehicle_radius. Primitives are checked as their chord swept by
// vehicle_radius + the arc's sagitta, so the whole arc is covered.
// Arc geometry uses cella::fmath (deterministic on every target), never libm sin/cos/tan. The
// parts of an arc that do not depend on the pose (turn angle, chord, sagitta) are tabulated
// once per configuration for the three primitive sets (fast forward, step forward, step
// reverse) as the chord in the vehicle frame, so expanding a node costs one sin/cos pair (its
// heading) and a rotation per successor; and a step's first avoidance layer (the same for
// every chain of one direction) is computed and checked against the map once per step.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "cella/cell_cost.hpp"
#include "cella/float_math.hpp"
#include "cella/geometry.hpp"
#include "cella/map_query.hpp"
#include "cella/planner_base.hpp"
#include "cella/static_vector.hpp"
#include "cella/visit_memory.hpp"

namespace cella {

/// Tuning of a CarSearch. Lengths in metres, angles in radians.
struct CarSearchConfig {
  float wheelbase = 0.33f;       ///< rear to front axle
  float max_steer = 0.45f;       ///< steering limit, |delta| <= max_steer (< pi/2)
  float step_length = 0.4f;      ///< l in avoidance mode
  float fast_length = 0.8f;      ///< l in fast mode
  float vehicle_radius = 0.3f;   ///< obstacle inflation
  float avoidance_range = 2.5f;  ///< how far "the way ahead" reaches
  float goal_tolerance = 0.3f;   ///< Arrived when H is below this
  float w1 = 1.0f;               ///< weight of H
  float w2 = 0.6f;               ///< weight of L
  std::uint8_t layers = 0;       ///< avoidance layers; 0 means MaxLayers
  std::uint8_t clear_steps_to_restore = 5;
  float reverse_min_distance = 0.6f;  ///< once reversing, back up at least this far
  bool commit_unknown = false;        ///< treat Unknown as Free (only for fully known maps)
  /// Visit memory (as CellSearchConfig::visit_weight, cells of step_length): J added per entry
  /// the car made into a candidate's cell, so it stops sweeping to and fro in front of a gap it
  /// does not take. 0 = off; > 0 needs VisitSlots > 0.
  float visit_weight = 0.0f;
  std::uint8_t visit_cap = 255;  ///< entries counted at most, 1..255
};

/// A node of a car path: the pose reached and the primitive that reached it.
struct CarNode {
  Vec3 position = Vec3::Zero();  ///< z is the plane height
  float theta = 0.0f;            ///< heading, rad
  float steer = 0.0f;            ///< steering angle of the primitive into this node
  std::int8_t direction = 1;     ///< +1 forward, -1 reverse
};

/// The result of one CarSearch::step.
template <std::size_t MaxLayers>
struct CarPlan : PlanStats {
  StaticVector<CarNode, MaxLayers> path;  ///< committed primitives, in order
};

/// The compile-time capacities of a CarSearch, named (profiles.hpp holds the shipped ones).
struct CarSearchCapacity {
  /// Avoidance layers at most (primitives chained per step). 2..32.
  static constexpr std::size_t max_layers = 5;
  /// Steering angles per direction (odd, so straight ahead is one). 3..31.
  static constexpr std::size_t steer_samples = 7;
  /// Slots of the visit memory (a power of two, one byte each); 0: the type has no memory.
  static constexpr std::size_t visit_slots = 0;
};

/// Cell A* planner for a car, with the capacities of `Capacity` (CarSearchCapacity).
template <class Capacity = CarSearchCapacity>
class CarSearch : public PlannerBase<Capacity::visit_slots> {
  static constexpr std::size_t MaxLayers = Capacity::max_layers;
  static constexpr std::size_t SteerSamples = Capacity::steer_samples;
  static constexpr std::size_t VisitSlots = Capacity::visit_slots;
  static_assert(MaxLayers >= 2 && MaxLayers <= 32, "max_layers must be 2..32");
  static_assert(SteerSamples >= 3 && SteerSamples % 2 == 1 && SteerSamples <= 31,
                "steer_samples: odd, 3..31");
  using Base = PlannerBase<Capacity::visit_slots>;
  using Base::cost_;
  using Base::goal_;
  using Base::visits_;

 public:
  using Plan = CarPlan<MaxLayers>;
  static constexpr std::size_t kMaxLayers = MaxLayers;
  static constexpr std::size_t kSteerSamples = SteerSamples;
  /// Compile-time bound of nodes_evaluated per step: a fast layer, then for each direction up
  /// to SteerSamples first primitives, each continued greedily and as an arc.
  static constexpr std::size_t kMaxNodesPerStep =
      SteerSamples + 2 * SteerSamples * (2 * SteerSamples + (SteerSamples + 1) * (MaxLayers - 1));

  /// Starts a mission from `start` (z = the plane) to `goal` (its z is replaced by the
  /// plane's). O(SteerSamples). On error the previous mission is left untouched.
  PlanError reset(const Vec3& start, const Vec3& goal, const CarSearchConfig& config = CarSearchConfig{}) {
    static_assert(kFast == 0 && kForward == 1 && kReverse == 2, "arc set order");
    if (!all_finite(start) || !all_finite(goal)) return PlanError::NotFinite;
    if (!common_config_ok(config.vehicle_radius, config.avoidance_range, config.goal_tolerance, config.w1,
                          config.w2, config.visit_weight, config.visit_cap, VisitSlots > 0) ||
        !(config.wheelbase > 0.0f) || !(config.max_steer > 0.0f) || !(config.max_steer < 1.5f) ||
        !(config.step_length > 0.0f) || !(config.fast_length > 0.0f) || config.layers > MaxLayers ||
        (config.layers != 0 && config.layers < 2) || !(config.reverse_min_distance >= 0.0f)) {
      return PlanError::BadConfig;
    }
    cfg_ = config;
    if (cfg_.layers == 0) cfg_.layers = static_cast<std::uint8_t>(MaxLayers);
    plane_z_ = start.z();
    goal_ = Vec3(goal.x(), goal.y(), plane_z_);
    cost_.reset(start, goal_, cfg_.w1, cfg_.w2, cfg_.clear_steps_to_restore);
    this->target_ = goal_;
    for (std::size_t i = 0; i < SteerSamples; ++i) {
      const float t = static_cast<float>(i) / static_cast<float>(SteerSamples - 1);  // 0..1
      steer_[i] = -cfg_.max_steer + 2.0f * cfg_.max_steer * t;
      if (i == SteerSamples / 2) steer_[i] = 0.0f;  // exactly straight
      float s = 0.0f, c = 0.0f;
      fmath::sin_cos(steer_[i], s, c);
      curvature_[i] = s / c / cfg_.wheelbase;
    }
    fill_arcs(arcs_[kFast], cfg_.fast_length, 1);
    fill_arcs(arcs_[kForward], cfg_.step_length, 1);
    fill_arcs(arcs_[kReverse], cfg_.step_length, -1);
    reversing_ = false;
    visits_.clear();
    return PlanError::None;
  }

  /// One planning step from the measured pose (`position`, heading `theta`). Never blocks, no
  /// heap; at most kMaxNodesPerStep primitives evaluated, map queries made lazily in J order.
  template <class Map>
  Plan step(const Map& map, const Vec3& position, float theta) {
    Plan plan;
    const Vec3 p(position.x(), position.y(), plane_z_);
    float h = 0.0f;
    // NaN/Inf: NoPath (never plan from a broken estimate); Arrived; the recovery radius.
    if (!this->begin_step(map, all_finite(position) && std::isfinite(theta), p, cfg_.step_length,
                          cfg_.vehicle_radius, cfg_.goal_tolerance, plan, h))
      return plan;
    // Way ahead (swept at the full radius), and the sign flip with hysteresis.
    const Vec3 aim = this->heading_point(p);
    const float ha = (aim - p).norm();
    const Vec3 to_goal = (aim - p) / ha;
    const float reach = cfg_.avoidance_range < ha ? cfg_.avoidance_range : ha;
    bump(plan.map_queries, 1);
    this->observe_way(map.along(p, p + to_goal * reach, cfg_.vehicle_radius) == Occupancy::Occupied, plan);

    CarNode start;
    start.position = p;
    start.theta = fmath::wrap_angle(theta);
    if (cost_.sign() > 0 && !reversing_) {
      CarNode pick;
      if (best_successor(map, start, arcs_[kFast], true, plan, pick)) {
        (void)plan.path.push_back(pick);
        plan.mode = PlanMode::Fast;
        return plan;
      }
    }
    // Avoidance: a chain of primitives starting forward and, if that chain cannot grow to
    // the full cell (a pocket ahead), one starting in reverse. While backing out (until
    // reverse_min_distance is covered) the reverse chain is preferred, so the car does not
    // dither between the two.
    const std::size_t layers = cfg_.layers;
    Chain fwd, rev;
    best_chain(map, start, arcs_[kForward], plan, fwd);
    if (reversing_ && (p - reverse_origin_).norm() >= cfg_.reverse_min_distance) reversing_ = false;
    const Chain* chosen = &fwd;
    if (reversing_ || fwd.count < layers) {
      best_chain(map, start, arcs_[kReverse], plan, rev);
      if (reversing_ ? rev.count > 0 : rev.count > fwd.count) chosen = &rev;
    }
    const std::size_t commit = chosen->count < layers ? chosen->count : layers - 1;
    for (std::size_t i = 0; i < commit && chosen->known[i]; ++i) (void)plan.path.push_back(chosen->picks[i]);
    if (chosen->count > 0) cost_.choose_side(chosen->picks[chosen->count - 1].position);
    if (!plan.path.empty()) {
      plan.mode = PlanMode::Avoid;
      if (plan.path[0].direction < 0 && !reversing_) {
        reversing_ = true;
        reverse_origin_ = p;
      }
    }
    return plan;
  }

  /// Plans toward `target` (its z replaced by the plane's) from now on, as CellSearch::aim (the
  /// car has no dead-end watch, so the route's cost left is not used). O(1).
  PlanError aim(const Vec3& from, const Vec3& target, float /*route_left*/ = -1.0f,
                std::uint32_t /*route_id*/ = 0) {
    if (!all_finite(from) || !all_finite(target)) return PlanError::NotFinite;
    this->aim_at(Vec3(from.x(), from.y(), plane_z_), Vec3(target.x(), target.y(), plane_z_));
    return PlanError::None;
  }

  /// The pose reached from `from` by the primitive (steer, direction d, arc length l).
  /// O(1), deterministic (fmath). Exact arc of the bicycle model.
  [[nodiscard]] CarNode primitive(const CarNode& from, float steer, std::int8_t d, float l) const {
    float s = 0.0f, c = 0.0f;
    fmath::sin_cos(steer, s, c);
    const Arc arc = make_arc(s / c / cfg_.wheelbase, d, l);
    fmath::sin_cos(from.theta, s, c);
    return advance(from, s, c, arc, steer, d);
  }

  /// The config in use (layers resolved). O(1).
  [[nodiscard]] const CarSearchConfig& config() const { return cfg_; }
  /// Steering angle of sample i (i < SteerSamples). O(1).
  [[nodiscard]] float steer_sample(std::size_t i) const { return steer_[i]; }

 private:
  // The pose-independent part of one primitive: arc length l in direction d at curvature
  // kappa turns the heading by dtheta and moves the axle along the chord, at heading + half.
  struct Arc {
    float dtheta = 0.0f;
    float dx = 0.0f;       // the chord in the vehicle frame: chord * (cos(half), sin(half)),
    float dy = 0.0f;       // chord = d * l * sin(half) / half (d * l when straight), half = dtheta / 2
    float sagitta = 0.0f;  // l^2 |kappa| / 8: how far the arc bulges from its chord
  };
  // One primitive set: every steering sample at one length and direction.
  struct ArcSet {
    float l = 0.0f;
    std::int8_t d = 1;
    Arc arc[SteerSamples];
  };
  static constexpr std::size_t kFast = 0, kForward = 1, kReverse = 2;

  [[nodiscard]] static Arc make_arc(float kappa, std::int8_t d, float l) {
    Arc a;
    const float dl = static_cast<float>(d) * l;
    a.dtheta = dl * kappa;
    const float half = 0.5f * a.dtheta;
    float chord = dl;
    float s = 0.0f, c = 1.0f;
    if (half > 1e-4f || half < -1e-4f) {
      fmath::sin_cos(half, s, c);
      chord = dl * s / half;
    }
    a.dx = chord * c;
    a.dy = chord * s;
    const float k = kappa < 0.0f ? -kappa : kappa;
    a.sagitta = l * l * k * 0.125f;
    return a;
  }
  void fill_arcs(ArcSet& set, float l, std::int8_t d) {
    set.l = l;
    set.d = d;
    for (std::size_t i = 0; i < SteerSamples; ++i) set.arc[i] = make_arc(curvature_[i], d, l);
  }

  // Exact arc of the bicycle model from `from`, whose heading has sine s and cosine c: the
  // tabulated chord rotated into the world frame. O(1), no transcendental.
  [[nodiscard]] static CarNode advance(const CarNode& from, float s, float c, const Arc& arc, float steer,
                                       std::int8_t d) {
    CarNode to;
    to.position = from.position + Vec3(c * arc.dx - s * arc.dy, s * arc.dx + c * arc.dy, 0.0f);
    to.theta = fmath::wrap_angle(from.theta + arc.dtheta);
    to.steer = steer;
    to.direction = d;
    return to;
  }

  // The successors of one node for every steering sample, their J and their J order (ties
  // keep the sample order, so every target breaks them alike), and what the map said of each
  // (known[] once asked). A step's first avoidance layer is one of these, shared by all chains.
  struct Layer {
    CarNode nodes[SteerSamples];
    float j[SteerSamples];
    std::uint8_t order[SteerSamples];
    Occupancy occ[SteerSamples];
    bool asked[SteerSamples];
    Vec3 from;
  };

  struct Chain {
    CarNode picks[MaxLayers];
    bool known[MaxLayers] = {};
    std::size_t count = 0;
  };

  // A chain of up to `layers` primitives in direction d, the first the valid one of J rank >=
  // first_rank (its rank goes to used_rank). Later ones: the least-J valid successor (greedy),
  // or with hold_steer the same steering as the first (a constant-curvature arc). Only the
  // outermost may be Unknown. Direction never changes inside a chain (that would dither).
  template <class Map>
  void grow_chain(const Map& map, Layer& first, const ArcSet& set, std::size_t first_rank, bool hold_steer,
                  Plan& plan, Chain& chain, std::size_t& used_rank) {
    const std::size_t layers = cfg_.layers;
    chain.count = 0;
    used_rank = SteerSamples;
    CarNode prev;
    std::size_t steer_index = SteerSamples;
    for (std::size_t k = 1; k <= layers; ++k) {
      const bool outer = k == layers;
      CarNode pick;
      bool ok = false;
      if (k == 1) {
        ok = pick_valid(map, first, set, !outer, plan, pick, first_rank, &used_rank, &steer_index);
      } else if (hold_steer) {
        ok = fixed_successor(map, prev, set, !outer, steer_index, plan, pick);
      } else {
        ok = best_successor(map, prev, set, !outer, plan, pick);
      }
      if (!ok) return;
      chain.picks[chain.count] = pick;
      chain.known[chain.count] = last_known_;
      ++chain.count;
      prev = pick;
    }
  }

  // The successor of `from` with steering sample `i`, if valid.
  template <class Map>
  bool fixed_successor(const Map& map, const CarNode& from, const ArcSet& set, bool need_known, std::size_t i,
                       Plan& plan, CarNode& out) {
    bump(plan.nodes_evaluated, 1);
    float s = 0.0f, c = 0.0f;
    fmath::sin_cos(from.theta, s, c);
    const CarNode n = advance(from, s, c, set.arc[i], steer_[i], set.d);
    const Occupancy o = query(map, from.position, n.position, cfg_.vehicle_radius + set.arc[i].sagitta, plan);
    if (!(o == Occupancy::Free || (!need_known && o == Occupancy::Unknown))) return false;
    out = n;
    last_known_ = o == Occupancy::Free;
    return true;
  }

  // The first chain that reaches the full depth, trying the first primitives in J order, each
  // continued greedily and, failing that, as a constant-curvature arc; else the deepest chain.
  // At most 2 * SteerSamples chains.
  template <class Map>
  void best_chain(const Map& map, const CarNode& start, const ArcSet& set, Plan& plan, Chain& best) {
    best.count = 0;
    Chain chain;
    Layer first;
    expand(start, set, plan, first);
    std::size_t rank = 0;
    while (rank < SteerSamples) {
      std::size_t used = SteerSamples;
      grow_chain(map, first, set, rank, false, plan, chain, used);
      if (chain.count > best.count) best = chain;
      if (best.count == cfg_.layers || used >= SteerSamples) return;
      grow_chain(map, first, set, used, true, plan, chain, used);
      if (chain.count > best.count) best = chain;
      if (best.count == cfg_.layers) return;
      rank = used + 1;
    }
  }

  // A primitive's swept query at radius r (vehicle_radius + its sagitta). One leaving the car
  // while it recovers is swept at from_radius_ + the sagitta and must end one level further out.
  template <class Map>
  Occupancy query(const Map& map, const Vec3& a, const Vec3& b, float r, Plan& plan) const {
    bump(plan.map_queries, 1);
    const bool recover = this->leaves_recovering(a, cfg_.vehicle_radius);
    const float from_radius = this->from_radius_;
    Occupancy o = map.along(a, b, recover ? r - (cfg_.vehicle_radius - from_radius) : r);
    if (recover && o != Occupancy::Occupied) {
      bump(plan.map_queries, 1);
      o = worst(o, map.around(b, recovery_exit_radius(from_radius, cfg_.vehicle_radius)));
    }
    return (cfg_.commit_unknown && o == Occupancy::Unknown) ? Occupancy::Free : o;
  }

  // The successors of `from` for every steering sample, their J and J order; nothing asked of
  // the map yet. O(SteerSamples^2) (the sort; SteerSamples <= 31).
  void expand(const CarNode& from, const ArcSet& set, Plan& plan, Layer& layer) const {
    float s = 0.0f, c = 0.0f;
    fmath::sin_cos(from.theta, s, c);
    for (std::size_t i = 0; i < SteerSamples; ++i) {
      layer.nodes[i] = advance(from, s, c, set.arc[i], steer_[i], set.d);
      layer.j[i] = cost_(layer.nodes[i].position) + visits_.penalty(layer.nodes[i].position, cfg_.step_length,
                                                                    cfg_.visit_weight, cfg_.visit_cap);
      layer.order[i] = static_cast<std::uint8_t>(i);
      layer.asked[i] = false;
    }
    layer.from = from.position;
    bump(plan.nodes_evaluated, SteerSamples);
    // Insertion sort of the order by J; ties keep the sample order (deterministic).
    for (std::size_t i = 1; i < SteerSamples; ++i) {
      const std::uint8_t key = layer.order[i];
      std::size_t k = i;
      while (k > 0 && layer.j[layer.order[k - 1]] > layer.j[key]) {
        layer.order[k] = layer.order[k - 1];
        --k;
      }
      layer.order[k] = key;
    }
  }

  // The valid successor of least J rank >= from_rank in `layer`; the map is asked about each
  // sample at most once per layer. need_known: Unknown is not acceptable.
  template <class Map>
  bool pick_valid(const Map& map, Layer& layer, const ArcSet& set, bool need_known, Plan& plan, CarNode& out,
                  std::size_t from_rank = 0, std::size_t* used_rank = nullptr,
                  std::size_t* used_steer = nullptr) {
    for (std::size_t i = from_rank; i < SteerSamples; ++i) {
      const std::size_t n = layer.order[i];
      if (!layer.asked[n]) {
        layer.occ[n] =
            query(map, layer.from, layer.nodes[n].position, cfg_.vehicle_radius + set.arc[n].sagitta, plan);
        layer.asked[n] = true;
      }
      const Occupancy o = layer.occ[n];
      if (o == Occupancy::Free || (!need_known && o == Occupancy::Unknown)) {
        out = layer.nodes[n];
        last_known_ = o == Occupancy::Free;
        if (used_rank != nullptr) *used_rank = i;
        if (used_steer != nullptr) *used_steer = n;
        return true;
      }
    }
    return false;
  }

  // Least-J valid successor of `from`. need_known: Unknown is not acceptable.
  template <class Map>
  bool best_successor(const Map& map, const CarNode& from, const ArcSet& set, bool need_known, Plan& plan,
                      CarNode& out) {
    Layer layer;
    expand(from, set, plan, layer);
    return pick_valid(map, layer, set, need_known, plan, out);
  }

  CarSearchConfig cfg_{};
  float plane_z_ = 0.0f;
  float steer_[SteerSamples]{};
  float curvature_[SteerSamples]{};
  ArcSet arcs_[3]{};  // kFast, kForward, kReverse; filled by reset()
  Vec3 reverse_origin_ = Vec3::Zero();
  bool reversing_ = false;
  bool last_known_ = true;
};

/// The map queries of map_query.hpp restricted to one horizontal slice of a 3-D map: the plane
/// a 2-D range scanner sees, at the queried points' z. A car's swept sphere would reach voxel
/// layers above and below the scan plane that no scanner observes (Unknown), so a planar
/// vehicle plans on the slice: along/around test the slice voxels whose square comes within
/// radius of the segment in x-y (conservatively: centre distance <= radius + half a voxel
/// diagonal). Holds a reference to the map. Cost of along: O(voxels of the x-y bounding box
/// of the segment dilated by radius) calls of map.at(), stopping at the first Occupied; boxes
/// wider than kMaxSpan voxels answer Unknown. Never allocates.
template <class Map>
class PlanarSlice {
 public:
  static constexpr std::int32_t kMaxSpan = 256;

  explicit PlanarSlice(const Map& map) : map_(map) {}
  [[nodiscard]] Occupancy at(const Vec3& p) const { return map_.at(p); }
  [[nodiscard]] float resolution() const { return map_.resolution(); }
  [[nodiscard]] bool in_window(const Vec3& p) const { return map_.in_window(p); }
  [[nodiscard]] Occupancy around(const Vec3& p, float radius) const { return along(p, p, radius); }
  [[nodiscard]] Occupancy along(const Vec3& a, const Vec3& b, float radius) const {
    const float res = map_.resolution();
    if (!(radius >= 0.0f) || !(radius < 1.0e4f) || !all_finite(a) || !all_finite(b) || !(res > 0.0f)) {
      return Occupancy::Unknown;
    }
    const float inv = 1.0f / res;
    const float lo_x = (a.x() < b.x() ? a.x() : b.x()) - radius,
                hi_x = (a.x() < b.x() ? b.x() : a.x()) + radius;
    const float lo_y = (a.y() < b.y() ? a.y() : b.y()) - radius,
                hi_y = (a.y() < b.y() ? b.y() : a.y()) + radius;
    if (!(hi_x - lo_x < static_cast<float>(kMaxSpan) * res) ||
        !(hi_y - lo_y < static_cast<float>(kMaxSpan) * res) ||
        !(lo_x * inv > -1.0e6f && hi_x * inv < 1.0e6f && lo_y * inv > -1.0e6f && hi_y * inv < 1.0e6f)) {
      return Occupancy::Unknown;
    }
    const std::int32_t x0 = floor_i(lo_x * inv), x1 = floor_i(hi_x * inv);
    const std::int32_t y0 = floor_i(lo_y * inv), y1 = floor_i(hi_y * inv);
    const float reach = radius + 0.7072f * res;
    const float reach2 = reach * reach;
    const float dx = b.x() - a.x(), dy = b.y() - a.y();
    const float dd = dx * dx + dy * dy;
    Occupancy w = Occupancy::Free;
    for (std::int32_t iy = y0; iy <= y1; ++iy) {
      for (std::int32_t ix = x0; ix <= x1; ++ix) {
        const float cx = (static_cast<float>(ix) + 0.5f) * res, cy = (static_cast<float>(iy) + 0.5f) * res;
        float t = dd > 0.0f ? ((cx - a.x()) * dx + (cy - a.y()) * dy) / dd : 0.0f;
        t = t < 0.0f ? 0.0f : (t > 1.0f ? 1.0f : t);
        const float ex = a.x() + t * dx - cx, ey = a.y() + t * dy - cy;
        if (ex * ex + ey * ey > reach2) continue;
        w = worst(w, map_.at(Vec3(cx, cy, a.z())));
        if (w == Occupancy::Occupied) return w;
      }
    }
    return w;
  }

 private:
  static std::int32_t floor_i(float v) {
    const auto i = static_cast<std::int32_t>(v);
    return static_cast<float>(i) > v ? i - 1 : i;
  }
  const Map& map_;
};

}  // namespace cella
