// An MCAP reader for the recordings cubed's tools write (writer.hpp): the file front to back,
// every chunk decompressed (zstd, lz4 frame, or none) and its CRC checked, each message handed
// to the caller with its channel's topic. Reads the whole file into memory (a minute of the
// cube is ~2 MB compressed, ~10 MB in chunks). Throws std::runtime_error naming the file and
// the byte offset of what is wrong.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace cubed::mcap {

struct MessageView {
  std::string_view topic;
  uint32_t sequence = 0;
  uint64_t log_time_ns = 0;
  std::string_view data;
};

// True if the file starts with MCAP's magic (false if it cannot be read).
bool is_mcap(const std::string& path);
// Every message in file order; returns how many.
uint64_t read_messages(const std::string& path, const std::function<void(const MessageView&)>& on_message);

}  // namespace cubed::mcap
