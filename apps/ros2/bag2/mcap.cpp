#include "mcap.h"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <memory>

#include "proprio/core/error.h"

namespace proprio::mcap {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";  // 8 bytes
constexpr size_t kMagicSize = 8;
// Record opcodes (the spec's "Records").
enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
// No chunk proprio reads may claim to decompress to more than this.
constexpr std::uint64_t kMaxChunkBytes = 512ull << 20;

// --- writing ---------------------------------------------------------------------------------

template <typename T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  for (size_t i = 0; i < sizeof(T); ++i)
    b[i] = static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xff);
  out.append(b, sizeof(T));
}
void putString(std::string& out, const std::string& s) {
  put<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out += s;
}
void record(std::string& out, Op op, const std::string& body) {
  put<std::uint8_t>(out, op);
  put<std::uint64_t>(out, body.size());
  out += body;
}

std::string schemaBody(const Schema& s) {
  std::string b;
  put<std::uint16_t>(b, s.id);
  putString(b, s.name);
  putString(b, s.encoding);
  putString(b, s.data);  // uint32 length-prefixed bytes
  return b;
}

std::string channelBody(const Channel& c) {
  std::string b, map;
  put<std::uint16_t>(b, c.id);
  put<std::uint16_t>(b, c.schema_id);
  putString(b, c.topic);
  putString(b, c.message_encoding);
  for (const auto& [k, v] : c.metadata) {
    putString(map, k);
    putString(map, v);
  }
  putString(b, map);
  return b;
}

std::string compress(const std::string& in, Compression c) {
  if (c == Compression::kNone) return in;
  if (c == Compression::kZstd) {
    std::string out(ZSTD_compressBound(in.size()), '\0');
    const size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
    if (ZSTD_isError(n)) throw Error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
    return out;
  }
  LZ4F_preferences_t prefs{};
  prefs.frameInfo.contentSize = in.size();
  std::string out(LZ4F_compressFrameBound(in.size(), &prefs), '\0');
  const size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
  if (LZ4F_isError(n)) throw Error(std::string("lz4: ") + LZ4F_getErrorName(n));
  out.resize(n);
  return out;
}

const char* compressionName(Compression c) {
  return c == Compression::kZstd ? "zstd" : c == Compression::kLz4 ? "lz4" : "";
}

// --- reading ---------------------------------------------------------------------------------

// A bounds-checked cursor over one record's body (or a chunk's records).
class Cursor {
 public:
  Cursor(const char* data, size_t size, size_t base, const std::string& name)
      : p_(data), n_(size), base_(base), name_(name) {}
  template <typename T>
  T get(const char* field) {
    need(sizeof(T), field);
    std::uint64_t v = 0;
    for (size_t i = 0; i < sizeof(T); ++i)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(p_[at_ + i])) << (8 * i);
    at_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::string bytes(size_t n, const char* field) {
    need(n, field);
    std::string s(p_ + at_, n);
    at_ += n;
    return s;
  }
  std::string string(const char* field) { return bytes(get<std::uint32_t>(field), field); }
  std::string rest() { return bytes(n_ - at_, "data"); }
  size_t offset() const { return base_ + at_; }
  bool done() const { return at_ == n_; }
  size_t left() const { return n_ - at_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw Error(name_ + ": byte " + std::to_string(offset()) + ": " + what);
  }

 private:
  void need(size_t n, const char* field) const {
    if (n > n_ - at_)
      fail(std::string(field) + " needs " + std::to_string(n) + " bytes, the record has " +
           std::to_string(n_ - at_) + " left");
  }
  const char* p_;
  size_t n_, at_ = 0, base_;
  const std::string& name_;
};

std::string decompress(const std::string& in, const std::string& compression, std::uint64_t size,
                       Cursor& where) {
  if (size > kMaxChunkBytes)
    where.fail("chunk claims " + std::to_string(size) + " uncompressed bytes (more than 512 MiB)");
  if (compression.empty()) {
    if (in.size() != size)
      where.fail("uncompressed chunk of " + std::to_string(in.size()) + " bytes claims " +
                 std::to_string(size));
    return in;
  }
  std::string out(size, '\0');
  if (compression == "zstd") {
    const size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n)) where.fail(std::string("zstd chunk: ") + ZSTD_getErrorName(n));
    if (n != size)
      where.fail("zstd chunk decompresses to " + std::to_string(n) + " bytes, not " +
                 std::to_string(size));
    return out;
  }
  if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
      where.fail("lz4: no decompression context");
    std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> guard(
        ctx, &LZ4F_freeDecompressionContext);
    size_t src_at = 0, dst_at = 0;
    for (;;) {
      size_t src_n = in.size() - src_at, dst_n = out.size() - dst_at;
      const size_t r =
          LZ4F_decompress(ctx, out.data() + dst_at, &dst_n, in.data() + src_at, &src_n, nullptr);
      if (LZ4F_isError(r)) where.fail(std::string("lz4 chunk: ") + LZ4F_getErrorName(r));
      src_at += src_n;
      dst_at += dst_n;
      if (r == 0) break;  // the frame is complete
      if (src_n == 0 && dst_n == 0) where.fail("lz4 chunk: truncated frame");
    }
    if (dst_at != size || src_at != in.size())
      where.fail("lz4 chunk decompresses to " + std::to_string(dst_at) + " bytes, not " +
                 std::to_string(size));
    return out;
  }
  where.fail("unknown chunk compression '" + compression + "' (none, zstd or lz4)");
}

