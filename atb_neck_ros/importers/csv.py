"""CSV records: one header row, one column per channel, a time column (the map's
``time_column``, default the first column; ``time_unit`` s or ms). CSV carries no units: the
map gives each channel's ``unit``."""

from __future__ import annotations

import csv as _csv
from pathlib import Path

import numpy as np

from ..errors import UserError
from .record import Record, SourceChannel, pre_trigger_time_zero

TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6}


def read(path, time_column: str | None = None, time_unit: str = "s") -> Record:
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            sample = fh.read(4096)
            fh.seek(0)
            try:
                dialect = _csv.Sniffer().sniff(sample, delimiters=",;\t")
            except _csv.Error:
                dialect = _csv.excel
            rows = list(_csv.reader(fh, dialect))
    except (OSError, UnicodeDecodeError) as e:
        raise UserError(f"{path}: not a readable CSV file ({e})") from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if len(rows) < 3:
        raise UserError(f"{path}: CSV needs a header row and at least two data rows")
    header = [h.strip() for h in rows[0]]
    bad = [k + 2 for k, r in enumerate(rows[1:]) if len(r) != len(header)]
    if bad:
        raise UserError(f"{path}: rows {bad[:5]} have a different number of columns than the "
                        f"header ({len(header)}: {', '.join(header)})")
    try:
        data = np.array([[float(x) if x.strip() else np.nan for x in r] for r in rows[1:]])
    except ValueError as e:
        raise UserError(f"{path}: non-numeric cell ({e})") from None
    tcol = header[0] if time_column is None else time_column
    if tcol not in header:
        raise UserError(f"{path}: time_column '{tcol}' not in the header "
                        f"({', '.join(header)})")
    if time_unit not in TIME_UNITS:
        raise UserError(f"{path}: time_unit '{time_unit}' (expected s, ms or us)")
    t = data[:, header.index(tcol)] * TIME_UNITS[time_unit]
    channels = {}
    for k, name in enumerate(header):
        if name == tcol:
            continue
        y = data[:, k]
        ok = np.isfinite(y) & np.isfinite(t)        # an empty cell: this channel ends earlier
        channels[name] = SourceChannel(name, t[ok], y[ok], "")
    t0, note = pre_trigger_time_zero(channels.values())
    return Record(str(path), "csv", channels, time_zero_s=t0, time_zero_note=note)
