// The oracle check: grid A* (octile, no corner cutting / the strict 3-D sub-move rule) against
// the optimal length of the problems of every 2-D scenario file in shared/datasets/movingai-2d
// and every 3-D Warframe file, within 1e-4 relative. Under ctest each file is checked on an
// evenly spread subset (every problem of files up to 2 x kProblemsPerFile2D records, about
// kProblemsPerFile2D of larger ones; every kStride3D-th 3-D record), so both ends of each
// file's length range are covered and `make test` stays inside its time budget: every 2-D
// problem takes about 40 min on 2 cores. CELLA_ORACLE_FULL=1 checks every 2-D problem;
// `make bench` (bench_movingai, key astar_oracle) runs the full sets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <string>

#include "cella/baselines/oracle.hpp"

namespace {

using namespace cella::baselines;

constexpr std::size_t kStride3D = 500;  // 20 of the 10,000 records of each .3dscen file
constexpr std::size_t kProblemsPerFile2D = 250;

std::size_t records_in(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  std::string line;
  while (std::getline(in, line)) n += line.empty() ? 0 : 1;
  return n > 0 ? n - 1 : 0;  // the version line
}

std::size_t stride_2d(const std::string& path) {
  const char* full = std::getenv("CELLA_ORACLE_FULL");
  if (full != nullptr && std::string(full) == "1") return 1;
  return std::max<std::size_t>(1, records_in(path) / kProblemsPerFile2D);
}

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
  const std::size_t stride = is_3d(scen) ? kStride3D : stride_2d(scen);
  ASSERT_TRUE(check_oracle_file(scen, stride, r, error)) << error;
  EXPECT_GT(r.checked, 0u);
  EXPECT_EQ(r.checked, (r.problems + stride - 1) / stride);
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
