// ROS 2 bags without ROS: the containers (rosbag2's SQLite, MCAP) and the
// messages' CDR encoding, each read as its public specification lays it out
// (MCAP: mcap.dev/spec; CDR: OMG's DDS-XTypes, the XCDR1 form ROS 2 writes).
#include "bag/ros2.h"

#include "bag/choose.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>

#include <lz4frame.h>
#include <sqlite3.h>
#include <zlib.h>
#include <zstd.h>

namespace autocal::bag::ros2 {
namespace {

double NsSeconds(uint64_t ns) { return StampSeconds(static_cast<uint32_t>(ns / 1000000000ULL), ns % 1000000000ULL); }

// ---------------------------------------------------------------- CDR

// A CDR-encoded message: a 4-byte encapsulation header (its second byte 0
// big-endian, 1 little-endian), then the fields, each primitive aligned to
// its size counted from after the header.
class Cdr {
 public:
  Cdr(const uint8_t* data, size_t size) : p_(data), n_(size) {}
  bool Start(std::string* why) {
    if (n_ < 4) return Fail("shorter than its 4-byte CDR header", why);
    if (p_[1] > 1) return Fail("CDR encapsulation " + std::to_string(p_[1]) + ", not XCDR1 (0 or 1)", why);
    little_ = p_[1] == 1;
    pos_ = 4;
    return true;
  }
  template <typename T>
  bool Get(T* v) {
    pos_ = 4 + (pos_ - 4 + sizeof(T) - 1) / sizeof(T) * sizeof(T);
    if (pos_ + sizeof(T) > n_) return false;
    uint8_t b[sizeof(T)];
    std::memcpy(b, p_ + pos_, sizeof(T));
    if (!little_) std::reverse(b, b + sizeof(T));
    std::memcpy(v, b, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  bool String(std::string* s) {
    uint32_t len;
    if (!Get(&len) || len > n_ - pos_) return false;
    s->assign(reinterpret_cast<const char*>(p_ + pos_), len > 0 && p_[pos_ + len - 1] == 0 ? len - 1 : len);
    pos_ += len;
    return true;
  }
  bool Bytes(std::vector<uint8_t>* out) {
    uint32_t count;
    if (!Get(&count) || count > n_ - pos_) return false;
    out->assign(p_ + pos_, p_ + pos_ + count);
    pos_ += count;
    return true;
  }
  bool Doubles(std::vector<double>* out) {
    uint32_t count;
    if (!Get(&count) || count > (n_ - pos_) / 8 + 1) return false;
    out->resize(count);
    for (double& v : *out)
      if (!Get(&v)) return false;
    return true;
  }
  bool Strings(std::vector<std::string>* out) {
    uint32_t count;
    if (!Get(&count) || count > (n_ - pos_) / 4 + 1) return false;
    out->resize(count);
    for (std::string& s : *out)
      if (!String(&s)) return false;
    return true;
  }
  // std_msgs/Header: builtin_interfaces/Time (int32 sec, uint32 nanosec), frame_id.
  bool Header(double* t, bool* zero, std::string* frame_id) {
    int32_t sec;
    uint32_t nanosec;
    if (!Get(&sec) || !Get(&nanosec) || !String(frame_id)) return false;
    *zero = sec == 0 && nanosec == 0;
    *t = sec < 0 ? sec + nanosec * 1e-9 : StampSeconds(static_cast<uint32_t>(sec), nanosec);
    return true;
  }

 private:
  bool Fail(const std::string& what, std::string* why) {
    *why = what;
    return false;
  }
  const uint8_t* p_;
  size_t n_, pos_ = 4;
  bool little_ = true;
};

// ---------------------------------------------------------------- MCAP


// Little-endian fields of a record's content.
class Fields {
 public:
  Fields(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  template <typename T>
  bool Get(T* v) {
    if (pos_ + sizeof(T) > n_) return false;
    *v = 0;
    for (size_t i = 0; i < sizeof(T); ++i) *v |= static_cast<T>(static_cast<T>(p_[pos_ + i]) << (8 * i));
    pos_ += sizeof(T);
    return true;
  }
  bool String(std::string* s) {
    uint32_t len;
    if (!Get(&len) || len > n_ - pos_) return false;
    s->assign(reinterpret_cast<const char*>(p_ + pos_), len);
    pos_ += len;
    return true;
  }
  // A uint32 byte length and that many bytes (Map, Array, Schema data): skipped, or their bounds.
  bool Span(uint32_t* len) { return Get(len) && *len <= n_ - pos_ && ((pos_ += *len), true); }
  const uint8_t* Here() const { return p_ + pos_; }
  size_t Left() const { return n_ - pos_; }
  void Skip(size_t k) { pos_ += std::min(k, Left()); }

 private:
  const uint8_t* p_;
  size_t n_, pos_ = 0;
};

struct McapChannel {
  std::string topic, type, encoding;
};

// Bytes whose storage only grows and is never zeroed: a file's records are
// read into one such buffer in turn, and a chunk (megabytes) followed by its
// message index (bytes) would otherwise clear the chunk's worth of memory
// each time.
class Bytes {
 public:
  uint8_t* Resize(size_t n) {
    if (n > capacity_) {
      data_.reset(new uint8_t[n]);  // default-initialised: not zeroed
      capacity_ = n;
    }
    size_ = n;
    return data_.get();
  }
  void Clear() { size_ = 0; }
  const uint8_t* data() const { return data_.get(); }
  uint8_t operator[](size_t i) const { return data_[i]; }
  uint8_t* data() { return data_.get(); }
  size_t size() const { return size_; }

 private:
  std::unique_ptr<uint8_t[]> data_;
  size_t size_ = 0, capacity_ = 0;
};

// One MCAP file read front to back, one message at a time: chunks are
// decompressed (and their CRC checked) as they come; a damaged chunk is
// skipped, and the messages its index after it lists are counted lost.
class McapScan {
 public:
  ~McapScan() {
    if (f_) std::fclose(f_);
    ZSTD_freeDCtx(zstd_);
    LZ4F_freeDecompressionContext(lz4_);
  }
  bool Open(const std::string& path, std::string* error) {
    path_ = path;
    f_ = std::fopen(path.c_str(), "rb");
    uint8_t magic[8];
    if (!f_ || std::fread(magic, 1, 8, f_) != 8 || std::memcmp(magic, kMagic, 8) != 0) {
      *error = path + ": not an MCAP file (it does not begin with MCAP's magic bytes).";
      return false;
    }
    std::fseek(f_, 0, SEEK_END);
    size_ = static_cast<uint64_t>(std::ftell(f_));
    std::fseek(f_, 8, SEEK_SET);
    return true;
  }
  // The channels the file's summary repeats, for the messages whose Channel
  // record sat in a damaged chunk.
  void Seed(const std::map<uint16_t, McapChannel>& channels) { channels_.insert(channels.begin(), channels.end()); }
  // Chunks holding none of `channels` (by the file's chunk index) are skipped unread.
  void OnlyChunksWith(const std::set<uint64_t>& chunk_offsets) { only_ = chunk_offsets, use_only_ = true; }

  // The next message (channel id, log time, data); false at the end (or at
  // a fatal error: then `error` is set).
  bool Next(uint16_t* channel, uint64_t* log_time, const uint8_t** data, size_t* size, std::string* error) {
    for (;;) {
      if (chunk_pos_ < chunk_.size()) {
        uint8_t op;
        uint64_t len;
        if (!RecordIn(chunk_, &chunk_pos_, &op, &len)) {
          Damage("a record runs past its chunk's end");
          chunk_pos_ = chunk_.size();
          continue;
        }
        const uint8_t* body = chunk_.data() + chunk_pos_;
        chunk_pos_ += len;
        if (Handle(op, body, len, channel, log_time, data, size)) return true;
        continue;
      }
      uint8_t head[9];
      const long at = std::ftell(f_);
      const size_t got = std::fread(head, 1, 9, f_);
      if (got == 0) return false;
      if (got < 9) return Cut(at);
      const uint8_t op = head[0];
      uint64_t len = 0;
      for (int i = 0; i < 8; ++i) len |= static_cast<uint64_t>(head[1 + i]) << (8 * i);
      if (op == kFooter || op == kDataEnd) return false;  // the summary after it repeats the data
      if (len > size_ - static_cast<uint64_t>(at) - 9) return Cut(at);
      if (op == kChunk && use_only_ && !only_.count(static_cast<uint64_t>(at))) {
        if (std::fseek(f_, static_cast<long>(len), SEEK_CUR) != 0) return Cut(at);
        last_chunk_damaged_ = false;  // the index after it is this chunk's, not a damaged one's
        continue;
      }
      if (op == kMessageIndex) {  // channel id, then the byte length of its (time, offset) pairs
        uint8_t index[6];
        if (len < 6 || std::fread(index, 1, 6, f_) != 6 || std::fseek(f_, static_cast<long>(len - 6), SEEK_CUR) != 0)
          return Cut(at);
        // Wanted only to count what a damaged chunk lost.
        Fields r(index, 6);
        uint16_t id;
        uint32_t bytes;
        if (last_chunk_damaged_ && r.Get(&id) && r.Get(&bytes)) lost_[id] += bytes / 16;
        continue;
      }
      body_.Resize(len);
      if (len > 0 && std::fread(body_.data(), 1, len, f_) != len) return Cut(at);
      if (op == kChunk) {
        if (!ReadChunk(at, error)) return false;
        continue;
      }
      last_chunk_damaged_ = false;
      if (Handle(op, body_.data(), body_.size(), channel, log_time, data, size)) return true;
    }
  }

  const std::map<uint16_t, McapChannel>& channels() const { return channels_; }
  const std::map<uint16_t, long>& lost() const { return lost_; }
  const std::vector<std::string>& damage() const { return damage_; }

 private:
  static bool RecordIn(const Bytes& b, size_t* pos, uint8_t* op, uint64_t* len) {
    if (*pos + 9 > b.size()) return false;
    *op = b[*pos];
    *len = 0;
    for (int i = 0; i < 8; ++i) *len |= static_cast<uint64_t>(b[*pos + 1 + i]) << (8 * i);
    *pos += 9;
    return *len <= b.size() - *pos;
  }
  bool Cut(long at) {
    damage_.push_back("the file ends inside the record at byte " + std::to_string(at) +
                      " (a recording cut off): what came after is lost");
    return false;
  }
  void Damage(const std::string& what) {
    damage_.push_back(what);
    last_chunk_damaged_ = true;
  }
  bool ReadChunk(long at, std::string* error) {
    Fields r(body_.data(), body_.size());
    uint64_t start, end, uncompressed, records;
    uint32_t crc;
    std::string compression;
    if (!r.Get(&start) || !r.Get(&end) || !r.Get(&uncompressed) || !r.Get(&crc) || !r.String(&compression) ||
        !r.Get(&records) || records > r.Left()) {
      Damage("the chunk at byte " + std::to_string(at) + " is malformed");
      return true;
    }
    last_chunk_damaged_ = false;
    chunk_pos_ = 0;
    // A chunk is a few megabytes; a size beyond what any recorder writes is damage, not a request.
    if (uncompressed > kMaxChunk) {
      Damage("the chunk at byte " + std::to_string(at) + " claims " + std::to_string(uncompressed) + " bytes");
      return true;
    }
    if (compression.empty()) {
      if (records > 0) std::memcpy(chunk_.Resize(records), r.Here(), records);  // an empty chunk: no buffer to copy to
    } else if (compression == "zstd") {
      chunk_.Resize(uncompressed);
      if (!zstd_) zstd_ = ZSTD_createDCtx();
      const size_t n = ZSTD_decompressDCtx(zstd_, chunk_.data(), chunk_.size(), r.Here(), records);
      if (ZSTD_isError(n) || n != uncompressed) {
        chunk_.Clear();
        Damage("the zstd chunk at byte " + std::to_string(at) + " does not decompress");
        return true;
      }
    } else if (compression == "lz4") {
      chunk_.Resize(uncompressed);
      if (!lz4_) LZ4F_createDecompressionContext(&lz4_, LZ4F_VERSION);
      LZ4F_resetDecompressionContext(lz4_);  // whatever a damaged frame before left in it
      size_t out = chunk_.size(), in = records;
      // The whole frame into one buffer in one call: what it decompressed
      // stays where it is, so LZ4 need not copy each block's history aside.
      LZ4F_decompressOptions_t options{};
      options.stableDst = 1;
      const size_t rc = LZ4F_decompress(lz4_, chunk_.data(), &out, r.Here(), &in, &options);
      if (LZ4F_isError(rc) || rc != 0 || out != uncompressed) {
        chunk_.Clear();
        Damage("the lz4 chunk at byte " + std::to_string(at) + " does not decompress");
        return true;
      }
    } else {
      *error = path_ + ": the chunk at byte " + std::to_string(at) + " is compressed with '" + compression +
               "', which autocal does not read (zstd, lz4 or none); convert the file with `mcap convert` or "
               "record with zstd or lz4.";
      return false;
    }
    if (crc != 0 && !Verified(at, false)) {
      if (crc32(0L, chunk_.data(), static_cast<uInt>(chunk_.size())) != crc) {
        chunk_.Clear();
        Damage("the chunk at byte " + std::to_string(at) + " fails its CRC");
      } else {
        Verified(at, true);
      }
    }
    return true;
  }
  // Whether this process has found the chunk's CRC right before (the joint
  // states and each camera are read by readers of their own, and each
  // decompresses every chunk that holds its messages); `mark` records it.
  bool Verified(long at, bool mark) {
    static std::mutex mutex;
    static std::set<std::pair<std::string, long>> verified;
    const std::lock_guard<std::mutex> lock(mutex);
    if (mark) verified.insert({path_, at});
    return verified.count({path_, at}) > 0;
  }
  // A Schema, Channel or Message record; true for a message.
  bool Handle(uint8_t op, const uint8_t* body, size_t len, uint16_t* channel, uint64_t* log_time,
              const uint8_t** data, size_t* size) {
    Fields r(body, len);
    if (op == kSchema) {
      uint16_t id;
      std::string name;
      if (r.Get(&id) && r.String(&name)) schemas_[id] = name;
    } else if (op == kChannel) {
      uint16_t id, schema;
      McapChannel c;
      if (r.Get(&id) && r.Get(&schema) && r.String(&c.topic) && r.String(&c.encoding)) {
        c.type = schemas_.count(schema) ? schemas_[schema] : "";
        channels_[id] = c;
      }
    } else if (op == kMessage) {
      uint32_t sequence;
      uint64_t publish;
      if (!r.Get(channel) || !r.Get(&sequence) || !r.Get(log_time) || !r.Get(&publish)) return false;
      *data = r.Here(), *size = r.Left();
      return true;
    }
    return false;
  }

  static constexpr uint64_t kMaxChunk = uint64_t{1} << 30;
  std::string path_;
  FILE* f_ = nullptr;
  uint64_t size_ = 0;
  // A record as read, and a chunk decompressed; and the decompressors'
  // state, kept from chunk to chunk (each would otherwise allocate its
  // buffers anew).
  Bytes body_, chunk_;
  ZSTD_DCtx* zstd_ = nullptr;
  LZ4F_dctx* lz4_ = nullptr;
  size_t chunk_pos_ = 0;
  bool last_chunk_damaged_ = false;
  std::set<uint64_t> only_;
  bool use_only_ = false;
  std::map<uint16_t, std::string> schemas_;
  std::map<uint16_t, McapChannel> channels_;
  std::map<uint16_t, long> lost_;
  std::vector<std::string> damage_;
};

// The summary section at the file's end: its channels, their message counts
// and log-time span, and which chunks hold each channel. False when the file
// has none (then it is scanned).
struct McapSummary {
  std::map<uint16_t, McapChannel> channels;
  std::map<uint16_t, uint64_t> counts;
  std::map<uint16_t, std::set<uint64_t>> chunks_of;  // channel → chunk offsets
  uint64_t start = 0, end = 0;
  bool has_chunk_index = false;
};
bool ReadSummary(const std::string& path, McapSummary* s) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  auto close = [&](bool ok) {
    std::fclose(f);
    return ok;
  };
  // The footer: opcode, length 20, summary_start, summary_offset_start, crc; then the magic.
  uint8_t tail[29 + 8];
  if (std::fseek(f, -static_cast<long>(sizeof tail), SEEK_END) != 0 || std::fread(tail, 1, sizeof tail, f) != sizeof tail ||
      tail[0] != kFooter || std::memcmp(tail + 29, kMagic, 8) != 0)
    return close(false);
  Fields footer(tail + 9, 20);
  uint64_t summary_start;
  footer.Get(&summary_start);
  const long footer_at = std::ftell(f) - static_cast<long>(sizeof tail);
  if (summary_start == 0 || static_cast<long>(summary_start) >= footer_at) return close(false);
  std::vector<uint8_t> b(static_cast<size_t>(footer_at - static_cast<long>(summary_start)));
  if (std::fseek(f, static_cast<long>(summary_start), SEEK_SET) != 0 || std::fread(b.data(), 1, b.size(), f) != b.size())
    return close(false);
  std::map<uint16_t, std::string> schemas;
  size_t pos = 0;
  bool stats = false;
  while (pos + 9 <= b.size()) {
    const uint8_t op = b[pos];
    uint64_t len = 0;
    for (int i = 0; i < 8; ++i) len |= static_cast<uint64_t>(b[pos + 1 + i]) << (8 * i);
    pos += 9;
    if (len > b.size() - pos) return close(false);
    Fields r(b.data() + pos, len);
    pos += len;
    if (op == kSchema) {
      uint16_t id;
      std::string name;
      if (r.Get(&id) && r.String(&name)) schemas[id] = name;
    } else if (op == kChannel) {
      uint16_t id, schema;
      McapChannel c;
      if (r.Get(&id) && r.Get(&schema) && r.String(&c.topic) && r.String(&c.encoding))
        c.type = schemas.count(schema) ? schemas[schema] : "", s->channels[id] = c;
    } else if (op == kStatistics) {
      uint64_t messages;
      uint16_t schema_count;
      uint32_t channel_count, attachments, metadata, chunk_count, map_len;
      if (!r.Get(&messages) || !r.Get(&schema_count) || !r.Get(&channel_count) || !r.Get(&attachments) ||
          !r.Get(&metadata) || !r.Get(&chunk_count) || !r.Get(&s->start) || !r.Get(&s->end) || !r.Get(&map_len))
        return close(false);
      Fields m(r.Here(), std::min<size_t>(map_len, r.Left()));
      uint16_t id;
      uint64_t count;
      while (m.Get(&id) && m.Get(&count)) s->counts[id] = count;
      stats = true;
    } else if (op == kChunkIndex) {
      uint64_t start, end, offset, length;
      uint32_t map_len;
      if (!r.Get(&start) || !r.Get(&end) || !r.Get(&offset) || !r.Get(&length) || !r.Get(&map_len)) return close(false);
      Fields m(r.Here(), std::min<size_t>(map_len, r.Left()));
      uint16_t id;
      uint64_t index_offset;
      while (m.Get(&id) && m.Get(&index_offset)) s->chunks_of[id].insert(offset);
      s->has_chunk_index = true;
    }
  }
  return close(stats);
}

// ---------------------------------------------------------------- SQLite (.db3)

struct Db3Topic {
  int64_t id;
  std::string name, type, format;
};

class Db3 {
 public:
  ~Db3() {
    if (stmt_) sqlite3_finalize(stmt_);
    if (db_) sqlite3_close(db_);
  }
  bool Open(const std::string& path, std::string* error) {
    path_ = path;
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
      *error = path + ": cannot open the SQLite file (" + std::string(db_ ? sqlite3_errmsg(db_) : "no memory") + ").";
      return false;
    }
    sqlite3_stmt* q = nullptr;
    if (sqlite3_prepare_v2(db_, "SELECT id, name, type, serialization_format FROM topics", -1, &q, nullptr) !=
        SQLITE_OK) {
      *error = path + ": not a ROS 2 bag (no rosbag2 topics table: " + sqlite3_errmsg(db_) + ").";
      return false;
    }
    int rc;
    while ((rc = sqlite3_step(q)) == SQLITE_ROW)
      topics_.push_back({sqlite3_column_int64(q, 0), Text(q, 1), Text(q, 2), Text(q, 3)});
    sqlite3_finalize(q);
    if (rc != SQLITE_DONE) {
      *error = path + ": cannot read its topics (" + std::string(sqlite3_errmsg(db_)) + "); the file is damaged.";
      return false;
    }
    return true;
  }
  const std::vector<Db3Topic>& topics() const { return topics_; }
  // Count, first and last timestamp of a topic's messages.
  bool Span(int64_t topic, long* count, int64_t* first, int64_t* last, std::string* error) {
    sqlite3_stmt* q = nullptr;
    sqlite3_prepare_v2(db_, "SELECT COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages WHERE topic_id = ?", -1,
                       &q, nullptr);
    sqlite3_bind_int64(q, 1, topic);
    const bool ok = q && sqlite3_step(q) == SQLITE_ROW;
    if (ok) *count = sqlite3_column_int64(q, 0), *first = sqlite3_column_int64(q, 1), *last = sqlite3_column_int64(q, 2);
    else *error = path_ + ": cannot read its messages (" + std::string(sqlite3_errmsg(db_)) + "); the file is damaged.";
    sqlite3_finalize(q);
    return ok;
  }
  bool Select(int64_t topic, std::string* error) {
    if (sqlite3_prepare_v2(db_, "SELECT timestamp, data FROM messages WHERE topic_id = ? ORDER BY timestamp, id", -1,
                           &stmt_, nullptr) != SQLITE_OK) {
      *error = path_ + ": cannot read its messages (" + std::string(sqlite3_errmsg(db_)) + ").";
      return false;
    }
    sqlite3_bind_int64(stmt_, 1, topic);
    return true;
  }
  // The next selected message; false at the end, or with `error` on a damaged file.
  bool Next(uint64_t* t, const uint8_t** data, size_t* size, std::string* error) {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_DONE) return false;
    if (rc != SQLITE_ROW) {
      *error = path_ + ": a message cannot be read (" + std::string(sqlite3_errmsg(db_)) + "); the file is damaged.";
      return false;
    }
    *t = static_cast<uint64_t>(sqlite3_column_int64(stmt_, 0));
    *data = static_cast<const uint8_t*>(sqlite3_column_blob(stmt_, 1));
    *size = static_cast<size_t>(sqlite3_column_bytes(stmt_, 1));
    return true;
  }

