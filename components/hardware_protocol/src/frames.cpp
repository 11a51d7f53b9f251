#include "lola/hardware_protocol/frames.hpp"

#include <cmath>
#include <cstring>

#include "lola/hardware_protocol/crc32.hpp"

namespace lola::hardware_protocol {
namespace {

// Little-endian stores and loads by shifts: independent of the host's byte order and
// alignment.
void put_u8(uint8_t* p, uint8_t v) {
  p[0] = v;
}
void put_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
void put_u32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i)
    p[i] = static_cast<uint8_t>(v >> (8 * i));
}
void put_u64(uint8_t* p, uint64_t v) {
  for (int i = 0; i < 8; ++i)
    p[i] = static_cast<uint8_t>(v >> (8 * i));
}
void put_i64(uint8_t* p, int64_t v) {
  put_u64(p, static_cast<uint64_t>(v));
}
void put_f64(uint8_t* p, double v) {
  static_assert(sizeof(double) == 8, "IEEE 754 binary64 doubles");
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  put_u64(p, bits);
}

uint16_t get_u16(const uint8_t* p) {
  return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
uint32_t get_u32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i)
    v = (v << 8) | p[i];
  return v;
}
uint64_t get_u64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i)
    v = (v << 8) | p[i];
  return v;
}
int64_t get_i64(const uint8_t* p) {
  const uint64_t u = get_u64(p);
  int64_t v;
  std::memcpy(&v, &u, sizeof v);  // two's complement, without an implementation-defined cast
  return v;
}
double get_f64(const uint8_t* p) {
  const uint64_t bits = get_u64(p);
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

template <std::size_t N>
void put_f64s(uint8_t* p, const std::array<double, N>& values) {
  for (std::size_t i = 0; i < N; ++i)
    put_f64(p + 8 * i, values[i]);
}
template <std::size_t N>
void put_u32s(uint8_t* p, const std::array<uint32_t, N>& values) {
  for (std::size_t i = 0; i < N; ++i)
    put_u32(p + 4 * i, values[i]);
}
/// False if any value is not finite (the array is filled anyway).
template <std::size_t N>
bool get_f64s(const uint8_t* p, std::array<double, N>& values) {
  bool finite = true;
  for (std::size_t i = 0; i < N; ++i) {
    values[i] = get_f64(p + 8 * i);
    finite = finite && std::isfinite(values[i]);
  }
  return finite;
}
template <std::size_t N>
void get_u32s(const uint8_t* p, std::array<uint32_t, N>& values) {
  for (std::size_t i = 0; i < N; ++i)
    values[i] = get_u32(p + 4 * i);
}

void put_header(uint8_t* p, FrameType type, std::size_t length, const FrameHeader& h) {
  put_u32(p + layout::kMagic, kMagic);
  put_u16(p + layout::kVersion, kVersion);
  put_u8(p + layout::kType, static_cast<uint8_t>(type));
  put_u8(p + layout::kFlags, 0);
  put_u32(p + layout::kLength, static_cast<uint32_t>(length));
  put_u32(p + layout::kSession, h.session);
  put_u32(p + layout::kSequence, h.sequence);
  put_u32(p + layout::kReserved, 0);
  put_u64(p + layout::kTick, h.tick);
  put_i64(p + layout::kStampNs, h.stamp_ns);
}

void put_crc(uint8_t* p, std::size_t crc_offset) {
  put_u32(p + crc_offset, crc32(p, crc_offset));
}

/// The checks every frame type shares, in the documented order, up to and including the CRC.
DecodeResult check_frame(const uint8_t* data, std::size_t size, FrameType type,
                         std::size_t frame_size) {
  if (data == nullptr || size < layout::kHeaderSize + layout::kCrcSize) {
    return DecodeResult::kTooShort;
  }
  if (get_u32(data + layout::kMagic) != kMagic) return DecodeResult::kBadMagic;
  if (get_u16(data + layout::kVersion) != kVersion) return DecodeResult::kWrongVersion;
  if (data[layout::kType] != static_cast<uint8_t>(type)) return DecodeResult::kWrongType;
  if (get_u32(data + layout::kLength) != frame_size || size != frame_size) {
    return DecodeResult::kWrongLength;
  }
  const std::size_t crc_offset = frame_size - layout::kCrcSize;
  if (get_u32(data + crc_offset) != crc32(data, crc_offset)) return DecodeResult::kBadCrc;
  if (data[layout::kFlags] != 0 || get_u32(data + layout::kReserved) != 0) {
    return DecodeResult::kBadField;
  }
  return DecodeResult::kOk;
}

void get_header(const uint8_t* p, FrameHeader& h) {
  h.session = get_u32(p + layout::kSession);
  h.sequence = get_u32(p + layout::kSequence);
  h.tick = get_u64(p + layout::kTick);
  h.stamp_ns = get_i64(p + layout::kStampNs);
}

}  // namespace

