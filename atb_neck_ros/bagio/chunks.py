"""MCAP at the chunk level: whole topics in and out as arrays of equal-size messages.

Reading uses the file's summary (``mcap``'s reader: chunk indexes, channels) and each chunk's
message indexes, so the messages of the wanted channels are gathered with NumPy indexing
instead of one Python call per message; it is refused (:class:`Unsupported`) when the file is
not of the simple kind (no summary or message index, a compression we do not read): the
caller then takes rosbags' per-message path.

Writing is :class:`OrderedStorage`, the MCAP storage under rosbags' rosbag2 ``Writer``: it
holds the messages written (arrays of equal-size records, or single records) and puts them
on disk as chunks in log-time order, within a chunk and across chunks, with every CRC the
MCAP format has (chunk, data section, summary) — what a strict reader checks (``mcap doctor``,
a streaming reader returns messages in file order).
"""

from __future__ import annotations

import struct
import zlib
from io import BytesIO

import numpy as np

from .rows import rows_at, scatter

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
                lens = rows_at(b, off + 1, 8).view("<u8").ravel()
                if not (b[off] == MESSAGE_OP).all() or (lens < 22).any() or \
                        (off + 9 + lens > len(b)).any():
                    raise Unsupported("message index not at a message")
                log = log.astype(np.int64)
                if (lens == lens[0]).all():
                    data = rows_at(b, off, int(lens[0]) + 9) if whole else \
                        rows_at(b, off + HEAD, int(lens[0]) - 22)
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


# --- writing ----------------------------------------------------------------------------

CHUNK_BYTES = 1 << 20          # records per chunk, as rosbags and rosbag2 chunk (1 MiB)
try:                           # the same CRC-32, 30x faster (ISA-L: 15 µs/MiB, zlib 440 here)
    from isal.isal_zlib import crc32
except ImportError:            # pragma: no cover - the pinned requirements have it
    crc32 = zlib.crc32


class CrcFile:
    """A binary file that keeps the CRC-32 of what has been written to it."""

    def __init__(self, fh, crc: int = 0):
        self.fh, self.crc = fh, crc

    def write(self, data) -> int:
        self.crc = crc32(data, self.crc)
        return self.fh.write(data)

    def tell(self) -> int:
        return self.fh.tell()

    def flush(self) -> None:
        self.fh.flush()

    def fileno(self) -> int:
        return self.fh.fileno()

    def close(self) -> None:
        self.fh.close()


def record(channel_id: int, log_ns: int, data) -> bytes:
    """One MCAP message record (publish time = log time, sequence 0)."""
    return struct.pack("<BQHIQQ", MESSAGE_OP, 22 + len(data), channel_id, 0, log_ns,
                       log_ns) + bytes(data)


