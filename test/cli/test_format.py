"""The text layer of the CLI (atb_neck_ros/cli/format.py): aligned tables and a progress line
that refreshes in place on a terminal and prints a few plain lines when piped."""

import io

from atb_neck_ros.cli.format import Progress, table


class _Stream(io.StringIO):
    def __init__(self, tty):
        super().__init__()
        self._tty = tty

    def isatty(self):
        return self._tty


def test_table_aligns_columns_under_a_rule():
    lines = table([("a", "1 G"), ("longer", "22 G")], header=("quantity", "value"))
    assert lines[0].index("value") == lines[2].index("1 G") == lines[3].index("22 G")
    assert set(lines[1].strip()) <= {"─", " "}


def test_progress_on_a_terminal_rewrites_one_line():
    s = _Stream(tty=True)
    p = Progress("replay", stream=s)
    for k in range(1, 11):
        p(0.5 * k, 0.9)
    p.log("replay: stopped")                     # a log line starts below the progress line
    p.done()
    out = s.getvalue()
    assert out.count("\r") == 10 and out.count("\n") == 2
    assert out.endswith("5.0 s elapsed (bag 0.9 s + start-up)\x1b[K\nreplay: stopped\n")


def test_progress_piped_prints_a_few_lines():
    s = _Stream(tty=False)
    p = Progress("replay", stream=s, every_s=2.0)
    for k in range(1, 21):                       # 10 s at 0.5 s per call
        p(0.5 * k, 0.9)
    p.done()
    lines = s.getvalue().splitlines()
    assert 4 <= len(lines) <= 6 and "\r" not in s.getvalue()


def test_replay_table_says_when_the_recording_is_incomplete():
    from atb_neck_ros.cli.format import replay_table
    s = {"predicted_head_z_peak_G": 16.5, "predicted_head_z_peak_t_ms": 81.0,
         "max_compression_in": 0.9, "max_compression_mm": 23.0, "max_compression_t_ms": 80.0,
         "nij_peak": {"value": 0.2, "t_ms": 82.0, "mode": "CF"}, "dri": 13.0, "dri_limit": 18.0,
         **{f"min_margin_{k}": {"value": 1.0, "t_ms": 1.0}
            for k in ("axial_N", "shear_N", "moment_Nm", "nij")},
         "recorded": {"/seat/imu": {"recorded": 895, "expected": 895},
                      "/predicted/head/imu": {"recorded": 467, "expected": 895},
                      "/diagnostics": {"recorded": 40, "expected": None}}}
    text = "\n".join(replay_table(s))
    assert "INCOMPLETE" in text and "/predicted/head/imu 467 of 895" in text
    s["recorded"]["/predicted/head/imu"]["recorded"] = 895
    assert "complete" in "\n".join(replay_table(s)) and "INCOMPLETE" not in \
        "\n".join(replay_table(s))


def test_progress_gives_no_eta_until_a_few_items_are_done(capsys, monkeypatch):
    """A sweep's first run carries the pool's start-up: a line on it alone once said
    ~2440 s left for a 4 s run. The estimate waits for 5 runs and 5 % of them."""
    from atb_neck_ros.cli import format as fmt
    monkeypatch.setattr(fmt.sys.stderr, "isatty", lambda: False, raising=False)
    p = fmt.RunsProgress("envelope --population")
    for done in (1, 4, 70, 140, 1400):
        p(done, 1400)
    lines = capsys.readouterr().err.splitlines()
    assert "left" not in lines[0] and lines[0].endswith("s elapsed"), lines[0]
    assert "left" in lines[1] and "(10 %)" in lines[1], lines
    assert "left" not in lines[-1]                                   # done
    b = fmt.BatchProgress()
    b(0, 27, 0, 0, None, None, None)
    b(1, 27, 0, 0, 60.0, 26.0, {"status": "ok"})
    b(5, 27, 0, 0, 40.0, 33.0, {"status": "ok"})
    b(27, 27, 0, 0, 40.0, 0.0, {"status": "ok"})
    first, one, five, last = capsys.readouterr().err.splitlines()
    assert "ETA after 5 records computed" in first and "-- records/min" in one
    assert "ETA after 5" in one and "40.0 records/min; ETA 33 s" in five and "ETA 0 s" in last


def test_progress_eta_leaves_the_start_up_out(capsys, monkeypatch):
    """2.4 s of pool start-up before the first of 2600 runs, then 1 ms a run: at 10 % the
    estimate is what is left of the runs (2.3 s), not of the start-up spread over them."""
    from atb_neck_ros.cli import format as fmt
    monkeypatch.setattr(fmt.sys.stderr, "isatty", lambda: False, raising=False)
    clock = iter([0.0, 2.4, 2.4 + 0.259])
    monkeypatch.setattr(fmt.time, "perf_counter", lambda: next(clock))
    p = fmt.RunsProgress("envelope --population")
    p(1, 2600)
    p(260, 2600)
    line = capsys.readouterr().err.splitlines()[-1]
    assert line.endswith("2.7 s elapsed, ~2 s left"), line
