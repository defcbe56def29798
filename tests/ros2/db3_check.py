#!/usr/bin/env python3
"""rosbag2's SQLite storage, independently of proprio: Python's sqlite3 module and the tables as
rosbag2_storage_sqlite3 creates them (SqliteStorage::initialize in ros2/rosbag2; schema version 3
in Humble, 4 in Jazzy). Used by tests/ros2/bag2_test.cpp.

  db3_check.py inspect FILE.db3 OUT.json
      The schema row, each table's columns, the topics, message definitions and metadata rows,
      and per topic the number of messages, whether their timestamps ascend, and the first
      message's bytes (hex).
  db3_check.py write IN.json OUT.db3 VERSION
      A new bag of schema VERSION (3 or 4) with IN.json's topics and messages
      ({"topics": [{"name", "type"}], "messages": [{"topic", "timestamp", "hex"}]}), inserted in
      reverse order so that row ids do not follow time.
"""
import json
import sqlite3
import sys

CREATE = {
    3: [
        "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);",
        "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);",
        "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
        "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);",
        "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, data BLOB NOT NULL);",
        "CREATE INDEX timestamp_idx ON messages (timestamp ASC);",
    ],
}
CREATE[4] = [CREATE[3][0], CREATE[3][1],
             "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
             "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL,type_description_hash TEXT NOT NULL);",
             "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY,topic_type TEXT NOT NULL,encoding TEXT NOT NULL,"
             "encoded_message_definition TEXT NOT NULL,type_description_hash TEXT NOT NULL);",
             CREATE[3][3], CREATE[3][4]]


def inspect(path, out):
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    tables = [r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type='table' ORDER BY name")]
    result = {
        "integrity": db.execute("PRAGMA integrity_check").fetchone()[0],
        "schema": [list(r) for r in db.execute("SELECT schema_version, ros_distro FROM schema")],
        "columns": {t: [r[1] for r in db.execute(f"PRAGMA table_info({t})")] for t in tables},
        "topics": [dict(zip(("id", "name", "type", "serialization_format"), r))
                   for r in db.execute("SELECT id, name, type, serialization_format FROM topics ORDER BY id")],
        "metadata": [list(r) for r in db.execute("SELECT metadata_version, metadata FROM metadata")],
        "definitions": ([list(r) for r in db.execute(
            "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions")]
            if "message_definitions" in tables else None),
        "messages": {},
    }
    for t in result["topics"]:
        rows = db.execute("SELECT timestamp, data FROM messages WHERE topic_id = ? ORDER BY id", (t["id"],)).fetchall()
        stamps = [r[0] for r in rows]
        result["messages"][t["name"]] = {
            "count": len(rows), "ascending": stamps == sorted(stamps),
            "first_timestamp": stamps[0] if stamps else None,
            "first_hex": rows[0][1].hex() if rows else None}
    with open(out, "w") as f:
        json.dump(result, f)


def write(spec_path, out, version):
    spec = json.load(open(spec_path))
    db = sqlite3.connect(out)
    for stmt in CREATE[version]:
        db.execute(stmt)
    db.execute("INSERT INTO schema VALUES (?, ?)", (version, "jazzy" if version == 4 else "humble"))
    ids = {}
    for i, t in enumerate(spec["topics"], 1):
        ids[t["name"]] = i
        cols = (i, t["name"], t["type"], "cdr", "")
        if version == 4:
            db.execute("INSERT INTO topics VALUES (?, ?, ?, ?, ?, '')", cols)
        else:
            db.execute("INSERT INTO topics VALUES (?, ?, ?, ?, ?)", cols)
    for m in reversed(spec["messages"]):
        db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                   (ids[m["topic"]], m["timestamp"], bytes.fromhex(m["hex"])))
    db.commit()
    db.close()


if __name__ == "__main__":
    if sys.argv[1] == "inspect":
        inspect(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "write":
        write(sys.argv[2], sys.argv[3], int(sys.argv[4]))
    else:
        sys.exit(__doc__)
