// The robot link's wire protocol, version 1 (docs/hardware_protocol.md): the STATE frame the
// robot's embedded controller sends at 1 kHz and the COMMAND frame it receives, as plain
// structs, and their encoding to / decoding from fixed-layout little-endian UDP payloads
// with a CRC-32. No DDS, no sockets, no allocation: encode() writes into the caller's
// buffer, decode() into the caller's struct.
//
// Byte order is explicit (shifts, not struct casts), so the encoding is the same on any host.
// Offsets below are the ones docs/hardware_protocol.md tabulates; tests/unit/hardware_protocol
// checks them on an encoded frame.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace lola::hardware_protocol {

inline constexpr uint32_t kMagic = 0x414C4F4Cu;  // bytes 'L' 'O' 'L' 'A' on the wire
inline constexpr uint16_t kVersion = 1;
inline constexpr std::size_t kJointCount = 24;  // = lola_msgs RobotConstants JOINT_COUNT

enum class FrameType : uint8_t { kState = 1, kCommand = 2 };

/// Drive mode of a COMMAND frame (= lola_msgs JointCommand MODE_*).
enum class CommandMode : uint8_t { kPosition = 0, kHold = 1, kDamp = 2 };

// Layout (byte offsets from the start of the UDP payload).
namespace layout {
inline constexpr std::size_t kMagic = 0;      // u32
inline constexpr std::size_t kVersion = 4;    // u16
inline constexpr std::size_t kType = 6;       // u8
inline constexpr std::size_t kFlags = 7;      // u8, 0 in version 1
inline constexpr std::size_t kLength = 8;     // u32, whole frame incl. CRC [bytes]
inline constexpr std::size_t kSession = 12;   // u32
inline constexpr std::size_t kSequence = 16;  // u32
inline constexpr std::size_t kReserved = 20;  // u32, 0 in version 1
inline constexpr std::size_t kTick = 24;      // u64
inline constexpr std::size_t kStampNs = 32;   // i64
inline constexpr std::size_t kHeaderSize = 40;
inline constexpr std::size_t kCrcSize = 4;  // u32 CRC-32 after the payload

namespace state {
inline constexpr std::size_t kJ = kJointCount;
inline constexpr std::size_t kJointPosition = kHeaderSize;                       // f64[24]
inline constexpr std::size_t kJointVelocity = kJointPosition + 8 * kJ;           // f64[24]
inline constexpr std::size_t kJointTorque = kJointVelocity + 8 * kJ;             // f64[24]
inline constexpr std::size_t kMotorCurrent = kJointTorque + 8 * kJ;              // f64[24]
inline constexpr std::size_t kJointStatus = kMotorCurrent + 8 * kJ;              // u32[24]
inline constexpr std::size_t kImuOrientation = kJointStatus + 4 * kJ;            // f64[4] w x y z
inline constexpr std::size_t kImuAngularVelocity = kImuOrientation + 32;         // f64[3]
inline constexpr std::size_t kImuLinearAcceleration = kImuAngularVelocity + 24;  // f64[3]
inline constexpr std::size_t kFootWrench = kImuLinearAcceleration + 24;  // 2 x (f64[3], f64[3])
inline constexpr std::size_t kWrenchSize = 48;
inline constexpr std::size_t kDeviceStatus = kFootWrench + 2 * kWrenchSize;  // u32
inline constexpr std::size_t kCommandsMissed = kDeviceStatus + 4;            // u32
inline constexpr std::size_t kEchoSession = kCommandsMissed + 4;             // u32
inline constexpr std::size_t kEchoSequence = kEchoSession + 4;               // u32
inline constexpr std::size_t kEchoDelayNs = kEchoSequence + 4;               // u32
inline constexpr std::size_t kLinkCounters = kEchoDelayNs + 4;               // u32[8]
inline constexpr std::size_t kCrc = kLinkCounters + 8 * 4;
inline constexpr std::size_t kFrameSize = kCrc + kCrcSize;
}  // namespace state

namespace command {
inline constexpr std::size_t kJ = kJointCount;
inline constexpr std::size_t kStateTick = kHeaderSize;        // u64
inline constexpr std::size_t kBusSequence = kStateTick + 8;   // u32
inline constexpr std::size_t kMode = kBusSequence + 4;        // u8
inline constexpr std::size_t kPadding = kMode + 1;            // u8[3], 0 in version 1
inline constexpr std::size_t kPosition = kPadding + 3;        // f64[24]
inline constexpr std::size_t kVelocity = kPosition + 8 * kJ;  // f64[24]
inline constexpr std::size_t kCrc = kVelocity + 8 * kJ;
inline constexpr std::size_t kFrameSize = kCrc + kCrcSize;
}  // namespace command
}  // namespace layout

inline constexpr std::size_t kStateFrameSize = layout::state::kFrameSize;      // 1136 bytes
inline constexpr std::size_t kCommandFrameSize = layout::command::kFrameSize;  // 444 bytes
inline constexpr std::size_t kMaxFrameSize =
    kStateFrameSize > kCommandFrameSize ? kStateFrameSize : kCommandFrameSize;

