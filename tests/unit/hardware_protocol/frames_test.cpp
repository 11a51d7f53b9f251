// Round trips of both frames (every field, bit for bit), the CRC-32, the byte layout at the
// offsets docs/hardware_protocol.md documents, and every rejection reason.
#include "lola/hardware_protocol/frames.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "lola/hardware_protocol/crc32.hpp"
#include "test_frames.hpp"

namespace lola::hardware_protocol {
namespace {

uint64_t bits_of(double v) {
  uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
template <std::size_t N>
void expect_same(const std::array<double, N>& a, const std::array<double, N>& b, const char* what) {
  for (std::size_t i = 0; i < N; ++i)
    EXPECT_EQ(bits_of(a[i]), bits_of(b[i])) << what << "[" << i << "]";
}
void expect_same(const FrameHeader& a, const FrameHeader& b) {
  EXPECT_EQ(a.session, b.session);
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.tick, b.tick);
  EXPECT_EQ(a.stamp_ns, b.stamp_ns);
}
void expect_same(const StateFrame& a, const StateFrame& b) {
  expect_same(a.header, b.header);
  expect_same(a.joint_position, b.joint_position, "joint_position");
  expect_same(a.joint_velocity, b.joint_velocity, "joint_velocity");
  expect_same(a.joint_torque, b.joint_torque, "joint_torque");
  expect_same(a.motor_current, b.motor_current, "motor_current");
  EXPECT_EQ(a.joint_status, b.joint_status);
  expect_same(a.imu_orientation, b.imu_orientation, "imu_orientation");
  expect_same(a.imu_angular_velocity, b.imu_angular_velocity, "imu_angular_velocity");
  expect_same(a.imu_linear_acceleration, b.imu_linear_acceleration, "imu_linear_acceleration");
  for (int foot = 0; foot < 2; ++foot) {
    expect_same(a.foot_wrench[foot].force, b.foot_wrench[foot].force, "force");
    expect_same(a.foot_wrench[foot].torque, b.foot_wrench[foot].torque, "torque");
  }
  EXPECT_EQ(a.device_status, b.device_status);
  EXPECT_EQ(a.commands_missed, b.commands_missed);
  EXPECT_EQ(a.command_echo_session, b.command_echo_session);
  EXPECT_EQ(a.command_echo_sequence, b.command_echo_sequence);
  EXPECT_EQ(a.command_echo_delay_ns, b.command_echo_delay_ns);
  EXPECT_EQ(a.link.commands_accepted, b.link.commands_accepted);
  EXPECT_EQ(a.link.commands_lost, b.link.commands_lost);
  EXPECT_EQ(a.link.commands_duplicated, b.link.commands_duplicated);
  EXPECT_EQ(a.link.commands_reordered, b.link.commands_reordered);
  EXPECT_EQ(a.link.commands_late, b.link.commands_late);
  EXPECT_EQ(a.link.commands_rejected, b.link.commands_rejected);
  EXPECT_EQ(a.link.commands_corrupted, b.link.commands_corrupted);
  EXPECT_EQ(a.link.commands_wrong_version, b.link.commands_wrong_version);
}
void expect_same(const CommandFrame& a, const CommandFrame& b) {
  expect_same(a.header, b.header);
  EXPECT_EQ(a.state_tick, b.state_tick);
  EXPECT_EQ(a.bus_sequence, b.bus_sequence);
  EXPECT_EQ(a.mode, b.mode);
  expect_same(a.position, b.position, "position");
  expect_same(a.velocity, b.velocity, "velocity");
}

uint32_t u32_at(const std::vector<uint8_t>& b, std::size_t at) {
  return uint32_t{b[at]} | uint32_t{b[at + 1]} << 8 | uint32_t{b[at + 2]} << 16 |
         uint32_t{b[at + 3]} << 24;
}
uint64_t u64_at(const std::vector<uint8_t>& b, std::size_t at) {
  return uint64_t{u32_at(b, at)} | uint64_t{u32_at(b, at + 4)} << 32;
}
double f64_at(const std::vector<uint8_t>& b, std::size_t at) {
  const uint64_t u = u64_at(b, at);
  double v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}
void put_u32_at(std::vector<uint8_t>& b, std::size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i)
    b[at + i] = static_cast<uint8_t>(v >> (8 * i));
}
void put_f64_at(std::vector<uint8_t>& b, std::size_t at, double v) {
  uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  for (int i = 0; i < 8; ++i)
    b[at + i] = static_cast<uint8_t>(u >> (8 * i));
}
/// Recomputes the trailing CRC (for frames altered on purpose with a valid CRC).
void reseal(std::vector<uint8_t>& b) {
  const std::size_t at = b.size() - 4;
  put_u32_at(b, at, crc32(b.data(), at));
}

std::vector<uint8_t> encoded(const StateFrame& f) {
  std::vector<uint8_t> b(kStateFrameSize);
  EXPECT_EQ(encode(f, b.data(), b.size()), kStateFrameSize);
  return b;
}
std::vector<uint8_t> encoded(const CommandFrame& f) {
  std::vector<uint8_t> b(kCommandFrameSize);
  EXPECT_EQ(encode(f, b.data(), b.size()), kCommandFrameSize);
  return b;
}

TEST(Crc32, KnownVectors) {
  const std::string check = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(check.data()), check.size()), 0xCBF43926u);
  EXPECT_EQ(crc32(nullptr, 0), 0u);
  const uint8_t a = 'a';
  EXPECT_EQ(crc32(&a, 1), 0xE8B7BE43u);
  const std::string fox = "The quick brown fox jumps over the lazy dog";
  EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(fox.data()), fox.size()), 0x414FA339u);
}