 private:
  static std::string Text(sqlite3_stmt* q, int c) {
    const unsigned char* t = sqlite3_column_text(q, c);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  std::string path_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
  std::vector<Db3Topic> topics_;
};

// ---------------------------------------------------------------- topics over files

struct TopicSpan {
  std::string type;
  long count = 0;
  uint64_t first = UINT64_MAX, last = 0;
};

// Every topic of the files with its type, count and span. An MCAP file's
// summary gives the counts without a message read, but only the file's span:
// `exact` reads every message for each topic's own. A .db3's count and span
// of a topic cost a pass over its messages table: `only` names the topics
// they are found for (every topic when not given; none for "").
bool Topics(const std::vector<std::string>& files, Format format, std::map<std::string, TopicSpan>* out,
            std::string* error, bool exact = false, std::string* damage = nullptr,
            const std::optional<std::string>& only = std::nullopt) {
  for (const std::string& f : files) {
    if (format == Format::kDb3) {
      Db3 db;
      if (!db.Open(f, error)) return false;
      for (const Db3Topic& t : db.topics()) {
        TopicSpan& s = (*out)[t.name];
        s.type = t.type;
        if (only && t.name != *only && (only->empty() || t.name != *only + "/compressed")) continue;
        long count;
        int64_t first, last;
        if (!db.Span(t.id, &count, &first, &last, error)) return false;
        s.count += count;
        if (count > 0)
          s.first = std::min<uint64_t>(s.first, first), s.last = std::max<uint64_t>(s.last, last);
      }
      continue;
    }
    McapSummary summary;
    if (!exact && ReadSummary(f, &summary)) {
      for (const auto& [id, c] : summary.channels) {
        TopicSpan& s = (*out)[c.topic];
        s.type = c.type;
        s.count += summary.counts.count(id) ? static_cast<long>(summary.counts.at(id)) : 0;
        // The summary's statistics give the file's span, not each channel's: a channel's is the file's.
        if (s.count > 0) s.first = std::min(s.first, summary.start), s.last = std::max(s.last, summary.end);
      }
      continue;
    }
    McapScan scan;  // every message read (or no summary: a file cut off)
    if (!scan.Open(f, error)) return false;
    if (ReadSummary(f, &summary)) scan.Seed(summary.channels);
    uint16_t channel;
    uint64_t t;
    const uint8_t* data;
    size_t size;
    while (scan.Next(&channel, &t, &data, &size, error)) {
      const auto c = scan.channels().find(channel);
      if (c == scan.channels().end()) continue;
      TopicSpan& s = (*out)[c->second.topic];
      s.type = c->second.type, ++s.count, s.first = std::min(s.first, t), s.last = std::max(s.last, t);
    }
    if (!error->empty()) return false;
    for (const auto& [id, c] : scan.channels())
      if (!out->count(c.topic)) (*out)[c.topic].type = c.type;
    for (const std::string& d : scan.damage()) {
      long lost = 0;
      for (const auto& [id, n] : scan.lost()) lost += n;
      if (damage) *damage += (damage->empty() ? "" : "; ") + f + ": " + d;
      if (damage && lost > 0) *damage += " (" + std::to_string(lost) + " messages lost in all)";
    }
  }
  return true;
}

// A topic's messages over the files in order, decoded from CDR.
class Ros2TopicReader : public TopicReader {
 public:
  // `span`: the topic's count and time span, or nullptr to find them when
  // first asked (a .db3's cost a pass over its messages table).
  Ros2TopicReader(std::vector<std::string> files, Format format, const std::string& topic, const std::string& type,
                  const TopicSpan* span)
      : files_(std::move(files)), format_(format) {
    topic_ = topic, type_ = type;
    if (span) SetSpan(*span), std::call_once(spanned_, [] {});
  }
  long Count() const override {
    FindSpan();
    return count_;
  }
  double Rate() const override {
    FindSpan();
    return rate_;
  }
  std::string Damage() const override { return damage_; }

