"""Where a helmet's CG is, in the frames helmet designers use (thesis §5.1, Table 5.1, App. A).

Three frames, all head-fixed, x forward and z up, planar (x, z), metres:

* ``head_cg`` — from the model's head CG (the head segment: L7's head + HGU-26/P helmet +
  MBU-5/P mask), head frame: what the ``helmet_mass`` effect's dx, dz are;
* ``oc`` — from the occipital condyle (the upper neck joint): oc_to_head_cg + (dx, dz);
* ``tragion`` — from the thesis's anatomical origin (the midpoint of the ear canals' superior
  edges, the external auditory meati; Fig. 5.6), the frame Table 5.1 is measured in.

Orientation: App. A step 3 turns the anatomical frame into the ATB head segment's by 180°
about x (x forward, y right, z down); our head frame is the ATB's with z negated (model/
segments.py), so at zero joint angles it is the anatomical frame itself and the three frames
differ by translations only. Translation: App. A step 2 puts the combined head/helmet/mask CG
at (−0.1350, 0.0, 0.9115) in from the anatomical origin (the 0.0634 in lateral shift
neglected, as the thesis does). Eq. 5-2 puts the OC at (−0.92, −2.13) in from that CG (our
frame), so the OC is at (−1.055, −1.2185) in from the origin; Table 5.1 lists (−1.04, −1.22):
the thesis's own numbers differ by 0.015 in (0.38 mm) in x, Eq. 5-2's rounding. We anchor the
anatomical origin to the OC by App. A + Eq. 5-2, so L7's head CG lands exactly on App. A's
numbers and the OC frame is the model's own joint.
"""

from __future__ import annotations

from ..errors import UserError
from ..model.segments import IN, LB, L7

FRAMES = ("head_cg", "oc", "tragion")
DESCRIBE = {"head_cg": "from the head CG (head frame)",
            "oc": "from the occipital condyle",
            "tragion": "from the anatomical origin (ear canals, thesis Fig. 5.6)"}

# Thesis Table 5.1 / App. A, anatomical coordinates (x forward, z up), converted to m once
HEAD_CG_ANATOMICAL = (-0.1350 * IN, 0.9115 * IN)   # App. A step 2: head + helmet + mask CG
HEAD_ONLY_CG_ANATOMICAL = (-0.01 * IN, 1.12 * IN)  # Table 5.1, head alone
OC_ANATOMICAL_TABLE = (-1.04 * IN, -1.22 * IN)     # Table 5.1 (listed, not used: see above)
HEAD_ONLY_MASS = 9.43 * LB       # kg, §5.2 text (Table 5.1 prints 9.3 lb; 9.43 + 3.63 = 13.06)
HELMET_MASK_MASS = 3.63 * LB     # kg, §5.2: HGU-26/P helmet + MBU-5/P mask
# the OC from the anatomical origin, anchored as the module says (L7 geometry)
OC_ANATOMICAL = (HEAD_CG_ANATOMICAL[0] - L7.oc_to_head_cg[0],
                 HEAD_CG_ANATOMICAL[1] - L7.oc_to_head_cg[1])


def helmet_mask_cg_anatomical() -> tuple:
    """CG of L7's own helmet + mask (anatomical, m): the combined CG less the head's,
    by mass (Table 5.1 and §5.2)."""
    m, mh, mhm = HEAD_ONLY_MASS + HELMET_MASK_MASS, HEAD_ONLY_MASS, HELMET_MASK_MASS
    return tuple((m * c - mh * h) / mhm
                 for c, h in zip(HEAD_CG_ANATOMICAL, HEAD_ONLY_CG_ANATOMICAL))


def check_frame(frame: str) -> str:
    if frame not in FRAMES:
        raise UserError(f"--cg-frame {frame}: one of {', '.join(FRAMES)}")
    return frame


def _origin(frame: str, oc_to_head_cg) -> tuple:
    """The head CG's position in ``frame`` (m): what is added to a head-CG offset."""
    if frame == "head_cg":
        return (0.0, 0.0)
    ox, oz = oc_to_head_cg
    if frame == "oc":
        return (ox, oz)
    return (ox + OC_ANATOMICAL[0], oz + OC_ANATOMICAL[1])


def from_head_cg(frame: str, dx, dz, oc_to_head_cg=L7.oc_to_head_cg):
    """A point (dx, dz) from the head CG (head frame) → its coordinates in ``frame``.
    ``oc_to_head_cg``: the model's head CG from the OC (its segments, any helmet folded in)."""
    x0, z0 = _origin(check_frame(frame), oc_to_head_cg)
    return dx + x0, dz + z0


def to_head_cg(frame: str, x, z, oc_to_head_cg=L7.oc_to_head_cg):
    """Coordinates in ``frame`` → the offset from the head CG (head frame)."""
    x0, z0 = _origin(check_frame(frame), oc_to_head_cg)
    return x - x0, z - z0


def anatomical_to_frame(frame: str, x, z, oc_to_head_cg=L7.oc_to_head_cg):
    """A point given from the anatomical origin → ``frame``."""
    x0, z0 = _origin("tragion", oc_to_head_cg)
    return from_head_cg(frame, x - x0, z - z0, oc_to_head_cg)


def grid_to_head_cg(frame: str, xs, zs, oc_to_head_cg=L7.oc_to_head_cg):
    """An envelope's CG grid given in ``frame`` (x values, z values) → the helmet_mass
    effect's offsets from the head CG (dx values, dz values), rounded to 1e-12 m."""
    import numpy as np
    dx = np.round(to_head_cg(frame, np.asarray(xs, float), 0.0, oc_to_head_cg)[0], 12)
    dz = np.round(to_head_cg(frame, 0.0, np.asarray(zs, float), oc_to_head_cg)[1], 12)
    return dx, dz