TEST(Crc32, UpdateContinues) {
  const std::string text = "123456789";
  const auto* p = reinterpret_cast<const uint8_t*>(text.data());
  EXPECT_EQ(crc32_update(crc32(p, 4), p + 4, 5), 0xCBF43926u);
}

TEST(Frames, SizesAreTheDocumentedOnes) {
  EXPECT_EQ(layout::kHeaderSize, 40u);
  EXPECT_EQ(kStateFrameSize, 1136u);
  EXPECT_EQ(kCommandFrameSize, 444u);
  EXPECT_LE(kMaxFrameSize, 1472u);  // one UDP datagram in one 1500-byte Ethernet frame
}

TEST(Frames, StateRoundTripKeepsEveryField) {
  for (uint32_t salt : {0u, 1u, 77u}) {
    const StateFrame in = test::sample_state(salt);
    const std::vector<uint8_t> bytes = encoded(in);
    StateFrame out;
    out.joint_position.fill(99.0);
    ASSERT_EQ(decode(bytes.data(), bytes.size(), out), DecodeResult::kOk);
    expect_same(in, out);
    EXPECT_EQ(encoded(out), bytes);
  }
}

TEST(Frames, CommandRoundTripKeepsEveryField) {
  for (CommandMode mode : {CommandMode::kPosition, CommandMode::kHold, CommandMode::kDamp}) {
    CommandFrame in = test::sample_command(static_cast<uint32_t>(mode));
    in.mode = mode;
    const std::vector<uint8_t> bytes = encoded(in);
    CommandFrame out;
    ASSERT_EQ(decode(bytes.data(), bytes.size(), out), DecodeResult::kOk);
    expect_same(in, out);
    EXPECT_EQ(encoded(out), bytes);
  }
}

TEST(Frames, ExtremeFiniteValuesSurvive) {
  StateFrame in = test::sample_state();
  in.joint_position[0] = std::numeric_limits<double>::max();
  in.joint_position[1] = std::numeric_limits<double>::lowest();
  in.joint_position[2] = std::numeric_limits<double>::denorm_min();
  in.joint_position[3] = -std::numeric_limits<double>::min();
  in.header.stamp_ns = std::numeric_limits<int64_t>::min();
  in.header.tick = std::numeric_limits<uint64_t>::max();
  const std::vector<uint8_t> bytes = encoded(in);
  StateFrame out;
  ASSERT_EQ(decode(bytes.data(), bytes.size(), out), DecodeResult::kOk);
  expect_same(in, out);
}