  bool Next(JointState* m) override {
    if (!Raw()) return false;
    Cdr c(data_, size_);
    std::string why;
    bool zero;
    if (!c.Start(&why) || !c.Header(&m->t, &zero, &m->frame_id) || !c.Strings(&m->name) || !c.Doubles(&m->position))
      return Bad(why.empty() ? "its CDR ends early" : why);
    if (zero) return Zero();
    if (m->position.size() != m->name.size())
      return Bad("it has " + std::to_string(m->name.size()) + " names and " + std::to_string(m->position.size()) +
                 " positions; a JointState needs one position per name");
    return true;
  }
  bool Next(Image* m) override {
    if (!Raw()) return false;
    Cdr c(data_, size_);
    std::string why;
    bool zero;
    if (!c.Start(&why) || !c.Header(&m->t, &zero, &m->frame_id)) return Bad(why.empty() ? "its CDR ends early" : why);
    if (zero) return Zero();
    if (type_ == kCompressedType) {
      m->compressed = true, m->width = m->height = m->step = 0;
      if (!c.String(&m->encoding) || !c.Bytes(&m->data)) return Bad("its CDR ends early");
      return true;
    }
    uint8_t big;
    m->compressed = false;
    if (!c.Get(&m->height) || !c.Get(&m->width) || !c.String(&m->encoding) || !c.Get(&big) || !c.Get(&m->step) ||
        !c.Bytes(&m->data))
      return Bad("its CDR ends early");
    return true;
  }

