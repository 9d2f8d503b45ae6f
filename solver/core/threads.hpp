#pragma once
// Thread count control. The count changes speed only, never results (DESIGN.md §4).
namespace sphfdem {

// An element-wise loop (a cell per particle, a gather, a scan) runs in parallel from this many
// elements; below, a parallel region's start costs more than it saves. Such loops were the
// serial parts of a 2-thread step (the grids' builds alone 7 % at 128k fluid particles).
constexpr long parallel_loop_min = 8192;

// 0 means "all cores"; returns the count actually used.
int resolve_thread_count(int requested);

// Sets the OpenMP thread count for the lifetime of the object and restores it afterwards.
class ThreadScope {
 public:
  explicit ThreadScope(int requested);
  ~ThreadScope();
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;
  int count() const { return count_; }

 private:
  int previous_;
  int count_;
};

}  // namespace sphfdem
