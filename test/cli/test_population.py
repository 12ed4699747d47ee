"""What `atb-neck population` shows a reader, on a population document made here (no fits):
the printed table's columns (every cell starts at its header's column, each interval says
what it is of) and the estimates figure's legend (an entry for every band drawn)."""

import pytest

from atb_neck_ros.cli import population as cli
from atb_neck_ros.cli import population_envelope as penv_cli
from test import atb

KEYS = ("effects.slip_joint.k1", "effects.slip_hardening.k2", "effects.slip_joint.c1")
UNITS = {KEYS[0]: "N/m", KEYS[1]: "N/m²", KEYS[2]: "N·s/m"}
PARAMS = {  # mean, mean_ci95, sd, sd_ci95 (of the SYNTHETIC cohort's run)
    KEYS[0]: (8459.0, [7513.0, 9523.0], 0.152, [0.101, 0.295]),
    KEYS[1]: (7.016e5, [6.027e5, 8.167e5], 0.197, [0.132, 0.379]),
    KEYS[2]: (255.5, [226.7, 288.0], 0.155, [0.104, 0.299]),
}


def population_doc():
    import math
    params = {}
    for k, (m, ci, sd, sci) in PARAMS.items():
        params[k] = {"unit": UNITS[k], "mean": m, "mean_ci95": ci, "sd": sd, "sd_ci95": sci,
                     "cv": math.sqrt(math.expm1(sd ** 2)), "covariate": None,
                     "range95": [m * math.exp(-1.96 * sd), m * math.exp(1.96 * sd)]}
    subjects = {f"C0{i}": {k: {"value": m * (1 + 0.05 * (i - 2)), "sigma": 0.02 * m}
                           for k, (m, *_) in PARAMS.items()} for i in range(1, 4)}
    corr = {a: {b: {"r": 0.1, "ci95": [-0.5, 0.6]} for b in KEYS} for a in KEYS}
    summ = {m: {"records": 3, "title": m, "head_fz_rms_G_median": 0.5, "head_fz_rms_G_max": 0.9,
                "head_fz_peak_abs_error_G_median": 0.3, "head_fz_peak_abs_error_G_max": 0.6}
            for m in ("loso", "own", "l7")}
    return {"synthetic": True, "provenance": "SYNTHETIC test cohort", "n_subjects": 3,
            "n_records": 9, "parameters": params, "subjects": subjects, "correlation": corr,
            "loso": {"summary": summ}, "left_out": [], "elapsed_s": 1.0,
            "outputs": {"population": "p.json", "subjects": "s.csv", "typical": "t.yaml",
                        "figures": []}}


def _starts(line):
    """Start columns of the cells of a table line (cells are 2+ spaces apart)."""
    first = len(line) - len(line.lstrip())
    return [i for i, ch in enumerate(line) if ch != " " and (i == first or line[i - 2:i] == "  ")]


def test_every_cell_starts_at_its_headers_column(capsys):
    cli._print_summary(population_doc(), KEYS, UNITS)
    lines = capsys.readouterr().out.splitlines()
    head = next(i for i, ln in enumerate(lines) if ln.strip().startswith("parameter"))
    cols = _starts(lines[head])
    assert len(cols) == 7, lines[head]
    assert set(lines[head + 1].strip()) <= {"─", " "}                      # the rule
    rows = lines[head + 2:head + 2 + len(KEYS)]
    for row in rows:
        assert _starts(row) == cols, "\n".join([lines[head], row])
    # each interval names what it is of, and every number has its unit
    header = lines[head]
    assert "typical: 95 % interval" in header and "spread: 95 % interval" in header
    assert "spread = the between-subject SD of ln(value); 95 % intervals of each" in \
        " ".join(lines[:head])
    assert "[7513, 9523] N/m" in rows[0] and "8459 N/m" in rows[0] and "15 %" in rows[0]
    assert "[6.027e+05, 8.167e+05] N/m²" in rows[1]


