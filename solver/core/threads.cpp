#include "core/threads.hpp"

#include <omp.h>

namespace sphfdem {

int resolve_thread_count(int requested) {
  return requested > 0 ? requested : omp_get_num_procs();
}

ThreadScope::ThreadScope(int requested)
    : previous_(omp_get_max_threads()), count_(resolve_thread_count(requested)) {
  omp_set_num_threads(count_);
}

ThreadScope::~ThreadScope() { omp_set_num_threads(previous_); }

}  // namespace sphfdem
