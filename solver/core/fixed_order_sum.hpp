#pragma once
// Sums whose result does not depend on the thread count: a pairwise tree over the values in
// index order (DESIGN.md §4). Pairwise summation also keeps the round-off at O(log n).
#include <cstddef>
#include <span>

namespace sphfdem {

double pairwise_sum(std::span<const double> values);

}  // namespace sphfdem
