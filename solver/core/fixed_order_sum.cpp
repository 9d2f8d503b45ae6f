#include "core/fixed_order_sum.hpp"

namespace sphfdem {

double pairwise_sum(std::span<const double> values) {
  constexpr std::size_t leaf = 16;  // below this a plain loop is as accurate and faster
  if (values.size() <= leaf) {
    double sum = 0.0;
    for (double v : values) sum += v;
    return sum;
  }
  const std::size_t half = values.size() / 2;
  return pairwise_sum(values.first(half)) + pairwise_sum(values.subspan(half));
}

}  // namespace sphfdem
