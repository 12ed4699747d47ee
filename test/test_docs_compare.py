"""The comparer of quoted outputs (test/docs.py): text exactly, decimals within one unit in
their last printed digit, in the format the quote shows."""

import pytest

from test import docs

STEP = ("step 1: head_pitch               head-z RMS 0.7812 G; × noise floor: head_fz 13.85, "
        "head_fx 17.03, head_rate {rate}, all 108.64  (ambiguous)")


def test_last_digit_of_a_floor_multiple_may_differ_by_one():
    # the helmet chain's step 1 as quoted in docs/diagnosis.md and as another machine printed it
    docs.check_quoted([STEP.format(rate="186.89")], STEP.format(rate="186.88"))
    docs.check_quoted([STEP.format(rate="186.89")], STEP.format(rate="186.90"))


@pytest.mark.parametrize("printed", ["186.5", "186.50", "186.87", "186.9", "186.890", "-186.89",
                                     "186.89e0", "head_rate"])
def test_a_different_number_or_format_fails(printed):
    with pytest.raises(AssertionError, match="head_rate"):
        docs.check_quoted([STEP.format(rate="186.89")], STEP.format(rate=printed))


def test_text_and_integers_still_compare_exactly():
    with pytest.raises(AssertionError):
        docs.check_quoted([STEP.format(rate="186.89")],
                          STEP.format(rate="186.89").replace("ambiguous", "high"))
    with pytest.raises(AssertionError):
        docs.check_quoted([STEP.format(rate="186.89")],
                          STEP.format(rate="186.89").replace("step 1", "step 2"))
    with pytest.raises(AssertionError):
        docs.check_quoted(["fitted 590 samples"], "fitted 591 samples")


@pytest.mark.parametrize("quoted, printed, ok", [
    ("dm 2.71 ± 0.08 kg", "dm 2.72 ± 0.07 kg", True),
    ("dm 2.71 ± 0.08 kg", "dm 2.73 ± 0.08 kg", False),
    ("rate 1.5e-03 s", "rate 1.6e-03 s", True),
    ("rate 1.5e-03 s", "rate 1.7e-03 s", False),
    ("rate 1.5e-03 s", "rate 1.5e-04 s", False),
    ("c2 -0.01 N", "c2 0.00 N", True),
    ("version 1.2.3", "version 1.2.4", False),     # not a decimal: text
    ("bags/l7_0.5 ok", "bags/l7_0.6 ok", False),    # part of a name: text
    ("… head_rate 186.89 …", "x head_rate 186.88 y", True),
    ("at <time> 0.30 s", "at 20261219_205800 0.31 s", True),
])
def test_decimal_tokens(quoted, printed, ok):
    assert docs.line_matches(quoted, printed) is ok
