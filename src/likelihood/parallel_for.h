// Parallel loops over a batch of hypotheses with a fixed number of threads.
//
// Internal to the likelihood module. Results stay independent of the thread
// count because every index is computed by one thread alone into its own
// output slot; only the scheduling changes.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>

namespace llctrack::internal {

class BatchParallelFor {
 public:
  // num_threads: 0 = all cores.
  explicit BatchParallelFor(int num_threads);
  ~BatchParallelFor();

  // Calls body(begin, end) on disjoint ranges covering [0, count), chunks of
  // at least `grain` indices, possibly concurrently; returns when all are done.
  void Run(size_t count, size_t grain, const std::function<void(size_t, size_t)>& body);

  // Runs `background` as a task of the pool while the calling thread runs
  // `foreground`, then waits for both. Lets the caller keep one thread on
  // work that must stay on it (OpenGL calls) while the pool works on the
  // rest; `background` may itself call Run().
  void RunAlongside(const std::function<void()>& background,
                    const std::function<void()>& foreground);

  int num_threads() const;

 private:
  struct Arena;
  std::unique_ptr<Arena> arena_;
};

}  // namespace llctrack::internal
