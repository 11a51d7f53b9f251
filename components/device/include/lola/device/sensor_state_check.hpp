// What every consumer of rt/lola/sensors checks before it takes a sample: the hal publishes
// only checked, calibrated values (components/hal), so a sample that fails here did not come
// from it (a second writer, a corrupted or replayed sample: tests/fault/bad_input). Checked
// before the sample's tick counts (TickSequence), so a refused sample of the current tick
// does not make the hal's own sample of that tick look like a duplicate. No robot model: the
// bounds are physical, not the joints' limits (the hal checks those).
#pragma once

#include "lola_msgs/msg/SensorState.h"

namespace lola::device {

/// Why `m` cannot be a sample of the hal, or nullptr: a non-finite value anywhere, or
/// |inclination| > pi/2, |inclination rate| > 50 rad/s, |q| > 2 pi, |qdot| > 100 rad/s,
/// an IMU quaternion (VALID_IMU set) whose norm is off 1 by more than 0.01, a total normal force
/// outside
/// [-1e3, 1e5] N.
const char* sensor_state_problem(const lola_msgs::msg::SensorState& m);

}  // namespace lola::device
