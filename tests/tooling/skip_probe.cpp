// A GoogleTest program whose one test calls GTEST_SKIP(): test-run-suites-summary runs it under
// the project's SKIP_REGULAR_EXPRESSION to show ctest, and run-suites, count it as skipped.
#include <gtest/gtest.h>

TEST(SkipProbe, SkipsItself) {
  GTEST_SKIP() << "skipped on purpose";
}