// The golden layout: fields at the offsets of docs/hardware_protocol.md, little-endian.
TEST(Frames, StateLayoutIsFixed) {
  const StateFrame f = test::sample_state();
  const std::vector<uint8_t> b = encoded(f);
  EXPECT_EQ(b[0], 'L');
  EXPECT_EQ(b[1], 'O');
  EXPECT_EQ(b[2], 'L');
  EXPECT_EQ(b[3], 'A');
  EXPECT_EQ(b[4], 1);  // version 1, little-endian u16
  EXPECT_EQ(b[5], 0);
  EXPECT_EQ(b[6], 1);  // STATE
  EXPECT_EQ(b[7], 0);  // flags
  EXPECT_EQ(u32_at(b, 8), 1136u);
  EXPECT_EQ(u32_at(b, 12), f.header.session);
  EXPECT_EQ(u32_at(b, 16), f.header.sequence);
  EXPECT_EQ(u32_at(b, 20), 0u);
  EXPECT_EQ(u64_at(b, 24), f.header.tick);
  EXPECT_EQ(b[24], 0xEF);  // least significant byte first
  EXPECT_EQ(static_cast<int64_t>(u64_at(b, 32)), f.header.stamp_ns);
  EXPECT_EQ(f64_at(b, 40), f.joint_position[0]);
  EXPECT_EQ(f64_at(b, 40 + 8 * 23), f.joint_position[23]);
  EXPECT_EQ(f64_at(b, 232 + 8 * 5), f.joint_velocity[5]);
  EXPECT_EQ(f64_at(b, 424 + 8 * 7), f.joint_torque[7]);
  EXPECT_EQ(f64_at(b, 616 + 8 * 11), f.motor_current[11]);
  EXPECT_EQ(u32_at(b, 808 + 4 * 13), f.joint_status[13]);
  EXPECT_EQ(f64_at(b, 904), f.imu_orientation[0]);  // w first
  EXPECT_EQ(f64_at(b, 904 + 24), f.imu_orientation[3]);
  EXPECT_EQ(f64_at(b, 936 + 8), f.imu_angular_velocity[1]);
  EXPECT_EQ(f64_at(b, 960 + 16), f.imu_linear_acceleration[2]);
  EXPECT_EQ(f64_at(b, 984 + 16), f.foot_wrench[0].force[2]);
  EXPECT_EQ(u64_at(b, 1008), bits_of(-0.0));  // foot_wrench[0].torque[0], the sign kept
  EXPECT_EQ(f64_at(b, 1032), f.foot_wrench[1].force[0]);
  EXPECT_EQ(f64_at(b, 1056 + 16), f.foot_wrench[1].torque[2]);
  EXPECT_EQ(u32_at(b, 1080), f.device_status);
  EXPECT_EQ(u32_at(b, 1084), f.commands_missed);
  EXPECT_EQ(u32_at(b, 1088), f.command_echo_session);
  EXPECT_EQ(u32_at(b, 1092), f.command_echo_sequence);
  EXPECT_EQ(u32_at(b, 1096), f.command_echo_delay_ns);
  EXPECT_EQ(u32_at(b, 1100), f.link.commands_accepted);
  EXPECT_EQ(u32_at(b, 1104), f.link.commands_lost);
  EXPECT_EQ(u32_at(b, 1120), f.link.commands_rejected);
  EXPECT_EQ(u32_at(b, 1128), f.link.commands_wrong_version);
  EXPECT_EQ(u32_at(b, 1132), crc32(b.data(), 1132));
}

TEST(Frames, CommandLayoutIsFixed) {
  const CommandFrame f = test::sample_command();
  const std::vector<uint8_t> b = encoded(f);
  EXPECT_EQ(u32_at(b, 0), kMagic);
  EXPECT_EQ(b[6], 2);  // COMMAND
  EXPECT_EQ(u32_at(b, 8), 444u);
  EXPECT_EQ(u32_at(b, 16), f.header.sequence);
  EXPECT_EQ(u64_at(b, 24), f.header.tick);
  EXPECT_EQ(u64_at(b, 40), f.state_tick);
  EXPECT_EQ(u32_at(b, 48), f.bus_sequence);
  EXPECT_EQ(b[52], 2);  // damp
  EXPECT_EQ(b[53] | b[54] | b[55], 0);
  EXPECT_EQ(f64_at(b, 56), f.position[0]);
  EXPECT_EQ(f64_at(b, 56 + 8 * 23), f.position[23]);
  EXPECT_EQ(f64_at(b, 248 + 8 * 9), f.velocity[9]);
  EXPECT_EQ(u32_at(b, 440), crc32(b.data(), 440));
}

TEST(Frames, EncodeNeedsTheWholeFrameOfCapacity) {
  std::vector<uint8_t> b(kStateFrameSize, 0xAB);
  EXPECT_EQ(encode(test::sample_state(), b.data(), kStateFrameSize - 1), 0u);
  EXPECT_EQ(encode(test::sample_command(), b.data(), kCommandFrameSize - 1), 0u);
  EXPECT_EQ(encode(test::sample_command(), nullptr, 4096), 0u);
  for (uint8_t byte : b)
    EXPECT_EQ(byte, 0xAB);  // nothing written
  EXPECT_EQ(encode(test::sample_command(), b.data(), b.size()), kCommandFrameSize);
}

// Each rejection reason, and that `out` stays untouched.
class Rejections : public ::testing::Test {
 protected:
  DecodeResult state(const std::vector<uint8_t>& b) {
    StateFrame out;
    out.header.tick = 4242;
    const DecodeResult r = decode(b.data(), b.size(), out);
    if (r != DecodeResult::kOk) {
      EXPECT_EQ(out.header.tick, 4242u) << to_string(r);
    }
    return r;
  }
  DecodeResult command(const std::vector<uint8_t>& b) {
    CommandFrame out;
    out.state_tick = 4242;
    const DecodeResult r = decode(b.data(), b.size(), out);
    if (r != DecodeResult::kOk) {
      EXPECT_EQ(out.state_tick, 4242u) << to_string(r);
    }
    return r;
  }
  const std::vector<uint8_t> s_ = encoded(test::sample_state());
  const std::vector<uint8_t> c_ = encoded(test::sample_command());
};

