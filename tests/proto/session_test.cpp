// Session rules: in-order execution, duplicate suppression with cached answers, bounded
// host window with retransmission and give-up.
#include <gtest/gtest.h>

#include "codec/session.hpp"

namespace {

armlink_Reply ack(uint32_t seq) {
  armlink_Reply r = armlink_Reply_init_zero;
  r.which_body = armlink_Reply_ack_tag;
  r.body.ack.seq = seq;
  return r;
}

using V = armlink::McuSession::Verdict;

TEST(McuSession, NothingBeforeHello) {
  armlink::McuSession s;
  EXPECT_EQ(s.classify(1), V::kIgnore);
}

TEST(McuSession, InOrderDuplicateAndGap) {
  armlink::McuSession s;
  ASSERT_TRUE(s.on_hello(77));
  EXPECT_EQ(s.classify(2), V::kIgnore);  // gap: 1 missing
  EXPECT_EQ(s.classify(1), V::kExecute);
  s.record(1, ack(1));
  EXPECT_EQ(s.classify(1), V::kDuplicate);
  ASSERT_NE(s.cached(1), nullptr);
  EXPECT_EQ(s.cached(1)->body.ack.seq, 1u);
  EXPECT_EQ(s.classify(2), V::kExecute);
  EXPECT_EQ(s.classify(0), V::kIgnore);
}

TEST(McuSession, DuplicateHelloKeepsSequenceNewHelloResets) {
  armlink::McuSession s;
  s.on_hello(5);
  s.record(1, ack(1));
  EXPECT_FALSE(s.on_hello(5));  // a late copy of the same Hello
  EXPECT_EQ(s.last_executed(), 1u);
  EXPECT_TRUE(s.on_hello(6));
  EXPECT_EQ(s.last_executed(), 0u);
  EXPECT_EQ(s.classify(1), V::kExecute);
  EXPECT_EQ(s.cached(1), nullptr);
}

TEST(McuSession, StaleBeyondCacheIsIgnored) {
  armlink::McuSession s;
  s.on_hello(1);
  for (uint32_t i = 1; i <= 20; ++i) s.record(i, ack(i));
  EXPECT_EQ(s.classify(20), V::kDuplicate);
  EXPECT_EQ(s.classify(5), V::kIgnore);  // evicted: never re-executed
}

TEST(HostWindow, RetransmitsOldestFirstAndGivesUp) {
  armlink::HostWindow w(100, 3);
  const uint8_t f[] = {0, 1, 2, 0};
  ASSERT_TRUE(w.add(1, f, sizeof f, 0));
  ASSERT_TRUE(w.add(2, f, sizeof f, 10));
  EXPECT_EQ(w.due(50), nullptr);
  auto* s = w.due(120);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->seq, 1u);
  s = w.due(120);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->seq, 2u);
  EXPECT_TRUE(w.complete(2));
  EXPECT_FALSE(w.complete(2));
  s = w.due(300);
  ASSERT_NE(s, nullptr);
  EXPECT_LE(s->tries, w.max_tries());
  s = w.due(500);
  ASSERT_NE(s, nullptr);
  EXPECT_GT(s->tries, w.max_tries());  // the caller gives up now
}

TEST(HostWindow, Bounded) {
  armlink::HostWindow w;
  const uint8_t f[] = {0};
  for (uint32_t i = 1; i <= uint32_t(armlink::HostWindow::kWindow); ++i)
    ASSERT_TRUE(w.add(i, f, 1, 0));
  EXPECT_TRUE(w.full());
  EXPECT_FALSE(w.add(99, f, 1, 0));
}

}  // namespace
