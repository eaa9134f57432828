// An MCAP writer (https://mcap.dev/spec, format version 0): JSON messages on JSON-Schema
// channels, in chunks of at most about a second or 1 MiB, each compressed (zstd or lz4 frame)
// and followed by its message indexes; on close the summary section (schemas, channels,
// statistics, chunk and metadata indexes), the summary offsets and the footer, so a reader
// seeks by the index. A file whose writer died mid-way holds every chunk closed before it:
// readers that scan (mcap recover, @mcap/core's stream reader) read those.
//
// Not real-time: cubestat's recorder calls it between drains of the ring.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace cubed::mcap {

enum class Compression { none, zstd, lz4 };
// "none", "zstd", "lz4"; parse_compression throws std::invalid_argument naming what it expected.
const char* to_string(Compression c) noexcept;
Compression parse_compression(std::string_view text);

struct WriterOptions {
  Compression compression = Compression::zstd;
  std::string library = "cubed";  // the Header's library field
  int64_t chunk_span_ns = 1'000'000'000;  // a chunk closes after a second of log time...
  std::size_t chunk_bytes = 1 << 20;      // ...or this many uncompressed bytes
};

class Writer {
 public:
  // Creates (truncates) the file and writes the magic and the Header. Throws std::runtime_error
  // naming the file.
  Writer(const std::string& path, WriterOptions options);
  ~Writer();  // closes, if close() was not called (errors then go unreported)
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // A JSON-Schema schema and a "json" channel on `topic`; returns the channel id (1, 2, ...).
  uint16_t add_channel(const std::string& topic, const std::string& schema_name, const std::string& schema_json);
  // A Metadata record (name, key/value pairs), indexed in the summary.
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& values);
  // One message; log_time_ns must not go back in time on a channel (cubed's edge times do not).
  // A chunk closed by it is flushed to the file at once: a recording cut short keeps it.
  void write(uint16_t channel, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
             std::string_view json);
  // Writes the summary and the footer. Throws std::runtime_error naming the file.
  void close();

  uint64_t messages() const noexcept { return message_count_; }
  uint32_t chunks() const noexcept { return static_cast<uint32_t>(chunk_indexes_.size()); }
  uint64_t bytes_written() const noexcept { return offset_; }

 private:
  struct Channel {
    uint16_t id;
    uint16_t schema_id;
    std::string topic, schema_name, schema_json;
  };
  struct ChunkIndex {
    uint64_t start_time, end_time, offset, length;
    std::map<uint16_t, uint64_t> message_index_offsets;
    uint64_t message_index_length, compressed_size, uncompressed_size;
  };
  struct MetadataIndex {
    uint64_t offset, length;
    std::string name;
  };

  void put(const std::string& bytes);  // to the file, counting the offset and the data CRC
  void close_chunk();
  std::string schema_record(const Channel& c) const;
  std::string channel_record(const Channel& c) const;

  std::string path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  bool closed_ = false;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;

  std::vector<Channel> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  std::map<uint16_t, uint64_t> channel_message_counts_;
  uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;

  // The open chunk: its uncompressed records, their time span and per-channel message offsets.
  std::string chunk_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
};

}  // namespace cubed::mcap
