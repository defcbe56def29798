#include "bag_check.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "proprio/core/error.h"

namespace proprio::bag {

namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr size_t kMagicSize = sizeof kMagic - 1;
// rosbag allocates a chunk's uncompressed size at once: more than this is no real chunk.
constexpr std::uint64_t kMaxChunkBytes = 1ull << 30;

enum Op : std::uint8_t {
  kMessageData = 0x02,
  kBagHeader = 0x03,
  kIndexData = 0x04,
  kChunk = 0x05,
  kChunkInfo = 0x06,
  kConnection = 0x07,
};

class Walker {
 public:
  Walker(const std::string& bytes, std::string name) : b_(bytes), name_(std::move(name)) {}

  void run() {
    if (b_.size() < kMagicSize || b_.compare(0, kMagicSize, kMagic) != 0)
      throw Error(name_ + ": not a readable ROS 1 bag: the file does not start with the " +
                  "format 2.0 line '#ROSBAG V2.0'");
    records(kMagicSize, b_.size(), false);
    // rosbag reads its connection and chunk-info records from index_pos on: it must be where a
    // record starts (else rosbag takes whatever bytes lie there as a header length).
    if (have_header_ && !top_starts_.count(index_pos_))
      fail(kMagicSize, "index_pos " + std::to_string(index_pos_) +
                           " is not where a record starts (0: the bag was not closed, unindexed)");
  }

 private:
  using Fields = std::map<std::string, std::string>;

  [[noreturn]] void fail(size_t at, const std::string& what) const {
    throw Error(name_ + ": corrupt bag at byte " + std::to_string(at) + ": " + what);
  }

  std::uint32_t u32(size_t at) const {
    std::uint32_t v;
    std::memcpy(&v, b_.data() + at, 4);
    return v;  // bags are little-endian, as this machine
  }

  std::uint64_t field(const Fields& f, const char* key, size_t size, size_t at) const {
    auto it = f.find(key);
    if (it == f.end()) fail(at, std::string("record lacks its '") + key + "' field");
    if (it->second.size() != size)
      fail(at, std::string("field '") + key + "' has " + std::to_string(it->second.size()) +
                   " bytes, " + std::to_string(size) + " expected");
    std::uint64_t v = 0;
    std::memcpy(&v, it->second.data(), size);
    return v;
  }

  Fields header(size_t at, size_t len) const {
    Fields f;
    size_t p = at;
    const size_t end = at + len;
    while (p < end) {
      if (end - p < 4) fail(p, "a header field's length is cut off");
      const std::uint32_t n = u32(p);
      p += 4;
      if (n > end - p)
        fail(p - 4, "a header field claims " + std::to_string(n) + " bytes, " +
                        std::to_string(end - p) + " are left in the header");
      const std::string kv = b_.substr(p, n);
      const size_t eq = kv.find('=');
      if (eq == std::string::npos) fail(p, "a header field has no '='");
      f[kv.substr(0, eq)] = kv.substr(eq + 1);
      p += n;
    }
    return f;
  }

  // The records in [begin, end); inside a chunk only message data and connections may appear.
  // (begin: where the chunk's data starts, so that offsets inside it are relative to it.)
  void records(size_t begin, size_t end, bool in_chunk) {
    const size_t base = begin;
    size_t p = begin;
    while (p < end) {
      const size_t at = p;
      if (end - p < 4) fail(p, "a record's header length is cut off");
      const std::uint32_t hlen = u32(p);
      p += 4;
      if (hlen > end - p)
        fail(at, "record header of " + std::to_string(hlen) + " bytes, " + std::to_string(end - p) +
                     " are left");
      const Fields f = header(p, hlen);
      p += hlen;
      if (end - p < 4) fail(p, "a record's data length is cut off");
      const std::uint32_t dlen = u32(p);
      p += 4;
      if (dlen > end - p)
        fail(at, "record data of " + std::to_string(dlen) + " bytes, " + std::to_string(end - p) +
                     " are left");
      if (!in_chunk) top_starts_.insert(at);
      record(f, at, p, dlen, in_chunk, at - base);
      p += dlen;
    }
  }

