#include "writer.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <fmt/format.h>

namespace cubed::mcap {
namespace {

// Record opcodes (spec, "Records").
enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
constexpr char kMagic[] = "\x89MCAP0\r\n";  // 8 bytes: the version byte is ASCII '0'

// Little-endian fields and the spec's length-prefixed types ("Serialization").
void u8(std::string& b, uint8_t v) { b.push_back(static_cast<char>(v)); }
void u16(std::string& b, uint16_t v) {
  for (int i = 0; i < 2; ++i) b.push_back(static_cast<char>(v >> (8 * i)));
}
void u32(std::string& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>(v >> (8 * i)));
}
void u64(std::string& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<char>(v >> (8 * i)));
}
void str(std::string& b, std::string_view s) {
  u32(b, static_cast<uint32_t>(s.size()));
  b.append(s);
}
void string_map(std::string& b, const std::map<std::string, std::string>& m) {
  std::string entries;
  for (const auto& [k, v] : m) {
    str(entries, k);
    str(entries, v);
  }
  str(b, entries);  // a map is its entries' byte length, then the entries
}
void offset_map(std::string& b, const std::map<uint16_t, uint64_t>& m) {
  u32(b, static_cast<uint32_t>(m.size() * 10));
  for (const auto& [k, v] : m) {
    u16(b, k);
    u64(b, v);
  }
}
// <opcode><content length uint64><content>
std::string record(Op op, const std::string& content) {
  std::string r;
  r.reserve(9 + content.size());
  u8(r, op);
  u64(r, content.size());
  r += content;
  return r;
}

uint32_t crc32_of(const std::string& bytes, uint32_t crc = 0) {
  return static_cast<uint32_t>(::crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

std::string compress(Compression c, const std::string& in) {
  std::string out;
  switch (c) {
    case Compression::none: return in;
    case Compression::zstd: {
      out.resize(ZSTD_compressBound(in.size()));
      const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), ZSTD_CLEVEL_DEFAULT);
      if (ZSTD_isError(n)) throw std::runtime_error(fmt::format("zstd: {}", ZSTD_getErrorName(n)));
      out.resize(n);
      return out;
    }
    case Compression::lz4: {  // the LZ4 frame format (spec, "well-known compression formats")
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = in.size();
      out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
      const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(n)) throw std::runtime_error(fmt::format("lz4: {}", LZ4F_getErrorName(n)));
      out.resize(n);
      return out;
    }
  }
  return in;
}

}  // namespace

const char* to_string(Compression c) noexcept {
  switch (c) {
    case Compression::none: return "none";
    case Compression::zstd: return "zstd";
    case Compression::lz4: return "lz4";
  }
  return "?";
}

Compression parse_compression(std::string_view text) {
  if (text == "none") return Compression::none;
  if (text == "zstd") return Compression::zstd;
  if (text == "lz4") return Compression::lz4;
  throw std::invalid_argument(fmt::format("compression '{}': expected none, zstd or lz4", text));
}

Writer::Writer(const std::string& path, WriterOptions options) : path_(path), options_(std::move(options)) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) throw std::runtime_error(fmt::format("cannot create {}: {}", path, std::strerror(errno)));
  put(std::string(kMagic, 8));
  std::string header;
  str(header, "");  // no well-known profile: cubed's messages are JSON with JSON Schemas
  str(header, options_.library);
  put(record(kHeader, header));
}

Writer::~Writer() {
  try {
    close();
  } catch (const std::exception&) {
  }
}