 private:
  // The next raw message of the topic, from the next file when one ends.
  bool Raw() {
    for (;;) {
      if (!open_) {
        if (file_ >= files_.size()) return false;
        if (!OpenFile()) return false;
      }
      uint64_t t;
      std::string error;
      bool got = false;
      if (db_) {
        got = db_->Next(&t, &data_, &size_, &error);
      } else {
        uint16_t channel;
        while ((got = mcap_->Next(&channel, &t, &data_, &size_, &error))) {
          if (channels_.count(channel)) break;
          // Without a summary a channel becomes known as the file is read.
          const auto c = mcap_->channels().find(channel);
          if (watch_all_ && c != mcap_->channels().end() && c->second.topic == topic_) {
            channels_.insert(channel);
            break;
          }
        }
      }
      if (got) {
        ++index_;
        return true;
      }
      if (!error.empty()) {
        error_ = error;
        return false;
      }
      if (mcap_) NoteDamage();
      db_.reset(), mcap_.reset(), open_ = false, ++file_;
    }
  }
  bool OpenFile() {
    const std::string& f = files_[file_];
    open_ = true;
    if (format_ == Format::kDb3) {
      db_ = std::make_unique<Db3>();
      if (!db_->Open(f, &error_)) return false;
      for (const Db3Topic& t : db_->topics())
        if (t.name == topic_) return db_->Select(t.id, &error_);
      db_.reset(), open_ = false, ++file_;  // not in this file
      return true;
    }
    mcap_ = std::make_unique<McapScan>();
    if (!mcap_->Open(f, &error_)) return false;
    McapSummary summary;
    channels_.clear();
    const bool has_summary = ReadSummary(f, &summary);
    if (has_summary) mcap_->Seed(summary.channels);
    if (has_summary && summary.has_chunk_index) {
      std::set<uint64_t> chunks;
      for (const auto& [id, c] : summary.channels)
        if (c.topic == topic_) {
          channels_.insert(id);
          chunks.insert(summary.chunks_of[id].begin(), summary.chunks_of[id].end());
        }
      mcap_->OnlyChunksWith(chunks);
    }
    watch_all_ = channels_.empty();
    return true;
  }
  void NoteDamage() {
    long lost = 0;
    for (const auto& [id, n] : mcap_->lost()) {
      const auto c = mcap_->channels().find(id);
      if (c != mcap_->channels().end() && c->second.topic == topic_) lost += n;
    }
    for (const std::string& d : mcap_->damage()) {
      damage_ += (damage_.empty() ? "" : "; ") + files_[file_] + ": " + d;
    }
    if (lost > 0) damage_ += ", " + std::to_string(lost) + " messages on " + topic_ + " lost with it";
  }
  bool Bad(const std::string& why) {
    error_ = files_[std::min(file_, files_.size() - 1)] + ": message " + std::to_string(index_) + " on " + topic_ +
             " cannot be read: " + why + ".";
    return false;
  }
  bool Zero() {
    error_ = files_[std::min(file_, files_.size() - 1)] + ": message " + std::to_string(index_) + " on " + topic_ +
             " has a header.stamp of 0, so its time is unknown: the publisher does not stamp its messages (set "
             "header.stamp where it publishes them, then record again).";
    return false;
  }

