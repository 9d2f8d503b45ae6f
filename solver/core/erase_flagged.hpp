#pragma once
// Removes the entries i of v with gone[i] != 0, keeping the others in order; entries past the
// end of gone are kept (e.g. wall particles after the flagged fluid block).
#include <cstddef>
#include <vector>

namespace sphfdem {

template <class T>
std::size_t erase_flagged(std::vector<T>& v, const std::vector<char>& gone) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (i >= gone.size() || !gone[i]) v[k++] = v[i];  // k <= i: a forward copy is safe
  const std::size_t removed = v.size() - k;
  v.resize(k);
  return removed;
}

}  // namespace sphfdem
