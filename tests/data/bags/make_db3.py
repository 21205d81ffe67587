"""Writes a rosbag2 sqlite3 storage file (the schema of rosbag2_storage_default_plugins,
Humble: tables schema, metadata, topics, messages) from the JSON that make_fixtures.mjs
passes: {topics: [{id, name, type, serialization_format, offered_qos_profiles}],
messages: [{topic_id, timestamp (ns string), data (base64 CDR)}]}.
Usage: python3 make_db3.py messages.json out.db3"""
import base64
import json
import os
import sqlite3
import sys

src, out = sys.argv[1], sys.argv[2]
with open(src) as f:
    bag = json.load(f)
if os.path.exists(out):
    os.remove(out)
db = sqlite3.connect(out)
db.executescript("""
CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);
CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);
CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);
CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, data BLOB NOT NULL);
CREATE INDEX timestamp_idx ON messages (timestamp ASC);
""")
db.execute("INSERT INTO schema VALUES (3, 'humble')")
for t in bag["topics"]:
    db.execute("INSERT INTO topics VALUES (?, ?, ?, ?, ?)",
               (t["id"], t["name"], t["type"], t["serialization_format"], t["offered_qos_profiles"]))
db.executemany("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
               ((m["topic_id"], int(m["timestamp"]), base64.b64decode(m["data"])) for m in bag["messages"]))
db.commit()
db.execute("VACUUM")
db.close()
