// Parser robustness (issue 6): one million random and mutated datagrams with a fixed seed —
// random bytes, random bytes behind a valid header, bit flips of valid frames, byte
// overwrites, truncations, extensions, and valid frames altered and resealed with a correct
// CRC. Both decoders see every datagram. Nothing may crash (this file is also built with
// AddressSanitizer and UndefinedBehaviorSanitizer: hardware_protocol_sanitized_test), and an
// accepted datagram must be exactly the canonical encoding of what was decoded, with a CRC
// that a bitwise reference implementation agrees with.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "lola/hardware_protocol/crc32.hpp"
#include "lola/hardware_protocol/frames.hpp"
#include "lola/hardware_protocol/sequence_tracker.hpp"
#include "test_frames.hpp"

namespace lola::hardware_protocol {
namespace {

constexpr int kDatagrams = 1000000;
constexpr std::size_t kBufferSize = 2048;

/// CRC-32 bit by bit, independent of the library's table.
uint32_t reference_crc32(const uint8_t* data, std::size_t size) {
  uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) {
    c ^= data[i];
    for (int b = 0; b < 8; ++b)
      c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

uint32_t le32(const uint8_t* p) {
  return uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
}

/// The independent verdict on an accepted datagram of `frame_size` bytes and `type`.
void expect_valid(const uint8_t* data, std::size_t size, std::size_t frame_size, uint8_t type) {
  ASSERT_EQ(size, frame_size);
  ASSERT_EQ(le32(data), kMagic);
  ASSERT_EQ(data[4] | data[5] << 8, kVersion);
  ASSERT_EQ(data[6], type);
  ASSERT_EQ(le32(data + 8), frame_size);
  ASSERT_EQ(le32(data + size - 4), reference_crc32(data, size - 4));
}

struct Stats {
  std::array<long, kDecodeResultCount> state{};
  std::array<long, kDecodeResultCount> command{};
  long accepted_mutants = 0;  // resealed mutants that are still valid frames
};

class Fuzzer {
 public:
  explicit Fuzzer(uint64_t seed) : rng_(seed) {
    std::mt19937_64 pool_rng(seed ^ 0x9E3779B97F4A7C15ull);
    for (auto& b : states_) {
      b.resize(kStateFrameSize);
      encode(test::random_state(pool_rng), b.data(), b.size());
    }
    for (auto& b : commands_) {
      b.resize(kCommandFrameSize);
      encode(test::random_command(pool_rng), b.data(), b.size());
    }
  }

  void run(int count, Stats& stats) {
    for (int i = 0; i < count; ++i) {
      const Kind kind = make();
      check(kind, stats);
      if (::testing::Test::HasFatalFailure()) {
        ADD_FAILURE() << "datagram " << i << " kind " << static_cast<int>(kind);
        return;
      }
    }
  }

 private:
  enum class Kind {
    kRandom,              // random bytes, random length
    kRandomBehindHeader,  // a valid header for the type and length, random rest
    kFewBitFlips,         // 1-3 bit flips of a valid frame: CRC-32 detects every one
    kManyBitFlips,        // 4-64 bit flips
    kByteOverwrites,      // 1-16 random bytes overwritten
    kTruncated,           // a valid frame cut short
    kExtended,            // a valid frame with 1-64 bytes appended
    kResealed,            // a valid frame altered anywhere, then given a correct CRC
    kValid,               // a valid frame unchanged
  };
  static constexpr int kKinds = 9;

  uint64_t next() { return rng_(); }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }
  void fill_random(uint8_t* p, std::size_t n) {
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      const uint64_t r = next();
      std::memcpy(p + i, &r, 8);
    }
    if (i < n) {
      const uint64_t r = next();
      std::memcpy(p + i, &r, n - i);
    }
  }
  const std::vector<uint8_t>& pick_valid() {
    return (next() & 1) ? states_[below(states_.size())] : commands_[below(commands_.size())];
  }
  void copy_valid() {
    const std::vector<uint8_t>& v = pick_valid();
    std::memcpy(buffer_.data(), v.data(), v.size());
    size_ = v.size();
  }
  void flip_bits(int flips) {
    for (int f = 0; f < flips; ++f) {
      const std::size_t bit = below(size_ * 8);
      buffer_[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    }
  }

  Kind make() {
    const Kind kind = static_cast<Kind>(below(kKinds));
    switch (kind) {
      case Kind::kRandom:
        size_ = below(1300);
        fill_random(buffer_.data(), size_);
        break;
      case Kind::kRandomBehindHeader: {
        copy_valid();
        fill_random(buffer_.data() + layout::kHeaderSize, size_ - layout::kHeaderSize);
        break;
      }
      case Kind::kFewBitFlips: {
        copy_valid();
        const int flips = 1 + static_cast<int>(below(3));
        // Flipping the same bit twice undoes it: draw distinct bits.
        std::array<std::size_t, 3> bits{};
        for (int f = 0; f < flips; ++f) {
          bool fresh;
          do {
            bits[f] = below(size_ * 8);
            fresh = true;
            for (int g = 0; g < f; ++g)
              fresh = fresh && bits[g] != bits[f];
          } while (!fresh);
          buffer_[bits[f] / 8] ^= static_cast<uint8_t>(1u << (bits[f] % 8));
        }
        break;
      }
      case Kind::kManyBitFlips:
        copy_valid();
        flip_bits(4 + static_cast<int>(below(61)));
        break;
      case Kind::kByteOverwrites: {
        copy_valid();
        const int n = 1 + static_cast<int>(below(16));
        for (int k = 0; k < n; ++k)
          buffer_[below(size_)] = static_cast<uint8_t>(next());
        break;
      }
      case Kind::kTruncated:
        copy_valid();
        size_ = below(size_);
        break;
      case Kind::kExtended: {
        copy_valid();
        const std::size_t extra = 1 + below(64);
        fill_random(buffer_.data() + size_, extra);
        size_ += extra;
        break;
      }
      case Kind::kResealed: {
        copy_valid();
        const int n = 1 + static_cast<int>(below(4));
        for (int k = 0; k < n; ++k) {
          const std::size_t at = below(size_ - 4);
          // Half the time a whole field's worth: a NaN / Inf pattern or a random double.
          if ((next() & 1) && at + 8 <= size_ - 4) {
            const uint64_t patterns[] = {0x7FF8000000000000ull, 0x7FF0000000000000ull,
                                         0xFFF0000000000001ull, next()};
            std::memcpy(buffer_.data() + at, &patterns[below(4)], 8);
          } else {
            buffer_[at] = static_cast<uint8_t>(next());
          }
        }
        const uint32_t crc = crc32(buffer_.data(), size_ - 4);
        for (int k = 0; k < 4; ++k)
          buffer_[size_ - 4 + k] = static_cast<uint8_t>(crc >> (8 * k));
        break;
      }
      case Kind::kValid:
        copy_valid();
        break;
    }
    return kind;
  }

  void check(Kind kind, Stats& stats) {
    const uint8_t* data = buffer_.data();
    const DecodeResult rs = decode(data, size_, state_);
    const DecodeResult rc = decode(data, size_, command_);
    ++stats.state[static_cast<int>(rs)];
    ++stats.command[static_cast<int>(rc)];
    ASSERT_FALSE(rs == DecodeResult::kOk && rc == DecodeResult::kOk);

    if (rs == DecodeResult::kOk) {
      expect_valid(data, size_, kStateFrameSize, 1);
      ASSERT_EQ(encode(state_, reencoded_.data(), reencoded_.size()), size_);
      ASSERT_EQ(std::memcmp(reencoded_.data(), data, size_), 0) << "not the canonical encoding";
      tracker_.observe(state_.header.session, state_.header.sequence);
    }
    if (rc == DecodeResult::kOk) {
      expect_valid(data, size_, kCommandFrameSize, 2);
      ASSERT_LE(static_cast<uint8_t>(command_.mode), 2);
      for (std::size_t j = 0; j < kJointCount; ++j) {
        ASSERT_TRUE(std::isfinite(command_.position[j]) && std::isfinite(command_.velocity[j]));
      }
      ASSERT_EQ(encode(command_, reencoded_.data(), reencoded_.size()), size_);
      ASSERT_EQ(std::memcmp(reencoded_.data(), data, size_), 0) << "not the canonical encoding";
      tracker_.observe(command_.header.session, command_.header.sequence);
    }
    const bool any = rs == DecodeResult::kOk || rc == DecodeResult::kOk;
    if (kind == Kind::kFewBitFlips || kind == Kind::kTruncated || kind == Kind::kExtended) {
      ASSERT_FALSE(any) << "a corrupted frame was accepted";
    }
    if (kind == Kind::kTruncated) {
      ASSERT_TRUE(rs == DecodeResult::kTooShort || rs == DecodeResult::kWrongLength ||
                  rs == DecodeResult::kWrongType);
    }
    if (kind == Kind::kExtended) {
      ASSERT_TRUE(rs == DecodeResult::kWrongLength || rs == DecodeResult::kWrongType);
    }
    if (kind == Kind::kValid) {
      ASSERT_TRUE(any) << "a valid frame was refused";
    }
    if (kind == Kind::kResealed && any) ++stats.accepted_mutants;
    const SequenceCounters& c = tracker_.counters();
    ASSERT_EQ(c.accepted + c.duplicated + c.reordered, c.received);
  }

  std::mt19937_64 rng_;
  std::array<std::vector<uint8_t>, 16> states_, commands_;
  std::array<uint8_t, kBufferSize> buffer_{};
  std::array<uint8_t, kBufferSize> reencoded_{};
  std::size_t size_ = 0;
  StateFrame state_;
  CommandFrame command_;
  SequenceTracker tracker_;
};

TEST(Robustness, OneMillionRandomAndMutatedDatagrams) {
  Fuzzer fuzzer(20240606);
  Stats stats;
  fuzzer.run(kDatagrams, stats);
  // Every reason was reached by the mix (the seed is fixed, so are these).
  for (int r = 0; r < kDecodeResultCount; ++r) {
    EXPECT_GT(stats.state[r] + stats.command[r], 0) << to_string(static_cast<DecodeResult>(r));
  }
  EXPECT_GT(stats.accepted_mutants, 0);  // resealed changes to plain values are still frames
  std::printf("state decode:  ");
  for (int r = 0; r < kDecodeResultCount; ++r) {
    std::printf(" %s %ld", to_string(static_cast<DecodeResult>(r)), stats.state[r]);
  }
  std::printf("\ncommand decode:");
  for (int r = 0; r < kDecodeResultCount; ++r) {
    std::printf(" %s %ld", to_string(static_cast<DecodeResult>(r)), stats.command[r]);
  }
  std::printf("\nresealed mutants accepted: %ld\n", stats.accepted_mutants);
}

}  // namespace
}  // namespace lola::hardware_protocol