class OrderedStorage:
    """The MCAP file under rosbags' ``Writer`` (its ``StorageWriter`` interface: add_msgtype,
    add_connection, write, close, abort), plus :meth:`add_records` for arrays of records.

    Messages are held until :meth:`release` (up to a log time no later message will precede:
    each channel's messages arrive in log-time order, so the earliest of the channels' last
    log times; ``BagWriter`` asks once a chunk's worth is held) or :meth:`flush_all` (everything
    held: the caller promises nothing earlier follows — a recorder, whose log time is its
    clock) and go to disk sorted by log time (stable: ties keep the order written) as chunks
    of about ``CHUNK_BYTES``. ``out_of_order`` counts messages written after a later one was
    already on disk (a producer that broke the promise): 0 for every bag the project writes.
    """

    def __init__(self, path, compression=None, library: str = "atb_neck_ros"):
        from importlib.metadata import version
        self.path = path / f"{path.name}.mcap"
        self.bio = CrcFile(self.path.open("xb"))
        head = struct.pack("<I", 4) + b"ros2"
        lib = f"{library} (rosbags {version('rosbags')})".encode()
        head += struct.pack("<I", len(lib)) + lib
        self.bio.write(b"\x89MCAP0\r\n" + struct.pack("<BQ", 0x01, len(head)) + head)
        self.schemas, self.channels, self.chunks = [], [], []
        self.channel_stats, self.last_log = {}, {}
        self.message_start_time, self.message_end_time = 2 ** 63 - 1, 0
        self.held, self.singles, self.held_bytes = [], {}, 0
        self.on_disk_until, self.out_of_order = 0, 0

    # rosbags' StorageWriter interface --------------------------------------------------
    def add_msgtype(self, connection) -> None:
        from rosbags.rosbag2.storage_mcap import Schema, write_schema
        from rosbags.interfaces import MessageDefinitionFormat
        fmt = "ros2msg" if connection.msgdef.format == MessageDefinitionFormat.MSG else \
            "ros2idl"
        self.schemas.append(Schema(len(self.schemas) + 1, connection.msgtype, fmt,
                                   connection.msgdef.data))
        self._top(write_schema, self.schemas[-1])

    def add_connection(self, connection, offered_qos_profiles: str) -> None:
        from rosbags.rosbag2.storage_mcap import Channel, write_channel, write_string
        meta = BytesIO()
        write_string(meta, "offered_qos_profiles")
        write_string(meta, offered_qos_profiles)
        self.channels.append(Channel(connection.id, connection.msgtype, connection.topic,
                                     connection.ext.serialization_format, meta.getvalue()))
        self.channel_stats[connection.id] = 0
        self.last_log[connection.id] = -1
        self._top(write_channel, self.channels[-1], self.schemas)

    def _top(self, fn, *args) -> None:
        """A schema or channel record, at the top level (before any message that uses it)."""
        rec = BytesIO()
        fn(rec, *args)
        self.bio.write(rec.getvalue())

    def write(self, connection, timestamp: int, data) -> None:
        logs, recs = self.singles.setdefault(connection.id, ([], []))
        logs.append(timestamp)
        recs.append(record(connection.id, timestamp, data))
        self._count(connection.id, timestamp, timestamp, 1, HEAD + len(data))

    # arrays -----------------------------------------------------------------------------
    def add_records(self, channel_id: int, log_ns: np.ndarray, recs: np.ndarray) -> None:
        """N whole message records (N×(31+L) uint8, see :func:`records`) of one channel."""
        if not len(log_ns):
            return
        recs[:, 9:11] = np.frombuffer(struct.pack("<H", channel_id), np.uint8)
        self.held.append((np.asarray(log_ns, np.int64), channel_id, recs))
        self._count(channel_id, int(log_ns.min()), int(log_ns.max()), len(log_ns), recs.size)

    def _count(self, cid, lo, hi, n, size) -> None:
        self.channel_stats[cid] += n
        self.last_log[cid] = max(self.last_log[cid], hi)
        self.message_start_time = min(self.message_start_time, lo)
        self.message_end_time = max(self.message_end_time, hi)
        self.held_bytes += size

    def watermark(self) -> int:
        """No message still to come is earlier than this (each channel in log-time order)."""
        return min(self.last_log.values(), default=0)

    # putting messages on disk -------------------------------------------------------------
    def _take(self, until):
        """The held messages with log time < ``until`` (None: all), as [(log, cid, recs)]."""
        for cid, (logs, recs) in self.singles.items():
            if logs:
                self.held.append((np.array(logs, np.int64), cid, recs))
        self.singles = {}
        if until is None:
            out, self.held = self.held, []
            return out
        out, keep = [], []
        for log, cid, recs in self.held:
            m = log < until
            k = int(m.sum())
            if k == len(log):
                out.append((log, cid, recs))
            elif k == 0:
                keep.append((log, cid, recs))
            elif m[:k].all():                      # the usual case: in order, a prefix
                out.append((log[:k], cid, recs[:k]))
                keep.append((log[k:], cid, recs[k:]))
            else:
                pick = [r for r, x in zip(recs, m) if x] if isinstance(recs, list) else recs[m]
                rest = [r for r, x in zip(recs, m) if not x] if isinstance(recs, list) else \
                    recs[~m]
                out.append((log[m], cid, pick))
                keep.append((log[~m], cid, rest))
        self.held = keep
        return out

    def release(self, until=None) -> None:
        """Put the held messages with log time < ``until`` (None: all) on disk, in order."""
        parts = self._take(until)
        if not parts:
            return
        log = np.concatenate([p[0] for p in parts])
        part = np.repeat(np.arange(len(parts)), [len(p[0]) for p in parts])
        first = np.cumsum([0] + [len(p[0]) for p in parts])
        size = np.concatenate([np.full(len(p[0]), p[2].shape[1]) if isinstance(p[2], np.ndarray)
                               else np.fromiter(map(len, p[2]), np.int64, len(p[2]))
                               for p in parts])
        order = np.argsort(log, kind="stable")
        if log[order[0]] < self.on_disk_until:
            self.out_of_order += int(np.sum(log < self.on_disk_until))
        ends = np.cumsum(size[order])
        a = 0
        while a < len(order):              # chunks of about CHUNK_BYTES
            base = ends[a - 1] if a else 0
            b = max(a + 1, int(np.searchsorted(ends, base + CHUNK_BYTES, "right")))
            self._chunk(parts, order[a:b], log, part, first, ends[a:b] - base, size)
            a = b
        self.on_disk_until = max(self.on_disk_until, int(log.max()))
        self.held_bytes = sum(r.size if isinstance(r, np.ndarray) else sum(map(len, r))
                              for _, _, r in self.held)

    def flush_all(self) -> None:
        self.release(None)

    def _chunk(self, parts, idx, log, part, first, ends, size) -> None:
        total = int(ends[-1])
        dest = ends - size[idx]                     # each message's offset in the chunk
        buf = np.empty(total, np.uint8)
        pidx = part[idx]
        by = np.argsort(pidx, kind="stable")           # the chunk's messages, part by part
        cuts = np.flatnonzero(np.diff(pidx[by])) + 1
        for g in np.split(by, cuts):
            p = int(pidx[g[0]])
            local, at = idx[g] - first[p], dest[g]
            recs = parts[p][2]
            if isinstance(recs, np.ndarray):
                lo, hi = int(local[0]), int(local[-1])
                rows = recs[lo:hi + 1] if hi - lo + 1 == len(local) else recs[local]
                scatter(buf, at, rows)
            else:
                for o, i in zip(at.tolist(), local.tolist()):
                    r = recs[i]
                    buf[o:o + len(r)] = np.frombuffer(r, np.uint8)
        crc = crc32(buf)
        lo, hi = int(log[idx].min()), int(log[idx].max())
        bio = self.bio
        chunk_start = bio.tell()
        bio.write(struct.pack("<BQQQQIIQ", CHUNK_OP, 8 + 8 + 8 + 4 + 4 + 8 + total, lo, hi,
                              total, crc, 0, total))
        bio.write(memoryview(buf))
        chunk_end = bio.tell()
        cids = np.array([parts[p][1] for p in range(len(parts))])[pidx]
        by = np.argsort(cids, kind="stable")           # per channel, in log-time order
        offsets = []
        for g in np.split(by, np.flatnonzero(np.diff(cids[by])) + 1):
            cid = int(cids[g[0]])
            pairs = np.empty((len(g), 2), "<u8")
            pairs[:, 0], pairs[:, 1] = log[idx[g]], dest[g]
            raw = pairs.tobytes()
            offsets.append((cid, bio.tell()))
            bio.write(struct.pack("<BQHI", MESSAGE_INDEX_OP, 2 + 4 + len(raw), cid, len(raw))
                      + raw)
        ci = bytearray(struct.pack("<QQQQI", lo, hi, chunk_start, chunk_end - chunk_start,
                                   len(offsets) * 10))
        for cid, off in offsets:
            ci += struct.pack("<HQ", cid, off)
        ci += struct.pack("<QIQQ", bio.tell() - chunk_end, 0, total, total)
        self.chunks.append(bytes(ci))

    def close(self, version: int, metadata: str) -> None:
        """Everything held, then the data end (data-section CRC) and the summary: schemas,
        channels, chunk indexes, metadata index, statistics, summary offsets, footer (summary
        CRC), as the MCAP specification lays them out."""
        self.flush_all()
        bio = self.bio
        meta_start = bio.tell()
        sub = struct.pack("<I", 19) + b"serialized_metadata" + \
            struct.pack("<I", len(metadata.encode())) + metadata.encode()
        body = struct.pack("<I", 7) + b"rosbag2" + struct.pack("<I", len(sub)) + sub
        bio.write(struct.pack("<BQ", 0x0C, len(body)) + body)
        meta_end = bio.tell()
        bio.write(struct.pack("<BQI", 0x0F, 4, bio.crc))          # data end
        bio.crc = 0                                               # the summary's own CRC
        schema_start = bio.tell()
        from rosbags.rosbag2.storage_mcap import write_channel, write_schema
        for s in self.schemas:
            self._top(write_schema, s)
        channel_start = bio.tell()
        for c in self.channels:
            self._top(write_channel, c, self.schemas)
        chunk_start = bio.tell()
        for ci in self.chunks:
            bio.write(struct.pack("<BQ", CHUNK_INDEX_OP, len(ci)) + ci)
        mi_start = bio.tell()
        body = struct.pack("<QQI", meta_start, meta_end - meta_start, 7) + b"rosbag2"
        bio.write(struct.pack("<BQ", 0x0D, len(body)) + body)
        stats_start = bio.tell()
        cs = b"".join(struct.pack("<HQ", c, n) for c, n in sorted(self.channel_stats.items()))
        start = self.message_start_time if sum(self.channel_stats.values()) else 0
        body = struct.pack("<QHIIIIQQI", sum(self.channel_stats.values()), len(self.schemas),
                           len(self.channels), 0, 1, len(self.chunks), start,
                           self.message_end_time, len(cs)) + cs
        bio.write(struct.pack("<BQ", 0x0B, len(body)) + body)
        offsets_start = bio.tell()
        for op, a, b in ((0x03, schema_start, channel_start), (0x04, channel_start, chunk_start),
                         (CHUNK_INDEX_OP, chunk_start, mi_start), (0x0D, mi_start, stats_start),
                         (0x0B, stats_start, offsets_start)):
            if b > a:
                bio.write(struct.pack("<BQBQQ", 0x0E, 17, op, a, b - a))
        bio.write(struct.pack("<BQQQ", 0x02, 20, schema_start, offsets_start))
        bio.fh.write(struct.pack("<I", bio.crc) + b"\x89MCAP0\r\n")
        bio.close()

    def abort(self) -> None:
        self.bio.close()
