#include "cella/baselines/dstar_lite.hpp"

#include <algorithm>

namespace cella::baselines {

DStarLite::DStarLite(const Grid& map) : map_(map), nodes_(map.cells()) {}

void DStarLite::reset(const Cell& start, const Cell& goal) {
  nodes_.clear();
  heap_.clear();
  start_ = last_ = start;
  goal_ = goal;
  km_ = 0;
  expanded_ = 0;
  bool ins;
  Node& g = nodes_.get(map_.index(goal), ins);
  g.rhs = 0;
  if (!map_.is_blocked(goal)) heap_set(map_.index(goal), g, key_of(goal, g));
}

DStarLite::Key DStarLite::key_of(const Cell& c, const Node& n) const {
  const std::int64_t m = std::min(n.g, n.rhs);
  if (m >= kInf) return Key{kInf, kInf};
  return Key{m + octile_int(start_, c) + km_, m};
}

std::int64_t DStarLite::g_of(CellIndex i) const {
  const Node* n = nodes_.find(i);
  return n ? n->g : kInf;
}

std::int64_t DStarLite::g_start() const {
  return g_of(map_.index(start_));
}

void DStarLite::place(std::size_t pos, const HeapEntry& e) {
  heap_[pos] = e;
  nodes_.find(e.i)->heap = std::int32_t(pos);
}

void DStarLite::sift_up(std::size_t pos) {
  const HeapEntry e = heap_[pos];
  while (pos > 0) {
    const std::size_t parent = (pos - 1) / 2;
    if (!(e.key < heap_[parent].key)) break;
    place(pos, heap_[parent]);
    pos = parent;
  }
  place(pos, e);
}

void DStarLite::sift_down(std::size_t pos) {
  const HeapEntry e = heap_[pos];
  const std::size_t n = heap_.size();
  for (;;) {
    std::size_t child = 2 * pos + 1;
    if (child >= n) break;
    if (child + 1 < n && heap_[child + 1].key < heap_[child].key) ++child;
    if (!(heap_[child].key < e.key)) break;
    place(pos, heap_[child]);
    pos = child;
  }
  place(pos, e);
}

void DStarLite::heap_set(CellIndex i, Node& n, const Key& k) {
  if (n.heap < 0) {
    heap_.push_back(HeapEntry{k, i});
    n.heap = std::int32_t(heap_.size() - 1);
    sift_up(heap_.size() - 1);
    return;
  }
  const std::size_t pos = std::size_t(n.heap);
  const Key old = heap_[pos].key;
  heap_[pos].key = k;
  if (k < old)
    sift_up(pos);
  else
    sift_down(pos);
}

void DStarLite::heap_remove(Node& n) {
  if (n.heap < 0) return;
  const std::size_t pos = std::size_t(n.heap);
  n.heap = -1;
  const HeapEntry last = heap_.back();
  heap_.pop_back();
  if (pos == heap_.size()) return;
  place(pos, last);
  sift_up(pos);
  sift_down(std::size_t(nodes_.find(last.i)->heap));
}

void DStarLite::update_vertex(const Cell& u) {
  if (!map_.inside(u)) return;
  const CellIndex ui = map_.index(u);
  bool ins;
  Node* n = &nodes_.get(ui, ins);
  if (u != goal_) {
    std::int64_t best = kInf;
    if (!map_.is_blocked(u)) {
      for (const Move& m : moves(map_.three_d())) {
        if (!move_allowed(map_, u, m)) continue;
        const std::int64_t gv = g_of(map_.index(Cell{u.x + m.dx, u.y + m.dy, u.z + m.dz}));
        if (gv < kInf) best = std::min(best, gv + m.icost);
      }
    }
    n = nodes_.find(ui);  // g_of never inserts, but keep the pointer honest
    n->rhs = best;
  }
  if (n->g != n->rhs)
    heap_set(ui, *n, key_of(u, *n));
  else
    heap_remove(*n);
}

bool DStarLite::compute() {
  const CellIndex si = map_.index(start_);
  bool ins;
  nodes_.get(si, ins);
  for (;;) {
    const Node* s = nodes_.find(si);
    const Key ks = key_of(start_, *s);
    if (heap_.empty()) break;
    if (!(heap_[0].key < ks) && s->rhs == s->g) break;
    const HeapEntry top = heap_[0];
    const Cell u = map_.cell(top.i);
    Node* n = nodes_.find(top.i);
    const Key knew = key_of(u, *n);
    ++expanded_;
    if (top.key < knew) {
      heap_set(top.i, *n, knew);
    } else if (n->g > n->rhs) {
      n->g = n->rhs;
      heap_remove(*n);
      for (const Move& m : moves(map_.three_d())) {
        if (move_allowed(map_, u, m)) update_vertex(Cell{u.x + m.dx, u.y + m.dy, u.z + m.dz});
      }
    } else {
      n->g = kInf;
      update_vertex(u);
      for (const Move& m : moves(map_.three_d())) {
        const Cell v{u.x + m.dx, u.y + m.dy, u.z + m.dz};
        if (map_.inside(v)) update_vertex(v);
      }
    }
  }
  return g_start() < kInf;
}

void DStarLite::cells_changed(const Cell& start, const std::vector<Cell>& changed) {
  start_ = start;
  if (changed.empty()) return;
  km_ += octile_int(last_, start_);
  last_ = start_;
  for (const Cell& c : changed) {
    update_vertex(c);
    for (const Move& m : moves(map_.three_d())) update_vertex(Cell{c.x + m.dx, c.y + m.dy, c.z + m.dz});
  }
}

bool DStarLite::next(Cell& out) const {
  std::int64_t best = kInf, best_h = kInf;
  for (const Move& m : moves(map_.three_d())) {
    if (!move_allowed(map_, start_, m)) continue;
    const Cell v{start_.x + m.dx, start_.y + m.dy, start_.z + m.dz};
    const std::int64_t gv = g_of(map_.index(v));
    if (gv >= kInf) continue;
    const std::int64_t c = gv + m.icost, h = octile_int(v, goal_);
    if (c < best || (c == best && h < best_h)) best = c, best_h = h, out = v;
  }
  return best < kInf;
}

}  // namespace cella::baselines
