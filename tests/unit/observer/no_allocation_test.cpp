// The observer's per-tick call allocates nothing (lola_test_allocation_counter replaces
// malloc & co.): both directions through standing, a heading change, a gap, a restart and
// a non-finite sample.
#include <gtest/gtest.h>

#include <cmath>

#include "lola/observer/biped_observer.hpp"
#include "lola/test/allocation_counter.hpp"

using lola::test::AllocationCounter;

namespace lola::observer {
namespace {

TEST(NoAllocation, TheCounterSeesMallocAndOperatorNew) {
  EXPECT_TRUE(lola::test::counter_sees_allocations());
}

TEST(NoAllocation, BipedObserverStep) {
  BipedObserver o{ObserverConfig{}};
  pattern::PatternSample plan;
  plan.com_position << 0.0, 0.0, 0.935;
  plan.feet[0].position << 0.0, 0.09, 0.0;
  plan.feet[1].position << 0.0, -0.09, 0.0;
  const std::array<Eigen::Vector3d, 2> offsets{Eigen::Vector3d(0.01, 0, 0),
                                               Eigen::Vector3d::Zero()};
  SensorInput s;
  s.sole_force = {280.0, 280.0};
  double sink = 0.0;
  AllocationCounter counter;
  for (uint64_t k = 1; k < 3000; ++k) {
    s.tick = k == 2000 ? 1 : (k == 1500 ? k + 100 : k);
    s.inclination << 0.01 * std::sin(1e-3 * k), 0.005;
    s.inclination_rate << 0.01 * std::cos(1e-3 * k), 0.0;
    if (k == 700) s.inclination.x() = std::nan("");
    plan.feet[0].yaw = plan.feet[1].yaw = 1e-4 * k;
    plan.com_position.y() = 0.02 * std::sin(4e-3 * k);
    plan.feet[1].position.z() = k % 800 < 300 ? 0.02 : 0.0;
    sink += o.step(s, plan, offsets).state[0][kPhi];
  }
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace lola::observer