void readRecord(Op op, Cursor& c, Contents& out, const std::string& name, bool in_chunk);

// The records of one chunk, after checking its sizes and CRC.
void readChunk(Cursor& c, Contents& out, const std::string& name) {
  c.get<std::uint64_t>("message_start_time");
  c.get<std::uint64_t>("message_end_time");
  const auto size = c.get<std::uint64_t>("uncompressed_size");
  const auto crc = c.get<std::uint32_t>("uncompressed_crc");
  const std::string compression = c.string("compression");
  const auto n = c.get<std::uint64_t>("records length");
  if (n != c.left())
    c.fail("chunk records of " + std::to_string(n) + " bytes, the record has " +
           std::to_string(c.left()));
  const size_t at = c.offset();
  const std::string records = decompress(c.bytes(n, "records"), compression, size, c);
  if (crc != 0 && mcap::crc32(records.data(), records.size()) != crc)
    throw Error(name + ": byte " + std::to_string(at) + ": chunk CRC mismatch");
  Cursor r(records.data(), records.size(), 0, name);
  while (!r.done()) {
    const auto op = static_cast<Op>(r.get<std::uint8_t>("opcode in chunk"));
    const auto len = r.get<std::uint64_t>("record length in chunk");
    if (len > r.left())
      throw Error(name + ": chunk at byte " + std::to_string(at) + ": record of " +
                  std::to_string(len) + " bytes past the chunk's end");
    const std::string body = r.bytes(len, "record");
    Cursor b(body.data(), body.size(), 0, name);
    try {
      readRecord(op, b, out, name, true);
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + " (inside the chunk at byte " + std::to_string(at) + ")");
    }
  }
}

void readRecord(Op op, Cursor& c, Contents& out, const std::string& name, bool in_chunk) {
  switch (op) {
    case kHeader:
      out.profile = c.string("profile");
      out.library = c.string("library");
      return;
    case kSchema: {
      Schema s;
      s.id = c.get<std::uint16_t>("schema id");
      s.name = c.string("schema name");
      s.encoding = c.string("schema encoding");
      s.data = c.string("schema data");
      if (s.id == 0) c.fail("schema id 0 is reserved");
      out.schemas[s.id] = s;
      return;
    }
    case kChannel: {
      Channel ch;
      ch.id = c.get<std::uint16_t>("channel id");
      ch.schema_id = c.get<std::uint16_t>("schema id");
      ch.topic = c.string("topic");
      ch.message_encoding = c.string("message encoding");
      const std::string map = c.string("metadata");
      Cursor m(map.data(), map.size(), c.offset() - map.size(), name);
      while (!m.done()) {
        std::string k = m.string("metadata key");
        ch.metadata[k] = m.string("metadata value");
      }
      if (ch.schema_id != 0 && out.schemas.count(ch.schema_id) == 0)
        c.fail("channel " + std::to_string(ch.id) + " names schema " +
               std::to_string(ch.schema_id) + ", which no earlier record defines");
      out.channels[ch.id] = ch;
      return;
    }
    case kMessage: {
      Message m;
      m.channel_id = c.get<std::uint16_t>("channel id");
      m.sequence = c.get<std::uint32_t>("sequence");
      m.log_time = c.get<std::uint64_t>("log time");
      m.publish_time = c.get<std::uint64_t>("publish time");
      m.data = c.rest();
      if (out.channels.count(m.channel_id) == 0)
        c.fail("message on channel " + std::to_string(m.channel_id) +
               ", which no earlier record defines");
      out.messages.push_back(std::move(m));
      return;
    }
    case kChunk:
      if (in_chunk) c.fail("a chunk inside a chunk");
      readChunk(c, out, name);
      return;
    default:
      if (in_chunk) c.fail("record opcode " + std::to_string(op) + " inside a chunk");
      return;  // indexes, statistics, attachments, metadata: not needed to read the messages
  }
}

}  // namespace

