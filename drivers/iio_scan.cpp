#include "drivers/iio_scan.h"

#include <algorithm>
#include <charconv>

namespace stepguard {

namespace {

bool take_number(std::string_view& text, int& out) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), out);
  if (error != std::errc{} || end == text.data()) {
    return false;
  }
  text.remove_prefix(static_cast<std::size_t>(end - text.data()));
  return true;
}

bool take(std::string_view& text, std::string_view prefix) {
  if (text.substr(0, prefix.size()) != prefix) {
    return false;
  }
  text.remove_prefix(prefix.size());
  return true;
}

}  // namespace

std::optional<IioScanType> parse_iio_scan_type(std::string_view text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) {
    text.remove_suffix(1);
  }
  IioScanType type;
  if (take(text, "be:")) {
    type.big_endian = true;
  } else if (!take(text, "le:")) {
    return std::nullopt;
  }
  if (take(text, "s")) {
    type.is_signed = true;
  } else if (take(text, "u")) {
    type.is_signed = false;
  } else {
    return std::nullopt;
  }
  if (!take_number(text, type.real_bits) || !take(text, "/") ||
      !take_number(text, type.storage_bits)) {
    return std::nullopt;
  }
  if (take(text, "X") && !take_number(text, type.repeat)) {
    return std::nullopt;
  }
  if (!take(text, ">>") || !take_number(text, type.shift) || !text.empty()) {
    return std::nullopt;
  }
  const bool storage_ok = type.storage_bits == 8 || type.storage_bits == 16 ||
                          type.storage_bits == 32 || type.storage_bits == 64;
  if (!storage_ok || type.real_bits < 1 || type.real_bits + type.shift > type.storage_bits ||
      type.repeat < 1) {
    return std::nullopt;
  }
  return type;
}

std::size_t layout_iio_scan(std::vector<IioScanChannel>& channels) {
  std::sort(channels.begin(), channels.end(),
            [](const IioScanChannel& a, const IioScanChannel& b) { return a.index < b.index; });
  std::size_t offset = 0;
  std::size_t largest = 1;
  for (IioScanChannel& channel : channels) {
    const auto bytes = static_cast<std::size_t>(channel.type.storage_bits / 8);
    offset = (offset + bytes - 1) / bytes * bytes;
    channel.offset = offset;
    offset += bytes * static_cast<std::size_t>(channel.type.repeat);
    largest = std::max(largest, bytes);
  }
  return (offset + largest - 1) / largest * largest;
}

std::int64_t iio_channel_value(std::span<const std::uint8_t> record,
                               const IioScanChannel& channel) {
  const IioScanType& type = channel.type;
  const auto bytes = static_cast<std::size_t>(type.storage_bits / 8);
  std::uint64_t word = 0;
  for (std::size_t i = 0; i < bytes; ++i) {
    const std::size_t at = channel.offset + (type.big_endian ? i : bytes - 1 - i);
    word = (word << 8) | record[at];
  }
  word >>= static_cast<unsigned>(type.shift);
  const unsigned bits = static_cast<unsigned>(type.real_bits);
  if (bits < 64) {
    word &= (std::uint64_t{1} << bits) - 1;
    if (type.is_signed && (word & (std::uint64_t{1} << (bits - 1))) != 0) {
      word |= ~((std::uint64_t{1} << bits) - 1);  // sign-extend
    }
  }
  return static_cast<std::int64_t>(word);
}

}  // namespace stepguard
