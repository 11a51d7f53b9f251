// The bus inputs of the predictive stabilization as the local_stabilizer_ik uses them: the
// translation of lola_msgs StabilizerOutput into StabilizerCommand and of the observer's
// InclinationEstimate into the inclination of SensorInput. No DDS entities, only the
// generated types. No allocation.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "lola/local_stabilizer_ik/stabilizer_modification.hpp"
#include "lola_msgs/msg/InclinationEstimate.h"
#include "lola_msgs/msg/StabilizerOutput.h"

namespace lola::local_stabilizer_ik {

/// Reads `message` into `command`. Returns why it cannot be used (unknown mode, u_x or u_y
/// longer than kMaxStabilizerSamples, u_step_s <= 0, a non-finite number: check_command()),
/// or nullptr. `command` is unspecified after a refusal. The cost, iteration and solve-time
/// fields are diagnostics and not read.
const char* from_message(const lola_msgs::msg::StabilizerOutput& message,
                         StabilizerCommand& command);

/// The observer's inclination [about W x (lateral), about W y (sagittal)] [rad] and its rate
/// [rad/s] in SensorInput's order (lola/model/inclination.hpp's signs), from an estimate's
/// sagittal and lateral lean in its T frame (state_x[1], state_y[1], rates [3]; the
/// InclinationEstimate IDL): about x = -(phi_x s + phi_y c), about y = phi_x c - phi_y s with
/// c, s of frame_yaw. True
/// if `estimate` is valid, those four numbers are finite and its tick is in
/// [sensor_tick - max_age_ticks, sensor_tick]; otherwise false and the outputs untouched
/// (the caller keeps the hal's phi_m).
bool estimate_inclination(const lola_msgs::msg::InclinationEstimate& estimate, uint64_t sensor_tick,
                          uint64_t max_age_ticks, Eigen::Vector2d& inclination,
                          Eigen::Vector2d& inclination_rate);

}  // namespace lola::local_stabilizer_ik
