"""MCAP at the chunk level: whole topics in and out as arrays of equal-size messages.

Reading uses the file's summary (``mcap``'s reader: chunk indexes, channels) and each chunk's
message indexes, so the messages of the wanted channels are gathered with NumPy indexing
instead of one Python call per message. Writing builds a chunk of message records from arrays
and hands it to rosbags' MCAP storage writer, which keeps writing everything else (schemas,
channels with their QoS, statistics, chunk indexes, the rosbag2 metadata record and
metadata.yaml). Either returns None / is refused when the file or the messages are not of the
simple kind (no summary or message index, a compression we do not read, messages of varying
size): the caller then takes rosbags' per-message path.
"""

from __future__ import annotations

import struct
from io import BytesIO

import numpy as np

MESSAGE_OP, CHUNK_OP, MESSAGE_INDEX_OP, CHUNK_INDEX_OP = 0x05, 0x06, 0x07, 0x08
HEAD = 31                  # opcode u8, length u64, channel u16, sequence u32, log u64, pub u64


class Unsupported(Exception):
    """The file is not of the simple, indexed kind read here."""


def _decompress(data: bytes, compression: str, size: int) -> bytes:
    if compression == "":
        return data
    if compression == "zstd":
        try:
            from compression import zstd          # Python 3.14 / backports
        except ImportError:
            try:
                from backports import zstd
            except ImportError:
                raise Unsupported("zstd") from None
        return zstd.decompress(data)
    if compression == "lz4":
        import lz4.frame
        return lz4.frame.decompress(data)
    raise Unsupported(compression)


def summary(path):
    """(channels {id: (topic, schema name)}, chunk indexes) from the file's summary."""
    from mcap.reader import make_reader
    try:
        with open(path, "rb") as fh:
            s = make_reader(fh).get_summary()
    except Exception as e:  # noqa: BLE001 - any defect sends the caller to rosbags' reader
        raise Unsupported(str(e)) from None
    if s is None or not s.chunk_indexes:
        raise Unsupported("no summary")
    chans = {cid: (c.topic, s.schemas[c.schema_id].name if c.schema_id in s.schemas else "")
             for cid, c in s.channels.items()}
    if len({t for t, _ in chans.values()}) != len(chans):
        raise Unsupported("a topic on several channels")
    return chans, sorted(s.chunk_indexes, key=lambda c: c.chunk_start_offset)