const char* to_string(DecodeResult result) {
  switch (result) {
    case DecodeResult::kOk:
      return "ok";
    case DecodeResult::kTooShort:
      return "too_short";
    case DecodeResult::kBadMagic:
      return "bad_magic";
    case DecodeResult::kWrongVersion:
      return "wrong_version";
    case DecodeResult::kWrongType:
      return "wrong_type";
    case DecodeResult::kWrongLength:
      return "wrong_length";
    case DecodeResult::kBadCrc:
      return "bad_crc";
    case DecodeResult::kBadField:
      return "bad_field";
    case DecodeResult::kNonFinite:
      return "non_finite";
  }
  return "unknown";
}

uint8_t peek_type(const uint8_t* data, std::size_t size) {
  if (data == nullptr || size < layout::kHeaderSize) return 0;
  if (get_u32(data + layout::kMagic) != kMagic || get_u16(data + layout::kVersion) != kVersion) {
    return 0;
  }
  return data[layout::kType];
}

std::size_t encode(const StateFrame& f, uint8_t* buffer, std::size_t capacity) {
  namespace s = layout::state;
  if (buffer == nullptr || capacity < kStateFrameSize) return 0;
  uint8_t* p = buffer;
  put_header(p, FrameType::kState, kStateFrameSize, f.header);
  put_f64s(p + s::kJointPosition, f.joint_position);
  put_f64s(p + s::kJointVelocity, f.joint_velocity);
  put_f64s(p + s::kJointTorque, f.joint_torque);
  put_f64s(p + s::kMotorCurrent, f.motor_current);
  put_u32s(p + s::kJointStatus, f.joint_status);
  put_f64s(p + s::kImuOrientation, f.imu_orientation);
  put_f64s(p + s::kImuAngularVelocity, f.imu_angular_velocity);
  put_f64s(p + s::kImuLinearAcceleration, f.imu_linear_acceleration);
  for (std::size_t foot = 0; foot < 2; ++foot) {
    uint8_t* w = p + s::kFootWrench + foot * s::kWrenchSize;
    put_f64s(w, f.foot_wrench[foot].force);
    put_f64s(w + 24, f.foot_wrench[foot].torque);
  }
  put_u32(p + s::kDeviceStatus, f.device_status);
  put_u32(p + s::kCommandsMissed, f.commands_missed);
  put_u32(p + s::kEchoSession, f.command_echo_session);
  put_u32(p + s::kEchoSequence, f.command_echo_sequence);
  put_u32(p + s::kEchoDelayNs, f.command_echo_delay_ns);
  const LinkCounters& c = f.link;
  const uint32_t counters[8] = {
      c.commands_accepted, c.commands_lost,     c.commands_duplicated, c.commands_reordered,
      c.commands_late,     c.commands_rejected, c.commands_corrupted,  c.commands_wrong_version};
  for (int i = 0; i < 8; ++i)
    put_u32(p + s::kLinkCounters + 4 * i, counters[i]);
  put_crc(p, s::kCrc);
  return kStateFrameSize;
}