void Writer::put(const std::string& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw std::runtime_error(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
  data_crc_ = crc32_of(bytes, data_crc_);
  offset_ += bytes.size();
}

std::string Writer::schema_record(const Channel& c) const {
  std::string s;
  u16(s, c.schema_id);
  str(s, c.schema_name);
  str(s, "jsonschema");
  str(s, c.schema_json);  // uint32-prefixed bytes: the same layout as a string
  return record(kSchema, s);
}

std::string Writer::channel_record(const Channel& c) const {
  std::string s;
  u16(s, c.id);
  u16(s, c.schema_id);
  str(s, c.topic);
  str(s, "json");
  string_map(s, {});
  return record(kChannel, s);
}

uint16_t Writer::add_channel(const std::string& topic, const std::string& schema_name, const std::string& schema_json) {
  const auto id = static_cast<uint16_t>(channels_.size() + 1);
  channels_.push_back({id, id, topic, schema_name, schema_json});
  // In the data section, ahead of any message on it (outside a chunk: a chunk is written whole).
  put(schema_record(channels_.back()));
  put(channel_record(channels_.back()));
  channel_message_counts_[id] = 0;
  return id;
}

void Writer::add_metadata(const std::string& name, const std::map<std::string, std::string>& values) {
  std::string m;
  str(m, name);
  string_map(m, values);
  const std::string r = record(kMetadata, m);
  metadata_indexes_.push_back({offset_, r.size(), name});
  put(r);
}

void Writer::write(uint16_t channel, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
                   std::string_view json) {
  if (channel == 0 || channel > channels_.size())
    throw std::invalid_argument(fmt::format("{}: message on unknown channel {}", path_, channel));
  if (!chunk_.empty() && (chunk_.size() >= options_.chunk_bytes ||
                          log_time_ns >= chunk_start_ + static_cast<uint64_t>(options_.chunk_span_ns)))
    close_chunk();
  if (chunk_.empty()) chunk_start_ = chunk_end_ = log_time_ns;
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  chunk_index_[channel].emplace_back(log_time_ns, chunk_.size());
  std::string m;
  m.reserve(22 + json.size());
  u16(m, channel);
  u32(m, sequence);
  u64(m, log_time_ns);
  u64(m, publish_time_ns);
  m.append(json);
  chunk_ += record(kMessage, m);
  if (message_count_ == 0) first_time_ = last_time_ = log_time_ns;
  first_time_ = std::min(first_time_, log_time_ns);
  last_time_ = std::max(last_time_, log_time_ns);
  ++message_count_;
  ++channel_message_counts_[channel];
}

void Writer::close_chunk() {
  if (chunk_.empty()) return;
  const std::string compressed = compress(options_.compression, chunk_);
  std::string c;
  u64(c, chunk_start_);
  u64(c, chunk_end_);
  u64(c, chunk_.size());
  u32(c, crc32_of(chunk_));
  str(c, options_.compression == Compression::none ? "" : to_string(options_.compression));
  u64(c, compressed.size());
  c += compressed;
  ChunkIndex index{chunk_start_, chunk_end_, offset_, 0, {}, 0, compressed.size(), chunk_.size()};
  const std::string chunk_record = record(kChunk, c);
  index.length = chunk_record.size();
  put(chunk_record);
  // One Message Index per channel in the chunk, right after it: log time and offset of each message.
  const uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string mi;
    u16(mi, channel);
    u32(mi, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      u64(mi, t);
      u64(mi, off);
    }
    index.message_index_offsets[channel] = offset_;
    put(record(kMessageIndex, mi));
  }
  index.message_index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  chunk_.clear();
  chunk_index_.clear();
  // A closed chunk is on disk: a recording cut short keeps it.
  if (std::fflush(file_) != 0) throw std::runtime_error(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
}

void Writer::close() {
  if (closed_ || file_ == nullptr) return;
  closed_ = true;
  close_chunk();
  std::string end;
  u32(end, data_crc_);  // every byte of the file before this record
  put(record(kDataEnd, end));

  // The summary, grouped by opcode, each group's place in a Summary Offset record.
  const uint64_t summary_start = offset_;
  std::string summary;
  struct Group {
    Op op;
    uint64_t start, length;
  };
  std::vector<Group> groups;
  const auto group = [&](Op op, const std::vector<std::string>& records) {
    if (records.empty()) return;
    const uint64_t start = summary_start + summary.size();
    for (const std::string& r : records) summary += r;
    groups.push_back({op, start, summary_start + summary.size() - start});
  };
  std::vector<std::string> schemas, channels, statistics, chunk_indexes, metadata_indexes;
  for (const Channel& c : channels_) {
    schemas.push_back(schema_record(c));
    channels.push_back(channel_record(c));
  }
  std::string st;
  u64(st, message_count_);
  u16(st, static_cast<uint16_t>(channels_.size()));
  u32(st, static_cast<uint32_t>(channels_.size()));
  u32(st, 0);  // attachments
  u32(st, static_cast<uint32_t>(metadata_indexes_.size()));
  u32(st, static_cast<uint32_t>(chunk_indexes_.size()));
  u64(st, first_time_);
  u64(st, last_time_);
  offset_map(st, channel_message_counts_);
  statistics.push_back(record(kStatistics, st));
  for (const ChunkIndex& ci : chunk_indexes_) {
    std::string r;
    u64(r, ci.start_time);
    u64(r, ci.end_time);
    u64(r, ci.offset);
    u64(r, ci.length);
    offset_map(r, ci.message_index_offsets);
    u64(r, ci.message_index_length);
    str(r, options_.compression == Compression::none ? "" : to_string(options_.compression));
    u64(r, ci.compressed_size);
    u64(r, ci.uncompressed_size);
    chunk_indexes.push_back(record(kChunkIndex, r));
  }
  for (const MetadataIndex& mi : metadata_indexes_) {
    std::string r;
    u64(r, mi.offset);
    u64(r, mi.length);
    str(r, mi.name);
    metadata_indexes.push_back(record(kMetadataIndex, r));
  }
  group(kSchema, schemas);
  group(kChannel, channels);
  group(kStatistics, statistics);
  group(kChunkIndex, chunk_indexes);
  group(kMetadataIndex, metadata_indexes);
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const Group& g : groups) {
    std::string so;
    u8(so, g.op);
    u64(so, g.start);
    u64(so, g.length);
    summary += record(kSummaryOffset, so);
  }
  // The footer's CRC covers the summary, the summary offsets and the footer up to the CRC itself.
  std::string footer_head;
  u8(footer_head, kFooter);
  u64(footer_head, 20);
  u64(footer_head, summary_start);
  u64(footer_head, summary_offset_start);
  const uint32_t summary_crc = crc32_of(footer_head, crc32_of(summary));
  put(summary);
  put(footer_head);
  std::string tail;
  u32(tail, summary_crc);
  tail.append(kMagic, 8);
  put(tail);
  const int flushed = std::fflush(file_);
  const int err = errno;
  std::fclose(file_);
  file_ = nullptr;
  if (flushed != 0) throw std::runtime_error(fmt::format("cannot write {}: {}", path_, std::strerror(err)));
}

}  // namespace cubed::mcap