def _chunk_messages(fh, ci, wanted):
    """{channel: (log ns, record offsets, records buffer)} of one chunk, from its indexes."""
    wanted = [c for c in ci.message_index_offsets if c in wanted]
    if not wanted:
        return {}
    if ci.message_index_length == 0:
        raise Unsupported("chunk without message index")
    fh.seek(ci.chunk_start_offset)
    raw = fh.read(ci.chunk_length + ci.message_index_length)
    if raw[0] != CHUNK_OP:
        raise Unsupported("chunk index points elsewhere")
    pos = 9 + 24 + 4
    n = struct.unpack_from("<I", raw, pos)[0]
    compression = raw[pos + 4:pos + 4 + n].decode()
    pos += 4 + n
    size = struct.unpack_from("<Q", raw, pos)[0]
    pos += 8
    records = _decompress(raw[pos:pos + size], compression, ci.uncompressed_size)
    out = {}
    for cid in wanted:
        at = ci.message_index_offsets[cid] - ci.chunk_start_offset
        if raw[at] != MESSAGE_INDEX_OP:
            raise Unsupported("bad message index")
        n = struct.unpack_from("<I", raw, at + 11)[0]
        pairs = np.frombuffer(raw, "<u8", n // 8, at + 15).reshape(-1, 2)
        out[cid] = (pairs[:, 0], pairs[:, 1].astype(np.int64), records)
    return out


def _rows(b: np.ndarray, starts: np.ndarray, n: int) -> np.ndarray:
    """The ``n`` bytes at each of ``starts`` in ``b``, as an N×n array (a strided view when
    the rows are evenly spaced, else a row gather through a sliding window: no index array
    of N×n elements)."""
    if len(starts) > 1:
        step = np.diff(starts)
        if (step == step[0]).all() and step[0] > 0:
            view = np.lib.stride_tricks.as_strided(b[starts[0]:], (len(starts), n),
                                                   (int(step[0]), 1), writeable=False)
            return view.copy()
    win = np.lib.stride_tricks.sliding_window_view(b, n) if n else np.zeros((len(b), 0),
                                                                            np.uint8)
    return win[starts]


def iter_chunks(path, topics, whole: bool = False):
    """The channel map {topic: schema name}, then per chunk {topic: (log ns int64, data)}
    for the ``topics`` (names; None = all): data is an N×L uint8 array when the chunk's
    messages of that topic are all L bytes (``whole``: the N×(31+L) message records, for a
    copy), else a list of bytes. Raises Unsupported for a file that is not indexed."""
    chans, chunks = summary(path)
    yield {t: s for t, s in chans.values()}
    wanted = {cid for cid, (topic, _) in chans.items() if topics is None or topic in topics}
    with open(path, "rb") as fh:
        for ci in chunks:
            got = {}
            for cid, (log, off, buf) in _chunk_messages(fh, ci, wanted).items():
                b = np.frombuffer(buf, np.uint8)
                if len(off) == 0:
                    continue
                if off.max() + HEAD > len(b):
                    raise Unsupported("message index beyond the chunk")
                lens = _rows(b, off + 1, 8).view("<u8").ravel()
                if not (b[off] == MESSAGE_OP).all() or (lens < 22).any() or \
                        (off + 9 + lens > len(b)).any():
                    raise Unsupported("message index not at a message")
                log = log.astype(np.int64)
                if (lens == lens[0]).all():
                    data = _rows(b, off, int(lens[0]) + 9) if whole else \
                        _rows(b, off + HEAD, int(lens[0]) - 22)
                else:
                    data = [bytes(buf[o + HEAD:o + 9 + n]) for o, n in
                            zip(off.tolist(), lens.tolist())]
                got[chans[cid][0]] = (log, data)
            yield got


def read_fixed(path, topics):
    """(``{topic: (schema name, log ns, data)}`` over the whole file in log-time order, data
    an N×L uint8 array or, for messages of varying size, a list of bytes; ``{topic: schema
    name}`` of every channel); see :func:`iter_chunks`."""
    it = iter_chunks(path, topics)
    chans = next(it)
    parts = {}
    for item in it:
        for topic, piece in item.items():
            parts.setdefault(topic, []).append(piece)
    out = {}
    for topic in (t for t in chans if topics is None or t in topics):
        ps = parts.get(topic)
        if not ps:
            out[topic] = (chans[topic], np.zeros(0, np.int64), np.zeros((0, 0), np.uint8))
            continue
        log = np.concatenate([p[0] for p in ps])
        order = np.argsort(log, kind="stable")
        if all(isinstance(p[1], np.ndarray) for p in ps) and \
                len({p[1].shape[1] for p in ps}) == 1:
            data = np.concatenate([p[1] for p in ps])[order]
        else:
            flat = [bytes(r) for p in ps for r in p[1]]
            data = [flat[i] for i in order.tolist()]
        out[topic] = (chans[topic], log[order], data)
    return out, chans


def records(channel_id: int, log_ns: np.ndarray, data: np.ndarray) -> np.ndarray:
    """MCAP message records (N×(31+L) uint8) for N messages of L bytes on one channel;
    publish time = log time, sequence 0 (as rosbags writes them)."""
    n, L = data.shape
    out = np.empty((n, HEAD + L), np.uint8)
    head = np.zeros(1, np.dtype({"names": ["op", "len", "cid"], "formats": ["u1", "<u8", "<u2"],
                                 "offsets": [0, 1, 9], "itemsize": HEAD}))
    head["op"], head["len"], head["cid"] = MESSAGE_OP, 22 + L, channel_id
    out[:, :HEAD] = head.view(np.uint8)                # sequence 0
    stamp = np.ascontiguousarray(log_ns, "<u8").view(np.uint8).reshape(n, 8)
    out[:, 15:23] = stamp
    out[:, 23:31] = stamp
    out[:, HEAD:] = data
    return out


def write_chunk(storage, writer, blocks, whole: bool = False) -> bool:
    """Append one chunk holding ``blocks`` [(connection, log ns, N×L data)] (``whole``: N×
    (31+L) message records as :func:`iter_chunks` gives them, re-labelled with the
    connection's channel id) to a rosbags
    ``McapWriter`` ``storage`` of ``writer`` (a rosbags Writer): the chunk record, its
    message indexes and its chunk index, plus the counts both keep. Returns False (nothing
    written) when the storage is not the one this was written against."""
    need = ("bio", "chunk", "chunks", "close_chunk", "channel_stats", "compression",
            "message_start_time", "message_end_time")
    if not all(hasattr(storage, k) for k in need) or storage.compression != "" or \
            not all(hasattr(writer, k) for k in ("counts", "min_timestamp", "max_timestamp")):
        return False
    blocks = [b for b in blocks if len(b[1])]
    if not blocks:
        return True
    if storage.chunk.msgs:
        storage.close_chunk()           # messages rosbags buffered
    elif storage.chunk.bio.tell():      # only schema and channel records: top level
        storage.bio.write(storage.chunk.bio.getvalue())
        storage.chunk.bio = BytesIO()
    parts, index, pos = [], [], 0
    t_lo, t_hi = min(int(b[1].min()) for b in blocks), max(int(b[1].max()) for b in blocks)
    for conn, log, data in blocks:
        if whole:
            rec = data
            rec[:, 9:11] = np.frombuffer(struct.pack("<H", conn.id), np.uint8)
        else:
            rec = records(conn.id, log, data)
        offs = pos + np.arange(len(rec), dtype=np.uint64) * np.uint64(rec.shape[1])
        index.append((conn.id, np.column_stack([np.asarray(log, np.uint64), offs])))
        parts.append(rec)
        pos += rec.size
    bio = storage.bio
    chunk_start = bio.tell()
    head = struct.pack("<BQQQQIIQ", CHUNK_OP, 8 + 8 + 8 + 4 + 4 + 8 + pos, t_lo, t_hi, pos, 0,
                       0, pos)
    bio.write(head)
    for rec in parts:
        bio.write(memoryview(np.ascontiguousarray(rec)).cast("B"))
    chunk_end = bio.tell()
    offsets = []
    for cid, pairs in index:
        offsets.append((cid, bio.tell()))
        raw = np.ascontiguousarray(pairs, "<u8").tobytes()
        bio.write(struct.pack("<BQHI", MESSAGE_INDEX_OP, 2 + 4 + len(raw), cid, len(raw)))
        bio.write(raw)
    ci = bytearray(struct.pack("<QQQQI", t_lo, t_hi, chunk_start, chunk_end - chunk_start,
                               len(offsets) * 10))
    for cid, off in offsets:
        ci += struct.pack("<HQ", cid, off)
    ci += struct.pack("<QIQQ", bio.tell() - chunk_end, 0, pos, pos)
    rec = BytesIO()
    rec.write(ci)
    storage.chunks.append(rec)
    for conn, log, _ in blocks:
        storage.channel_stats[conn.id] += len(log)
        writer.counts[conn.id] += len(log)
    storage.message_start_time = min(storage.message_start_time, t_lo)
    storage.message_end_time = max(storage.message_end_time, t_hi)
    writer.min_timestamp = min(writer.min_timestamp, t_lo)
    writer.max_timestamp = max(writer.max_timestamp, t_hi)
    return True
