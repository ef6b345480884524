// BoundedQueue (core/bounded_queue.hpp): blocking and dropping pushes, close, cancel, capacity.
#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>

#include "oad2d/core/bounded_queue.hpp"

namespace oad2d {
namespace {

TEST(BoundedQueue, DropOldestKeepsTheNewestAndCountsWhatItDropped) {
  BoundedQueue<int> q(3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(q.push_drop_oldest(i), 0u);
  EXPECT_EQ(q.push_drop_oldest(3), 1u);
  q.set_capacity(2);
  EXPECT_EQ(q.push_drop_oldest(4), 2u);  // down to the new bound, then the new item
  q.close();
  int v = -1;
  ASSERT_TRUE(q.pop(v));
  EXPECT_EQ(v, 3);
  ASSERT_TRUE(q.pop(v));
  EXPECT_EQ(v, 4);
  EXPECT_FALSE(q.pop(v));
}

TEST(BoundedQueue, CloseDrainsCancelDropsAndBothRefuseNewItems) {
  BoundedQueue<int> closed(4);
  closed.push(1);
  closed.close();
  EXPECT_FALSE(closed.push(2));
  EXPECT_EQ(closed.push_drop_oldest(3), 0u);
  int v = 0;
  EXPECT_TRUE(closed.pop(v));  // what was queued before the close is still delivered
  EXPECT_FALSE(closed.pop(v));

  BoundedQueue<int> cancelled(4);
  cancelled.push(1);
  cancelled.cancel();
  EXPECT_FALSE(cancelled.pop(v));  // dropped
  EXPECT_FALSE(cancelled.push(2));
}

TEST(BoundedQueue, ABlockedProducerAndConsumerAreReleasedByCancel) {
  BoundedQueue<int> q(1);
  q.push(0);
  std::thread producer([&] { EXPECT_FALSE(q.push(1)); });  // blocks: full
  BoundedQueue<int> empty(1);
  std::thread consumer([&] {
    int v;
    EXPECT_FALSE(empty.pop(v));  // blocks: empty
  });
  q.cancel();
  empty.cancel();
  producer.join();
  consumer.join();
}

TEST(BoundedQueue, TheProducersFailureReachesTheConsumer) {
  BoundedQueue<int> q(2);
  q.push(7);
  q.fail(std::make_exception_ptr(std::runtime_error("decoder died")));
  int v = 0;
  EXPECT_TRUE(q.pop(v));
  EXPECT_THROW(q.pop(v), std::runtime_error);
}

}  // namespace
}  // namespace oad2d
