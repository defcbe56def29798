#include "db3.h"

#include <sqlite3.h>

#include <functional>
#include <map>
#include <memory>

#include "proprio/core/error.h"

namespace proprio::db3 {
namespace {

using Db = std::unique_ptr<sqlite3, decltype(&sqlite3_close)>;
using Stmt = std::unique_ptr<sqlite3_stmt, decltype(&sqlite3_finalize)>;

[[noreturn]] void fail(sqlite3* db, const std::string& path, const std::string& what) {
  throw Error(path + ": " + what + ": " + (db ? sqlite3_errmsg(db) : "cannot open"));
}

Stmt prepare(sqlite3* db, const std::string& path, const std::string& sql) {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) != SQLITE_OK)
    fail(db, path, "not a rosbag2 SQLite bag (" + sql.substr(0, sql.find(' ', 7)) + ")");
  return Stmt(s, &sqlite3_finalize);
}

void exec(sqlite3* db, const std::string& path, const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "";
    sqlite3_free(err);
    throw Error(path + ": " + sql.substr(0, 40) + "...: " + msg);
  }
}

std::string text(sqlite3_stmt* s, int col) {
  const auto* p = sqlite3_column_text(s, col);
  return p ? reinterpret_cast<const char*>(p) : "";
}

// Steps `s` once: true for a row, false at the end; a failure names the file.
bool step(sqlite3* db, sqlite3_stmt* s, const std::string& path, const char* what) {
  const int rc = sqlite3_step(s);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db, path, what);
}

}  // namespace

mcap::Contents read(const std::string& path) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr);
  Db db(raw, &sqlite3_close);
  if (rc != SQLITE_OK) fail(raw, path, "cannot open as SQLite");
  mcap::Contents out;
  out.profile = "ros2";
  std::map<std::string, std::uint16_t> schema_of;  // type -> schema id
  {
    Stmt s = prepare(db.get(), path,
                     "SELECT id, name, type, serialization_format FROM topics ORDER BY id");
    while (step(db.get(), s.get(), path, "reading the topics table")) {
      const sqlite3_int64 id = sqlite3_column_int64(s.get(), 0);
      if (id < 1 || id > 65535)
        throw Error(path + ": topics table: id " + std::to_string(id) + " out of range");
      mcap::Channel ch;
      ch.id = static_cast<std::uint16_t>(id);
      ch.topic = text(s.get(), 1);
      const std::string type = text(s.get(), 2);
      ch.message_encoding = text(s.get(), 3);
      auto [it, added] = schema_of.emplace(type, static_cast<std::uint16_t>(schema_of.size() + 1));
      if (added) out.schemas[it->second] = {it->second, type, "ros2msg", ""};
      ch.schema_id = it->second;
      out.channels[ch.id] = ch;
    }
  }
  Stmt s = prepare(db.get(), path,
                   "SELECT id, topic_id, timestamp, data FROM messages ORDER BY timestamp, id");
  while (step(db.get(), s.get(), path, "reading the messages table")) {
    const sqlite3_int64 row = sqlite3_column_int64(s.get(), 0);
    const sqlite3_int64 topic = sqlite3_column_int64(s.get(), 1);
    const sqlite3_int64 t = sqlite3_column_int64(s.get(), 2);
    if (topic < 1 || topic > 65535 || out.channels.count(static_cast<std::uint16_t>(topic)) == 0)
      throw Error(path + ": messages table, row " + std::to_string(row) + ": topic_id " +
                  std::to_string(topic) + " names no topic");
    if (t < 0)
      throw Error(path + ": messages table, row " + std::to_string(row) + ": timestamp " +
                  std::to_string(t) + " before 1970");
    mcap::Message m;
    m.channel_id = static_cast<std::uint16_t>(topic);
    m.sequence = static_cast<std::uint32_t>(row);
    m.log_time = m.publish_time = static_cast<std::uint64_t>(t);
    const void* blob = sqlite3_column_blob(s.get(), 3);
    m.data.assign(static_cast<const char*>(blob),
                  static_cast<size_t>(sqlite3_column_bytes(s.get(), 3)));
    out.messages.push_back(std::move(m));
  }
  return out;
}

