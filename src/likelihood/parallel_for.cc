#include "likelihood/parallel_for.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

namespace llctrack::internal {

struct BatchParallelFor::Arena {
  explicit Arena(int threads) : arena(threads > 0 ? threads : tbb::task_arena::automatic) {}
  tbb::task_arena arena;
};

BatchParallelFor::BatchParallelFor(int num_threads)
    : arena_(std::make_unique<Arena>(num_threads)) {}

BatchParallelFor::~BatchParallelFor() = default;

void BatchParallelFor::Run(size_t count, size_t grain,
                           const std::function<void(size_t, size_t)>& body) {
  if (count == 0) return;
  arena_->arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, count, grain > 0 ? grain : 1),
        [&](const tbb::blocked_range<size_t>& range) { body(range.begin(), range.end()); });
  });
}

void BatchParallelFor::RunAlongside(const std::function<void()>& background,
                                    const std::function<void()>& foreground) {
  arena_->arena.execute([&] {
    tbb::task_group group;
    group.run(background);
    foreground();
    group.wait();
  });
}

int BatchParallelFor::num_threads() const { return arena_->arena.max_concurrency(); }

}  // namespace llctrack::internal
