#pragma once
// Thread count control. The count changes speed only, never results (DESIGN.md §4).
namespace sphfdem {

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
