"""The diagnosis as a results object (statsmodels' idea): what ``diagnose`` returns.

A :class:`Diagnosis` is the docs/design.md §6 document itself — a dict of plain values
(noise, candidates, verdict, residual signature, …), read as ``d["verdict"]`` — with the
objects the next step goes on from as attributes, never as keys, so nothing internal reaches
a JSON document: ``fits`` ({"baseline": Fit, effect: Fit}, each fitted jointly with what the
config refits), ``problem`` (the fitting problem: the record on the fit's grid, its noise)
and ``chain_spec`` (the spec at the end of the greedy chain, which the residual signature
describes). A dict subclass pickles with its attributes (a pool worker's answer) as it is."""

from __future__ import annotations


class Diagnosis(dict):
    """One record's diagnosis (module docstring); ``to_json()`` and ``summary()``."""

    def __init__(self, doc: dict, *, fits: dict, problem, chain_spec):
        super().__init__(doc)
        self.fits, self.problem, self.chain_spec = fits, problem, chain_spec

    def to_json(self) -> dict:
        """The document as JSON holds it (``atb_neck_ros.jsondoc``)."""
        from ...jsondoc import plain
        return plain(dict(self))

    def summary(self) -> str:
        """The verdict and the candidates as ``atb-neck diagnose`` prints them."""
        from ..reporting.wording import explained_words
        from .verdict import verdict_words
        v = self["verdict"]
        lines = [f"verdict: {verdict_words(v)}: {v.get('reason', '')}"]
        for c in self["candidates"]:
            lines.append(f"  {c['effect']:24s} ΔBIC {c['delta_bic']:10.1f}  explained "
                         f"{explained_words(c['explained_fraction'])}  residual "
                         f"{c['residual_rms_over_noise']:.2f}× noise")
        lines.append("ΔBIC: change of the Bayesian information criterion against the config "
                     "as given (≤ −10: significant; lower is better); explained: share of the "
                     "config's residual energy the fit removes; residual: RMS in units of the "
                     "noise floor")
        return "\n".join(lines)


def diagnose_doc(r, d: Diagnosis) -> dict:
    """The diagnose JSON of a run and its diagnosis (``atb-neck diagnose --json``, batch):
    the run's baseline errors and failure windows, the diagnosis, the run's provenance."""
    from ..evaluation.compare import compare
    c = compare(r)
    out = {"baseline": {"rms": {k: v["rms"] for k, v in c["channels"].items()},
                        "iso18571": {k: v["iso18571"] for k, v in c["channels"].items()}},
           "failure_windows": [{k: w[k] for k in ("channel", "t_start", "t_end")}
                               for w in c["failure_windows"]],
           **d}
    if r.reconstruction:
        out["provenance"] = r.reconstruction
    return out
