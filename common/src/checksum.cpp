// SPDX-License-Identifier: GPL-3.0-or-later
#include "ringfrag/common/checksum.hpp"

#include <fmt/format.h>

#include <boost/crc.hpp>

namespace ringfrag {

std::string crc32_hex(const void* data, std::size_t size) {
  boost::crc_32_type crc;
  crc.process_bytes(data, size);
  return fmt::format("{:08x}", crc.checksum());
}

std::string crc64_hex(const std::string& text) {
  boost::crc_optimal<64, 0x42F0E1EBA9EA3693ULL, ~0ULL, ~0ULL, true, true> crc;  // CRC-64/XZ
  crc.process_bytes(text.data(), text.size());
  return fmt::format("{:016x}", crc.checksum());
}

}  // namespace ringfrag
