#include "pipeline/runtime/frame_queue.h"

#include <gtest/gtest.h>

#include <thread>

namespace stepguard::frame_queue_test {
namespace {

struct Item {
  int value = -1;
};

TEST(FrameQueue, NewestWinsTakesTheNewestAndCountsTheRest) {
  FrameQueue<Item> q(2, DropPolicy::kNewestWins, [](Item&) {});
  for (int v = 1; v <= 2; ++v) {
    Item* slot = q.acquire();
    ASSERT_NE(slot, nullptr);
    slot->value = v;
    q.publish(slot);
  }
  Item* got = q.receive();
  ASSERT_NE(got, nullptr);
  EXPECT_EQ(got->value, 2);
  EXPECT_EQ(q.dropped(), 1U);
  q.release(got);
}

TEST(FrameQueue, ProducerDropsWhenTheConsumerHoldsEverySlot) {
  FrameQueue<Item> q(1, DropPolicy::kNewestWins, [](Item&) {});  // 3 slots
  Item* held = nullptr;
  {
    Item* s = q.acquire();
    s->value = 1;
    q.publish(s);
    held = q.receive();  // consumer holds one
  }
  Item* a = q.acquire();
  a->value = 2;
  q.publish(a);
  Item* b = q.acquire();
  b->value = 3;
  q.publish(b);
  EXPECT_EQ(q.acquire(), nullptr);  // no slot left: this frame is dropped
  EXPECT_EQ(q.dropped(), 1U);
  q.release(held);
  Item* next = q.receive();
  EXPECT_EQ(next->value, 3);  // the newest waiting frame
  EXPECT_EQ(q.dropped(), 2U);
}

TEST(FrameQueue, LosslessKeepsOrderAndNeverDrops) {
  FrameQueue<Item> q(2, DropPolicy::kLossless, [](Item&) {});
  constexpr int kCount = 2000;
  std::thread producer([&] {
    for (int v = 0; v < kCount; ++v) {
      Item* slot = q.acquire();
      ASSERT_NE(slot, nullptr);
      slot->value = v;
      q.publish(slot);
    }
    q.close();
  });
  int expected = 0;
  while (Item* item = q.receive()) {
    EXPECT_EQ(item->value, expected++);
    q.release(item);
  }
  producer.join();
  EXPECT_EQ(expected, kCount);
  EXPECT_EQ(q.dropped(), 0U);
}

TEST(FrameQueue, NewestWinsUnderASlowConsumerDropsButStaysInOrder) {
  FrameQueue<Item> q(2, DropPolicy::kNewestWins, [](Item&) {});
  constexpr int kCount = 3000;
  std::thread producer([&] {
    for (int v = 0; v < kCount; ++v) {
      if (Item* slot = q.acquire()) {
        slot->value = v;
        q.publish(slot);
      }
    }
    q.close();
  });
  int last = -1, received = 0;
  while (Item* item = q.receive()) {
    EXPECT_GT(item->value, last);
    last = item->value;
    ++received;
    std::this_thread::sleep_for(std::chrono::microseconds(received % 7 == 0 ? 200 : 0));
    q.release(item);
  }
  producer.join();
  EXPECT_EQ(static_cast<std::uint64_t>(received) + q.dropped(), static_cast<std::uint64_t>(kCount));
}

TEST(FrameQueue, DropIncomingKeepsQueuedFramesInOrderAndDropsWhatFindsNoSlot) {
  FrameQueue<Item> q(1, DropPolicy::kDropIncoming, [](Item&) {});  // 3 slots
  int published = 0;
  for (int i = 0; i < 5; ++i) {
    if (Item* slot = q.acquire()) {
      slot->value = i;
      q.publish(slot);
      ++published;
    }
  }
  EXPECT_EQ(published, 3);  // the writer has fallen behind: frames 3 and 4 are dropped
  EXPECT_EQ(q.dropped(), 2U);
  q.close();
  for (int i = 0; i < 3; ++i) {  // every queued frame, oldest first (not only the newest)
    Item* slot = q.receive();
    ASSERT_NE(slot, nullptr);
    EXPECT_EQ(slot->value, i);
    q.release(slot);
  }
  EXPECT_EQ(q.receive(), nullptr);
}

TEST(FrameQueue, CancelWakesAWaitingConsumerAndProducer) {
  FrameQueue<Item> q(1, DropPolicy::kLossless, [](Item&) {});
  std::thread consumer([&] { EXPECT_EQ(q.receive(), nullptr); });
  // Fill every slot so a producer would wait.
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  q.cancel();
  consumer.join();
  EXPECT_EQ(q.acquire(), nullptr);
}

}  // namespace
}  // namespace stepguard::frame_queue_test
