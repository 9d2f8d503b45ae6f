// core/: state hash, fixed-order sums, seeded random numbers, error kinds.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "core/fixed_order_sum.hpp"
#include "core/random.hpp"
#include "core/state_hash.hpp"
#include "core/threads.hpp"

namespace sphfdem {
namespace {

TEST(StateHash, KnownValueAndSensitivityToOneBit) {
  StateHash empty;
  EXPECT_EQ(empty.hex(), "cbf29ce484222325");  // FNV-1a 64 offset basis
  StateHash a;
  a.add(std::string("a"));
  EXPECT_EQ(a.hex(), "af63dc4c8601ec8c");  // FNV-1a 64 of "a"
  std::vector<double> x = {1.0, 2.0, 3.0};
  StateHash h1, h2;
  h1.add(x);
  x[1] = std::nextafter(2.0, 3.0);
  h2.add(x);
  EXPECT_NE(h1.hex(), h2.hex());
}

TEST(PairwiseSum, ExactForIntegersAndIndependentOfThreads) {
  std::vector<double> v(1000);
  for (int i = 0; i < 1000; ++i) v[i] = i + 1;
  EXPECT_EQ(pairwise_sum(v), 500500.0);
  std::vector<double> w(10007);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = 1.0 / static_cast<double>(i + 1);
  double first;
  {
    ThreadScope t(1);
    first = pairwise_sum(w);
  }
  ThreadScope t(2);
  EXPECT_EQ(pairwise_sum(w), first);
}

TEST(Random, SeededSequenceIsReproducible) {
  Random a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
  }
  EXPECT_NE(Random(42).uniform(), c.uniform());
  // GSL's manual (Random Number Generation, examples): mt19937 with its default seed gives
  // 4293858116 first; seed 0 selects the default seed. uniform() is that over 2^32.
  Random d(0);
  EXPECT_EQ(d.uniform(), 4293858116.0 / 4294967296.0);
}

TEST(Error, KindsMapToExitCodes) {
  EXPECT_EQ(Error(ErrorKind::input, "x").exit_code(), 2);
  EXPECT_EQ(Error(ErrorKind::instability, "x").exit_code(), 3);
  EXPECT_EQ(Error(ErrorKind::internal, "x").exit_code(), 4);
  try {
    SPHFDEM_REQUIRE(input, 1 + 1 == 3, "value " << 42 << " is bad");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "value 42 is bad");
  }
}

}  // namespace
}  // namespace sphfdem