  std::vector<std::string> files_;
  Format format_;
  void SetSpan(const TopicSpan& s) const {
    count_ = s.count;
    const double span = s.count > 1 ? (NsSeconds(s.last) - NsSeconds(s.first)) : 0;
    rate_ = span > 0 ? (s.count - 1) / span : 0;
  }
  void FindSpan() const {
    std::call_once(spanned_, [this] {
      std::map<std::string, TopicSpan> topics;
      std::string error;
      if (Topics(files_, format_, &topics, &error, false, nullptr, topic_) && topics.count(topic_))
        SetSpan(topics.at(topic_));
      else
        count_ = -1, rate_ = 0;  // unknown: the files changed since they were opened
    });
  }
  mutable std::once_flag spanned_;
  mutable long count_ = -1;
  mutable double rate_ = 0;
  size_t file_ = 0;
  bool open_ = false, watch_all_ = false;
  std::unique_ptr<Db3> db_;
  std::unique_ptr<McapScan> mcap_;
  std::set<uint16_t> channels_;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
  long index_ = -1;
  std::string damage_;
};

}  // namespace

bool ReadInfo(const std::vector<std::string>& files, Format format, Info* info, std::string* error) {
  *info = Info();
  info->files = files;
  info->format = format == Format::kDb3 ? "ROS 2 bag (SQLite)" : "ROS 2 bag (MCAP)";
  std::map<std::string, TopicSpan> topics;
  if (!Topics(files, format, &topics, error, /*exact=*/true, &info->damage)) return false;
  uint64_t begin = UINT64_MAX, end = 0;
  for (const auto& [name, s] : topics) {
    TopicInfo t;
    t.topic = name, t.type = s.type, t.count = s.count;
    if (s.count > 0) t.first = NsSeconds(s.first), t.last = NsSeconds(s.last), begin = std::min(begin, s.first),
                     end = std::max(end, s.last);
    info->messages += s.count;
    info->topics.push_back(t);
  }
  if (info->messages > 0) info->begin = NsSeconds(begin), info->end = NsSeconds(end);
  for (const std::string& f : files) {
    FILE* h = std::fopen(f.c_str(), "rb");
    if (!h) continue;
    std::fseek(h, 0, SEEK_END);
    info->bytes += static_cast<uint64_t>(std::ftell(h));
    std::fclose(h);
  }
  return true;
}

std::unique_ptr<TopicReader> OpenTopic(const std::vector<std::string>& files, Format format, const std::string& topic,
                                       const std::string& kind, std::string* error) {
  // Every topic's name and type; a .db3's counts and spans wait until asked.
  std::map<std::string, TopicSpan> topics;
  if (!Topics(files, format, &topics, error, false, nullptr, "")) return nullptr;
  std::map<std::string, std::string> types;
  for (const auto& [t, s] : topics) types[t] = s.type;
  const std::string name =
      ChooseTopic(files, types, topic, kind,
                  kind == "joint_state" ? std::vector<std::string>{kJointStateType}
                                        : std::vector<std::string>{kImageType, kCompressedType},
                  kind == "joint_state" ? kJointStateType : "sensor_msgs/msg/Image or CompressedImage", error);
  if (name.empty()) return nullptr;
  const TopicSpan& s = topics.at(name);
  return std::make_unique<Ros2TopicReader>(files, format, name, s.type, format == Format::kDb3 ? nullptr : &s);
}

}  // namespace autocal::bag::ros2
