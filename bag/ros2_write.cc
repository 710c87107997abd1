// ROS 2 bags written without ROS: rosbag2's SQLite file (.db3) and MCAP
// (.mcap, zstd chunks with their message indexes and a summary that lists
// every chunk), each message CDR-encoded (XCDR1, little-endian). The layouts
// are the readers' in ros2.cc, from the same public specifications
// (mcap.dev/spec; rosbag2's sqlite3 storage tables and metadata.yaml).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include <sqlite3.h>
#include <yaml-cpp/yaml.h>
#include <zlib.h>
#include <zstd.h>

#include "bag/ros2.h"

namespace autocal::bag::ros2 {
namespace {

namespace fs = std::filesystem;

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the CDR and MCAP writers copy little-endian values as they are");

uint64_t Nanoseconds(double t) {
  uint32_t sec, nsec;
  SecondsToStamp(std::max(t, 0.0), &sec, &nsec);
  return uint64_t{sec} * 1000000000ULL + nsec;
}

// Little-endian bytes; `Cdr` aligns each primitive to its size counted from
// after the 4-byte encapsulation header, MCAP records do not align.
class Bytes {
 public:
  template <typename T>
  void Put(T v) {
    const size_t at = b_.size();
    b_.resize(at + sizeof(T));
    std::memcpy(b_.data() + at, &v, sizeof(T));
  }
  void Raw(const uint8_t* p, size_t n) { b_.insert(b_.end(), p, p + n); }
  void Raw(const std::string& s) { Raw(reinterpret_cast<const uint8_t*>(s.data()), s.size()); }
  std::vector<uint8_t>& data() { return b_; }

 protected:
  std::vector<uint8_t> b_;
};

class Cdr : public Bytes {
 public:
  Cdr() { b_ = {0x00, 0x01, 0x00, 0x00}; }  // CDR_LE
  template <typename T>
  void Put(T v) {
    while ((b_.size() - 4) % sizeof(T) != 0) b_.push_back(0);
    Bytes::Put(v);
  }
  void String(const std::string& s) {  // its length counts the terminating NUL
    Put(static_cast<uint32_t>(s.size() + 1));
    Raw(s);
    b_.push_back(0);
  }
  void Header(double t, const std::string& frame_id) {
    const uint64_t ns = Nanoseconds(t);
    Put(static_cast<int32_t>(ns / 1000000000ULL));
    Put(static_cast<uint32_t>(ns % 1000000000ULL));
    String(frame_id);
  }
  void Sequence(const std::vector<uint8_t>& d) {
    Put(static_cast<uint32_t>(d.size()));
    Raw(d.data(), d.size());
  }
};

std::vector<uint8_t> Encode(const JointState& m) {
  Cdr c;
  c.Header(m.t, m.frame_id);
  c.Put(static_cast<uint32_t>(m.name.size()));
  for (const std::string& n : m.name) c.String(n);
  c.Put(static_cast<uint32_t>(m.position.size()));
  for (double p : m.position) c.Put(p);
  c.Put(uint32_t{0});  // velocity
  c.Put(uint32_t{0});  // effort
  return std::move(c.data());
}

std::vector<uint8_t> Encode(const Image& m) {
  Cdr c;
  c.Header(m.t, m.frame_id);
  if (m.compressed) {
    c.String(m.encoding);
  } else {
    c.Put(m.height);
    c.Put(m.width);
    c.String(m.encoding);
    c.Put(uint8_t{0});  // is_bigendian
    c.Put(m.step);
  }
  c.Sequence(m.data);
  return std::move(c.data());
}

// The message definitions, as rosbag2 stores them in an MCAP schema
// ("ros2msg": the type's fields, then each type it uses after a line of 80 '=').
std::string Definition(const std::string& type) {
  const std::string rule(80, '=');
  std::string fields;
  if (type == kJointStateType)
    fields = "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n";
  else if (type == kImageType)
    fields = "std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n"
             "uint32 step\nuint8[] data\n";
  else
    fields = "std_msgs/Header header\nstring format\nuint8[] data\n";
  return fields + rule + "\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n" + rule +
         "\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
}

struct TopicCount {
  std::string type;
  uint64_t count = 0;
};

// What both formats share: encoding, the topics seen, the time span, and a
// bag folder's metadata.yaml.
class Ros2Writer : public Writer {
 public:
  bool Write(const std::string& topic, const JointState& m) override {
    return Add(topic, kJointStateType, Nanoseconds(m.t), Encode(m));
  }
  bool Write(const std::string& topic, const Image& m) override {
    return Add(topic, m.compressed ? kCompressedType : kImageType, Nanoseconds(m.t), Encode(m));
  }
  bool Close() override {
    if (!Finish()) return false;
    return folder_.empty() || WriteMetadata();
  }
  // A bag folder (rosbag2's layout): the file in it, and metadata.yaml at Close.
  void InFolder(const std::string& folder, const std::string& storage) { folder_ = folder, storage_ = storage; }

