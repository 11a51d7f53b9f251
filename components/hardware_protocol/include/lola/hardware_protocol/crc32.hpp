// CRC-32 as Ethernet, zlib and PNG compute it (IEEE 802.3: reflected, polynomial 0xEDB88320,
// initial value and final XOR 0xFFFFFFFF). crc32("123456789") == 0xCBF43926.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lola::hardware_protocol {

/// CRC-32 of `size` bytes at `data`.
uint32_t crc32(const uint8_t* data, std::size_t size);

/// Continues a CRC over more bytes: crc32_update(crc32(a), b) == crc32(a + b).
uint32_t crc32_update(uint32_t crc, const uint8_t* data, std::size_t size);

}  // namespace lola::hardware_protocol
