"""Writes the small seed inputs of fuzz/seeds/ from the committed fixtures of
tests/data/bags (the larger fixtures themselves are seeds too, referenced
where they are by fuzz/CMakeLists.txt):

  seeds/ros2msg/*.msg     the message definitions (schemas) of the MCAP
                          fixtures, and the kitchen-sink definition followed
                          by a NUL and its CDR message (the target's format)
  seeds/cdr/*.cdr         one message of each topic of the SQLite fixture
  seeds/sqlite/*.db3      the SQLite fixture cut to three messages per topic,
                          with 512-byte pages (a few KB instead of 104 KB), as
                          Humble writes it and as Iron does (with the
                          message_definitions table, filled from the MCAP
                          schemas), and one whose columns hold other types
                          than rosbag2 writes (TEXT, REAL and NULL stamps and
                          data, a cut message, an unknown topic id)

Run from the repository root: python3 fuzz/make_seeds.py"""
import json
import os
import sqlite3
import struct

BAGS = "tests/data/bags"
OUT = "fuzz/seeds"


def mcap_schemas(path):
    """{name: (encoding, text)} of the Schema records of an MCAP file whose
    chunks are uncompressed (short_plain.mcap)."""
    data = open(path, "rb").read()
    schemas = {}

    def records(buf, pos, end):
        while pos + 9 <= end:
            op = buf[pos]
            (length,) = struct.unpack_from("<Q", buf, pos + 1)
            body = pos + 9
            yield op, body, body + length
            pos = body + length

    def string(buf, pos):
        (n,) = struct.unpack_from("<I", buf, pos)
        return buf[pos + 4:pos + 4 + n].decode(), pos + 4 + n

    def scan(buf, pos, end):
        for op, body, stop in records(buf, pos, end):
            if op == 0x03:  # Schema
                name, p = string(buf, body + 2)
                encoding, p = string(buf, p)
                (n,) = struct.unpack_from("<I", buf, p)
                schemas[name] = (encoding, buf[p + 4:p + 4 + n].decode())
            elif op == 0x06:  # Chunk: start, end, uncompressed size, crc, compression, records
                p = body + 8 + 8 + 8 + 4
                compression, p = string(buf, p)
                (n,) = struct.unpack_from("<Q", buf, p)
                if compression == "":
                    scan(buf, p + 8, p + 8 + n)

    scan(data, 8, len(data) - 8)
    return schemas


def main():
    for d in ("ros2msg", "cdr", "sqlite"):
        os.makedirs(os.path.join(OUT, d), exist_ok=True)
    schemas = mcap_schemas(os.path.join(BAGS, "short_plain.mcap"))
    for name, (encoding, text) in sorted(schemas.items()):
        assert encoding == "ros2msg", (name, encoding)
        with open(os.path.join(OUT, "ros2msg", name.replace("/", "_") + ".msg"), "w") as f:
            f.write(text)
    kitchen = json.load(open(os.path.join(BAGS, "fixtures.json")))["kitchen_sink"]["definition"]
    with open(os.path.join(OUT, "ros2msg", "kitchen_sink_with_message.msg"), "wb") as f:
        f.write(kitchen.encode() + b"\0" + open(os.path.join(BAGS, "kitchen_sink.le.cdr"), "rb").read())

    src = sqlite3.connect(os.path.join(BAGS, "short_sqlite", "short_sqlite_0.db3"))
    topics = src.execute("SELECT id, name, type, serialization_format, offered_qos_profiles FROM topics").fetchall()
    messages = []
    for t in topics:
        rows = src.execute("SELECT topic_id, timestamp, data FROM messages WHERE topic_id = ? ORDER BY id LIMIT 3",
                           (t[0],)).fetchall()
        messages += rows
        with open(os.path.join(OUT, "cdr", t[2].replace("/", "_") + ".cdr"), "wb") as f:
            f.write(rows[0][2])
    for distro in ("humble", "iron"):
        out = os.path.join(OUT, "sqlite", distro + ".db3")
        if os.path.exists(out):
            os.remove(out)
        db = sqlite3.connect(out)
        db.execute("PRAGMA page_size = 512")
        for (sql,) in src.execute("SELECT sql FROM sqlite_master WHERE sql IS NOT NULL"):
            db.execute(sql)
        db.execute("INSERT INTO schema VALUES (3, ?)", (distro,))
        db.executemany("INSERT INTO topics VALUES (?, ?, ?, ?, ?)", topics)
        db.executemany("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)", messages)
        if distro == "iron":
            db.execute("CREATE TABLE message_definitions(id INTEGER PRIMARY KEY, topic_type TEXT NOT NULL, "
                       "encoding TEXT NOT NULL, encoded_message_definition TEXT NOT NULL, type_description_hash "
                       "TEXT NOT NULL)")
            for t in topics:
                encoding, text = schemas[t[2]]
                db.execute("INSERT INTO message_definitions (topic_type, encoding, encoded_message_definition, "
                           "type_description_hash) VALUES (?, ?, ?, '')", (t[2], encoding, text))
        db.commit()
        db.execute("VACUUM")
        db.close()
    # SQLite's columns hold any type whatever the table says: stamps as TEXT,
    # REAL and NULL, data as TEXT and NULL, a topic id that names no topic.
    out = os.path.join(OUT, "sqlite", "odd_column_types.db3")
    if os.path.exists(out):
        os.remove(out)
    db = sqlite3.connect(out)
    db.execute("PRAGMA page_size = 512")
    db.execute("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type TEXT, serialization_format TEXT, "
               "offered_qos_profiles TEXT)")
    db.execute("CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp INTEGER, data BLOB)")
    db.executemany("INSERT INTO topics VALUES (?, ?, ?, ?, ?)", topics)
    twist = messages[0][2]
    db.executemany("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                   [(1, "1700000000000000000", twist), (1, 1.7e18, twist), (1, None, twist),
                    (1, 1700000000100000000, "text"), (1, 1700000000200000000, None), (7, 1700000000300000000, twist),
                    (2, 1700000000400000000, messages[-1][2][:100])])
    db.commit()
    db.close()


if __name__ == "__main__":
    main()