 protected:
  virtual bool Put(const std::string& topic, const std::string& type, bool first, uint64_t ns,
                   const std::vector<uint8_t>& cdr) = 0;
  virtual bool Finish() = 0;
  bool Fail(const std::string& what) {
    error_ = path_ + ": " + what;
    return false;
  }
  std::string path_;

 private:
  bool Add(const std::string& topic, const std::string& type, uint64_t ns, const std::vector<uint8_t>& cdr) {
    auto [it, first] = topics_.try_emplace(topic);
    if (first) {
      it->second.type = type;
      order_.push_back(topic);
    } else if (it->second.type != type) {
      return Fail("the topic " + topic + " already holds " + it->second.type + ", not " + type + ".");
    }
    ++it->second.count;
    begin_ = std::min(begin_, ns), end_ = std::max(end_, ns);
    return Put(topic, type, first, ns, cdr);
  }
  bool WriteMetadata() {
    uint64_t messages = 0;
    for (const auto& [topic, t] : topics_) messages += t.count;
    const uint64_t begin = messages ? begin_ : 0, duration = messages ? end_ - begin_ : 0;
    const std::string file = fs::path(path_).filename().string();
    YAML::Emitter y;
    y << YAML::BeginMap << YAML::Key << "rosbag2_bagfile_information" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "version" << YAML::Value << 5;
    y << YAML::Key << "storage_identifier" << YAML::Value << storage_;
    y << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds" << YAML::Value
      << duration << YAML::EndMap;
    y << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds_since_epoch"
      << YAML::Value << begin << YAML::EndMap;
    y << YAML::Key << "message_count" << YAML::Value << messages;
    y << YAML::Key << "topics_with_message_count" << YAML::Value << YAML::BeginSeq;
    for (const std::string& topic : order_) {
      y << YAML::BeginMap << YAML::Key << "topic_metadata" << YAML::Value << YAML::BeginMap;
      y << YAML::Key << "name" << YAML::Value << topic << YAML::Key << "type" << YAML::Value << topics_[topic].type;
      y << YAML::Key << "serialization_format" << YAML::Value << "cdr";
      y << YAML::Key << "offered_qos_profiles" << YAML::Value << "" << YAML::EndMap;
      y << YAML::Key << "message_count" << YAML::Value << topics_[topic].count << YAML::EndMap;
    }
    y << YAML::EndSeq;
    y << YAML::Key << "compression_format" << YAML::Value << "" << YAML::Key << "compression_mode" << YAML::Value << "";
    y << YAML::Key << "relative_file_paths" << YAML::Value << YAML::BeginSeq << file << YAML::EndSeq;
    y << YAML::Key << "files" << YAML::Value << YAML::BeginSeq << YAML::BeginMap;
    y << YAML::Key << "path" << YAML::Value << file;
    y << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds_since_epoch"
      << YAML::Value << begin << YAML::EndMap;
    y << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds" << YAML::Value
      << duration << YAML::EndMap;
    y << YAML::Key << "message_count" << YAML::Value << messages << YAML::EndMap << YAML::EndSeq;
    y << YAML::EndMap << YAML::EndMap;
    const std::string path = (fs::path(folder_) / "metadata.yaml").string();
    std::ofstream out(path);
    out << y.c_str() << "\n";
    if (!out.flush()) return Fail("cannot write " + path + ".");
    return true;
  }

