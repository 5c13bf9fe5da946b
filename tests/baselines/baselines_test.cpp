// Unit tests of the baselines on hand-made worlds: readers, the move rule, A*.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "cella/baselines/astar.hpp"
#include "cella/baselines/movingai.hpp"

namespace {

using namespace cella::baselines;

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

Grid grid_from(const std::vector<std::string>& rows) {
  Grid g;
  g.resize(int(rows[0].size()), int(rows.size()), 1);
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x)
      g.blocked[g.index({x, y, 0})] = rows[std::size_t(y)][std::size_t(x)] == '@';
  return g;
}

TEST(MovingAiReader, ReadsMapAndScen) {
  const auto map = write_temp("t.map", "type octile\nheight 2\nwidth 3\nmap\n.@T\nGS.\n");
  Grid g;
  std::string err;
  ASSERT_TRUE(read_map(map, g, err)) << err;
  EXPECT_EQ(g.nx, 3);
  EXPECT_EQ(g.ny, 2);
  EXPECT_FALSE(g.is_blocked({0, 0, 0}));
  EXPECT_TRUE(g.is_blocked({1, 0, 0}));
  EXPECT_TRUE(g.is_blocked({2, 0, 0}));
  EXPECT_FALSE(g.is_blocked({0, 1, 0}));  // G
  EXPECT_FALSE(g.is_blocked({1, 1, 0}));  // S
  EXPECT_TRUE(g.is_blocked({-1, 0, 0}));  // outside
  const auto scen = write_temp("t.scen", "version 1\n0\tmaps/x/t.map\t3\t2\t0\t0\t2\t1\t2.41421356\n");
  std::vector<Problem> ps;
  ASSERT_TRUE(read_scen(scen, ps, err)) << err;
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(basename_of(ps[0].map), "t.map");
  EXPECT_EQ(ps[0].goal, (Cell{2, 1, 0}));
  EXPECT_NEAR(ps[0].optimal, 2.41421356, 1e-9);
}

TEST(MovingAiReader, RejectsBrokenFiles) {
  Grid g;
  std::string err;
  EXPECT_FALSE(read_map(write_temp("b1.map", "type octile\nheight 3\nwidth 3\nmap\n...\n"), g, err));
  EXPECT_NE(err.find("fewer rows"), std::string::npos) << err;
  EXPECT_FALSE(read_3dmap(write_temp("b2.3dmap", "voxel 2 2 2\n0 0 5\n"), g, err));
  EXPECT_NE(err.find("outside"), std::string::npos) << err;
  std::vector<Problem> ps;
  EXPECT_FALSE(read_scen(write_temp("b3.scen", "version 1\n0\tm.map\t3\n"), ps, err));
  EXPECT_FALSE(read_map("/nonexistent/x.map", g, err));
}

TEST(MoveRule, DiagonalNeedsBothSideCells) {
  // From (0,0) to (1,1): blocked (1,0) forbids the diagonal, so the path is 3 long... or longer.
  const Grid g = grid_from({"..", "@."});
  GridAStar a(g);
  const auto r = a.plan({0, 0, 0}, {1, 1, 0}, true);
  ASSERT_TRUE(r.found);
  EXPECT_DOUBLE_EQ(r.length, 2.0);  // around via (1,0): the diagonal is illegal
  ASSERT_EQ(r.path.size(), 3u);
  EXPECT_EQ(r.path[1], (Cell{1, 0, 0}));
  const Grid open = grid_from({"..", ".."});
  GridAStar b(open);
  EXPECT_NEAR(b.plan({0, 0, 0}, {1, 1, 0}, false).length, std::sqrt(2.0), 1e-12);
}

TEST(MoveRule, ThreeAxisDiagonalNeedsEdgeNeighbours) {
  Grid g;
  g.resize(2, 2, 2);
  const Move* diag = nullptr;
  for (const auto& m : moves(true))
    if (m.dx == 1 && m.dy == 1 && m.dz == 1) diag = &m;
  ASSERT_NE(diag, nullptr);
  EXPECT_EQ(diag->n_sub, 6);
  EXPECT_TRUE(move_allowed(g, {0, 0, 0}, *diag));
  g.blocked[g.index({1, 1, 0})] = 1;  // an edge neighbour, not a face neighbour
  EXPECT_FALSE(move_allowed(g, {0, 0, 0}, *diag));
  GridAStar a(g);
  const auto r = a.plan({0, 0, 0}, {1, 1, 1}, false);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.length, 1.0 + std::sqrt(2.0), 1e-12);
}

TEST(GridAStar, NoPathThroughAWall) {
  const Grid g = grid_from({".@.", ".@.", ".@."});
  GridAStar a(g);
  EXPECT_FALSE(a.plan({0, 0, 0}, {2, 2, 0}, false).found);
  EXPECT_FALSE(a.plan({1, 0, 0}, {2, 2, 0}, false).found);  // blocked start
  const auto same = a.plan({0, 1, 0}, {0, 1, 0}, true);
  EXPECT_TRUE(same.found);
  EXPECT_EQ(same.length, 0.0);
}

TEST(Octile, IsTheFreeSpaceDistance) {
  EXPECT_NEAR(octile({0, 0, 0}, {3, 1, 0}), 2.0 + std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(octile({0, 0, 0}, {3, 2, 1}), std::sqrt(3.0) + std::sqrt(2.0) + 1.0, 1e-12);
  EXPECT_EQ(octile_int({0, 0, 0}, {3, 2, 1}), 1732 + 1414 + 1000);
  Grid g;
  g.resize(6, 6, 6);
  GridAStar a(g);
  EXPECT_NEAR(a.plan({0, 0, 0}, {5, 3, 1}, false).length, octile({0, 0, 0}, {5, 3, 1}), 1e-9);
}

}  // namespace
