// SPDX-License-Identifier: GPL-3.0-or-later
// The checksums of what ringfrag reads back (docs/output.md, "Checksums"): CRC-32 for the check
// of a file's or a line's contents, CRC-64 for an identity. Both are Boost.CRC's.
#pragma once

#include <cstddef>
#include <string>

namespace ringfrag {

/// The CRC-32 (as zlib's) of `size` bytes at `data`, as 8 hex digits.
std::string crc32_hex(const void* data, std::size_t size);
/// The CRC-32 of `text` as 8 hex digits.
inline std::string text_checksum(const std::string& text) {
  return crc32_hex(text.data(), text.size());
}
/// The CRC-64 (ECMA-182, as xz's) of `text`, as 16 hex digits.
std::string crc64_hex(const std::string& text);

}  // namespace ringfrag
