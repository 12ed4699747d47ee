"""Recover a recording whose writer died (SIGKILL, power cut, full disk): ``atb-neck reindex``.

A writer that dies leaves an MCAP without summary and footer, and perhaps no (or a stale)
metadata.yaml. MCAP is a sequence of records (opcode, uint64 length, body); everything up to
the last whole record is valid, so the file is scanned record by record (the ``mcap`` library
decodes schemas, channels, messages and chunks) until the first record that is cut off or does
not decode; whatever follows is dropped and counted. The messages found are written to a new
rosbag2 bag (metadata.yaml + an indexed MCAP with summary and footer), like
``ros2 bag reindex``; custom_data comes from the metadata.yaml the recorder refreshes while it
records. Every reader of the project (:func:`read_damaged`, called at the top of
``bagio.read_bag``) reads such a recording through a recovered copy, with one warning line.
"""

from __future__ import annotations

import atexit
import io
import shutil
import struct
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from mcap.data_stream import ReadDataStream
from mcap.opcode import Opcode
from mcap.records import Channel, Chunk, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk

from ..errors import UserError

MAGIC = b"\x89MCAP0\r\n"
_FOOTER = 1 + 8 + 20 + len(MAGIC)           # footer record + closing magic (MCAP spec)
BACKUP_SUFFIX = ".unindexed"                # reindex keeps the original file under this name


def warn(message: str) -> None:
    print(f"atb-neck: warning: {message}", file=sys.stderr)


@dataclass
class Recovery:
    """What a scan found: messages per topic, bytes kept and dropped."""

    source: Path
    counts: dict = field(default_factory=dict)      # topic -> messages recovered
    size: int = 0                                   # bytes in the damaged file(s)
    valid: int = 0                                  # bytes up to the last whole record
    skipped_topics: dict = field(default_factory=dict)   # topic -> why not recovered

    @property
    def dropped(self) -> int:
        return self.size - self.valid

    @property
    def messages(self) -> int:
        return sum(self.counts.values())

    def describe(self) -> str:
        per = ", ".join(f"{t} {n}" for t, n in sorted(self.counts.items())) or "none"
        text = (f"{self.messages} messages recovered ({per}); {self.dropped} trailing bytes "
                f"dropped")
        for t, why in self.skipped_topics.items():
            text += f"; {t} not recovered ({why})"
        return text


# --- what is damaged ------------------------------------------------------------------------

def _closed(mcap: Path) -> bool:
    """True if the file ends with an MCAP footer and magic (its writer closed it)."""
    try:
        size = mcap.stat().st_size
        if size < len(MAGIC) + _FOOTER:
            return False
        with mcap.open("rb") as fh:
            head = fh.read(len(MAGIC))
            fh.seek(-_FOOTER, 2)
            tail = fh.read()
    except OSError:
        return False
    return head == MAGIC and tail[-8:] == MAGIC and tail[0] == Opcode.FOOTER


def _metadata(bag_dir: Path) -> dict:
    try:
        return yaml.safe_load((bag_dir / "metadata.yaml").read_text())[
            "rosbag2_bagfile_information"] or {}
    except (OSError, yaml.YAMLError, KeyError, TypeError):
        return {}


def _mcap_files(path: Path) -> list:
    if path.is_file():
        return [path]
    listed = [path / p for p in (_metadata(path).get("relative_file_paths") or [])]
    return [p for p in listed if p.is_file()] or sorted(path.glob("*.mcap"))


def damage(path) -> str | None:
    """What is wrong with a bag a writer left behind, or None if it needs no recovery (a
    closed bag, or not a recording at all: ``read_bag`` says so itself)."""
    path = Path(path)
    if path.is_dir():
        files = sorted(path.glob("*.mcap"))    # no YAML parse: read_bag calls this every time
        if not files:
            return None
        open_ = [f.name for f in files if not _closed(f)]
        if not (path / "metadata.yaml").exists():
            return "no metadata.yaml" + (f", {open_[0]} not closed (no MCAP footer)"
                                         if open_ else "")
        if open_:
            return f"{open_[0]} not closed (no MCAP footer)"
        return None
    if path.is_file() and path.suffix == ".mcap" and not _closed(path):
        return "not closed (no MCAP footer)"
    return None