  std::map<std::string, TopicCount> topics_;
  std::vector<std::string> order_;
  uint64_t begin_ = UINT64_MAX, end_ = 0;
  std::string folder_, storage_;
};

// ---------------------------------------------------------------- SQLite (.db3)

class Db3Writer : public Ros2Writer {
 public:
  ~Db3Writer() override {
    if (insert_) sqlite3_finalize(insert_);
    if (db_) sqlite3_close(db_);
  }
  bool Open(const std::string& path) {
    path_ = path;
    std::error_code ec;
    fs::remove(path, ec);
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK)
      return Fail("cannot create the SQLite file (" + std::string(db_ ? sqlite3_errmsg(db_) : "no memory") + ").");
    // rosbag2's tables; one transaction for the whole bag, as its writer batches them.
    return Exec("PRAGMA journal_mode=MEMORY; PRAGMA synchronous=OFF;"
                "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY, ros_distro TEXT NOT NULL);"
                "INSERT INTO schema VALUES (3, 'humble');"
                "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
                "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
                "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, "
                "timestamp INTEGER NOT NULL, data BLOB NOT NULL);"
                "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
                "BEGIN;") &&
           Prepare("INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)", &insert_);
  }

 protected:
  bool Put(const std::string& topic, const std::string& type, bool first, uint64_t ns,
           const std::vector<uint8_t>& cdr) override {
    if (first) {
      const int64_t id = static_cast<int64_t>(ids_.size()) + 1;
      ids_[topic] = id;
      sqlite3_stmt* q = nullptr;
      if (!Prepare("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", &q)) return false;
      sqlite3_bind_int64(q, 1, id);
      sqlite3_bind_text(q, 2, topic.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_text(q, 3, type.c_str(), -1, SQLITE_TRANSIENT);
      const int rc = sqlite3_step(q);
      sqlite3_finalize(q);
      if (rc != SQLITE_DONE) return Fail("cannot add the topic " + topic + " (" + sqlite3_errmsg(db_) + ").");
    }
    sqlite3_reset(insert_);
    sqlite3_bind_int64(insert_, 1, ids_[topic]);
    sqlite3_bind_int64(insert_, 2, static_cast<int64_t>(ns));
    sqlite3_bind_blob(insert_, 3, cdr.data(), static_cast<int>(cdr.size()), SQLITE_STATIC);
    if (sqlite3_step(insert_) != SQLITE_DONE) return Fail("cannot add a message (" + std::string(sqlite3_errmsg(db_)) + ").");
    return true;
  }
  bool Finish() override { return Exec("COMMIT;"); }

 private:
  bool Exec(const char* sql) {
    char* message = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &message) == SQLITE_OK) return true;
    const std::string what = message ? message : sqlite3_errmsg(db_);
    sqlite3_free(message);
    return Fail("cannot write the SQLite file (" + what + ").");
  }
  bool Prepare(const char* sql, sqlite3_stmt** q) {
    if (sqlite3_prepare_v2(db_, sql, -1, q, nullptr) == SQLITE_OK) return true;
    return Fail("cannot write the SQLite file (" + std::string(sqlite3_errmsg(db_)) + ").");
  }
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  std::map<std::string, int64_t> ids_;
};

// ---------------------------------------------------------------- MCAP


// An MCAP record's content.
class Record : public Bytes {
 public:
  void String(const std::string& s) {
    Put(static_cast<uint32_t>(s.size()));
    Raw(s);
  }
  // A byte-length-prefixed Map or Array whose entries `fill` writes.
  template <typename F>
  void Prefixed(F fill) {
    const size_t at = b_.size();
    Put(uint32_t{0});
    fill(*this);
    const uint32_t n = static_cast<uint32_t>(b_.size() - at - 4);
    std::memcpy(b_.data() + at, &n, 4);
  }
};

struct ChunkIndex {
  uint64_t start, end, offset, length, index_length, compressed, uncompressed;
  std::map<uint16_t, uint64_t> index_offsets;
};

class McapWriter : public Ros2Writer {
 public:
  ~McapWriter() override {
    if (f_) std::fclose(f_);
  }
  bool Open(const std::string& path) {
    path_ = path;
    f_ = std::fopen(path.c_str(), "wb");
    if (!f_) return Fail("cannot create the file (" + std::string(std::strerror(errno)) + ").");
    Emit(kMagic, 8);
    Record header;
    header.String("ros2");  // profile
    header.String("autocal");
    return EmitRecord(kHeader, header);
  }

