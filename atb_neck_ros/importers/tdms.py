"""NI TDMS records (LabVIEW drop towers), read with ``nptdms``.

Channels are named ``group/channel``. Timing is the NI waveform convention: ``wf_increment``
(s per sample) and ``wf_start_offset`` (s); a channel without them takes its times from the
map's ``time_channel`` (a ``group/channel`` of the same length). The unit is the channel's
``unit_string`` property (NI's), else ``unit``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import UserError
from .record import Record, SourceChannel, pre_trigger_time_zero, uniform_axis


def _nptdms():
    try:
        import nptdms
        return nptdms
    except ImportError:
        raise UserError("reading TDMS needs nptdms: pip install 'atb_neck_ros[import]' "
                        "(./scripts/venv installs it)") from None


def read(path, time_channel: str | None = None) -> Record:
    path = Path(path)
    nptdms = _nptdms()
    try:
        f = nptdms.TdmsFile.read(path)
    except Exception as e:  # noqa: BLE001 - nptdms raises many types for a bad file
        reason = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise UserError(f"{path}: not a readable TDMS file ({reason})") from None
    raw = {f"{g.name}/{c.name}": c for g in f.groups() for c in g.channels()}
    if not raw:
        raise UserError(f"{path}: TDMS file with no channels")
    t_ref = None
    if time_channel is not None:
        if time_channel not in raw:
            raise UserError(f"{path}: time_channel '{time_channel}' not in the file "
                            f"(channels: {', '.join(sorted(raw))})")
        t_ref = np.asarray(raw[time_channel][:], float)
    channels = {}
    for name, c in raw.items():
        if name == time_channel:
            continue
        y = np.asarray(c[:], float)
        props = c.properties
        if "wf_increment" in props:
            t = uniform_axis(name, float(props.get("wf_start_offset", 0.0)),
                             float(props["wf_increment"]), len(y))
        elif t_ref is not None:
            if len(t_ref) != len(y):
                raise UserError(f"{path}: {name} has {len(y)} samples but the time channel "
                                f"{time_channel} has {len(t_ref)}")
            t = t_ref
        else:
            raise UserError(f"{path}: {name} has no waveform timing (wf_increment); name a "
                            f"time_channel in the map")
        unit = str(props.get("unit_string", props.get("unit", "")))
        channels[name] = SourceChannel(name, t, y, unit)
    t0, note = pre_trigger_time_zero(channels.values())
    return Record(str(path), "tdms", channels, time_zero_s=t0, time_zero_note=note)
