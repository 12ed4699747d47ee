"""Thesis geometry and L7 mass properties, in SI (SPEC §4; thesis eqs 5-1..5-7, Table 5.1).

Vectors are (x, z) in the seat frame at zero joint angles (x forward, z up): the thesis's ATB
vectors with z negated. Inches and lbf·s²·in are converted once, here.
"""

from dataclasses import dataclass

IN = 0.0254                       # m
LB = 0.45359237                   # kg
LBF_S2_IN = 4.4482216152605 * IN  # kg·m² per lbf·s²·in
G = 9.80665                       # m/s², 1 G


@dataclass(frozen=True)
class Segments:
    """Mass properties and joint geometry of the neck and head segments (torso is driven)."""

    neck_mass: float = 1.99 * LB                 # kg (GEBOD, thesis §5.2)
    neck_inertia: float = 0.0150 * LBF_S2_IN     # kg·m², Iyy (eq 5-3)
    head_mass: float = 13.06 * LB                # kg, head + helmet + mask (Table 5.1)
    head_inertia: float = 0.3575 * LBF_S2_IN     # kg·m², Iyy (eq 5-1)
    c7t1_to_neck_cg: tuple = (0.77 * IN, 1.63 * IN)   # eq 5-6
    c7t1_to_oc: tuple = (1.78 * IN, 4.17 * IN)        # eqs 5-6 + 5-7
    oc_to_head_cg: tuple = (0.92 * IN, 2.13 * IN)     # eq 5-2
    oc_to_head_imu: tuple = (0.92 * IN, 2.13 * IN)    # IMU point = head CG before added mass


L7 = Segments()

# The photogrammetry target on the oxygen mask, from the head IMU point in the head frame (m).
# Not in the thesis; a reconstruction assumption (mouth/nose level, ahead of the head CG),
# used by the L7 generator and by the head_disp comparison channel alike.
IMU_TO_MASK_TARGET = (0.144935, 0.046661)