 protected:
  bool Put(const std::string& topic, const std::string& type, bool first, uint64_t ns,
           const std::vector<uint8_t>& cdr) override {
    if (first) {
      const uint16_t id = static_cast<uint16_t>(channels_.size() + 1);
      if (!schemas_.count(type)) {
        Record s;
        s.Put(static_cast<uint16_t>(schemas_.size() + 1));
        s.String(type);
        s.String("ros2msg");
        s.String(Definition(type));
        schemas_[type] = static_cast<uint16_t>(schemas_.size() + 1);
        schema_records_.push_back(s.data());
        InChunk(kSchema, s.data());
      }
      Record c;
      c.Put(id);
      c.Put(schemas_[type]);
      c.String(topic);
      c.String("cdr");
      c.Prefixed([](Record&) {});  // no metadata
      channels_[topic] = id;
      channel_records_.push_back(c.data());
      InChunk(kChannel, c.data());
    }
    const uint16_t id = channels_[topic];
    index_[id].push_back({ns, chunk_.size()});
    Record m;
    m.Put(id);
    m.Put(sequence_[id]++);
    m.Put(ns);  // log time
    m.Put(ns);  // publish time
    m.Raw(cdr.data(), cdr.size());
    InChunk(kMessage, m.data());
    ++counts_[id];
    chunk_start_ = std::min(chunk_start_, ns), chunk_end_ = std::max(chunk_end_, ns);
    return chunk_.size() < kChunkSize || FlushChunk();
  }
  bool Finish() override {
    if (!FlushChunk()) return false;
    Record data_end;
    data_end.Put(uint32_t{0});  // no data-section CRC
    if (!EmitRecord(kDataEnd, data_end)) return false;
    // The summary: schemas, channels, statistics and chunk indexes, each group found by a summary offset.
    const uint64_t summary_start = at_;
    std::vector<std::pair<uint8_t, std::pair<uint64_t, uint64_t>>> groups;
    auto group = [&](uint8_t op, const std::vector<std::vector<uint8_t>>& records) {
      const uint64_t start = at_;
      for (const auto& r : records) EmitRecord(op, r);
      if (!records.empty()) groups.push_back({op, {start, at_ - start}});
    };
    group(kSchema, schema_records_);
    group(kChannel, channel_records_);
    Record stats;
    uint64_t messages = 0;
    for (const auto& [id, n] : counts_) messages += n;
    stats.Put(messages);
    stats.Put(static_cast<uint16_t>(schemas_.size()));
    stats.Put(static_cast<uint32_t>(channels_.size()));
    stats.Put(uint32_t{0});  // attachments
    stats.Put(uint32_t{0});  // metadata
    stats.Put(static_cast<uint32_t>(chunks_.size()));
    stats.Put(messages ? start_ : uint64_t{0});
    stats.Put(messages ? end_ : uint64_t{0});
    stats.Prefixed([&](Record& m) {
      for (const auto& [id, n] : counts_) m.Put(id), m.Put(n);
    });
    group(kStatistics, {stats.data()});
    std::vector<std::vector<uint8_t>> indexes;
    for (const ChunkIndex& c : chunks_) {
      Record r;
      r.Put(c.start);
      r.Put(c.end);
      r.Put(c.offset);
      r.Put(c.length);
      r.Prefixed([&](Record& m) {
        for (const auto& [id, offset] : c.index_offsets) m.Put(id), m.Put(offset);
      });
      r.Put(c.index_length);
      r.String("zstd");
      r.Put(c.compressed);
      r.Put(c.uncompressed);
      indexes.push_back(r.data());
    }
    group(kChunkIndex, indexes);
    const uint64_t offsets_start = at_;
    for (const auto& [op, span] : groups) {
      Record o;
      o.Put(op);
      o.Put(span.first);
      o.Put(span.second);
      EmitRecord(kSummaryOffset, o);
    }
    Record footer;
    footer.Put(summary_start);
    footer.Put(offsets_start);
    footer.Put(uint32_t{0});  // no summary CRC
    if (!EmitRecord(kFooter, footer) || !Emit(kMagic, 8)) return false;
    const bool closed = std::fclose(f_) == 0;
    f_ = nullptr;
    return closed || Fail("cannot finish the file (" + std::string(std::strerror(errno)) + ").");
  }

 private:
  // About a megabyte of records per chunk, as MCAP's own writers default to.
  static constexpr size_t kChunkSize = 1 << 20;