/// The fields every frame starts with (after magic, version, type, flags and length).
struct FrameHeader {
  uint32_t session = 0;   // sender's stream id, a fresh random value at each sender start
  uint32_t sequence = 0;  // sender's frame counter in this session, +1 per frame, wraps
  uint64_t tick = 0;      // STATE: device tick measured; COMMAND: device tick it is for
  int64_t stamp_ns = 0;   // device time of that tick [ns]
};

struct Wrench {
  std::array<double, 3> force{};   // [N], x y z, in the sensor frame
  std::array<double, 3> torque{};  // [N m], about x y z, at the sensor frame's origin
};

/// The robot's receive side of the command link, since its start (saturating at 2^32 - 1).
struct LinkCounters {
  uint32_t commands_accepted = 0;       // applied as the current command
  uint32_t commands_lost = 0;           // sequence gaps not filled later
  uint32_t commands_duplicated = 0;     // a sequence number already received
  uint32_t commands_reordered = 0;      // older than the newest received: dropped
  uint32_t commands_late = 0;           // tick older than the device's max age: dropped
  uint32_t commands_rejected = 0;       // decoded, refused by the device's command check
  uint32_t commands_corrupted = 0;      // too short / length / magic / type / CRC / field / NaN
  uint32_t commands_wrong_version = 0;  // another protocol version: dropped
};

/// Robot -> controller, one per device tick (1 kHz). Joint arrays in the joint order of
/// config/robot/lola.yaml; values as lola_msgs::msg::DeviceState has them.
struct StateFrame {
  FrameHeader header;
  std::array<double, kJointCount> joint_position{};           // q [rad], joint encoder
  std::array<double, kJointCount> joint_velocity{};           // qdot [rad/s]
  std::array<double, kJointCount> joint_torque{};             // drive torque estimate [N m]
  std::array<double, kJointCount> motor_current{};            // motor current [A] (0: not measured)
  std::array<uint32_t, kJointCount> joint_status{};           // DeviceState STATUS_* bits per drive
  std::array<double, 4> imu_orientation{1.0, 0.0, 0.0, 0.0};  // quaternion w x y z, IMU in world
  std::array<double, 3> imu_angular_velocity{};               // [rad/s], IMU frame
  std::array<double, 3> imu_linear_acceleration{};            // specific force [m/s^2], IMU frame
  std::array<Wrench, 2> foot_wrench{};                        // FTS readings [LEFT, RIGHT]
  uint32_t device_status = 0;          // DeviceState STATUS_* bits of the device as a whole
  uint32_t commands_missed = 0;        // ticks without a fresh command, since device start
  uint32_t command_echo_session = 0;   // session of the newest accepted command frame
  uint32_t command_echo_sequence = 0;  // its sequence number
  uint32_t command_echo_delay_ns = 0;  // its arrival -> this frame's send [ns], saturating
  LinkCounters link;
};

/// Controller -> robot, one per state frame answered. Values as lola_msgs::msg::JointCommand.
struct CommandFrame {
  FrameHeader header;         // tick: the device tick the set points are for (state_tick + 1)
  uint64_t state_tick = 0;    // tick of the STATE frame this command was computed from
  uint32_t bus_sequence = 0;  // JointCommand.sequence_number (the hal's counter)
  CommandMode mode = CommandMode::kHold;
  std::array<double, kJointCount> position{};  // q_d [rad]
  std::array<double, kJointCount> velocity{};  // qdot_d [rad/s]
};

/// Why decode() refused a frame, in the order the checks run (kOk: accepted).
enum class DecodeResult : uint8_t {
  kOk = 0,
  kTooShort,      // fewer bytes than a header and a CRC
  kBadMagic,      // not "LOLA"
  kWrongVersion,  // another protocol version
  kWrongType,     // not the frame type asked for (or an unknown one)
  kWrongLength,   // length field or datagram size differs from the type's fixed size
  kBadCrc,        // CRC-32 does not match
  kBadField,      // non-zero flags / reserved / padding, or an unknown command mode
  kNonFinite,     // a NaN or infinite floating-point value
};
inline constexpr int kDecodeResultCount = 9;

/// "ok", "too_short", ...: the counter name of a result.
const char* to_string(DecodeResult result);

/// Bytes written (kStateFrameSize / kCommandFrameSize), or 0 if `capacity` is too small.
/// Values are not checked (the receiver's decode() does).
std::size_t encode(const StateFrame& frame, uint8_t* buffer, std::size_t capacity);
std::size_t encode(const CommandFrame& frame, uint8_t* buffer, std::size_t capacity);

/// Decodes one UDP payload. `out` is written only when the result is kOk.
DecodeResult decode(const uint8_t* data, std::size_t size, StateFrame& out);
DecodeResult decode(const uint8_t* data, std::size_t size, CommandFrame& out);

/// The frame type byte of a payload that starts with a valid magic and version, else nothing
/// (0); for a receiver that takes both kinds on one socket.
uint8_t peek_type(const uint8_t* data, std::size_t size);

}  // namespace lola::hardware_protocol