  void record(const Fields& f, size_t at, size_t data, std::uint32_t dlen, bool in_chunk,
              size_t offset_in_chunk) {
    const auto op = static_cast<std::uint8_t>(field(f, "op", 1, at));
    if (in_chunk && op != kMessageData && op != kConnection)
      fail(at, "record of op " + std::to_string(op) + " inside a chunk");
    switch (op) {
      case kBagHeader: {
        if (at != kMagicSize) fail(at, "a second bag header");
        const std::uint64_t index = field(f, "index_pos", 8, at);
        index_pos_ = index;
        conn_count_ = field(f, "conn_count", 4, at);
        const std::uint64_t chunks = field(f, "chunk_count", 4, at);
        if (index > b_.size()) fail(at, "index_pos " + std::to_string(index) + " past the end");
        if (conn_count_ > b_.size() / 16 || chunks > b_.size() / 16)
          fail(at, "conn_count " + std::to_string(conn_count_) + " / chunk_count " +
                       std::to_string(chunks) + " cannot fit in a file of " +
                       std::to_string(b_.size()) + " bytes");
        have_header_ = true;
        return;
      }
      case kChunk: {
        const std::string& comp = f.count("compression") ? f.at("compression") : "";
        const std::uint64_t size = field(f, "size", 4, at);
        if (comp != "none" && comp != "bz2" && comp != "lz4")
          fail(at, "unknown chunk compression '" + comp + "'");
        if (size > kMaxChunkBytes)
          fail(at, "chunk of " + std::to_string(size) + " bytes uncompressed");
        chunk_starts_.insert(at);
        chunk_messages_.clear();
        chunk_size_ = size;
        chunk_known_ = comp == "none";
        if (comp == "none") {
          if (size != dlen)
            fail(at, "uncompressed chunk of " + std::to_string(dlen) + " bytes says size " +
                         std::to_string(size));
          records(data, data + dlen, true);
        }
        return;
      }
      case kIndexData: {
        if (field(f, "ver", 4, at) != 1) fail(at, "index data of an unknown version");
        connection(field(f, "conn", 4, at), at);
        const std::uint64_t count = field(f, "count", 4, at);
        if (count * 12 != dlen)
          fail(at, "index data of " + std::to_string(count) + " entries in " +
                       std::to_string(dlen) + " bytes (12 each)");
        const std::uint64_t conn = field(f, "conn", 4, at);
        for (std::uint64_t k = 0; k < count; ++k) {
          // Each entry points at a message of this connection in the chunk before it.
          const std::uint32_t off = u32(data + 12 * k + 8);
          auto it = chunk_messages_.find(off);
          if (off >= chunk_size_ ||
              (chunk_known_ && (it == chunk_messages_.end() || it->second != conn)))
            fail(data + 12 * k, "index entry points at offset " + std::to_string(off) +
                                    ", where the chunk holds no message of connection " +
                                    std::to_string(conn));
        }
        return;
      }
      case kChunkInfo: {
        if (field(f, "ver", 4, at) != 1) fail(at, "chunk info of an unknown version");
        const std::uint64_t pos = field(f, "chunk_pos", 8, at);
        field(f, "start_time", 8, at);
        field(f, "end_time", 8, at);
        const std::uint64_t count = field(f, "count", 4, at);
        if (!chunk_starts_.count(pos))
          fail(at, "chunk_pos " + std::to_string(pos) + " is not where a chunk starts");
        if (count * 8 != dlen)
          fail(at, "chunk info of " + std::to_string(count) + " connections in " +
                       std::to_string(dlen) + " bytes (8 each)");
        for (std::uint64_t k = 0; k < count; ++k) connection(u32(data + 8 * k), data + 8 * k);
        return;
      }
      case kConnection:
        connection(field(f, "conn", 4, at), at);
        if (!f.count("topic")) fail(at, "connection record lacks its 'topic' field");
        header(data, dlen);  // the connection header is fields too
        return;
      case kMessageData:
        connection(field(f, "conn", 4, at), at);
        field(f, "time", 8, at);
        if (in_chunk) chunk_messages_[offset_in_chunk] = field(f, "conn", 4, at);
        return;
      default:
        fail(at, "unknown record op " + std::to_string(op));
    }
  }

  void connection(std::uint64_t id, size_t at) const {
    if (have_header_ && id >= conn_count_)
      fail(at, "connection id " + std::to_string(id) + ", the bag header counts " +
                   std::to_string(conn_count_));
  }

  const std::string& b_;
  std::string name_;
  std::uint64_t conn_count_ = 0;
  bool have_header_ = false;
  std::set<size_t> chunk_starts_;                          // file offsets of chunk records
  std::map<std::uint64_t, std::uint64_t> chunk_messages_;  // last chunk: offset -> connection
  std::uint64_t chunk_size_ = 0;
  bool chunk_known_ = false;     // the last chunk was uncompressed, its messages known
  std::set<size_t> top_starts_;  // file offsets of the records outside chunks
  std::uint64_t index_pos_ = 0;
};

}  // namespace

namespace {

// Reads a serialized ROS message field by field, each length checked against what is left.
class MessageReader {
 public:
  MessageReader(const unsigned char* data, size_t size, const std::string& where)
      : p_(data), left_(size), where_(where) {}
  std::uint32_t u32(const char* field) {
    need(4, field);
    std::uint32_t v;
    std::memcpy(&v, p_, 4);
    skip(4);
    return v;
  }
  void bytes(size_t n, const char* field) {
    need(n, field);
    skip(n);
  }
  void string(const char* field) { bytes(u32(field), field); }
  // An array of `element` bytes each (0: strings).
  void array(size_t element, const char* field) {
    const std::uint32_t count = u32(field);
    if (element == 0) {
      if (count > left_ / 4) fail(field, count);
      for (std::uint32_t k = 0; k < count; ++k) string(field);
    } else {
      if (count > left_ / element) fail(field, count);
      skip(count * element);
    }
  }

 private:
  void need(size_t n, const char* field) const {
    if (n > left_) fail(field, n);
  }
  [[noreturn]] void fail(const char* field, size_t n) const {
    throw Error(where_ + ": corrupt message: field '" + field + "' claims " + std::to_string(n) +
                (n == 1 ? " entry" : " entries or bytes") + ", " + std::to_string(left_) +
                " bytes are left");
  }
  void skip(size_t n) {
    p_ += n;
    left_ -= n;
  }
  const unsigned char* p_;
  size_t left_;
  const std::string& where_;
};

}  // namespace

void checkJointStateBytes(const unsigned char* data, size_t size, const std::string& where) {
  MessageReader r(data, size, where);
  r.u32("header.seq");
  r.bytes(8, "header.stamp");
  r.string("header.frame_id");
  r.array(0, "name");
  r.array(8, "position");
  r.array(8, "velocity");
  r.array(8, "effort");
}

void checkStringBytes(const unsigned char* data, size_t size, const std::string& where) {
  MessageReader r(data, size, where);
  r.string("data");
}

void checkBagBytes(const std::string& bytes, const std::string& name) { Walker(bytes, name).run(); }

void checkBagStructure(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the bag");
  std::stringstream ss;
  ss << in.rdbuf();
  checkBagBytes(ss.str(), path);
}

}  // namespace proprio::bag
