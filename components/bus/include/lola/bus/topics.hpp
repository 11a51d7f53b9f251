// The bus contract: every topic's name and the QoS profiles (config/qos/lola_qos.xml) its
// writers and readers use. Names follow ROS 2 ("rt/" prefix), so `ros2 topic echo
// /lola/sensors` works against a running graph.
#pragma once

namespace lola::bus {

/// A topic name with its default writer and reader QoS profile names.
struct TopicSpec {
  const char* name;
  const char* writer_profile;
  const char* reader_profile;
};

namespace profiles {
inline constexpr const char* kParticipant = "lola.participant";         // UDPv4 only (default)
inline constexpr const char* kParticipantShm = "lola.participant.shm";  // SHM + UDPv4
inline constexpr const char* kStream = "lola.stream";               // 1 kHz, RELIABLE, KEEP_LAST 8
inline constexpr const char* kStreamLatest = "lola.stream.latest";  // reader: newest only
inline constexpr const char* kBestEffort = "lola.best_effort";
inline constexpr const char* kRecord = "lola.record";    // RELIABLE, KEEP_LAST 10000: no tick lost
inline constexpr const char* kLatched = "lola.latched";  // RELIABLE, TRANSIENT_LOCAL, last 1
inline constexpr const char* kCommand = "lola.command";  // RELIABLE, TRANSIENT_LOCAL, KEEP_ALL
inline constexpr const char* kEvent = "lola.event";      // RELIABLE, VOLATILE, last 16
inline constexpr const char* kHealth = "lola.health";    // keyed, TRANSIENT_LOCAL, last 1
}  // namespace profiles

namespace topics {
using namespace profiles;
// type DeviceState; device (simulator | hardware_bridge) -> hal
inline constexpr TopicSpec kDeviceState{"rt/lola/device/state", kStream, kStream};
// type JointCommand; hal -> device
inline constexpr TopicSpec kDeviceCommand{"rt/lola/device/command", kStream, kStream};
// type JointCommand; local_stabilizer_ik -> hal
inline constexpr TopicSpec kJointCommand{"rt/lola/control/joint_command", kStream, kStream};
// type SensorState; hal -> observer, mpc_stabilizer, local_stabilizer_ik
inline constexpr TopicSpec kSensors{"rt/lola/sensors", kStream, kStream};
// type InclinationEstimate; observer -> mpc_stabilizer, local_stabilizer_ik
inline constexpr TopicSpec kEstimate{"rt/lola/estimate", kStream, kStream};
// type WalkingPlan; planner -> observer, mpc_stabilizer, local_stabilizer_ik
inline constexpr TopicSpec kPlan{"rt/lola/plan", kLatched, kLatched};
// type ExecutedModification; local_stabilizer_ik -> planner, mpc_stabilizer
inline constexpr TopicSpec kModification{"rt/lola/control/modification", kLatched, kLatched};
// type StabilizerOutput; mpc_stabilizer -> local_stabilizer_ik
inline constexpr TopicSpec kStabilizer{"rt/lola/stabilizer", kEvent, kEvent};
// type UserCommand; user tools -> planner
inline constexpr TopicSpec kUserCommand{"rt/lola/user/command", kCommand, kCommand};
// type PushCommand; scenario -> simulator
inline constexpr TopicSpec kPush{"rt/lola/sim/push", kEvent, kEvent};
// type SimControl; scenario -> simulator
inline constexpr TopicSpec kSimControl{"rt/lola/sim/control", kLatched, kLatched};
// type GroundTruth; simulator -> tests and metrics only
inline constexpr TopicSpec kTruth{"rt/lola/sim/truth", kRecord, kRecord};
// type Health, keyed by component_name; every process -> monitors
inline constexpr TopicSpec kHealth{"rt/lola/health", profiles::kHealth, profiles::kHealth};
// type DeviceState; the bus probe's ping and echo
inline constexpr TopicSpec kProbePing{"rt/lola/probe/ping", kStream, kStream};
inline constexpr TopicSpec kProbePong{"rt/lola/probe/pong", kStream, kStream};
}  // namespace topics

}  // namespace lola::bus
