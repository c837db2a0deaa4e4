#include <gtest/gtest.h>

#include <thread>

#include "handsight/core/queue.hpp"

using namespace handsight;

TEST(BoundedQueue, DropOldestKeepsTheNewestItems) {
  BoundedQueue<int> q(3, OverflowPolicy::DropOldest);
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_EQ(q.dropped(), 7);
  q.close();
  std::vector<int> got;
  while (auto v = q.pop()) got.push_back(*v);
  EXPECT_EQ(got, (std::vector<int>{7, 8, 9}));
}

TEST(BoundedQueue, BlockNeverDropsAndKeepsOrder) {
  BoundedQueue<int> q(2, OverflowPolicy::Block);
  std::thread producer([&] {
    for (int i = 0; i < 1000; ++i) q.push(i);
    q.close();
  });
  std::vector<int> got;
  while (auto v = q.pop()) got.push_back(*v);
  producer.join();
  ASSERT_EQ(got.size(), 1000u);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(got[i], i);
  EXPECT_EQ(q.dropped(), 0);
}

TEST(BoundedQueue, CloseWakesABlockedProducerAndRefusesItsItem) {
  BoundedQueue<int> q(1, OverflowPolicy::Block);
  ASSERT_TRUE(q.push(1));
  bool result = true;
  std::thread producer([&] { result = q.push(2); });  // blocks: queue full
  q.close();
  producer.join();
  EXPECT_FALSE(result);
  EXPECT_EQ(*q.pop(), 1);  // drained after close
  EXPECT_FALSE(q.pop().has_value());
}
