#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stepguard {

// How one IIO channel is stored in a buffered scan, as its scan_elements/*_type file says:
// "[be|le]:[s|u]bits/storagebitsXrepeat>>shift", e.g. "le:s16/16>>0" or "be:s12/16>>4"
// (Documentation/ABI/testing/sysfs-bus-iio, "scan_elements").
struct IioScanType {
  bool big_endian = false;
  bool is_signed = true;
  int real_bits = 16;
  int storage_bits = 16;
  int shift = 0;
  int repeat = 1;
};

// Parses a *_type file's text; nullopt when it is not of that form.
std::optional<IioScanType> parse_iio_scan_type(std::string_view text);

// One enabled channel of a scan: where it sits in each record.
struct IioScanChannel {
  std::string name;  // e.g. "in_accel_x", "in_timestamp"
  int index = 0;     // its scan_elements/*_index: the order in the record
  IioScanType type;
  std::size_t offset = 0;  // bytes from the record's start, set by layout_iio_scan()
};

// Orders the channels by index and places each at the next multiple of its own storage
// size, as the kernel's iio_compute_scan_bytes() does; returns the record's size (padded
// to the largest element). Channels may come in any order.
std::size_t layout_iio_scan(std::vector<IioScanChannel>& channels);

// The value of a channel in one record: the storage word in its byte order, shifted
// right and masked to its real bits, sign-extended when signed.
std::int64_t iio_channel_value(std::span<const std::uint8_t> record, const IioScanChannel& channel);

}  // namespace stepguard