  void InChunk(uint8_t op, const std::vector<uint8_t>& content) {
    chunk_.push_back(op);
    const uint64_t n = content.size();
    const size_t at = chunk_.size();
    chunk_.resize(at + 8);
    std::memcpy(chunk_.data() + at, &n, 8);
    chunk_.insert(chunk_.end(), content.begin(), content.end());
  }
  bool FlushChunk() {
    if (chunk_.empty()) return true;
    std::vector<uint8_t> packed(ZSTD_compressBound(chunk_.size()));
    const size_t n = ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), 1);
    if (ZSTD_isError(n)) return Fail("cannot compress a chunk (" + std::string(ZSTD_getErrorName(n)) + ").");
    Record c;
    c.Put(chunk_start_);
    c.Put(chunk_end_);
    c.Put(static_cast<uint64_t>(chunk_.size()));
    c.Put(static_cast<uint32_t>(crc32(0L, chunk_.data(), static_cast<uInt>(chunk_.size()))));
    c.String("zstd");
    c.Put(static_cast<uint64_t>(n));
    c.Raw(packed.data(), n);
    ChunkIndex index{chunk_start_, chunk_end_, at_, 0, 0, n, chunk_.size(), {}};
    if (!EmitRecord(kChunk, c)) return false;
    index.length = at_ - index.offset;
    const uint64_t indexes_at = at_;
    for (auto& channel : index_) {
      std::vector<std::pair<uint64_t, uint64_t>>& entries = channel.second;  // a lambda takes no structured binding
      if (entries.empty()) continue;
      Record m;
      m.Put(channel.first);
      m.Prefixed([&](Record& a) {
        for (const auto& [t, offset] : entries) a.Put(t), a.Put(offset);
      });
      index.index_offsets[channel.first] = at_;
      if (!EmitRecord(kMessageIndex, m)) return false;
      entries.clear();
    }
    index.index_length = at_ - indexes_at;
    chunks_.push_back(index);
    start_ = std::min(start_, chunk_start_), end_ = std::max(end_, chunk_end_);
    chunk_.clear();
    chunk_start_ = UINT64_MAX, chunk_end_ = 0;
    return true;
  }
  bool EmitRecord(uint8_t op, Record& r) { return EmitRecord(op, r.data()); }
  bool EmitRecord(uint8_t op, const std::vector<uint8_t>& content) {
    uint8_t head[9] = {op};
    const uint64_t n = content.size();
    std::memcpy(head + 1, &n, 8);
    return Emit(head, 9) && Emit(content.data(), content.size());
  }
  bool Emit(const uint8_t* p, size_t n) {
    if (n > 0 && std::fwrite(p, 1, n, f_) != n) return Fail("cannot write (" + std::string(std::strerror(errno)) + ").");
    at_ += n;
    return true;
  }

  FILE* f_ = nullptr;
  uint64_t at_ = 0;
  std::vector<uint8_t> chunk_;
  uint64_t chunk_start_ = UINT64_MAX, chunk_end_ = 0, start_ = UINT64_MAX, end_ = 0;
  std::map<std::string, uint16_t> schemas_, channels_;
  std::vector<std::vector<uint8_t>> schema_records_, channel_records_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> index_;
  std::map<uint16_t, uint32_t> sequence_;
  std::map<uint16_t, uint64_t> counts_;
  std::vector<ChunkIndex> chunks_;
};

}  // namespace

std::unique_ptr<Writer> CreateWriter(const std::string& path, Format format, std::string* error) {
  const std::string ext = format == Format::kDb3 ? ".db3" : ".mcap";
  std::string file = path, folder;
  if (fs::path(path).extension() != ext) {
    // A bag folder, as `ros2 bag record -o NAME` makes one: NAME/NAME_0.ext and metadata.yaml.
    fs::path named(path);
    if (named.filename().empty()) named = named.parent_path();
    folder = named.string();
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) {
      *error = folder + ": cannot create the bag's folder (" + ec.message() + ").";
      return nullptr;
    }
    file = (fs::path(folder) / (fs::path(folder).filename().string() + "_0" + ext)).string();
  }
  std::unique_ptr<Ros2Writer> w;
  bool opened;
  if (format == Format::kDb3) {
    auto db3 = std::make_unique<Db3Writer>();
    opened = db3->Open(file);
    w = std::move(db3);
  } else {
    auto mcap = std::make_unique<McapWriter>();
    opened = mcap->Open(file);
    w = std::move(mcap);
  }
  if (!opened) {
    *error = w->Error();
    return nullptr;
  }
  if (!folder.empty()) w->InFolder(folder, format == Format::kDb3 ? "sqlite3" : "mcap");
  return w;
}

}  // namespace autocal::bag::ros2