def test_every_band_of_the_estimates_figure_has_a_legend_entry():
    pytest.importorskip("matplotlib")
    import matplotlib.pyplot as plt
    fig = cli.estimates_figure(population_doc(), KEYS, UNITS)
    try:
        ax = fig.axes[0]
        legend = ax.get_legend()
        entries = [t.get_text() for t in legend.get_texts()]
        bands = [p for p in ax.patches]                     # axhspan: one patch per band
        assert len(bands) == 2
        for band in bands:
            assert not band.get_label().startswith("_"), "a band without a legend entry"
            assert band.get_label() in entries
        inner = max(bands, key=lambda b: b.get_alpha())       # the darker one
        assert "typical" in inner.get_label() and "95 % interval" in inner.get_label()
        assert len(entries) == len(set(entries)) == 4         # bands, mean line, subjects
    finally:
        plt.close(fig)


def _atb(*args, cwd):
    return atb.cli(*args, cwd=cwd)


@pytest.mark.parametrize("records, msg", [
    ("records: [{bag: nope_bag, subject: A}]", "nope_bag: bag not found (record nope_bag)"),
    ("records: []", "lists no records (add 'records:'"),
])
def test_a_bad_records_list_is_one_line_naming_the_file_and_leaves_no_folder(
        tmp_path, records, msg):
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    subjects = tmp_path / "cohort.yaml"
    subjects.write_text("subjects:\n" + "".join(
        f"  - {{id: {s}, height_m: 1.75, mass_kg: 75.0}}\n" for s in "ABC") + records + "\n")
    out = tmp_path / "pop"
    p = _atb("population", "--subjects", subjects, "--config",
             root / "config" / "l7_fitted.yaml", "-o", out, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    line = lines[0].removeprefix("atb-neck: error: ")
    assert not line.startswith("batch:"), line
    assert line.startswith(f"--subjects {subjects}: ") and msg in line, line
    assert "give bag directories" not in line               # the batch command's hint
    assert not out.exists(), "an output folder left behind by an input error"


def _subject_limit(kg, by, beyond=False):
    return {"dm_limit_kg": kg, "beyond_grid": beyond, "dm_max_grid_kg": kg, "limited_by": by}


def test_envelope_limit_text_names_the_cause():
    """The envelope --population line says what limits, or that even the lightest helmet
    fails and on which criterion (what population_envelope.json's limited_by says)."""
    from atb_neck_ros.design import population_envelope as penv
    every_fails = penv.population_limit([_subject_limit(None, "dri")] * 100, 0.95)
    text = penv_cli.population_limit_text(every_fails, 0.0)
    assert text == "none: even the lightest helmet (+0.00 kg) fails for 100 of 100 " \
                   "subjects, on seat pulse DRI", text
    mixed = [_subject_limit(2.5 + 0.01 * k, "moment" if k % 4 else "nij") for k in range(20)]
    text = penv_cli.population_limit_text(penv.population_limit(mixed, 0.95), 0.0)
    assert text == "2.51 kg, limited by upper-neck moment for 15 and peak Nij for 5 (20 of " \
                   "20 subjects reach a limit on the grid)", text
    every_passes = penv.population_limit([_subject_limit(3.0, None, True)] * 20, 0.95)
    assert penv_cli.population_limit_text(every_passes, 0.0) == \
        "≥ 3.00 kg (20 of 20 subjects pass the whole grid)"
    assert penv_cli.l7_limit_text(_subject_limit(None, "dri"), 0.5) == \
        "none: even the lightest helmet (+0.50 kg) fails, on seat pulse DRI"
    assert penv_cli.l7_limit_text(_subject_limit(1.2, "nij"), 0.5) == "1.20 kg, limited by peak Nij"


def test_parameter_labels_name_the_effect_where_two_share_a_name():
    """Two pitch joints' S1 read 'S1–S1' in the correlation line: each must say its joint."""
    from atb_neck_ros.cli.population import _short
    keys = ["effects.neck_pitch.S1", "effects.head_pitch.S1", "effects.slip_joint.k1"]
    assert [_short(k, keys) for k in keys] == ["neck_pitch.S1", "head_pitch.S1", "k1"]
    assert _short("effects.slip_joint.k1") == "k1"
