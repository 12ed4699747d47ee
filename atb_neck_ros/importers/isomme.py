"""ISO-MME (ISO/TS 13499) test records: a ``.mme`` file, its directory, or a zip, read with
``pyisomme``; and the default map the 16-character channel codes imply.

Channel code (ISO/TS 13499, as ``pyisomme.Code`` splits it): test object [0], position [1],
main location [2:6] (``HEAD``, ``CHST``, ``SEAT``, ``SLED``, …), fine locations 1–3 [6:12],
physical dimension [12:14] (``AC`` acceleration, ``AV`` angular velocity, ``DS``
displacement), direction [14] (``X``/``Y``/``Z`` in the SAE J211 sign convention; ``1``/``2``/
``3`` are the same axes *divergent* from J211 and ``R`` is a resultant — neither is mapped by
default), filter class [15] (``0`` unfiltered, ``A`` CFC 1000, …, ``D`` CFC 60).

Every channel's time axis is relative to test time zero T0: "Time of first sample" (negative
for pre-trigger data) + k · "Sampling interval".
"""

from __future__ import annotations

import logging
import os
from pathlib import Path

import numpy as np

from ..errors import UserError
from .record import Record, SourceChannel
from ..topics import CHEST_IMU, CHEST_POSITION, HEAD_IMU, HEAD_POSITION, SEAT_IMU

TOPIC_OF = {("HEAD", "AC"): (HEAD_IMU, "linear_acceleration"),
            ("HEAD", "AV"): (HEAD_IMU, "angular_velocity"),
            ("HEAD", "DS"): (HEAD_POSITION, "point"),
            ("CHST", "AC"): (CHEST_IMU, "linear_acceleration"),
            ("CHST", "AV"): (CHEST_IMU, "angular_velocity"),
            ("CHST", "DS"): (CHEST_POSITION, "point"),
            ("SEAT", "AC"): (SEAT_IMU, "linear_acceleration"),
            ("SEAT", "AV"): (SEAT_IMU, "angular_velocity"),
            ("SLED", "AC"): (SEAT_IMU, "linear_acceleration")}   # only if no SEAT channel
# least processed first: unfiltered, CFC 1000 (two editions), prefiltered > CFC 1000, then
# ever lower channel classes
FILTER_PREFERENCE = "0APEBFCGDHLQS"


def _pyisomme():
    try:
        logging.getLogger("pyisomme").setLevel(logging.ERROR)
        os.environ.setdefault("TQDM_DISABLE", "1")      # pyisomme draws progress bars
        import pyisomme
        return pyisomme
    except ImportError:
        raise UserError("reading ISO-MME needs pyisomme: pip install 'atb_neck_ros[import]' "
                        "(./scripts/venv installs it)") from None


def is_isomme(path: Path) -> bool:
    if path.suffix.lower() == ".mme":
        return True
    if path.is_dir():
        return any(path.glob("*.mme")) or any(path.glob("*.MME"))
    if path.suffix.lower() == ".zip":
        import zipfile
        try:
            with zipfile.ZipFile(path) as z:
                return any(n.lower().endswith(".mme") for n in z.namelist())
        except zipfile.BadZipFile:
            return False
    return False


def read(path) -> Record:
    """All channels of the (first) test in ``path``, codes as names, units as stated."""
    path = Path(path)
    pyisomme = _pyisomme()
    try:
        tests = pyisomme.read(path)
    except Exception as e:  # noqa: BLE001 - pyisomme raises many types for a bad record
        reason = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise UserError(f"{path}: not a readable ISO-MME record ({reason})") from None
    tests = tests if isinstance(tests, list) else [tests]
    if not tests or not tests[0].channels:
        raise UserError(f"{path}: ISO-MME record with no channels")
    test = tests[0]
    channels = {}
    for ch in test.channels:
        t = np.asarray(ch.data.index, float)
        y = np.asarray(ch.data.iloc[:, 0], float)
        unit = "" if ch.unit is None else str(ch.get_info("Unit") or ch.unit.to_string())
        channels[str(ch.code)] = SourceChannel(str(ch.code), t, y, unit)
    notes = [f"{len(tests)} tests in the record; imported the first ({test.test_number})"] \
        if len(tests) > 1 else []
    return Record(str(path), "iso-mme", channels, time_zero_s=0.0,
                  time_zero_note="ISO-MME T0 (channel times are relative to it: 'Time of "
                                 "first sample' + k·'Sampling interval')",
                  axes="sae_j211", default_map=default_map(channels), notes=notes)


def _rank(code: str):
    fine = code[6:12]
    return (0 if fine == "000000" else 1, FILTER_PREFERENCE.find(code[15]) % 99, code)


def default_map(channels) -> list:
    """Map entries from the channel codes (module docstring). Where several channels name the
    same topic axis, the one at fine location 000000 and the least filtered wins; a tie that
    remains is left for :func:`resolve_default` to report."""
    groups = {}
    for code in channels:
        if len(code) != 16:
            continue
        key = (code[2:6], code[12:14])
        if key not in TOPIC_OF or code[14] not in "XYZ":
            continue
        topic, field = TOPIC_OF[key]
        groups.setdefault((topic, f"{field}.{code[14].lower()}", code[2:6]), []).append(code)
    seat_measured = any(k[0] == SEAT_IMU and k[2] == "SEAT" for k in groups)
    entries = []
    for (topic, field, loc), codes in sorted(groups.items()):
        if loc == "SLED" and seat_measured:
            continue
        codes = sorted(codes, key=_rank)
        best = [c for c in codes if _rank(c)[:2] == _rank(codes[0])[:2]]
        entry = {"source": codes[0], "topic": topic, "field": field}
        if len(best) > 1:
            entry["ambiguous"] = best
        if loc == "SLED":
            entry["note"] = "sled acceleration used as the seat drive (no SEAT channel)"
        entries.append(entry)
    return entries