# --- scanning -------------------------------------------------------------------------------

def _top_records(fh, size):
    """(opcode, body) of each whole top-level record; the offset after the last one is
    yielded as ``(None, end)`` when the file ends or a record is cut off."""
    pos = len(MAGIC)
    while pos + 9 <= size:
        head = fh.read(9)
        op, length = head[0], struct.unpack("<Q", head[1:])[0]
        if op == 0 or pos + 9 + length > size:       # zero fill or a record cut off
            break
        body = fh.read(length)
        yield op, body, pos
        pos += 9 + length
    yield None, None, pos


def _decode(op, body):
    """The records in one top-level record (a chunk holds several)."""
    stream = ReadDataStream(io.BytesIO(body))
    if op == Opcode.CHUNK:
        return breakup_chunk(Chunk.read(stream), validate_crc=True)
    if op == Opcode.SCHEMA:
        return [Schema.read(stream)]
    if op == Opcode.CHANNEL:
        return [Channel.read(stream)]
    if op == Opcode.MESSAGE:
        return [Message.read(stream, len(body))]
    if op == Opcode.METADATA:
        return [Metadata.read(stream)]
    return []


def scan(mcap: Path, rec: Recovery):
    """Yield the records of ``mcap`` up to the last whole one; fills ``rec.valid``/``size``."""
    size = mcap.stat().st_size
    rec.size += size
    with mcap.open("rb") as fh:
        if fh.read(len(MAGIC)) != MAGIC:
            raise UserError(f"{mcap}: not an MCAP file (no MCAP magic at its start)")
        for op, body, pos in _top_records(fh, size):
            if op is None or op == Opcode.DATA_END:  # what follows DataEnd is the summary
                rec.valid += size if op == Opcode.DATA_END else pos
                return
            try:
                records = _decode(op, body)
            except Exception:  # noqa: BLE001 - a record that does not decode ends the data
                rec.valid += pos
                return
            yield from records


# --- rebuilding -----------------------------------------------------------------------------

def _custom_data(path: Path, metadata_records) -> dict:
    custom = {}
    meta = _metadata(path) if path.is_dir() else {}
    custom.update(meta.get("custom_data") or {})
    for m in metadata_records:                     # rosbags writes one at close, if it got there
        if m.name == "rosbag2":
            try:
                info = yaml.safe_load(m.metadata.get("serialized_metadata", "")) or {}
                custom.update(info.get("custom_data") or {})
            except yaml.YAMLError:
                pass
    return {k: str(v) for k, v in custom.items()}


def _hashes(path: Path) -> dict:
    """type -> RIHS01 hash from a (provisional) metadata.yaml, for types the store lacks."""
    meta = _metadata(path) if path.is_dir() else {}
    out = {}
    for t in meta.get("topics_with_message_count") or []:
        tm = t.get("topic_metadata") or {}
        if tm.get("type") and tm.get("type_description_hash"):
            out[tm["type"]] = tm["type_description_hash"]
    return out


def rebuild(src, out) -> Recovery:
    """Write what can be recovered from the recording ``src`` as a new closed bag ``out``."""
    from .typestore import TYPESTORE          # here: reading a closed bag needs neither
    from .writer import BagWriter
    src = Path(src)
    rec = Recovery(src)
    files = _mcap_files(src)
    if not files:
        raise UserError(f"{src}: no .mcap file to recover")
    hashes = _hashes(src)
    schemas, channels, metas = {}, {}, []
    with BagWriter(out) as w:
        for f in files:
            schemas.clear()
            channels.clear()
            for r in scan(f, rec):
                if isinstance(r, Schema):
                    schemas[r.id] = r
                elif isinstance(r, Channel):
                    channels[r.id] = r
                elif isinstance(r, Metadata):
                    metas.append(r)
                elif isinstance(r, Message) and r.channel_id in channels:
                    ch = channels[r.channel_id]
                    schema = schemas.get(ch.schema_id)
                    msgtype = schema.name if schema else ""
                    if ch.topic in rec.skipped_topics:
                        continue
                    if ch.topic not in rec.counts:
                        try:
                            _add_topic(w, TYPESTORE, ch.topic, msgtype, schema, hashes)
                        except Exception as e:  # noqa: BLE001 - an unknown, unhashable type
                            rec.skipped_topics[ch.topic] = f"type {msgtype}: {e}"
                            continue
                        rec.counts[ch.topic] = 0
                    w.write(ch.topic, msgtype, r.log_time, r.data)
                    rec.counts[ch.topic] += 1
        for k, v in _custom_data(src, metas).items():
            w.set_custom_data(k, v)
    return rec