DecodeResult decode(const uint8_t* data, std::size_t size, StateFrame& out) {
  namespace s = layout::state;
  const DecodeResult structure = check_frame(data, size, FrameType::kState, kStateFrameSize);
  if (structure != DecodeResult::kOk) return structure;
  // Decode into a local copy: `out` stays untouched unless every value is finite.
  StateFrame f;
  const uint8_t* p = data;
  get_header(p, f.header);
  bool finite = get_f64s(p + s::kJointPosition, f.joint_position);
  finite = get_f64s(p + s::kJointVelocity, f.joint_velocity) && finite;
  finite = get_f64s(p + s::kJointTorque, f.joint_torque) && finite;
  finite = get_f64s(p + s::kMotorCurrent, f.motor_current) && finite;
  get_u32s(p + s::kJointStatus, f.joint_status);
  finite = get_f64s(p + s::kImuOrientation, f.imu_orientation) && finite;
  finite = get_f64s(p + s::kImuAngularVelocity, f.imu_angular_velocity) && finite;
  finite = get_f64s(p + s::kImuLinearAcceleration, f.imu_linear_acceleration) && finite;
  for (std::size_t foot = 0; foot < 2; ++foot) {
    const uint8_t* w = p + s::kFootWrench + foot * s::kWrenchSize;
    finite = get_f64s(w, f.foot_wrench[foot].force) && finite;
    finite = get_f64s(w + 24, f.foot_wrench[foot].torque) && finite;
  }
  if (!finite) return DecodeResult::kNonFinite;
  f.device_status = get_u32(p + s::kDeviceStatus);
  f.commands_missed = get_u32(p + s::kCommandsMissed);
  f.command_echo_session = get_u32(p + s::kEchoSession);
  f.command_echo_sequence = get_u32(p + s::kEchoSequence);
  f.command_echo_delay_ns = get_u32(p + s::kEchoDelayNs);
  uint32_t* const counters[8] = {&f.link.commands_accepted,   &f.link.commands_lost,
                                 &f.link.commands_duplicated, &f.link.commands_reordered,
                                 &f.link.commands_late,       &f.link.commands_rejected,
                                 &f.link.commands_corrupted,  &f.link.commands_wrong_version};
  for (int i = 0; i < 8; ++i)
    *counters[i] = get_u32(p + s::kLinkCounters + 4 * i);
  out = f;
  return DecodeResult::kOk;
}

std::size_t encode(const CommandFrame& f, uint8_t* buffer, std::size_t capacity) {
  namespace c = layout::command;
  if (buffer == nullptr || capacity < kCommandFrameSize) return 0;
  uint8_t* p = buffer;
  put_header(p, FrameType::kCommand, kCommandFrameSize, f.header);
  put_u64(p + c::kStateTick, f.state_tick);
  put_u32(p + c::kBusSequence, f.bus_sequence);
  put_u8(p + c::kMode, static_cast<uint8_t>(f.mode));
  for (std::size_t i = 0; i < 3; ++i)
    put_u8(p + c::kPadding + i, 0);
  put_f64s(p + c::kPosition, f.position);
  put_f64s(p + c::kVelocity, f.velocity);
  put_crc(p, c::kCrc);
  return kCommandFrameSize;
}

DecodeResult decode(const uint8_t* data, std::size_t size, CommandFrame& out) {
  namespace c = layout::command;
  const DecodeResult structure = check_frame(data, size, FrameType::kCommand, kCommandFrameSize);
  if (structure != DecodeResult::kOk) return structure;
  const uint8_t* p = data;
  const uint8_t mode = p[c::kMode];
  if (mode > static_cast<uint8_t>(CommandMode::kDamp) || p[c::kPadding] != 0 ||
      p[c::kPadding + 1] != 0 || p[c::kPadding + 2] != 0) {
    return DecodeResult::kBadField;
  }
  CommandFrame f;
  get_header(p, f.header);
  f.state_tick = get_u64(p + c::kStateTick);
  f.bus_sequence = get_u32(p + c::kBusSequence);
  f.mode = static_cast<CommandMode>(mode);
  bool finite = get_f64s(p + c::kPosition, f.position);
  finite = get_f64s(p + c::kVelocity, f.velocity) && finite;
  if (!finite) return DecodeResult::kNonFinite;
  out = f;
  return DecodeResult::kOk;
}

}  // namespace lola::hardware_protocol
