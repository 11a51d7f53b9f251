// Evaluating a pattern, and reading a plan message into a pattern that reserved the message
// bounds, allocate nothing. This executable replaces malloc & co. (forwarding to glibc's) and
// counts the calls made while the per-tick work runs; operator new ends in malloc too.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>

#include "lola/pattern/message_translators.hpp"
#include "lola/pattern/plan_follower.hpp"
#include "test_patterns.hpp"

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {

std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};

void note_allocation() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}

class AllocationCounter {
 public:
  AllocationCounter() {
    g_allocations = 0;
    g_counting = true;
  }
  ~AllocationCounter() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) {
  note_allocation();
  return __libc_realloc(pointer, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** pointer, std::size_t alignment, std::size_t size) {
  note_allocation();
  *pointer = __libc_memalign(alignment, size);
  return *pointer ? 0 : ENOMEM;
}
}

namespace lola::pattern {
namespace {

TEST(NoAllocation, TheCounterSeesOperatorNew) {
  long count = 0;
  {
    AllocationCounter counter;
    auto* p = new std::vector<int>(100);
    asm volatile("" : : "g"(p) : "memory");
    delete p;
    count = counter.count();
  }
  EXPECT_GE(count, 1);
}

TEST(NoAllocation, EvaluateAndReadingAMessage) {
  const WalkingPattern source = test::random_pattern(31, 40);  // 640 segments
  lola_msgs::msg::WalkingPlan message;
  to_message(source, message);
  WalkingPattern pattern;
  pattern.reserve_message_capacity();
  PlanFollower follower;
  PatternSample sample;
  double sink = 0.0;

  AllocationCounter counter;
  const PatternCheck check = from_message(message, pattern);
  for (int tick = 0; tick < 2000; ++tick) {
    const double t = -0.5 + 1e-3 * tick;
    pattern.evaluate(t, sample);
    sink +=
        sample.com_position.x() + sample.feet[1].yaw + pattern.evaluate(Channel::kComY, t).velocity;
  }
  follower.offer(message);
  follower.advance(source.start_tick);
  const long allocations = counter.count();
  EXPECT_TRUE(check.ok());
  EXPECT_EQ(allocations, 0);
  EXPECT_NE(sink, 0.0);
}

}  // namespace
}  // namespace lola::pattern
