#include "reader.hpp"

#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <stdexcept>
#include <vector>

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <fmt/format.h>

namespace cubed::mcap {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr uint8_t kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06, kDataEnd = 0x0F;

// A bounds-checked little-endian cursor over one record's bytes (spec, "Serialization").
class Cursor {
 public:
  Cursor(std::string_view bytes, const std::string& path, uint64_t base) : b_(bytes), path_(path), base_(base) {}
  uint8_t u8() { return static_cast<uint8_t>(take(1)[0]); }
  uint16_t u16() { return static_cast<uint16_t>(le(take(2))); }
  uint32_t u32() { return static_cast<uint32_t>(le(take(4))); }
  uint64_t u64() { return le(take(8)); }
  std::string_view str() { return take(u32()); }
  std::string_view bytes64() { return take(u64()); }
  std::string_view rest() { return take(b_.size() - at_); }
  bool done() const noexcept { return at_ == b_.size(); }
  uint64_t offset() const noexcept { return base_ + at_; }

 private:
  std::string_view take(uint64_t n) {
    if (n > b_.size() - at_)
      throw std::runtime_error(fmt::format("{}: truncated MCAP record at byte {} (wanted {} more bytes, {} left)", path_,
                                           base_ + at_, n, b_.size() - at_));
    const std::string_view v = b_.substr(at_, n);
    at_ += n;
    return v;
  }
  static uint64_t le(std::string_view v) {
    uint64_t x = 0;
    for (std::size_t i = v.size(); i-- > 0;) x = (x << 8) | static_cast<uint8_t>(v[i]);
    return x;
  }
  std::string_view b_;
  const std::string& path_;
  uint64_t base_;
  std::size_t at_ = 0;
};

std::string decompress(std::string_view compression, std::string_view in, uint64_t size, const std::string& path,
                       uint64_t offset) {
  if (compression.empty()) return std::string(in);
  std::string out(size, '\0');
  if (compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n) || n != size)
      throw std::runtime_error(fmt::format("{}: the zstd chunk at byte {} does not decompress to {} bytes: {}", path,
                                           offset, size, ZSTD_isError(n) ? ZSTD_getErrorName(n) : "wrong size"));
    return out;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
      throw std::runtime_error("lz4: cannot create a decompression context");
    std::size_t produced = 0, consumed = 0;
    std::size_t result = 1;
    while (result != 0 && consumed < in.size() && produced <= out.size()) {
      std::size_t dst = out.size() - produced, src = in.size() - consumed;
      result = LZ4F_decompress(ctx, out.data() + produced, &dst, in.data() + consumed, &src, nullptr);
      if (LZ4F_isError(result)) break;
      produced += dst;
      consumed += src;
      if (dst == 0 && src == 0) break;
    }
    LZ4F_freeDecompressionContext(ctx);
    if (LZ4F_isError(result) || result != 0 || produced != size)
      throw std::runtime_error(fmt::format("{}: the lz4 chunk at byte {} does not decompress to {} bytes{}", path,
                                           offset, size, LZ4F_isError(result) ? std::string(": ") + LZ4F_getErrorName(result) : ""));
    return out;
  }
  throw std::runtime_error(fmt::format("{}: chunk at byte {} compressed with '{}': expected zstd, lz4 or none", path,
                                       offset, compression));
}

struct Reader {
  const std::string& path;
  const std::function<void(const MessageView&)>& on_message;
  std::map<uint16_t, std::string> topics;
  uint64_t messages = 0;

  // Records one after another; inside a chunk only schemas, channels and messages.
  void records(std::string_view bytes, uint64_t base, bool in_chunk) {
    Cursor c(bytes, path, base);
    while (!c.done()) {
      const uint64_t at = c.offset();
      const uint8_t op = c.u8();
      Cursor r(c.bytes64(), path, at + 9);
      if (op == kChannel) {
        const uint16_t id = r.u16();
        r.u16();  // schema id
        topics[id] = std::string(r.str());
      } else if (op == kMessage) {
        MessageView m;
        const uint16_t channel = r.u16();
        m.sequence = r.u32();
        m.log_time_ns = r.u64();
        r.u64();  // publish time
        m.data = r.rest();
        const auto t = topics.find(channel);
        if (t == topics.end())
          throw std::runtime_error(fmt::format("{}: message at byte {} on channel {}, which no Channel record before it "
                                               "defines", path, at, channel));
        m.topic = t->second;
        on_message(m);
        ++messages;
      } else if (op == kChunk && !in_chunk) {
        r.u64();  // message start time
        r.u64();  // message end time
        const uint64_t size = r.u64();
        const uint32_t crc = r.u32();
        const std::string_view compression = r.str();
        const std::string inner = decompress(compression, r.bytes64(), size, path, at);
        const auto got = static_cast<uint32_t>(
            ::crc32(0, reinterpret_cast<const Bytef*>(inner.data()), static_cast<uInt>(inner.size())));
        if (crc != 0 && got != crc)
          throw std::runtime_error(fmt::format("{}: the chunk at byte {} fails its CRC (0x{:08x}, computed 0x{:08x})",
                                               path, at, crc, got));
        records(inner, 0, true);
      } else if (op == kDataEnd && !in_chunk) {
        return;  // the summary after it repeats what the data section said
      } else if (op == kSchema || !in_chunk) {
        continue;  // header, schemas, indexes, metadata: nothing a reader of samples needs
      } else {
        throw std::runtime_error(fmt::format("{}: record 0x{:02x} inside the chunk at byte {}: a chunk holds schemas, "
                                             "channels and messages", path, op, base));
      }
    }
  }
};

}  // namespace

bool is_mcap(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  return in.read(head, 8) && std::memcmp(head, kMagic, 8) == 0;
}

uint64_t read_messages(const std::string& path, const std::function<void(const MessageView&)>& on_message) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("{}: cannot open the recording for reading", path));
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (file.size() < 8 || std::memcmp(file.data(), kMagic, 8) != 0)
    throw std::runtime_error(fmt::format("{}: not an MCAP file (no magic bytes \\x89MCAP0\\r\\n at its start)", path));
  Reader reader{path, on_message, {}, 0};
  // A recording cut short ends inside a record: what came before it is read, then the error.
  reader.records(std::string_view(file).substr(8), 8, false);
  return reader.messages;
}

}  // namespace cubed::mcap
