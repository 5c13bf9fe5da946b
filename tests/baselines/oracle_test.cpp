// The oracle check: grid A* (octile, no corner cutting / the strict 3-D sub-move rule) against
// the optimal length of EVERY problem of every 2-D scenario file in shared/datasets/movingai-2d
// and of an evenly spread subset of the 3-D Warframe files (every kStride3D-th record of each,
// so both ends of each file's length range are covered) within 1e-4 relative. `bench_movingai`
// runs all 50,000 3-D problems (key astar_oracle); 3-D in full takes too long for ctest on 2 cores
// (A1's 20 records alone take about a minute).
#include <gtest/gtest.h>

#include <string>

#include "cella/baselines/oracle.hpp"

namespace {

using namespace cella::baselines;

constexpr std::size_t kStride3D = 500;  // 20 of the 10,000 records of each .3dscen file

bool is_3d(const std::string& p) {
  return p.size() > 7 && p.compare(p.size() - 7, 7, ".3dscen") == 0;
}

std::vector<std::string> scenarios() {
  return list_scenarios(CELLA_SHARED_DIR);
}

TEST(MovingAiData, AllScenarioFilesArePresent) {
  std::size_t n2 = 0, n3 = 0;
  for (const auto& s : scenarios()) (is_3d(s) ? n3 : n2)++;
  EXPECT_EQ(n2, 30u);  // 11 grid + 18 MAPF + 2 legacy, minus 8room_000 which has only a legacy file
  EXPECT_EQ(n3, 5u);
}

class OracleFile : public ::testing::TestWithParam<std::string> {};

TEST_P(OracleFile, AStarMatchesTheOptimalLength) {
  const std::string scen = GetParam();
  OracleFileResult r;
  std::string error;
  ASSERT_TRUE(check_oracle_file(scen, is_3d(scen) ? kStride3D : 1, r, error)) << error;
  EXPECT_GT(r.checked, 0u);
  if (!is_3d(scen)) {
    EXPECT_EQ(r.checked, r.problems);
  }
  EXPECT_EQ(r.mismatches, 0u) << (r.messages.empty() ? std::string() : r.messages.front());
  EXPECT_LE(r.max_rel_error, kOracleTolerance);
  // Unreachable length-0 records: only the two GPPC-2012 rmtst01 ones, and A* must agree.
  const bool rmtst = scen.find("rmtst01") != std::string::npos;
  EXPECT_EQ(r.unreachable, rmtst ? 2u : 0u);
  EXPECT_EQ(r.unreachable_confirmed, r.unreachable);
  RecordProperty("problems_checked", int(r.checked));
  RecordProperty("unreachable", int(r.unreachable));
}

std::string name_of(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = info.param.substr(info.param.find("movingai-"));
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

INSTANTIATE_TEST_SUITE_P(MovingAi, OracleFile, ::testing::ValuesIn(scenarios()), name_of);

}  // namespace
