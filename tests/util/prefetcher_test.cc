#include "llctrack/util/prefetcher.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <vector>

namespace llctrack {
namespace {

TEST(Prefetcher, GivesTheItemsInOrderThenEnds) {
  int next = 0;
  Prefetcher<int> items([&](int* item) { return next < 100 ? (*item = next++, true) : false; }, 3);
  std::vector<int> taken;
  int item = -1;
  while (items.Next(&item)) taken.push_back(item);
  ASSERT_EQ(taken.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(taken[i], i);
  EXPECT_FALSE(items.Next(&item));  // stays at the end
}

TEST(Prefetcher, MakesAtMostDepthAhead) {
  std::atomic<int> made{0};
  Prefetcher<int> items([&](int* item) { return (*item = made++) < 50; }, 2);
  int item = 0;
  for (int taken = 0; items.Next(&item); ++taken) {
    EXPECT_EQ(item, taken);
    // Taken + the ones waiting (2) + the one being made.
    EXPECT_LE(made.load(), taken + 1 + 2 + 1);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

TEST(Prefetcher, RethrowsAfterTheItemsMadeBefore) {
  int next = 0;
  Prefetcher<int> items(
      [&](int* item) {
        if (next == 3) throw std::runtime_error("frame 3 is damaged");
        *item = next++;
        return true;
      },
      5);
  int item = -1;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(items.Next(&item));
    EXPECT_EQ(item, i);
  }
  EXPECT_THROW(items.Next(&item), std::runtime_error);
}

TEST(Prefetcher, StopsAnEndlessMakerWhenDestroyed) {
  std::atomic<int> made{0};
  {
    Prefetcher<int> items([&](int* item) { return (*item = made++), true; }, 2);
    int item = 0;
    ASSERT_TRUE(items.Next(&item));
    EXPECT_EQ(item, 0);
  }  // joins here; a maker that never ends would hang the test
  EXPECT_LE(made.load(), 4);
}

}  // namespace
}  // namespace llctrack
