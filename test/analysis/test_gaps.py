"""Holes in a recorded stream (analysis/stamp_gaps.py), against counts written down by hand."""

import numpy as np

from atb_neck_ros.analysis.recordings import stamp_gaps

MS = 1_000_000


def test_own_gaps_counts_missing_steps():
    t = np.r_[0:10, 14:20, 21:30] * MS                 # 10..13 and 20 missing
    g = stamp_gaps.own_gaps(t)
    assert (g.messages, g.missing, g.gaps) == (25, 5, 2)
    assert abs(g.longest_s - 5e-3) < 1e-12 and abs(g.at_s - 10e-3) < 1e-12
    assert stamp_gaps.own_gaps(np.arange(10) * MS).missing == 0
    assert stamp_gaps.own_gaps(np.r_[0:10, 0:10] * MS).missing == 0     # a loop is not a gap


def test_against_the_drive_finds_the_issue_hole():
    """Four predictions missing at 67-70 ms (the issue's hand-started run), one at 0 ms."""
    drive = np.arange(895) * MS
    pred = np.setdiff1d(drive, np.r_[0, 67, 68, 69, 70] * MS)
    g = stamp_gaps.against(pred, drive)
    assert (g.missing, g.gaps) == (5, 2)
    assert abs(g.at_s - 67e-3) < 1e-12 and abs(g.longest_s - 5e-3) < 1e-12   # 66 to 71 ms
    assert "5 messages missing" in g.describe() and "at 67.0 ms" in g.describe()
    assert stamp_gaps.against(drive, drive).missing == 0