def _add_topic(writer, store, topic, msgtype, schema, hashes):
    if msgtype in store.types:
        writer.add_topic(topic, msgtype)
        return
    if schema is None or msgtype not in hashes:
        raise ValueError("not in the ROS 2 Jazzy type store and no hash in metadata.yaml")
    writer.add_topic(topic, msgtype, msgdef=schema.data.decode(), rihs01=hashes[msgtype])


# --- reindex (in place) and reading through a recovered copy --------------------------------

def reindex(path, log=print) -> Recovery:
    """Mend ``path`` in place: a closed MCAP and a fresh metadata.yaml; the damaged file is
    kept beside it with suffix ``.unindexed``. Returns what was recovered."""
    path = Path(path)
    if not path.exists():
        raise UserError(f"{path}: no such bag")
    if path.is_file() and path.suffix != ".mcap":
        raise UserError(f"{path}: not a rosbag2 bag (expected a directory or a .mcap file)")
    what = damage(path)
    if what is None:
        if path.is_dir() and not _mcap_files(path):
            raise UserError(f"{path}: no .mcap file to reindex")
        log(f"reindex: {path}: nothing to mend (metadata.yaml and a closed MCAP present)")
        return Recovery(path)
    work = Path(tempfile.mkdtemp(prefix=f".{path.name}.reindex-", dir=path.parent))
    try:
        name = path.stem if path.is_file() else path.name
        rec = rebuild(path, work / name)
        if not rec.messages:
            raise UserError(f"{path}: {what}; no message could be recovered "
                            f"({rec.dropped} bytes unreadable)")
        new_mcap = work / name / f"{name}.mcap"
        if path.is_file():
            path.replace(path.with_name(path.name + BACKUP_SUFFIX))
            new_mcap.replace(path)
        else:
            for f in _mcap_files(path):
                f.replace(f.with_name(f.name + BACKUP_SUFFIX))
            new_mcap.replace(path / new_mcap.name)
            (work / name / "metadata.yaml").replace(path / "metadata.yaml")
    except OSError as e:
        raise UserError(f"{path}: cannot write the reindexed bag ({e.strerror or e})") from None
    finally:
        shutil.rmtree(work, ignore_errors=True)
    log(f"reindex: {path}: {what}; {rec.describe()}; the original is kept as "
        f"*{BACKUP_SUFFIX}")
    return rec


_recovered = {}       # (path, size, mtime) -> recovered copy, so a process warns once per bag


def read_damaged(path, read, **kw):
    """If ``path`` is a recording its writer left open, ``read`` (bagio.read_bag) it through a
    recovered temporary copy with one warning line; else None."""
    path = Path(path)
    what = damage(path)
    if what is None:
        return None
    files = _mcap_files(path)
    key = (str(path.resolve()), tuple((f.stat().st_size, f.stat().st_mtime_ns) for f in files))
    if key not in _recovered:
        tmp = Path(tempfile.mkdtemp(prefix="atb_neck_recovered_"))
        atexit.register(shutil.rmtree, tmp, True)
        copy = tmp / (path.stem if path.is_file() else path.name)
        rec = rebuild(path, copy)
        if not rec.messages:
            raise UserError(f"{path}: {what} and no message could be recovered; the file holds "
                            f"no whole record")
        warn(f"{path}: {what}: reading {rec.describe()}; `atb-neck reindex {path}` mends it")
        _recovered[key] = copy
    copy = _recovered[key]
    try:
        bag = read(copy, **kw)
    except UserError as e:
        raise UserError(str(e).replace(str(copy), str(path))) from None
    bag.path = path
    return bag