void write(const std::string& path, const std::vector<mcap::Schema>& schemas,
           const std::vector<mcap::Channel>& channels, const std::vector<mcap::Message>& messages,
           const std::vector<std::string>& offered_qos, ros2::Distro distro,
           const std::string& metadata) {
  sqlite3* raw = nullptr;
  const int rc =
      sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  Db db(raw, &sqlite3_close);
  if (rc != SQLITE_OK) fail(raw, path, "cannot create");
  const bool jazzy = distro == ros2::Distro::kJazzy;
  // rosbag2_storage_sqlite3's tables (SqliteStorage::initialize), schema 3 (Humble) or 4.
  exec(db.get(), path, "PRAGMA journal_mode=MEMORY; PRAGMA synchronous=OFF; BEGIN;");
  exec(db.get(), path,
       "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);"
       "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,"
       "metadata TEXT NOT NULL);");
  exec(db.get(), path,
       std::string("CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT "
                   "NULL,serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL") +
           (jazzy ? ",type_description_hash TEXT NOT NULL);" : ");"));
  if (jazzy)
    exec(db.get(), path,
         "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY,topic_type TEXT NOT NULL,"
         "encoding TEXT NOT NULL,encoded_message_definition TEXT NOT NULL,"
         "type_description_hash TEXT NOT NULL);");
  exec(db.get(), path,
       "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER "
       "NOT NULL, data BLOB NOT NULL);CREATE INDEX timestamp_idx ON messages (timestamp ASC);");
  auto run = [&](const std::string& sql, const std::function<void(sqlite3_stmt*)>& bind) {
    Stmt s = prepare(db.get(), path, sql);
    bind(s.get());
    if (sqlite3_step(s.get()) != SQLITE_DONE) fail(db.get(), path, "writing");
  };
  auto bind_text = [](sqlite3_stmt* s, int i, const std::string& v) {
    sqlite3_bind_text(s, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  };
  run("INSERT INTO schema (schema_version, ros_distro) VALUES (?, ?)", [&](sqlite3_stmt* s) {
    sqlite3_bind_int(s, 1, jazzy ? 4 : 3);
    bind_text(s, 2, jazzy ? "jazzy" : "humble");
  });
  run("INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?)", [&](sqlite3_stmt* s) {
    sqlite3_bind_int(s, 1, jazzy ? 9 : 5);
    bind_text(s, 2, metadata);
  });
  std::map<std::uint16_t, const mcap::Schema*> schema;
  for (const auto& sc : schemas) schema[sc.id] = &sc;
  for (size_t k = 0; k < channels.size(); ++k) {
    const mcap::Channel& c = channels[k];
    const std::string type = schema.at(c.schema_id)->name;
    run(std::string("INSERT INTO topics (id, name, type, serialization_format, "
                    "offered_qos_profiles") +
            (jazzy ? ", type_description_hash) VALUES (?, ?, ?, ?, ?, '')"
                   : ") VALUES (?, ?, ?, ?, ?)"),
        [&](sqlite3_stmt* s) {
          sqlite3_bind_int(s, 1, c.id);
          bind_text(s, 2, c.topic);
          bind_text(s, 3, type);
          bind_text(s, 4, c.message_encoding);
          bind_text(s, 5, offered_qos.at(k));
        });
  }
  if (jazzy)
    for (const auto& sc : schemas)
      run("INSERT INTO message_definitions (topic_type, encoding, encoded_message_definition, "
          "type_description_hash) VALUES (?, ?, ?, '')",
          [&](sqlite3_stmt* s) {
            bind_text(s, 1, sc.name);
            bind_text(s, 2, sc.encoding);
            bind_text(s, 3, sc.data);
          });
  Stmt ins =
      prepare(db.get(), path, "INSERT INTO messages (timestamp, topic_id, data) VALUES (?, ?, ?)");
  for (const auto& m : messages) {
    sqlite3_bind_int64(ins.get(), 1, static_cast<sqlite3_int64>(m.log_time));
    sqlite3_bind_int(ins.get(), 2, m.channel_id);
    sqlite3_bind_blob(ins.get(), 3, m.data.data(), static_cast<int>(m.data.size()), SQLITE_STATIC);
    if (sqlite3_step(ins.get()) != SQLITE_DONE) fail(db.get(), path, "writing a message");
    sqlite3_reset(ins.get());
  }
  ins.reset();  // every statement finalized before the database closes
  exec(db.get(), path, "COMMIT;");
  if (sqlite3_close(db.release()) != SQLITE_OK) throw Error(path + ": cannot close the database");
}

}  // namespace proprio::db3