TEST_F(Rejections, TooShort) {
  EXPECT_EQ(state({}), DecodeResult::kTooShort);
  EXPECT_EQ(state(std::vector<uint8_t>(s_.begin(), s_.begin() + 43)), DecodeResult::kTooShort);
  StateFrame out;
  EXPECT_EQ(decode(nullptr, 1136, out), DecodeResult::kTooShort);
}

TEST_F(Rejections, BadMagic) {
  auto b = s_;
  b[3] = 'B';
  reseal(b);
  EXPECT_EQ(state(b), DecodeResult::kBadMagic);
}

TEST_F(Rejections, WrongVersion) {
  auto b = c_;
  b[4] = 2;
  reseal(b);
  EXPECT_EQ(command(b), DecodeResult::kWrongVersion);
  b[4] = 0;
  b[5] = 1;  // 256: the byte order matters
  reseal(b);
  EXPECT_EQ(command(b), DecodeResult::kWrongVersion);
}

TEST_F(Rejections, WrongType) {
  EXPECT_EQ(state(c_), DecodeResult::kWrongType);
  EXPECT_EQ(command(s_), DecodeResult::kWrongType);
  auto b = s_;
  b[6] = 3;
  reseal(b);
  EXPECT_EQ(state(b), DecodeResult::kWrongType);
  EXPECT_EQ(peek_type(s_.data(), s_.size()), 1);
  EXPECT_EQ(peek_type(c_.data(), c_.size()), 2);
  EXPECT_EQ(peek_type(c_.data(), 10), 0);
}

TEST_F(Rejections, WrongLength) {
  auto longer = s_;
  longer.push_back(0);
  EXPECT_EQ(state(longer), DecodeResult::kWrongLength);  // datagram longer than the frame
  auto shorter = s_;
  shorter.pop_back();
  EXPECT_EQ(state(shorter), DecodeResult::kWrongLength);
  auto field = c_;
  put_u32_at(field, 8, 445);  // length field disagrees
  reseal(field);
  EXPECT_EQ(command(field), DecodeResult::kWrongLength);
}

TEST_F(Rejections, BadCrc) {
  auto b = s_;
  b[500] ^= 0x10;
  EXPECT_EQ(state(b), DecodeResult::kBadCrc);
  auto c = c_;
  c[443] ^= 0x80;  // in the CRC itself
  EXPECT_EQ(command(c), DecodeResult::kBadCrc);
}

TEST_F(Rejections, BadField) {
  auto flags = s_;
  flags[7] = 1;
  reseal(flags);
  EXPECT_EQ(state(flags), DecodeResult::kBadField);
  auto reserved = c_;
  reserved[22] = 1;
  reseal(reserved);
  EXPECT_EQ(command(reserved), DecodeResult::kBadField);
  auto mode = c_;
  mode[52] = 3;
  reseal(mode);
  EXPECT_EQ(command(mode), DecodeResult::kBadField);
  auto padding = c_;
  padding[55] = 0x40;
  reseal(padding);
  EXPECT_EQ(command(padding), DecodeResult::kBadField);
}

TEST_F(Rejections, NonFinite) {
  const double bad[] = {
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
      -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::signaling_NaN()};
  for (double v : bad) {
    for (std::size_t at :
         {std::size_t{40}, std::size_t{616 + 8 * 23}, std::size_t{904}, std::size_t{1056 + 16}}) {
      auto b = s_;
      put_f64_at(b, at, v);
      reseal(b);
      EXPECT_EQ(state(b), DecodeResult::kNonFinite) << "offset " << at;
    }
    for (std::size_t at : {std::size_t{56}, std::size_t{248 + 8 * 23}}) {
      auto c = c_;
      put_f64_at(c, at, v);
      reseal(c);
      EXPECT_EQ(command(c), DecodeResult::kNonFinite) << "offset " << at;
    }
  }
}

TEST(Frames, ResultNames) {
  EXPECT_STREQ(to_string(DecodeResult::kOk), "ok");
  EXPECT_STREQ(to_string(DecodeResult::kBadCrc), "bad_crc");
  EXPECT_STREQ(to_string(DecodeResult::kNonFinite), "non_finite");
  EXPECT_STREQ(to_string(static_cast<DecodeResult>(kDecodeResultCount - 1)), "non_finite");
}

}  // namespace
}  // namespace lola::hardware_protocol