Compression parseCompression(const std::string& s) {
  if (s.empty() || s == "none") return Compression::kNone;
  if (s == "zstd") return Compression::kZstd;
  if (s == "lz4") return Compression::kLz4;
  throw Error("compression '" + s + "' is not none, zstd or lz4");
}

std::uint32_t crc32(const void* data, size_t size, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> kTable = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) crc = kTable[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

Contents read(const std::string& bytes, const std::string& name) {
  if (bytes.size() < 2 * kMagicSize || bytes.compare(0, kMagicSize, kMagic, kMagicSize) != 0)
    throw Error(name + ": not an MCAP file (no magic at byte 0)");
  if (bytes.compare(bytes.size() - kMagicSize, kMagicSize, kMagic, kMagicSize) != 0)
    throw Error(name + ": byte " + std::to_string(bytes.size() - kMagicSize) +
                ": no closing magic (a truncated or unfinished file)");
  Contents out;
  const size_t end = bytes.size() - kMagicSize;
  size_t at = kMagicSize;
  bool header = false;
  while (at < end) {
    Cursor head(bytes.data() + at, end - at, at, name);
    const auto op = static_cast<Op>(head.get<std::uint8_t>("opcode"));
    const auto len = head.get<std::uint64_t>("record length");
    if (len > end - at - 9)
      head.fail("record (opcode " + std::to_string(op) + ") of " + std::to_string(len) +
                " bytes past the end of the file");
    if (!header && op != kHeader) head.fail("the first record is not a header");
    header = true;
    Cursor body(bytes.data() + at + 9, len, at + 9, name);
    if (op == kDataEnd) {
      // The CRC of every byte before this record (0: not computed).
      const auto crc = body.get<std::uint32_t>("data section CRC");
      if (crc != 0 && crc32(bytes.data(), at) != crc)
        head.fail("data section CRC mismatch: the file's bytes before this record changed");
    }
    readRecord(op, body, out, name, false);
    at += 9 + len;
    if (op == kDataEnd || op == kFooter) break;  // the summary repeats what was read
  }
  if (!header) throw Error(name + ": no header record");
  return out;
}

namespace {

// Where one chunk and its message indexes are, for the summary's chunk index.
struct ChunkIndex {
  std::uint64_t start_time, end_time, offset, length, index_length, compressed, uncompressed;
  std::map<std::uint16_t, std::uint64_t> index_offsets;
};

// What the summary's statistics count.
struct Totals {
  std::map<std::uint16_t, std::uint64_t> counts;  // per channel
  std::uint64_t first_time = 0, last_time = 0;
};

// The messages in chunks of about `chunk_bytes`, each chunk followed by its message indexes.
std::vector<ChunkIndex> writeChunks(std::string& out, const std::vector<Message>& messages,
                                    Compression compression, size_t chunk_bytes, Totals& totals) {
  std::vector<ChunkIndex> chunks;
  size_t i = 0;
  while (i < messages.size()) {
    std::string recs;
    std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> index;
    std::uint64_t t0 = messages[i].log_time, t1 = t0;
    for (; i < messages.size() && recs.size() < chunk_bytes; ++i) {
      const Message& m = messages[i];
      index[m.channel_id].emplace_back(m.log_time, recs.size());
      std::string b;
      put<std::uint16_t>(b, m.channel_id);
      put<std::uint32_t>(b, m.sequence);
      put<std::uint64_t>(b, m.log_time);
      put<std::uint64_t>(b, m.publish_time);
      b += m.data;
      record(recs, kMessage, b);
      t0 = std::min(t0, m.log_time);
      t1 = std::max(t1, m.log_time);
      ++totals.counts[m.channel_id];
    }
    totals.first_time = chunks.empty() ? t0 : std::min(totals.first_time, t0);
    totals.last_time = std::max(totals.last_time, t1);
    const std::string packed = compress(recs, compression);
    std::string c;
    put<std::uint64_t>(c, t0);
    put<std::uint64_t>(c, t1);
    put<std::uint64_t>(c, recs.size());
    put<std::uint32_t>(c, crc32(recs.data(), recs.size()));
    putString(c, compressionName(compression));
    put<std::uint64_t>(c, packed.size());
    c += packed;
    ChunkIndex ci{t0, t1, out.size(), 0, 0, packed.size(), recs.size(), {}};
    record(out, kChunk, c);
    ci.length = out.size() - ci.offset;
    const size_t index_start = out.size();
    for (const auto& [channel, entries] : index) {
      ci.index_offsets[channel] = out.size();
      std::string b, arr;
      put<std::uint16_t>(b, channel);
      for (const auto& [time, offset] : entries) {
        put<std::uint64_t>(arr, time);
        put<std::uint64_t>(arr, offset);
      }
      putString(b, arr);
      record(out, kMessageIndex, b);
    }
    ci.index_length = out.size() - index_start;
    chunks.push_back(ci);
  }
  return chunks;
}

std::string statisticsBody(size_t messages, size_t schemas, size_t channels, size_t chunks,
                           const Totals& totals) {
  std::string b, map;
  put<std::uint64_t>(b, messages);
  put<std::uint16_t>(b, schemas);
  put<std::uint32_t>(b, channels);
  put<std::uint32_t>(b, 0);  // attachments
  put<std::uint32_t>(b, 0);  // metadata
  put<std::uint32_t>(b, chunks);
  put<std::uint64_t>(b, totals.first_time);
  put<std::uint64_t>(b, totals.last_time);
  for (const auto& [channel, n] : totals.counts) {
    put<std::uint16_t>(map, channel);
    put<std::uint64_t>(map, n);
  }
  putString(b, map);
  return b;
}

std::string chunkIndexBody(const ChunkIndex& ci, Compression compression) {
  std::string b, map;
  put<std::uint64_t>(b, ci.start_time);
  put<std::uint64_t>(b, ci.end_time);
  put<std::uint64_t>(b, ci.offset);
  put<std::uint64_t>(b, ci.length);
  for (const auto& [channel, offset] : ci.index_offsets) {
    put<std::uint16_t>(map, channel);
    put<std::uint64_t>(map, offset);
  }
  putString(b, map);
  put<std::uint64_t>(b, ci.index_length);
  putString(b, compressionName(compression));
  put<std::uint64_t>(b, ci.compressed);
  put<std::uint64_t>(b, ci.uncompressed);
  return b;
}

}  // namespace

std::string write(const std::vector<Schema>& schemas, const std::vector<Channel>& channels,
                  const std::vector<Message>& messages, Compression compression,
                  const std::string& profile, size_t chunk_bytes) {
  std::string out(kMagic, kMagicSize);
  {
    std::string h;
    putString(h, profile);
    putString(h, "proprio");
    record(out, kHeader, h);
  }
  for (const Schema& s : schemas) record(out, kSchema, schemaBody(s));
  for (const Channel& c : channels) record(out, kChannel, channelBody(c));
  Totals totals;
  const std::vector<ChunkIndex> chunks =
      writeChunks(out, messages, compression, chunk_bytes, totals);
  {
    std::string b;
    put<std::uint32_t>(b, crc32(out.data(), out.size()));
    record(out, kDataEnd, b);
  }
  // The summary: each group's records, then where each group starts.
  const std::uint64_t summary_start = out.size();
  std::vector<std::tuple<Op, std::uint64_t, std::uint64_t>> groups;
  auto group = [&](Op op, const std::vector<std::string>& bodies) {
    if (bodies.empty()) return;
    const std::uint64_t start = out.size();
    for (const std::string& b : bodies) record(out, op, b);
    groups.emplace_back(op, start, out.size() - start);
  };
  std::vector<std::string> bodies;
  for (const Schema& s : schemas) bodies.push_back(schemaBody(s));
  group(kSchema, bodies);
  bodies.clear();
  for (const Channel& c : channels) bodies.push_back(channelBody(c));
  group(kChannel, bodies);
  group(kStatistics,
        {statisticsBody(messages.size(), schemas.size(), channels.size(), chunks.size(), totals)});
  bodies.clear();
  for (const ChunkIndex& ci : chunks) bodies.push_back(chunkIndexBody(ci, compression));
  group(kChunkIndex, bodies);
  const std::uint64_t offsets_start = out.size();
  for (const auto& [op, start, length] : groups) {
    std::string b;
    put<std::uint8_t>(b, op);
    put<std::uint64_t>(b, start);
    put<std::uint64_t>(b, length);
    record(out, kSummaryOffset, b);
  }
  // The footer; its CRC covers the summary through its own summary_offset_start.
  put<std::uint8_t>(out, kFooter);
  put<std::uint64_t>(out, 20);
  put<std::uint64_t>(out, summary_start);
  put<std::uint64_t>(out, offsets_start);
  put<std::uint32_t>(out, crc32(out.data() + summary_start, out.size() - summary_start));
  out.append(kMagic, kMagicSize);
  return out;
}

}  // namespace proprio::mcap
